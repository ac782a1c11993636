"""Following instructions in the simulated world, and how well the robot does it (paper §6).

:func:`follow` carries out an :class:`~cogarch.tabletop.planning.instruct.Instruction` step by step:
the robot plans from its current state and hand to the goal
(:func:`~cogarch.inference.plan_from`), does the plan's first step (Eqs. 1–2), recognises the
step (its state, Eq. 3, and the object and motion it did, Fig. 5A) and plans again, until it
recognises its step as the goal's (it believes the goal reached) or ``max_steps`` steps are
done. The baseline follows the instruction with the policy alone: the next concept is the
policy's ``π(· | ẑ_t)`` (Eq. 4) with the instruction's top-concept posterior as a prior,
``z̄ ∝ π(· | ẑ_t) ⊙ P(z | sentence)`` (the posterior itself before the first step), acted on
by the model's own act (Fig. 5B); it stops by the same rule. Whether the instruction was
carried out is judged by the world's ground truth, not by the robot: some step did the asked
motion on an object of the asked category (and a pick-up must take the toy from the desk; the
pick-up while holding does not move).

:func:`evaluate_instructions` gives every object category × motion instruction (16, those of
the partner's lexicon, :func:`~cogarch.tabletop.world.lexicon.instruction_sentences`; the
Japanese ones use verb forms the partner never says) on the test toys, for several desk layouts,
from two starts: the hand empty, and the hand holding a toy of another category (picked up for
the robot before the instruction), which the robot must first put away.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.errors import InputError
from cogarch.tabletop.experiment.results import (
    FollowingScores,
    InstructionFollowing,
    InstructionResult,
    StartScores,
    UnderstoodInstruction,
)
from cogarch.tabletop.names import MOTIONS
from cogarch.tabletop.planning.instruct import Instruction, read_instruction
from cogarch.tabletop.planning.plan import (
    Recognised,
    concept_meanings,
    plan_from,
    planned_action,
    recognise,
)
from cogarch.tabletop.world import TabletopEnv
from cogarch.tabletop.world.lexicon import instruction_sentences
from cogarch.tabletop.world.objects import toy

__all__ = [
    "Outcome",
    "StepRecord",
    "evaluate_instructions",
    "follow",
    "hand_over",
    "instruction_sentences",
]

#: The two starts of the evaluation: the hand empty, or holding a toy of another category.
STARTS: Final = ("empty", "holding")


@dataclass(frozen=True)
class StepRecord:
    """One step of following an instruction, as the world saw it."""

    plan: tuple[str, ...]
    """The plan the step started, in words (empty for the baseline)."""
    object_id: str
    """The toy picked up or held."""
    motion: str
    """The motion done (the world's: ``pick_up`` when the hand was empty)."""
    was_holding: bool
    """Whether the hand held the toy before the step."""
    reward: float
    """The partner's reward."""
    utterances: tuple[str, ...]
    """What the partner said."""
    truth: dict[str, str]
    """The step's true object category, motion and reward sign."""
    state: int
    """The top concept the robot recognised after the step (argmax of ``ẑ_t``)."""
    recognised: tuple[str, str]
    """The object category and the motion the robot recognised in its step (Fig. 5A)."""


@dataclass(frozen=True)
class Outcome:
    """How following one instruction went."""

    steps: tuple[StepRecord, ...]
    reached: bool
    """Whether some step did what was asked, by the world's ground truth."""
    believed: bool
    """Whether the robot stopped because it recognised its step as the goal's."""
    no_plan: str | None = None
    """Why the robot stopped early without a plan, if it did."""


def _done(step: StepRecord, target: tuple[str, str]) -> bool:
    category, motion = target
    moved = motion != "pick_up" or not step.was_holding
    return (step.truth["object"], step.truth["motion"]) == target and moved


def follow(
    env: TabletopEnv,
    model: IntegratedModel,
    instruction: Instruction,
    obs: dict[str, Any],
    target: tuple[str, str],
    *,
    planner: bool = True,
    max_steps: int = 6,
    seen: Recognised | None = None,
) -> tuple[Outcome, dict[str, Any]]:
    """Carry out ``instruction`` from the world's observation ``obs`` (module docstring).

    ``target`` is the ``(category, motion)`` the world judges by; ``seen`` the robot's
    recognition of the step before, if it made one (it must have, if it holds a toy). Returns
    the outcome and the world's last observation.
    """
    goal = instruction.goal
    names = concept_meanings(model).object_names
    steps: list[StepRecord] = []
    believed, no_plan = False, None
    for _ in range(max_steps):
        holding = bool(obs["holding"])
        if holding and seen is None:
            raise InputError("the robot holds a toy it has not seen; give the step that took it")
        candidates = None if holding else obs["candidates"][obs["mask"] == 1]
        state = None if seen is None else seen.state
        planned: tuple[str, ...] = ()
        if planner:
            hand = seen.object if holding and seen is not None else None
            try:
                route = plan_from(model, state, goal, hand=hand)
            except InputError as exc:  # nothing the robot knows leads there
                no_plan = str(exc)
                break
            planned = tuple(step.describe() for step in route.steps)
            action = planned_action(model, route.steps[0].concept, candidates, holding)
        else:
            z_bar = (
                instruction.prior
                if state is None
                else model.next_concept(state) * instruction.prior
            )
            action = model.act(z_bar / z_bar.sum(), candidates, holding)
        obs, reward, _, _, info = env.step(np.asarray(action, dtype=np.int64))
        seen = recognise(model, info["observations"], info["utterances"], previous=state)
        recognised = (names[seen.object], seen.motion)
        steps.append(
            StepRecord(
                planned,
                str(info["object_id"]),
                str(info["motion"]),
                bool(info["was_holding"]),
                float(reward),
                tuple(info["utterances"]),
                dict(info["truth"]),
                int(np.argmax(seen.state)),
                recognised,
            )
        )
        if recognised == (goal.object, goal.motion):
            believed = True
            break
    reached = any(_done(step, target) for step in steps)
    return Outcome(tuple(steps), reached, believed, no_plan), obs


def hand_over(
    env: TabletopEnv, model: IntegratedModel, toy_id: str, candidate_ids: Sequence[str]
) -> tuple[dict[str, Any], Recognised]:
    """Pick ``toy_id`` up from the desk for the robot (the empty hand; ``candidate_ids``: the
    toy under each candidate, as the world reports them) and let it recognise that step."""
    if toy_id not in candidate_ids:
        on_desk = ", ".join(sorted(candidate_ids))
        raise InputError(f"{toy_id!r} is not on the desk; the toys there: {on_desk}")
    index = list(candidate_ids).index(toy_id)
    action = np.asarray([index, MOTIONS.index("pick_up")], dtype=np.int64)
    obs, _, _, _, info = env.step(action)
    return obs, recognise(model, info["observations"], info["utterances"])


def _start(
    env: TabletopEnv, model: IntegratedModel, layout: int, start: str, avoid: str, turn: int
) -> tuple[dict[str, Any], Recognised | None]:
    """Lay out the test toys with ``layout``; for the ``holding`` start, hand the robot a toy
    whose category is not ``avoid`` (the ``turn``-th such on the desk)."""
    obs, info = env.reset(seed=layout, options={"group": "test"})
    if start == "empty":
        return obs, None
    ids = info["candidate_ids"]
    others = [t for t in ids if toy(t).category != avoid]
    return hand_over(env, model, others[turn % len(others)], ids)


def _row(
    sentence: str,
    category: str,
    motion: str,
    instruction: Instruction | None,
    hits: dict[str, list[bool]],
) -> InstructionResult:
    """One instruction's line of the results: what it asks, what was understood, success."""
    understood = None
    if instruction is not None:
        goal = instruction.goal
        understood = UnderstoodInstruction(object=goal.object, motion=goal.motion)
    return InstructionResult(
        sentence=sentence,
        object=category,
        motion=motion,
        **{method: float(np.mean(h)) for method, h in hits.items()},
        understood=understood,
    )


def evaluate_instructions(
    env: TabletopEnv,
    model: IntegratedModel,
    layouts: Sequence[int],
    max_steps: int,
    sentences: Sequence[tuple[str, str, str]] | None = None,
) -> InstructionFollowing:
    """Success of the planner and of the policy-only baseline on every instruction (module
    docstring), for the desk layouts of ``layouts`` (reset seeds of the test group).
    ``sentences`` (``(sentence, category, motion)``) default to :func:`instruction_sentences`."""
    sentences = instruction_sentences() if sentences is None else list(sentences)
    methods = {"planner": True, "baseline": False}
    hits = {m: {s: [] for s in STARTS} for m in methods}
    lengths: dict[str, list[int]] = {m: [] for m in methods}
    rows = []
    for turn, (sentence, category, motion) in enumerate(sentences):
        row_hits: dict[str, list[bool]] = {m: [] for m in methods}
        try:
            instruction = read_instruction(model, sentence)
        except InputError:  # not understood: every trial of it fails
            for method in methods:
                for start in STARTS:
                    hits[method][start].extend([False] * len(layouts))
                row_hits[method] = [False] * (len(layouts) * len(STARTS))
            rows.append(_row(sentence, category, motion, None, row_hits))
            continue
        for layout in layouts:
            for start in STARTS:
                for method, planner in methods.items():
                    obs, seen = _start(env, model, layout, start, category, turn)
                    outcome, _ = follow(
                        env,
                        model,
                        instruction,
                        obs,
                        (category, motion),
                        planner=planner,
                        max_steps=max_steps,
                        seen=seen,
                    )
                    hits[method][start].append(outcome.reached)
                    row_hits[method].append(outcome.reached)
                    if outcome.reached:
                        lengths[method].append(len(outcome.steps))
        rows.append(_row(sentence, category, motion, instruction, row_hits))

    def summary(method: str) -> FollowingScores:
        every = [h for s in STARTS for h in hits[method][s]]
        return FollowingScores(
            success=float(np.mean(every)),
            n=len(every),
            by_start=StartScores(**{s: float(np.mean(hits[method][s])) for s in STARTS}),
            mean_steps=float(np.mean(lengths[method])) if lengths[method] else None,
        )

    understood = [
        r.understood is not None
        and r.understood == UnderstoodInstruction(object=r.object, motion=r.motion)
        for r in rows
    ]
    return InstructionFollowing(
        layouts=[int(s) for s in layouts],
        max_steps=max_steps,
        understood=float(np.mean(understood)),
        **{m: summary(m) for m in methods},
        sentences=rows,
    )
