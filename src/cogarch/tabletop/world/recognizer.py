"""The robot's speech recogniser: the partner's words with recognition errors (paper §3.1.1).

In the paper the partner's speech goes through a speech recogniser and MeCab before it becomes
the words w^w (§3.1.1, Fig. 7B); a recogniser makes mistakes. :class:`SpeechRecognizer`
simulates them at a word error rate, as the three kinds of error that the word error rate
counts:

- **substitution**: the word is heard as an acoustically close one, drawn from its confusion set,
  the :attr:`~SpeechRecognizer.confusion_size` words of :data:`VOCABULARY` nearest to it by edit
  distance of their romanized spellings (relative to the longer one), with probability
  proportional to their similarity (1 − that distance): "huru" → "kuru", "nigiru" → "nigeru",
  "boru" → "horu";
- **deletion**: the word is not heard;
- **insertion**: a short word that was not said (a filler "ano", a particle) is heard after it.

Each spoken word is substituted with probability ``word_error_rate × substitution share`` and
deleted with ``word_error_rate × deletion share``; a word is inserted after it with probability
``word_error_rate × insertion share`` (the shares are relative weights, normalised to 1;
:attr:`cogarch.tabletop.world.partner_config.PartnerConfig.error_rates`). The
expected number of errors per spoken word is therefore ``word_error_rate``; the realised rate
(:func:`word_error_rate`, the edit distance between the word sequences) is that within sampling
noise, slightly less when two errors happen to align as one.

:func:`vocabulary` is what the recogniser can output: the partner's lexicon
(:mod:`cogarch.tabletop.world.lexicon`, in the partner's language), words that sound like its
words but that the partner never says (the lexicon's ``near_misses``) and fillers. It is the
robot's vocabulary (the word modality's dimension); :data:`VOCABULARY` is the Japanese one.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Final

import numpy as np

from cogarch.errors import InputError
from cogarch.tabletop.world.lexicon import LEXICON, Lexicon, lexicon
from cogarch.tabletop.world.partner_config import PartnerConfig

__all__ = [
    "FILLERS",
    "INSERTIONS",
    "NEAR_MISSES",
    "VOCABULARY",
    "SpeechRecognizer",
    "confusions",
    "vocabulary",
    "edit_distance",
    "word_error_rate",
]

NEAR_MISSES: Final = LEXICON.near_misses
"""Real words close to the partner's that the partner never says: what a recogniser outputs
when it mishears (the Japanese lexicon's; each lexicon file lists its own)."""

FILLERS: Final = LEXICON.fillers
"""Hesitations the recogniser may insert (Japanese)."""

INSERTIONS: Final = (*FILLERS, *LEXICON.insertions)
"""The words an insertion error adds: fillers and particles, the short words a recogniser
inserts (Japanese)."""


def vocabulary(lexicon: Lexicon = LEXICON) -> tuple[str, ...]:
    """Every word the recogniser of a partner speaking ``lexicon`` can output, in a fixed
    order (the robot's vocabulary): the lexicon's words, its near misses and fillers."""
    return tuple(dict.fromkeys((*lexicon.words, *lexicon.near_misses, *lexicon.fillers)))


VOCABULARY: Final = vocabulary(LEXICON)
"""Every word the recogniser of the Japanese partner can output (the robot's vocabulary)."""


def edit_distance(a: Sequence[object], b: Sequence[object]) -> int:
    """Levenshtein distance: the fewest substitutions, deletions and insertions that turn ``a``
    into ``b`` (strings: of letters; word lists: of words)."""
    previous = list(range(len(b) + 1))
    for i, x in enumerate(a, start=1):
        current = [i]
        for j, y in enumerate(b, start=1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (x != y)))
        previous = current
    return previous[-1]


def word_error_rate(pairs: Sequence[tuple[str, str]]) -> float:
    """The word error rate of (spoken, recognised) sentence pairs: the word edit distances
    summed over the pairs, divided by the number of spoken words."""
    spoken = sum(len(s.split()) for s, _ in pairs)
    if spoken == 0:
        raise InputError("word_error_rate needs at least one spoken word")
    return sum(edit_distance(s.split(), h.split()) for s, h in pairs) / spoken


@cache
def confusions(
    word: str, size: int, lexicon: Lexicon = LEXICON
) -> tuple[tuple[str, ...], np.ndarray]:
    """The ``size`` words of the :func:`vocabulary` of ``lexicon`` nearest to ``word`` (ties in
    vocabulary order) and the probability of hearing each instead of it (proportional to
    similarity)."""
    scored = []
    for other in vocabulary(lexicon):
        if other != word:
            distance = edit_distance(word, other) / max(len(word), len(other))
            scored.append((distance, other))
    nearest = sorted(scored, key=lambda pair: pair[0])[:size]
    similarity = np.array([1.0 - d for d, _ in nearest]) + 1e-9
    p = similarity / similarity.sum()
    p.setflags(write=False)
    return tuple(w for _, w in nearest), p


class SpeechRecognizer:
    """Spoken sentences → recognised sentences with errors (see the module docstring).

    Args:
        config: the partner's settings; ``word_error_rate``, the three error shares and
            ``confusion_size`` are the recogniser's.
        random_state: seed or ``numpy.random.Generator`` (used, not copied).
    """

    def __init__(
        self, config: PartnerConfig, random_state: int | np.random.Generator | None = None
    ) -> None:
        self.config = config
        self._lexicon = lexicon(config.language)
        self._rng = np.random.default_rng(random_state)

    def recognize(self, sentence: str) -> str:
        """What the robot hears of ``sentence`` (words separated by spaces; may be empty)."""
        substitute, delete, insert = self.config.error_rates
        if self.config.word_error_rate == 0:
            return sentence
        heard: list[str] = []
        for word in sentence.split():
            draw = self._rng.random()
            if draw < substitute:
                words, p = confusions(word, self.config.confusion_size, self._lexicon)
                heard.append(words[self._rng.choice(len(words), p=p)])
            elif draw >= substitute + delete:
                heard.append(word)
            if self._rng.random() < insert:
                insertions = (*self._lexicon.fillers, *self._lexicon.insertions)
                heard.append(insertions[self._rng.integers(len(insertions))])
        return " ".join(heard)
