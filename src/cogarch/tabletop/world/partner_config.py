"""The simulated partner's settings: how a person speaks and how well the robot hears it.

The defaults are a realistic partner (paper §4.1, Fig. 7B: a person speaks after every step and
a speech recogniser turns the speech into words): the person mixes synonyms, sometimes names an
attribute of the toy, sometimes says nothing, and the recogniser gets 15 % of the words wrong
(:mod:`cogarch.tabletop.world.recognizer`). ``word_error_rate = 0`` hears every word as said.
``language`` is the partner's language, a lexicon of :mod:`cogarch.tabletop.world.lexicon`
(``"ja"``, the paper's romanized Japanese, or ``"en"``, English). A
configuration loads from TOML or JSON (:meth:`PartnerConfig.load`, the ``--partner`` file of
``cogarch experiment``, or the ``[partner]`` table of an experiment configuration)::

    language = "en"
    word_error_rate = 0.3
    silence_probability = 0.0

    [speech.right]            # what the partner says after the right motion
    evaluation = 1.0
    sore_evaluation = 0.0

``speech`` gives, for each kind of step, the relative weight of each sentence template (every
language's lexicon has the same templates, :mod:`cogarch.tabletop.world.lexicon`);
:data:`SPEECH_ACTS` says which templates can be true of a kind of step (an evaluation needs a
non-zero reward, "mata" a repeated motion). A kind with no template of positive weight is
silent; pick-up while holding always is (paper §6).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Final

from cogarch.config import bounded, check, from_mapping, load_config, to_mapping
from cogarch.errors import ConfigError

__all__ = ["DEFAULT_SPEECH", "SPEECH_ACTS", "PartnerConfig"]

_EVALUATIONS: Final = (
    "evaluation",
    "topic_evaluation",
    "verb_evaluation",
    "past_evaluation",
    "object_past_evaluation",
    "sore_evaluation",
    "bare_evaluation",
)
_ANY_STEP: Final = ("report", "short_report", "description", "naming")

SPEECH_ACTS: Final[Mapping[str, frozenset[str]]] = MappingProxyType(
    {
        "desk_pick_up": frozenset({"imperative", *_ANY_STEP}),
        "right": frozenset({*_EVALUATIONS, *_ANY_STEP}),
        "wrong": frozenset({*_EVALUATIONS, *_ANY_STEP}),
        "repeat": frozenset({"repeat", "verb_repeat", *_ANY_STEP}),
        "earned_clean_up": frozenset({*_EVALUATIONS, *_ANY_STEP}),
        "unearned_clean_up": frozenset(_ANY_STEP),
    }
)
"""Kind of step (:mod:`cogarch.tabletop.world.partner`) → the templates that can be true of it.

