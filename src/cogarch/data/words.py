"""The utterances of a dataset as word lists, by the configured tokenizer
(:mod:`cogarch.language.tokenize`).

Each utterance becomes its words as the tokenizer spells them, joined by single spaces, so that
the model reads one spelling whatever the file used. A tokenizer failure is a
:class:`~cogarch.errors.DataError` naming the row and the utterance (column) of
``utterances.txt``.
"""

from __future__ import annotations

import warnings
from collections.abc import Collection, Sequence

from cogarch.data.checks import located
from cogarch.errors import CogarchError, CogarchWarning, DataError
from cogarch.language import tokenize

__all__ = ["UnknownDataWordsWarning", "known_words", "tokenized", "vocabulary"]


class UnknownDataWordsWarning(CogarchWarning):
    """Words of the data that the learnt vocabulary lacks were left out."""


def tokenized(rows: Sequence[tuple[str, ...]], where: str, tokenizer: str) -> list[tuple[str, ...]]:
    """Each utterance of each row as its words by ``tokenizer``, space-separated."""
    out = []
    for row, utterances in enumerate(rows):
        words = []
        for column, text in enumerate(utterances):
            try:
                tokens = tokenize(text, None, tokenizer)
            except CogarchError as exc:
                raise DataError(f"{located(where, row, column)}: {exc}") from None
            except ValueError as exc:
                raise DataError(f"{located(where, row, column)}: {text!r}: {exc}") from None
            if not tokens:
                raise DataError(f"{located(where, row, column)}: {text!r} holds no word")
            words.append(" ".join(tokens))
        out.append(tuple(words))
    return out


def vocabulary(rows: Sequence[tuple[str, ...]]) -> list[str]:
    """Every word of the tokenized ``rows``, in first-seen order."""
    seen: dict[str, None] = {}
    for utterances in rows:
        for utterance in utterances:
            seen.update(dict.fromkeys(utterance.split()))
    return list(seen)


def known_words(
    rows: Sequence[tuple[str, ...]], known: Collection[str], where: str
) -> list[tuple[str, ...]]:
    """``rows`` with the words outside ``known`` left out (and utterances left empty dropped).

    One :class:`UnknownDataWordsWarning` lists the unknown words and the first row holding one.
    """
    out, unknown, first = [], set(), None
    for row, utterances in enumerate(rows):
        kept = []
        for utterance in utterances:
            words = utterance.split()
            missing = [w for w in words if w not in known]
            if missing and first is None:
                first = row
            unknown.update(missing)
            if len(missing) < len(words):
                kept.append(" ".join(w for w in words if w in known))
        out.append(tuple(kept))
    if unknown:
        warnings.warn(
            f"{located(where, first)} (and others): words the model never learnt were left "
            f"out: {', '.join(sorted(unknown))}",
            UnknownDataWordsWarning,
            stacklevel=2,
        )
    return out
