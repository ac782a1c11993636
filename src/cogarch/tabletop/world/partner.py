"""The simulated human partner: reward table and utterances (paper §4.1, Figs. 6D, 7B).

After every robot step the partner types a reward and speaks one or two sentences about the
object and the motion (paper §4.1, Fig. 7B), which the robot's speech recogniser turns into
words. :func:`reward_for` is the reward table; :class:`Partner` adds the utterances, drawn from
the grammar of :mod:`.lexicon`, which is also the judge (:func:`parse`,
:func:`table2_sentences`, re-exported here), and hears them through
:class:`~cogarch.tabletop.world.recognizer.SpeechRecognizer`. How the partner speaks is a
:class:`~cogarch.tabletop.world.partner_config.PartnerConfig`.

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
from typing import Final, TypeVar

import numpy as np

from cogarch.errors import InputError
from cogarch.tabletop.names import CATEGORIES, MOTIONS, reward_sign
from cogarch.tabletop.world.lexicon import (
    LEXICON,
    Lexicon,
    Parse,
    category_attributes,
    lexicon,
    parse,
    table2_sentences,
    template_slots,
)
from cogarch.tabletop.world.partner_config import PartnerConfig
from cogarch.tabletop.world.recognizer import SpeechRecognizer

__all__ = [
    "LEXICON",
    "RIGHT_MOTION",
    "Feedback",
    "Parse",
    "Partner",
    "PartnerConfig",
    "parse",
    "reward_for",
    "table2_sentences",
]

T = TypeVar("T")

RIGHT_MOTION: Final[Mapping[str, str]] = MappingProxyType(
    {"stuffed_toy": "grasp", "ball": "grasp", "maraca": "shake", "spray_can": "shake"}
)
"""Category → the motion that is rewarded +1 on it (paper Fig. 6D; see the module docstring)."""

_REWARD: Final[Mapping[str, int]] = MappingProxyType(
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
"""Kind of step → reward (the table in the module docstring); the kinds of step are also the
keys of the partner's speech (:data:`~cogarch.tabletop.world.partner_config.SPEECH_ACTS`)."""


@dataclass(frozen=True)
class _Step:
    """What the partner speaks about: the toy's category and attributes, motion, reward sign."""

    category: str
    motion: str
    reward: str
    attributes: tuple[str, ...]


def _check_attributes(
    category: str, attributes: Sequence[str] | None, words: Lexicon
) -> tuple[str, ...]:
    """The toy's attributes (its category's by default), each checked to fit the category."""
    if attributes is None:
        return words.attributes[category]
    if not attributes:
        raise InputError("attributes: a toy has at least its category's attributes")
    for attribute in attributes:
        if attribute not in category_attributes(category, words):
            raise InputError(f"attribute {attribute!r} is not true of any {category}")
    return tuple(attributes)


def _check_name(value: str, allowed: Sequence[str], what: str) -> None:
    if value not in allowed:
        raise InputError(f"unknown {what} {value!r}; expected one of {tuple(allowed)}")


def _step_kind(category: str, motion: str, was_holding: bool, motions_done: Sequence[str]) -> str:
    """Classify a step into a key of ``_REWARD`` (and of the partner's ``speech``), validating
    the input."""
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
    """The partner's reaction to one step: typed reward, spoken and recognised sentences."""

    reward: int
    spoken: tuple[str, ...]
    """What the partner said (ground truth, for evaluation)."""
    heard: tuple[str, ...]
    """What the recogniser made of each spoken sentence, in order ("" when no word was heard)."""

    @property
    def utterances(self) -> tuple[str, ...]:
        """The robot's words of the step: the recognised sentences that are not empty."""
        return tuple(h for h in self.heard if h)


