"""Planning an action sequence toward a goal by dynamic programming (paper §6).

The paper's §6: with a temporal module over the robot's states, "the Viterbi algorithm makes it
possible to plan long-term action sequences toward a specified goal state". The states are the
top-level concepts; the temporal module (:class:`~cogarch.temporal.Transitions`) gives
``A_ij = P(z_{t+1} = j | z_t = i)``, and the policy (Eq. 4) ``π(j | e_i)``, the robot's own
preference for the next concept. A plan from the current state is the path of concepts
``z_0, z_1, …, z_h`` (``1 ≤ h ≤ horizon`` moves) that reaches the goal and maximises

    log ẑ_{t, z_0} + Σ_{l=1..h} ( log A_{z_{l−1} z_l} + w log π(z_l | e_{z_{l−1}}) ),

with ``ẑ_t`` the robot's recognised state (Eq. 3), ``z_0`` the state the path starts from and
``w`` the configured ``policy_weight`` (0 by default: the transitions alone). The Viterbi
recursion finds the best path for every number of moves, and the most probable one is kept;
longer paths multiply more probabilities, so the shortest likely route wins. The transitions
are the temporal module's posterior means, in which a move never seen is improbable but not
impossible.

**The hand.** A step's concept means an object category and a motion (the most probable of
each it predicts, Eq. 9 and Eq. 1), and the hand constrains which steps can follow which
(Fig. 7B): with the hand empty the robot can only pick a toy up, and it picks up the object
its concept predicts; a toy held stays in the hand, the same toy (``w^O_t = w^O_{t−1}``),
through grasps and shakes until a clean-up empties the hand. (The pick-up while holding, which
does nothing, is never planned.) The recursion therefore runs over pairs (concept, category of
the toy in the hand, or none). The motion concepts act on the held toy, whatever object they
predict: the top concepts are too few for every object × motion (24 of them for some 28 kinds
of step), so "grasp the ball" may have no concept of its own and is done by a grasping concept
while a ball is held. A learnt transition that no hand can make (a recognition error in
training: a pick-up of a spray can "followed" by the shake of a maraca) moves the hand nowhere
it could not go.

**The goal** (:class:`Goal`) is a motion on a toy of an object category: a path reaches it with
a step whose concept's motion is the goal's, done on a toy of the goal's category (for a
pick-up, picked from the desk).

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
from cogarch.experience import Episode
from cogarch.inference.act import choose_object, label_distribution
from cogarch.names import TOP
from cogarch.tabletop.names import MOTIONS

if TYPE_CHECKING:
    from cogarch.agent import IntegratedModel

__all__ = [
    "ConceptMeanings",
    "Goal",
    "Plan",
    "PlannedStep",
    "Recognised",
    "concept_meanings",
    "hand_moves",
    "plan",
    "plan_from",
    "planned_action",
    "recognise",
    "viterbi",
]

_PICK_UP = "pick_up"  # takes a toy from the desk into the empty hand
_RELEASE = "clean_up"  # puts the held toy away: the hand is empty again


@dataclass(frozen=True)
class Goal:
    """What the robot is asked to do: a motion on a toy of an object category (names)."""

    object: str
    motion: str


@dataclass(frozen=True)
class PlannedStep:
    """One step of a plan: the top concept to reach, what it does, and its probability."""

    concept: int
    object: str
    """The category of the toy the step acts on: for a pick-up, the object the concept predicts
    (Eq. 9); otherwise the toy in the hand."""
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
    """A path of top concepts from the current state to the goal (module docstring)."""

    start: int
    """The current state the path starts from (the most probable, by Viterbi)."""
    steps: tuple[PlannedStep, ...]
    goal: Goal
    log_score: float
    """The path's score: its log-probability, plus the policy's term when it is weighed."""


@dataclass(frozen=True)
class Recognised:
    """What the robot recognised of one step (Fig. 5A): its state and what it did."""

    state: np.ndarray
    """``ẑ_t``, the top-concept posterior (Eq. 3)."""
    object: int
    """The most probable object category of the step (the toy picked up or held)."""
    motion: str
    """The most probable motion of the step."""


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


def _names(model: IntegratedModel, n_objects: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The names of the object categories and of the motion modality's values."""
    action = model.config.action
    names = model.category_names_.get(action.object_concept)
    objects = tuple(names) if names else tuple(f"category {i}" for i in range(n_objects))
    return objects, tuple(model.config.labels.get(action.motion_modality, MOTIONS))


