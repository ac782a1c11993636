"""The rules a dataset's contents obey, shared by :class:`~cogarch.data.Dataset` and the reader.

Each check raises one :class:`~cogarch.errors.DataError` whose message starts with ``where`` (a
file name, or ``observations['vision']`` for data built in Python) and names the row and column
of the first offending value, counted from 1 as a user counts.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from cogarch.errors import DataError

__all__ = ["check_episodes", "check_matrix", "check_rows", "check_utterances", "located"]

_BREAKS = re.compile(r"[\t\n\r]")


def located(where: str, row: int | None = None, column: int | None = None) -> str:
    """``"where row r, column c"`` with ``row`` and ``column`` given 0-based (printed 1-based)."""
    parts = [where]
    if row is not None:
        parts.append(f" row {row + 1}")
    if column is not None:
        parts.append(f"{',' if row is not None else ''} column {column + 1}")
    return "".join(parts)


def check_matrix(values: np.ndarray, where: str) -> np.ndarray:
    """One modality: a non-empty 2-D array of finite, non-negative numbers, as float64."""
    array = np.asarray(values)
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.integer)
        or np.issubdtype(array.dtype, np.floating)
        or array.dtype == np.bool_
    ):
        raise DataError(f"{where}: values must be real numbers, got an array of {array.dtype}")
    if array.ndim != 2:
        raise DataError(f"{where}: must be a 2-D table (rows × columns), got shape {array.shape}")
    if array.size == 0:
        raise DataError(f"{where} is empty (shape {array.shape}); a modality needs values")
    array = array.astype(np.float64, copy=False)
    if array.min() >= 0 and array.max() < np.inf:  # two reductions; NaN fails the first
        return array
    bad = ~np.isfinite(array) | (array < 0)
    row, column = (int(i) for i in np.argwhere(bad)[0])
    value = array[row, column]
    problem = "is negative" if value < 0 else "is not a finite number"
    more = int(bad.sum()) - 1
    tail = f" ({more} more such values)" if more else ""
    raise DataError(
        f"{located(where, row, column)}: {value:g} {problem}; values must be finite "
        f"counts or histogram weights >= 0{tail}"
    )


def check_rows(n_rows: int, expected: int, where: str, reference: str) -> None:
    """``where`` has ``n_rows`` rows, as many as ``reference`` (which has ``expected``)."""
    if n_rows != expected:
        missing = (
            f"row {n_rows + 1} is missing" if n_rows < expected else f"row {expected + 1} is extra"
        )
        raise DataError(
            f"{where}: {n_rows} rows, but {reference} has {expected} ({missing}); every file "
            "holds one row per observation"
        )


def check_episodes(ids: np.ndarray, where: str) -> np.ndarray:
    """Episode ids: one integer per row, non-decreasing (an episode's rows are contiguous)."""
    array = np.asarray(ids)
    if array.ndim != 1 or array.size == 0 or not np.issubdtype(array.dtype, np.integer):
        raise DataError(f"{where}: must be a non-empty list of integers, got {array!r}")
    back = np.flatnonzero(np.diff(array) < 0)
    if back.size:
        row = int(back[0]) + 1
        raise DataError(
            f"{located(where, row)}: episode {array[row]} after episode {array[row - 1]}; ids "
            "must not decrease (the rows of an episode are contiguous, episodes in order)"
        )
    return array.astype(np.int64, copy=False)


def check_utterances(rows: Sequence[Sequence[str]], where: str) -> list[tuple[str, ...]]:
    """Each row a tuple of utterances: non-blank strings without tab or line break."""
    out = [tuple(row) if not isinstance(row, str) else row for row in rows]
    texts = [text for row in out for text in row]
    if (
        not any(isinstance(row, str) for row in out)
        and all(isinstance(text, str) for text in texts)
        and all(map(str.strip, texts))
        and not _BREAKS.search("".join(texts))
    ):
        return out  # the common case, checked in bulk; the loop below names the culprit
    for row, utterances in enumerate(out):
        if isinstance(utterances, str):
            raise DataError(f"{located(where, row)}: a row is a tuple of utterances, not a str")
        for column, text in enumerate(utterances):
            if not isinstance(text, str) or not text.strip():
                raise DataError(f"{located(where, row, column)}: empty utterance {text!r}")
            if _BREAKS.search(text):
                raise DataError(
                    f"{located(where, row, column)}: an utterance cannot hold a tab or a line "
                    f"break (they separate utterances and rows), got {text!r}"
                )
    raise AssertionError("unreachable: the bulk check failed, so some row is bad")