class Partner:
    """Simulated human partner: reward table plus utterances (paper §4.1, Figs. 6D, 7B).

    After a step the partner is silent with probability ``config.silence_probability`` (and
    always after a pick-up while holding, paper §6); otherwise it says 1 … ``max_utterances``
    sentences, each from a different template of the step's kind (weights ``config.speech``),
    every slot filled with words true of the step: a noun of the category, a form of a verb of
    the motion, an evaluation of the reward's sign, attributes of the toy. Synonyms replace the
    word of Table 2 with probability ``config.synonym_probability``. The partner speaks
    ``config.language`` (:attr:`lexicon`). The robot hears the sentences through a
    :class:`~cogarch.tabletop.world.recognizer.SpeechRecognizer`.

    Args:
        random_state: seed or ``numpy.random.Generator`` (a Generator is used, not copied, so
            one generator can be threaded through a whole run); same seed, same utterances.
        config: how the partner speaks; the realistic default when None.
    """

    def __init__(
        self,
        random_state: int | np.random.Generator | None = None,
        config: PartnerConfig | None = None,
    ) -> None:
        self.random_state = random_state
        self.config = PartnerConfig() if config is None else config
        self.lexicon = lexicon(self.config.language)
        self._rng = np.random.default_rng(random_state)
        self._recognizer = SpeechRecognizer(self.config, self._rng)

    def react(
        self,
        category: str,
        motion: str,
        was_holding: bool,
        motions_done: Sequence[str],
        attributes: Sequence[str] | None = None,
    ) -> Feedback:
        """Reward and utterances for one step; arguments as in :func:`reward_for`.

        ``attributes`` are the attribute phrases true of the toy
        (:func:`~cogarch.tabletop.world.lexicon.toy_attributes` in the partner's language); by
        default those of its category.
        """
        kind = _step_kind(category, motion, was_holding, motions_done)
        attributes = _check_attributes(category, attributes, self.lexicon)
        reward = _REWARD[kind]
        weights = {t: w for t, w in self.config.speech.get(kind, {}).items() if w > 0}
        if not weights or self._rng.random() < self.config.silence_probability:
            return Feedback(reward, (), ())
        templates = tuple(weights)
        p = np.array([weights[t] for t in templates])
        n = min(int(self._rng.integers(1, self.config.max_utterances + 1)), len(templates))
        chosen = self._rng.choice(len(templates), size=n, replace=False, p=p / p.sum())
        step = _Step(category, motion, reward_sign(reward), attributes)
        spoken = tuple(self._say(templates[i], step) for i in chosen)
        return Feedback(reward, spoken, tuple(self._recognizer.recognize(s) for s in spoken))

    def _pick(self, options: Sequence[str]) -> str:
        return options[int(self._rng.integers(len(options)))]

    def _synonym(self, options: Sequence[T]) -> T:
        """The first option (Table 2's word), or another with ``synonym_probability``."""
        if len(options) > 1 and self._rng.random() < self.config.synonym_probability:
            return options[1 + int(self._rng.integers(len(options) - 1))]
        return options[0]

    def _fill(self, slot: str, step: _Step) -> str:
        """A phrase for ``slot`` that is true of ``step``."""
        words = self.lexicon
        if slot == "NOUN":
            return self._synonym(words.objects[step.category])
        if slot == "OBJ":
            noun = self._fill("NOUN", step)
            if self._rng.random() < self.config.attribute_probability:
                return f"{self._pick(step.attributes)} {noun}"
            return noun
        if slot == "ATTR":
            return self._pick(step.attributes)
        if slot in words.forms:
            return self._synonym(words.verbs[step.motion])[words.forms[slot]]
        if slot == "EVAL":
            heads = words.evaluations[step.reward]
            head = self._synonym(tuple(heads))
            return self._pick(heads[head]).format(HEAD=head)
        if slot == "INTERJ":
            return self._pick(words.interjections[step.reward])
        return self._pick(words.slots[slot])

    def _say(self, template: str, step: _Step) -> str:
        """One sentence of ``template`` about ``step``."""
        slots = template_slots(template, self.lexicon)
        fills = {slot: self._fill(slot, step) for slot in slots}
        return self.lexicon.render(self.lexicon.templates[template], fills)
