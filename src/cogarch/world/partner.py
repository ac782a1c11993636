"""The simulated human partner: reward table and utterances (paper §4.1, Figs. 6D, 7B).

After every robot step the partner types a reward and speaks one or two sentences about the
object and the motion (paper §4.1, Fig. 7B). :func:`reward_for` is the reward table;
:class:`Partner` adds the utterances, drawn from the grammar of :mod:`.lexicon`, which is also
the judge (:func:`parse`, :func:`table2_sentences`, re-exported here).

Reward table. The paper gives the rewards only as a figure (Fig. 6D); this table follows what its
text says: the robot learns to pick an object up, do the appropriate motion and clean it up
(§4.1, Fig. 7A), grasping a ball is rewarded (§4.1), and "good to shake stuffed animal" is never
said (§6). For that cycle to be the best one, repeating the right motion must not keep paying,
hence rules (a) and (b):

- pick-up from the desk: 0;
- pick-up while holding (nothing moves, paper §4.1): 0, and the partner says nothing (§6);
- grasp / shake that is right for the category: +1 (grasp for stuffed toy and ball, shake for
  maraca and spray can, :data:`RIGHT_MOTION`);
- grasp / shake that is wrong for the category: −1;
- grasp / shake already done on this held object: 0 (rule a, checked before right / wrong);
- clean-up after the right motion was done on this object: +1 (rule b);
- clean-up otherwise: 0 (rule b).

So the best return comes from the cycle pick-up → right motion → clean-up, worth +2 per object,
and a repeated wrong motion costs nothing more.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Final

import numpy as np

from cogarch.errors import InputError
from cogarch.names import CATEGORIES, MOTIONS, reward_sign
from cogarch.world.lexicon import LEXICON, Parse, expansions, parse, table2_sentences

__all__ = [
    "LEXICON",
    "RIGHT_MOTION",
    "Feedback",
    "Parse",
    "Partner",
    "parse",
    "reward_for",
    "table2_sentences",
]

RIGHT_MOTION: Final[Mapping[str, str]] = MappingProxyType(
    {"stuffed_toy": "grasp", "ball": "grasp", "maraca": "shake", "spray_can": "shake"}
)
"""Category → the motion that is rewarded +1 on it (paper Fig. 6D; see the module docstring)."""

_REWARD: Final = MappingProxyType(
    {
        "desk_pick_up": 0,
        "idle": 0,
        "right": 1,
        "wrong": -1,
        "repeat": 0,
        "earned_clean_up": 1,
        "unearned_clean_up": 0,
    }
)
"""Kind of step → reward (the table in the module docstring)."""

_EVALUATED: Final = MappingProxyType(
    {
        "evaluation": 4,
        "verb_evaluation": 2,
        "sore_evaluation": 2,
        "bare_evaluation": 1,
        "report": 1,
        "description": 1,
    }
)
_SPEECH: Final[Mapping[str, Mapping[str, int]]] = MappingProxyType(
    {
        "desk_pick_up": MappingProxyType({"imperative": 4, "report": 2, "description": 2}),
        "idle": MappingProxyType({}),
        "right": _EVALUATED,
        "wrong": _EVALUATED,
        "repeat": MappingProxyType({"repeat": 3, "verb_repeat": 1, "report": 1, "description": 1}),
        "earned_clean_up": _EVALUATED,
        "unearned_clean_up": MappingProxyType({"report": 3, "description": 1}),
    }
)
"""Kind of step → template → relative weight of the partner choosing it (paper §4.1, Table 2).

Evaluations ("... no ha ii ne", "sore ha ii ne", "dame da yo") are only spoken when the reward is
non-zero, since they carry its sign; zero-reward steps get the "tsukame" imperative, reports
("boru wo nigitta ne"), "mata" (again) for repeats, and descriptions ("yawarakai boru da ne").
"""


def _check_name(value: str, allowed: Sequence[str], what: str) -> None:
    if value not in allowed:
        raise InputError(f"unknown {what} {value!r}; expected one of {tuple(allowed)}")


def _step_kind(category: str, motion: str, was_holding: bool, motions_done: Sequence[str]) -> str:
    """Classify a step into a key of ``_REWARD`` / ``_SPEECH``, validating the input."""
    _check_name(category, CATEGORIES, "category")
    _check_name(motion, MOTIONS, "motion")
    for done in motions_done:
        _check_name(done, MOTIONS, "motion in motions_done")
    if "clean_up" in motions_done:
        raise InputError("motions_done contains 'clean_up', which releases the held object")
    if not was_holding:
        if motion != "pick_up":
            raise InputError(f"motion {motion!r} is invalid when not holding: only 'pick_up'")
        if motions_done:
            raise InputError(f"motions_done {tuple(motions_done)} given while not holding")
        return "desk_pick_up"
    if motion == "pick_up":
        return "idle"
    right = RIGHT_MOTION[category]
    if motion == "clean_up":
        return "earned_clean_up" if right in motions_done else "unearned_clean_up"
    if motion in motions_done:
        return "repeat"
    return "right" if motion == right else "wrong"


def reward_for(category: str, motion: str, was_holding: bool, motions_done: Sequence[str]) -> int:
    """Reward (+1 / 0 / −1) the partner gives for one step (the module docstring's table).

    Args:
        category: canonical category of the object picked up or held.
        motion: canonical motion the robot performed.
        was_holding: whether the robot held the object before this step.
        motions_done: motions already performed on the held object since it was picked up
            (``pick_up`` entries are allowed and ignored); empty when not holding.

    Raises:
        InputError: unknown names (the message names the bad value), a motion other than
            ``pick_up`` while not holding, or a history that cannot occur.
    """
    return _REWARD[_step_kind(category, motion, was_holding, motions_done)]


@dataclass(frozen=True)
class Feedback:
    """The partner's reaction to one step: typed reward and spoken sentences."""

    reward: int
    utterances: tuple[str, ...]


class Partner:
    """Simulated human partner: reward table plus utterances (paper §4.1, Figs. 6D, 7B).

    Args:
        random_state: seed or ``numpy.random.Generator`` (a Generator is used, not copied, so
            one generator can be threaded through a whole run); same seed, same utterances.
        max_utterances: at most this many sentences per step; the number is drawn uniformly
            from 1..max_utterances (capped by the number of templates that fit the step), each
            from a different template.
    """

    def __init__(
        self, random_state: int | np.random.Generator | None = None, max_utterances: int = 2
    ) -> None:
        if max_utterances < 1:
            raise InputError(f"max_utterances must be at least 1, got {max_utterances}")
        self.random_state = random_state
        self.max_utterances = max_utterances
        self._rng = np.random.default_rng(random_state)

    def react(
        self, category: str, motion: str, was_holding: bool, motions_done: Sequence[str]
    ) -> Feedback:
        """Reward and utterances for one step; arguments as in :func:`reward_for`."""
        kind = _step_kind(category, motion, was_holding, motions_done)
        reward = _REWARD[kind]
        weights = _SPEECH[kind]
        if not weights:
            return Feedback(reward, ())
        templates = tuple(weights)
        p = np.array([weights[t] for t in templates], dtype=float)
        n = min(int(self._rng.integers(1, self.max_utterances + 1)), len(templates))
        chosen = self._rng.choice(len(templates), size=n, replace=False, p=p / p.sum())
        step = (category, motion, reward_sign(reward))
        options = [expansions(templates[i], *step) for i in chosen]
        return Feedback(reward, tuple(o[self._rng.integers(len(o))] for o in options))
