"""What a person gives at a step: a reward and utterances, checked before anything is recorded.

The paper's partner types the reward on a keyboard (+1, 0 or −1; §4.1, Fig. 6D) and speaks;
here the person also types what they say. Every check happens here, for the web page and the
terminal alike, and a failure is a :class:`FeedbackError` whose message tells the person what
to change: the reward is one of −1, 0, 1; an utterance is plain text of at most
:data:`MAX_CHARACTERS` characters, not empty once trimmed, without markup or control
characters, and holds at least one word the robot knows. Words it does not know are reported
(:attr:`Utterance.unknown`), not dropped silently.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass

from cogarch.errors import CogarchError, InputError
from cogarch.language import Vocabulary

__all__ = [
    "MAX_CHARACTERS",
    "MAX_UTTERANCES",
    "REWARDS",
    "Feedback",
    "FeedbackError",
    "Utterance",
    "parse_feedback",
]

REWARDS = (-1, 0, 1)
MAX_CHARACTERS = 200
MAX_UTTERANCES = 10


class FeedbackError(InputError):
    """A reward or utterance the session cannot take; the message says why."""


@dataclass(frozen=True)
class Utterance:
    """One utterance: the ``text`` as typed (trimmed), its ``words`` in the lexicon's spelling,
    and those of them the robot does not know (left out of what it hears)."""

    text: str
    words: tuple[str, ...]
    unknown: tuple[str, ...]

    @property
    def heard(self) -> str:
        """The known words, as the robot hears them."""
        return " ".join(w for w in self.words if w not in self.unknown)


@dataclass(frozen=True)
class Feedback:
    """A step's reward and utterances, checked."""

    reward: int
    utterances: tuple[Utterance, ...]

    @property
    def heard(self) -> tuple[str, ...]:
        """Each utterance as the robot hears it (:attr:`Utterance.heard`)."""
        return tuple(u.heard for u in self.utterances)

    @property
    def unknown(self) -> tuple[str, ...]:
        """The unknown words of all utterances, once each, in order."""
        return tuple(dict.fromkeys(w for u in self.utterances for w in u.unknown))


def _reward(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value not in REWARDS:
        raise FeedbackError(f"the reward must be one of -1, 0, 1, got {value!r}")
    return value


def _utterance(text: object, vocabulary: Vocabulary) -> Utterance:
    if not isinstance(text, str):
        raise FeedbackError(f"an utterance must be text, got {type(text).__name__}")
    if len(text) > MAX_CHARACTERS:
        raise FeedbackError(
            f"an utterance may have at most {MAX_CHARACTERS} characters, this one has {len(text)}"
        )
    trimmed = text.strip()
    if not trimmed:
        raise FeedbackError("an utterance is empty; say something or send none")
    if "<" in trimmed or ">" in trimmed:
        raise FeedbackError("an utterance is plain words: '<' and '>' are not allowed")
    if any(unicodedata.category(c) == "Cc" for c in trimmed):
        raise FeedbackError("an utterance may not hold control characters")
    try:
        words = tuple(vocabulary.tokenize(trimmed))
    except CogarchError as exc:
        raise FeedbackError(str(exc)) from None
    unknown = tuple(w for w in words if w not in vocabulary)
    if len(unknown) == len(words):
        raise FeedbackError(
            f"the robot knows none of the words of {trimmed!r}"
            + (f" ({', '.join(unknown)})" if unknown else "")
            + f"; use its words, e.g. {', '.join(vocabulary.words[:3])}"
        )
    return Utterance(trimmed, words, unknown)


def parse_feedback(reward: object, utterances: object, vocabulary: Vocabulary) -> Feedback:
    """Check a person's reward and utterances (see the module docstring)."""
    if isinstance(utterances, str) or not isinstance(utterances, Sequence):
        raise FeedbackError("utterances must be a list of texts")
    if len(utterances) > MAX_UTTERANCES:
        raise FeedbackError(f"at most {MAX_UTTERANCES} utterances per step, got {len(utterances)}")
    checked = _reward(reward)
    return Feedback(checked, tuple(_utterance(u, vocabulary) for u in utterances))
