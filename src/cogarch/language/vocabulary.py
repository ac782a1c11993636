"""Word ↔ id maps, bags of words w^w and id sequences (paper §3.1.1, the words w^w).

The bag of words of an utterance is the word-count vector w^w of the lower MLDAs' word
modalities; the id sequence (same words, in order) is what the BHMM reads. Both come from the
same :meth:`Vocabulary.encode`, so they always agree. Words never seen in training are reported,
never fatal: :meth:`Vocabulary.encode` returns them and warns with :class:`UnknownWordsWarning`;
only an utterance with no known word at all is an error, because it carries no information.
"""

from __future__ import annotations

import warnings
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cogarch.errors import CogarchWarning, InputError, ModelFileError
from cogarch.language.tokenize import DEFAULT_TOKENIZER, tokenize

__all__ = ["Encoded", "Sentence", "UnknownWordsWarning", "Vocabulary"]

#: An utterance: raw text (read by the vocabulary's tokenizer) or a word list.
Sentence = str | Sequence[str]


class UnknownWordsWarning(CogarchWarning):
    """An utterance contains words that are not in the vocabulary; they were left out."""


@dataclass(frozen=True)
class Encoded:
    """An utterance as word ids (known words, in order) and the unknown words left out."""

    ids: np.ndarray
    unknown: tuple[str, ...]


def _words(
    sentence: Sentence, known: Collection[str] | None = None, tokenizer: str = DEFAULT_TOKENIZER
) -> list[str]:
    if isinstance(sentence, str):
        return tokenize(sentence, known, tokenizer)
    words = list(sentence)
    for word in words:
        if not isinstance(word, str) or not word or word != word.strip() or " " in word:
            raise InputError(f"a word must be a non-empty string without spaces, got {word!r}")
    return words


class Vocabulary:
    """An ordered set of words; a word's id is its position (first-seen order).

    ``tokenizer`` names the registered tokenizer that reads text
    (:mod:`cogarch.language.tokenize`); it is saved with the words.
    """

    def __init__(self, words: Iterable[str] = (), tokenizer: str = DEFAULT_TOKENIZER) -> None:
        self.tokenizer = tokenizer
        self._ids: dict[str, int] = {}
        self._words: list[str] = []
        for word in words:
            self.add(word)

    @classmethod
    def from_sentences(
        cls, sentences: Iterable[Sentence], tokenizer: str = DEFAULT_TOKENIZER
    ) -> Vocabulary:
        """The vocabulary of every word of ``sentences``, in first-seen order."""
        vocabulary = cls(tokenizer=tokenizer)
        for sentence in sentences:
            for word in _words(sentence, None, tokenizer):
                vocabulary.add(word)
        return vocabulary

    def add(self, word: str) -> int:
        """Add ``word`` if new; return its id."""
        (word,) = _words([word])
        if word not in self._ids:
            self._ids[word] = len(self._words)
            self._words.append(word)
        return self._ids[word]

    def __len__(self) -> int:
        return len(self._words)

    def __contains__(self, word: object) -> bool:
        return word in self._ids

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Vocabulary)
            and self._words == other._words
            and self.tokenizer == other.tokenizer
        )

    def __repr__(self) -> str:
        return f"Vocabulary({len(self)} words)"

    @property
    def words(self) -> tuple[str, ...]:
        """All words, indexed by id."""
        return tuple(self._words)

    def word_id(self, word: str) -> int:
        """The id of ``word``; :class:`~cogarch.errors.InputError` naming it if it is unknown."""
        try:
            return self._ids[word]
        except KeyError:
            raise InputError(f"word {word!r} is not in the vocabulary") from None

    def word(self, index: int) -> str:
        """The word with id ``index``."""
        if not 0 <= index < len(self._words):
            raise InputError(f"word id {index} out of range for {len(self)} words")
        return self._words[index]

    def decode(self, ids: Iterable[int]) -> list[str]:
        """Word ids → words."""
        return [self.word(int(i)) for i in ids]

    def tokenize(self, text: str) -> list[str]:
        """``text``'s words as this vocabulary's tokenizer reads them, its words the known
        spellings (unknown words are kept, for :meth:`encode` to report)."""
        return tokenize(text, self._ids, self.tokenizer)

    def encode(self, sentence: Sentence) -> Encoded:
        """Word ids of the known words of ``sentence`` (in order) and its unknown words.

        Text is tokenized with this vocabulary's words as the known spellings (a long vowel
        written double finds its word: "booru" is "boru"). Unknown words are left out with an
        :class:`UnknownWordsWarning`. Raises :class:`~cogarch.errors.InputError` if the
        sentence is empty or has no known word.
        """
        words = _words(sentence, self._ids, self.tokenizer)
        if not words:
            raise InputError(f"empty utterance {sentence!r}")
        ids = [self._ids[w] for w in words if w in self._ids]
        unknown = tuple(w for w in words if w not in self._ids)
        if not ids:
            raise InputError(f"no known word in utterance {sentence!r} (unknown: {list(unknown)})")
        if unknown:
            warnings.warn(
                f"unknown words left out of {sentence!r}: {list(unknown)}",
                UnknownWordsWarning,
                stacklevel=2,
            )
        return Encoded(np.asarray(ids, dtype=np.int64), unknown)

    def counts(self, ids: np.ndarray) -> np.ndarray:
        """Bag of words w^w (a count per vocabulary word) of an id sequence."""
        return np.bincount(np.asarray(ids, dtype=np.int64), minlength=len(self)).astype(float)

    def bag_of_words(self, sentences: Iterable[Sentence]) -> np.ndarray:
        """The (n_sentences, n_words) matrix of bags of words w^w (unknown words warn)."""
        rows = [self.counts(self.encode(sentence).ids) for sentence in sentences]
        return np.stack(rows) if rows else np.zeros((0, len(self)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (for ``model.json``)."""
        return {"words": list(self._words), "tokenizer": self.tokenizer}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Vocabulary:
        """Inverse of :meth:`to_dict`; :class:`~cogarch.errors.ModelFileError` if malformed."""
        words = data.get("words") if isinstance(data, Mapping) else None
        if not isinstance(words, list) or len(set(map(str, words))) != len(words):
            raise ModelFileError("corrupt vocabulary: expected {'words': [distinct strings]}")
        tokenizer = data.get("tokenizer", DEFAULT_TOKENIZER)
        if not isinstance(tokenizer, str):
            raise ModelFileError("corrupt vocabulary: 'tokenizer' must be a name")
        return cls(words, tokenizer)