def _motions(model: IntegratedModel, posterior: np.ndarray) -> np.ndarray:
    """``P(w^M | ·)`` per motion from posteriors ``(n, K_M)`` over the motion concept's
    categories (Eq. 1), through the robot's motor repertoire when the motion is sensed as a
    histogram (:func:`~cogarch.inference.act.label_distribution`)."""
    action, rows = model.config.action, model.config.motion_repertoire
    return label_distribution(
        model.concepts_, action.motion_concept, action.motion_modality, posterior, rows
    )


def concept_meanings(model: IntegratedModel) -> ConceptMeanings:
    """Every top concept's predicted object category and motion (through the mMLDA's Eq. 9)."""
    action = model.config.action
    concepts = model.concepts_
    one_hot = np.eye(model.config.top.n_slots)
    objects = concepts.predict_concept(action.object_concept, one_hot)
    predicted = concepts.predict_concept(action.motion_concept, one_hot)
    motions = _motions(model, predicted)
    object_names, motion_names = _names(model, objects.shape[1])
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


def recognise(
    model: IntegratedModel,
    observation: Mapping[str, np.ndarray],
    utterances: Sequence[str] = (),
    previous: np.ndarray | None = None,
) -> Recognised:
    """The robot's recognition of one step (a row per sensor modality, what the partner said;
    ``previous``, ``ẑ_{t−1}``, for the temporal prior): its state and what it did."""
    rows = {m: np.asarray(v, dtype=np.float64)[None, :] for m, v in observation.items()}
    posterior = model.categorize(Episode(rows, [tuple(utterances)]), previous)
    action = model.config.action
    motion = _motions(model, posterior[action.motion_concept])[0]
    objects = posterior[action.object_concept][0]
    _, motion_names = _names(model, objects.shape[0])
    return Recognised(
        posterior[TOP][0], int(np.argmax(objects)), motion_names[int(np.argmax(motion))]
    )