Evaluations carry the reward's sign, so only steps with a non-zero reward get them; the
imperative "X wo tsukame" only follows a pick-up from the desk; "mata" (again) only a repeat.
"""

_EVALUATED: Final = {
    "evaluation": 4.0,
    "topic_evaluation": 1.0,
    "verb_evaluation": 2.0,
    "past_evaluation": 1.0,
    "object_past_evaluation": 1.0,
    "sore_evaluation": 2.0,
    "bare_evaluation": 1.0,
    "report": 1.0,
    "short_report": 1.0,
    "description": 1.0,
}
DEFAULT_SPEECH: Final[dict[str, dict[str, float]]] = {
    "desk_pick_up": {
        "imperative": 4.0,
        "report": 2.0,
        "short_report": 1.0,
        "description": 2.0,
        "naming": 2.0,
    },
    "right": dict(_EVALUATED),
    "wrong": dict(_EVALUATED),
    "repeat": {"repeat": 3.0, "verb_repeat": 1.0, "report": 1.0, "description": 1.0},
    "earned_clean_up": dict(_EVALUATED),
    "unearned_clean_up": {"report": 3.0, "short_report": 1.0, "description": 1.0},
}
"""The default template weights per kind of step ("X wo V no ha ii ne" most often, as the
paper's frequent patterns, §4.1)."""


@dataclass(frozen=True)
class PartnerConfig:
    """How the simulated partner speaks and how the robot hears it (module docstring).

    - ``language``: the language the partner speaks (a lexicon's name: ``"ja"``, ``"en"``);
    - ``max_utterances``: at most this many sentences per step, their number drawn uniformly
      from 1 … max_utterances, each from a different template;
    - ``silence_probability``: the chance that the partner says nothing after a step (the
      reward is still given);
    - ``synonym_probability``: the chance that a noun, verb or evaluation word is one of its
      synonyms rather than the word of the paper's Table 2;
    - ``attribute_probability``: the chance that an object noun outside a description carries an
      attribute of the toy ("aoi boru wo nigiru no ha ii ne");
    - ``word_error_rate``: expected recognition errors per spoken word;
      ``substitution_share``, ``deletion_share``, ``insertion_share``: relative weights of the
      kinds of error; ``confusion_size``: how many near words a word may be misheard as
      (:mod:`cogarch.tabletop.world.recognizer`);
    - ``speech``: kind of step → template → relative weight (:data:`SPEECH_ACTS`).
    """

    language: str = "ja"
    max_utterances: int = bounded(2, low=1)
    silence_probability: float = bounded(0.1, low=0.0, high=1.0)
    synonym_probability: float = bounded(0.4, low=0.0, high=1.0)
    attribute_probability: float = bounded(0.25, low=0.0, high=1.0)
    word_error_rate: float = bounded(0.15, low=0.0, high=1.0)
    substitution_share: float = bounded(0.65, low=0.0)
    deletion_share: float = bounded(0.2, low=0.0)
    insertion_share: float = bounded(0.15, low=0.0)
    confusion_size: int = bounded(3, low=1)
    speech: dict[str, dict[str, float]] = bounded(DEFAULT_SPEECH)

    def __post_init__(self) -> None:
        check(self)
        # Imported here: the lexicons read the template names of SPEECH_ACTS from this module.
        from cogarch.tabletop.world.lexicon import check_language

        check_language(self.language)
        if self.substitution_share + self.deletion_share + self.insertion_share <= 0:
            raise ConfigError("substitution_share, deletion_share, insertion_share: all 0")
        for kind, weights in self.speech.items():
            if kind not in SPEECH_ACTS:
                raise ConfigError(
                    f"speech.{kind}: unknown kind of step; known: {', '.join(SPEECH_ACTS)}"
                )
            for template, weight in weights.items():
                if template not in SPEECH_ACTS[kind]:
                    raise ConfigError(
                        f"speech.{kind}.{template}: not a template that can be true of this "
                        f"step; allowed: {', '.join(sorted(SPEECH_ACTS[kind]))}"
                    )
                if weight < 0:
                    raise ConfigError(f"speech.{kind}.{template}: must be >= 0, got {weight!r}")

    @property
    def error_rates(self) -> tuple[float, float, float]:
        """Per spoken word: the probability of a substitution, of a deletion and of an
        insertion after it (``word_error_rate`` split by the shares)."""
        shares = (self.substitution_share, self.deletion_share, self.insertion_share)
        total = sum(shares)
        s, d, i = (self.word_error_rate * share / total for share in shares)
        return s, d, i

    def to_dict(self) -> dict[str, Any]:
        """Plain values, for JSON and TOML."""
        return to_mapping(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PartnerConfig:
        """Build from a mapping; a bad key is a ConfigError naming it."""
        return from_mapping(cls, data)

    @classmethod
    def load(cls, path: str | Path, base: PartnerConfig | None = None) -> PartnerConfig:
        """Load a ``.toml`` or ``.json`` file (overrides of ``base`` when given); errors name
        the file and the key."""
        return load_config(cls, path, base)
