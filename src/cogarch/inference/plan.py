"""Planning an action sequence toward a goal concept by dynamic programming (paper §6).

The paper's §6: with a temporal module over the robot's states, "the Viterbi algorithm makes it
possible to plan long-term action sequences toward a specified goal state". The states are the
top-level concepts; the temporal module (:class:`~cogarch.temporal.Transitions`) gives
``A_ij = P(z_{t+1} = j | z_t = i)``, and the policy (Eq. 4) ``π(j | e_i)``, the robot's own
preference for the next concept. A plan from the current state is the path of concepts
``z_0, z_1, …, z_h`` (``1 ≤ h ≤ horizon`` moves) that ends in a goal concept and maximises

    log ẑ_{t, z_0} + Σ_{l=1..h} ( log A_{z_{l−1} z_l} + w log π(z_l | e_{z_{l−1}}) ),

with ``ẑ_t`` the robot's recognised state (Eq. 3), ``z_0`` the state the path starts from and
``w`` the configured ``policy_weight`` (0 by default: the transitions alone). The Viterbi
recursion finds the best path for every number of moves, and the most probable one is kept;
longer paths multiply more probabilities, so the shortest likely route wins. The transitions
are the temporal module's posterior means (:class:`~cogarch.temporal.Transitions`), in which a
move never seen is improbable but not impossible.

The hand constrains the path (Fig. 7B): with it empty the robot can only pick a toy up; a toy
held stays in the hand, the same toy (``w^O_t = w^O_{t−1}``), until it is cleaned up. The
recursion therefore runs over pairs (concept, category of the held toy or none), with the
concept's meaning (its most probable object category and motion, Eq. 9) deciding the moves: a
pick-up concept needs the hand empty (or, the idle pick-up, holding its object) and fills it
with its object; any other concept needs its object in the hand; a clean-up concept empties
it. The current hand is the state's (empty after a clean-up, else its object held), or what
the caller knows (``holding``). A learnt transition that breaks these rules (a recognition
error in training: grasping a toy, then "grasping" another) is thereby never planned. Where the
rules leave no path (concepts too few to tell every object and motion apart, after a short
learning), the transitions alone are planned with. Before any step is observed (no ``ẑ_t``)
every state is taken as equally likely.

Each planned concept is an action by Eqs. 1–2 (:func:`planned_action`): with the hand empty, the
candidate on the desk closest to the object the concept predicts is picked up (Eq. 2); holding,
the motion it predicts most is done (Eq. 1, its most probable motion rather than a draw).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cogarch.errors import InputError
from cogarch.inference.act import choose_object
from cogarch.names import MOTIONS

if TYPE_CHECKING:
    from cogarch.agent import IntegratedModel

__all__ = [
    "ConceptMeanings",
    "Plan",
    "PlannedStep",
    "concept_meanings",
    "hand_moves",
    "plan",
    "plan_from",
    "planned_action",
    "viterbi",
]

_PICK_UP = "pick_up"  # takes a toy from the desk into the empty hand
_RELEASE = "clean_up"  # puts the held toy away: the hand is empty again


@dataclass(frozen=True)
class PlannedStep:
    """One step of a plan: the top concept to reach, what it means, and its probability."""

    concept: int
    object: str
    """The name of the object category the concept predicts (Eq. 9)."""
    motion: str
    """The motion the concept predicts most (Eq. 1)."""
    probability: float
    """``P(concept | the concept before)`` by the learnt transitions."""

    def describe(self) -> str:
        """The step in words: ``pick up the ball`` or ``shake the ball``."""
        verb = self.motion.replace("_", " ")
        return f"{verb} the {self.object.replace('_', ' ')}"


@dataclass(frozen=True)
class Plan:
    """A path of top concepts from the current state to a goal (module docstring)."""

    start: int
    """The current state the path starts from (the most probable, by Viterbi)."""
    steps: tuple[PlannedStep, ...]
    goal: tuple[int, ...]
    log_score: float
    """The path's score: its log-probability, plus the policy's term when it is weighed."""


@dataclass(frozen=True)
class ConceptMeanings:
    """What every top concept predicts of the lower concepts that act (Eqs. 1, 2 and 9)."""

    objects: np.ndarray
    """``(K, K_O)``: ``P(z^O | e_k)``, the object category each top concept predicts."""
    motions: np.ndarray
    """``(K, n_motions)``: ``P(w^M | e_k)``, the motion each top concept predicts (Eq. 1)."""
    object_names: tuple[str, ...]
    """The name of each object category (``category i`` for unnamed ones)."""
    motion_names: tuple[str, ...]
    """The name of each motion, in the index order of the motion modality."""

    def object_of(self, k: int) -> str:
        """The name of the object category top concept ``k`` predicts most."""
        return self.object_names[int(np.argmax(self.objects[k]))]

    def motion_of(self, k: int) -> str:
        """The name of the motion top concept ``k`` predicts most."""
        return self.motion_names[int(np.argmax(self.motions[k]))]


def concept_meanings(model: IntegratedModel) -> ConceptMeanings:
    """Every top concept's predicted object category and motion (through the mMLDA's Eq. 9)."""
    action = model.config.action
    concepts = model.concepts_
    one_hot = np.eye(model.config.top.n_categories)
    objects = concepts.predict_concept(action.object_concept, one_hot)
    predicted = concepts.predict_concept(action.motion_concept, one_hot)
    motions = concepts.predict_modality(action.motion_concept, action.motion_modality, predicted)
    k_o = objects.shape[1]
    names = model.category_names_.get(action.object_concept)
    object_names = tuple(names) if names else tuple(f"category {i}" for i in range(k_o))
    motion_names = tuple(model.config.labels.get(action.motion_modality, MOTIONS))
    if len(motion_names) != motions.shape[1]:
        raise InputError(
            f"the {action.motion_modality} modality has {motions.shape[1]} values, "
            f"not the {len(motion_names)} labels configured"
        )
    return ConceptMeanings(
        objects / objects.sum(axis=1, keepdims=True),
        motions / motions.sum(axis=1, keepdims=True),
        object_names,
        motion_names,
    )


def viterbi(
    log_start: np.ndarray, log_step: np.ndarray, goal: Sequence[int], horizon: int
) -> tuple[list[int], float]:
    """The best path from a current state through at most ``horizon`` moves to a state of
    ``goal`` (the Viterbi recursion).

    ``log_start[i]`` scores i as the current state, ``log_step[i, j]`` the move from i to j
    (``-inf`` forbids it). Returns the path, the current state first, and its score, the best
    over every number of moves; fewer moves win a tie. An empty path means no goal can be
    reached.
    """
    log_start = np.asarray(log_start, dtype=np.float64)
    log_step = np.asarray(log_step, dtype=np.float64)
    k = log_start.shape[0]
    if log_step.shape != (k, k):
        raise InputError(f"log_step must have shape ({k}, {k}), got {log_step.shape}")
    goals = np.unique(np.asarray(goal, dtype=np.int64))
    if goals.size == 0 or goals.min() < 0 or goals.max() >= k:
        raise InputError(f"goal states must be among 0..{k - 1}, got {list(goal)}")
    if horizon < 1:
        raise InputError(f"horizon must be >= 1, got {horizon}")
    score = log_start
    back: list[np.ndarray] = []
    best_score, best_moves, best_end = -np.inf, 0, -1
    for moves in range(1, horizon + 1):
        total = score[:, None] + log_step
        back.append(np.argmax(total, axis=0))
        score = total.max(axis=0)
        end = int(goals[np.argmax(score[goals])])
        if score[end] > best_score:
            best_score, best_moves, best_end = float(score[end]), moves, end
    if best_moves == 0:
        return [], -np.inf
    path = [best_end]
    for pointers in reversed(back[:best_moves]):
        path.append(int(pointers[path[-1]]))
    return path[::-1], best_score


def hand_moves(meanings: ConceptMeanings) -> tuple[np.ndarray, np.ndarray] | None:
    """The moves the hand allows between (concept, held object) states (module docstring).

    State ``(k, h)``: concept k was the last step and the hand holds an object of category h
    (``h = K_O``: empty). Returns the ``(K, H, K, H)`` mask of allowed moves and, per concept,
    the hand after it; ``None`` if the motions have no pick-up or no clean-up to reason with.
    """
    names = meanings.motion_names
    if _PICK_UP not in names or _RELEASE not in names:
        return None
    obj = meanings.objects.argmax(axis=1)
    motion = meanings.motions.argmax(axis=1)
    k, empty = obj.shape[0], meanings.objects.shape[1]
    picks = motion == names.index(_PICK_UP)
    after = np.where(motion == names.index(_RELEASE), empty, obj)
    hand = np.arange(empty + 1)[:, None]  # h, against each concept j
    allowed = (hand == obj[None, :]) | (picks[None, :] & (hand == empty))  # (H, K)
    arrive = np.arange(empty + 1)[None, :] == after[:, None]  # (K, H'): the hand after j
    moves = allowed[None, :, :, None] & arrive[None, None, :, :]
    return np.broadcast_to(moves, (k, empty + 1, k, empty + 1)), after


def plan_from(
    model: IntegratedModel,
    state: np.ndarray | None,
    goal: int | Sequence[int],
    *,
    holding: bool | None = None,
    horizon: int | None = None,
    policy_weight: float | None = None,
) -> Plan:
    """A plan from the current state ``ẑ_t`` (``None``: not known) to ``goal`` (one top
    concept or several). ``holding`` says whether the hand holds a toy, when known; otherwise
    the state tells (module docstring). ``horizon`` and ``policy_weight`` default to the
    configuration's (:class:`~cogarch.agent_config.TemporalConfig`)."""
    settings = model.config.temporal
    horizon = settings.horizon if horizon is None else horizon
    weight = settings.policy_weight if policy_weight is None else policy_weight
    goals = [goal] if isinstance(goal, int | np.integer) else list(goal)
    transition = model.transitions().transition_
    k = transition.shape[0]
    belief = np.full(k, 1.0 / k) if state is None else np.asarray(state, dtype=np.float64)
    if belief.shape != (k,):
        raise InputError(f"the state must have {k} values, got shape {belief.shape}")
    log_step = np.log(transition)
    if weight > 0:
        log_step = log_step + weight * np.log(model.policy_.policy(np.eye(k)))
    meanings = concept_meanings(model)
    with np.errstate(divide="ignore"):
        log_start = np.log(belief)
    hands = hand_moves(meanings)
    path: list[int] = []
    if hands is not None:
        moves, after = hands
        h = moves.shape[1]
        if holding is None:  # the state tells: empty after a clean-up, else its object held
            held = after
        elif holding:  # the object the state is about is held
            held = meanings.objects.argmax(axis=1)
        else:
            held = np.full(k, h - 1)
        start = np.where(np.arange(h)[None, :] == held[:, None], log_start[:, None], -np.inf)
        step = np.where(moves, log_step[:, None, :, None], -np.inf)
        wanted = [g * h + i for g in goals for i in range(h)]
        path, score = viterbi(start.reshape(-1), step.reshape(k * h, k * h), wanted, horizon)
        path = [state_index // h for state_index in path]
    if not path:  # no hand rules, or concepts too coarse for them: the transitions alone
        path, score = viterbi(log_start, log_step, goals, horizon)
    if not path:
        raise InputError(f"no plan reaches the goal {goals} from this state")
    steps = tuple(
        PlannedStep(j, meanings.object_of(j), meanings.motion_of(j), float(transition[i, j]))
        for i, j in itertools.pairwise(path)
    )
    return Plan(path[0], steps, tuple(int(g) for g in goals), score)


def plan(
    model: IntegratedModel,
    observation: Mapping[str, np.ndarray] | None,
    goal: int | Sequence[int],
    *,
    utterances: Sequence[str] = (),
    previous: np.ndarray | None = None,
    holding: bool | None = None,
    horizon: int | None = None,
) -> Plan:
    """Plan from one step's observation (a row per sensor modality, and what the partner said)
    to ``goal``: the state ``ẑ_t`` is recognised (Eq. 3; ``previous``, ``ẑ_{t−1}``, for the
    temporal prior), then :func:`plan_from`. ``observation`` ``None`` means nothing has been
    observed yet."""
    state = None if observation is None else model.state(observation, utterances, previous)
    return plan_from(model, state, goal, holding=holding, horizon=horizon)


def planned_action(
    model: IntegratedModel, concept: int, candidates: np.ndarray | None, holding: bool
) -> tuple[int, int]:
    """``(candidate index, motion index)`` that carries out a planned concept (Eqs. 1–2).

    Holding: the concept's most probable motion (Eq. 1). Not holding: the candidate whose
    features are closest to the concept's predicted object (Eq. 2), picked up.
    """
    target = np.eye(model.config.top.n_categories)[concept]
    if holding:
        return 0, int(np.argmax(concept_meanings(model).motions[concept]))
    if candidates is None or len(candidates) == 0:
        raise InputError("not holding and no candidate object on the desk")
    index, _ = choose_object(model.concepts_, target, candidates, model.config.action)
    return index, MOTIONS.index(_PICK_UP)