def hand_moves(meanings: ConceptMeanings, goal: Goal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The moves between (concept, hand) states that the hand allows, and the moves that do
    the goal (module docstring).

    Hand ``h`` is an object category, or ``K_O`` for the empty hand. Returns the ``(K, H, K,
    H)`` mask of moves ``(i, h) → (j, h')``, the ``(H, K)`` mask of the concepts ``j`` whose
    step from hand ``h`` does the goal, and each concept's most probable object category.
    """
    names = meanings.motion_names
    for needed in (_PICK_UP, _RELEASE, goal.motion):
        if needed not in names:
            raise InputError(f"planning needs the motion {needed!r}; the motions are {names}")
    wanted = np.asarray(meanings.object_names) == goal.object
    if not wanted.any():
        raise InputError(f"no object category is named {goal.object!r}")
    obj = meanings.objects.argmax(axis=1)
    motion = meanings.motions.argmax(axis=1)
    k, empty = obj.shape[0], meanings.objects.shape[1]
    picks = motion == names.index(_PICK_UP)
    hand = np.arange(empty + 1)[:, None]  # (H, 1), against each concept j
    legal = np.where(picks[None, :], hand == empty, hand != empty)  # (H, K)
    acted = np.where(picks[None, :], obj[None, :], hand)  # the toy the step acts on
    after = np.where(motion[None, :] == names.index(_RELEASE), empty, acted)
    arrive = np.arange(empty + 1)[None, None, :] == after[:, :, None]  # (H, K, H')
    moves = np.broadcast_to((legal[:, :, None] & arrive)[None], (k, empty + 1, k, empty + 1))
    is_wanted = np.append(wanted, False)  # indexed by the toy acted on; the last: none
    does = legal & (motion == names.index(goal.motion))[None, :] & is_wanted[acted]
    return moves, does, obj


def plan_from(
    model: IntegratedModel,
    state: np.ndarray | None,
    goal: Goal,
    *,
    hand: int | None = None,
    horizon: int | None = None,
    policy_weight: float | None = None,
) -> Plan:
    """A plan from the current state ``ẑ_t`` (``None``: not known) to ``goal``, with the toy of
    object category ``hand`` in the hand (``None``: the hand empty). ``horizon`` and
    ``policy_weight`` default to the configuration's
    (:class:`~cogarch.agent_config.TemporalConfig`)."""
    settings = model.config.temporal
    horizon = settings.horizon if horizon is None else horizon
    weight = settings.policy_weight if policy_weight is None else policy_weight
    transition = model.transitions().transition_
    k = transition.shape[0]
    belief = np.full(k, 1.0 / k) if state is None else np.asarray(state, dtype=np.float64)
    if belief.shape != (k,):
        raise InputError(f"the state must have {k} values, got shape {belief.shape}")
    log_step = np.log(transition)
    if weight > 0:
        log_step = log_step + weight * np.log(model.policy_.policy(np.eye(k)))
    meanings = concept_meanings(model)
    moves, does, obj = hand_moves(meanings, goal)
    h = moves.shape[1]
    if hand is not None and not 0 <= hand < h - 1:
        raise InputError(f"hand must be an object category among 0..{h - 2} or None, got {hand}")
    # (concept, hand) states, then one goal state per concept: entered by a step that does the
    # goal, and left by none
    n = k * h
    step = np.full((n + k, n + k), -np.inf)
    step[:n, :n] = np.where(moves, log_step[:, None, :, None], -np.inf).reshape(n, n)
    step[:n, n:] = np.where(does[None, :, :], log_step[:, None, :], -np.inf).reshape(n, k)
    start = np.full((k, h), -np.inf)
    with np.errstate(divide="ignore"):
        start[:, h - 1 if hand is None else hand] = np.log(belief)
    start = np.concatenate([start.reshape(-1), np.full(k, -np.inf)])
    path, score = viterbi(start, step, list(range(n, n + k)), horizon)
    if not path:
        raise InputError(
            f"no plan of at most {horizon} steps will {goal.motion} the {goal.object} from here"
        )
    concepts = [i // h for i in path[:-1]] + [path[-1] - n]
    hands = [i % h for i in path[:-1]]
    steps = []
    for (i, j), held in zip(itertools.pairwise(concepts), hands, strict=True):
        toy = obj[j] if meanings.motion_of(j) == _PICK_UP else held
        steps.append(
            PlannedStep(
                j, meanings.object_names[toy], meanings.motion_of(j), float(transition[i, j])
            )
        )
    return Plan(concepts[0], tuple(steps), goal, score)


def plan(
    model: IntegratedModel,
    observation: Mapping[str, np.ndarray] | None,
    goal: Goal,
    *,
    utterances: Sequence[str] = (),
    previous: np.ndarray | None = None,
    holding: bool | None = None,
    horizon: int | None = None,
) -> Plan:
    """Plan from one step's observation (a row per sensor modality, and what the partner said)
    to ``goal``. The step is recognised (:func:`recognise`): its state ``ẑ_t`` and, unless it
    was a clean-up or ``holding`` says otherwise, the toy in the hand. ``observation`` ``None``
    means nothing has been done yet: the state is unknown and the hand empty."""
    if observation is None:
        return plan_from(model, None, goal, horizon=horizon)
    seen = recognise(model, observation, utterances, previous)
    held = seen.motion != _RELEASE if holding is None else holding
    return plan_from(model, seen.state, goal, hand=seen.object if held else None, horizon=horizon)


def planned_action(
    model: IntegratedModel, concept: int, candidates: np.ndarray | None, holding: bool
) -> tuple[int, int]:
    """``(candidate index, motion index)`` that carries out a planned concept (Eqs. 1–2).

    Holding: the concept's most probable motion (Eq. 1). Not holding: the candidate whose
    features are closest to the concept's predicted object (Eq. 2), picked up.
    """
    target = np.eye(model.config.top.n_slots)[concept]
    if holding:
        return 0, int(np.argmax(concept_meanings(model).motions[concept]))
    if candidates is None or len(candidates) == 0:
        raise InputError("not holding and no candidate object on the desk")
    index, _ = choose_object(model.concepts_, target, candidates, model.config.action)
    return index, MOTIONS.index(_PICK_UP)
