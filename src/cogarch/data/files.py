"""Readers of the files of a dataset directory (the format: examples/tabletop_dataset/README.md).

Modality tables (``.txt``: whitespace- or comma-separated, the first row decides; ``.csv``:
comma-separated; ``.npy``: a 2-D array) are parsed by numpy's C reader; only when it fails does
a row-by-row pass run to name the row and column at fault. Text files are UTF-8 (a byte-order
mark is allowed) with ``\\n`` or ``\\r\\n`` line ends. Every problem is one
:class:`~cogarch.errors.DataError` naming the file, row and column, counted from 1.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Collection
from pathlib import Path

import numpy as np

from cogarch.data.checks import check_matrix, check_utterances, located
from cogarch.errors import DataError

__all__ = ["read_episodes", "read_labels", "read_matrix", "read_utterances"]

_INTEGER = re.compile(r"\s*[+-]?\d+\s*")


def _text(path: Path) -> str:
    data = path.read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        row = data.count(b"\n", 0, exc.start)
        byte = exc.start - (data.rfind(b"\n", 0, exc.start) + 1)
        raise DataError(
            f"{located(str(path), row)}, byte {byte + 1}: not UTF-8 text ({exc.reason})"
        ) from None


def _lines(path: Path) -> list[str]:
    """The file's rows: split at ``\\n`` (a final line end is optional), ``\\r`` dropped."""
    lines = _text(path).split("\n")
    if lines[-1] == "":
        lines.pop()
    return [line.removesuffix("\r") for line in lines]


def _non_blank(lines: list[str], where: str) -> list[str]:
    if not any(line.strip() for line in lines):
        raise DataError(f"{where} is empty; it needs one row per observation")
    for row, line in enumerate(lines):
        if not line.strip():
            raise DataError(f"{located(where, row)}: empty row; every row is one observation")
    return lines


def read_matrix(path: Path) -> np.ndarray:
    """One modality file as a float64 ``(n_rows, dim)`` array of finite values >= 0."""
    where = str(path)
    if path.suffix == ".npy":
        try:
            array = np.load(path, allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            raise DataError(f"{where}: not a readable .npy array ({exc})") from None
        return check_matrix(array, where)
    lines = _non_blank(_lines(path), where)
    delimiter = "," if path.suffix == ".csv" or "," in lines[0] else None
    try:
        array = np.loadtxt(lines, delimiter=delimiter, comments=None, dtype=np.float64, ndmin=2)
    except ValueError as exc:
        raise _diagnose(lines, delimiter, where, exc) from None
    return check_matrix(array, where)


def _diagnose(lines: list[str], delimiter: str | None, where: str, exc: ValueError) -> DataError:
    """The first ragged row or non-numeric value of a table numpy could not read."""
    width = len(lines[0].split(delimiter))
    separated = "commas" if delimiter else "whitespace"
    for row, line in enumerate(lines):
        values = line.split(delimiter)
        if len(values) != width:
            column = min(len(values), width)  # the first column missing or extra
            return DataError(
                f"{located(where, row, column)}: {len(values)} values, but row 1 has {width} "
                f"(values separated by {separated}); every row has the same number of columns"
            )
        for column, value in enumerate(values):
            try:
                float(value)
            except ValueError:
                hint = "; modality files have no header row" if row == 0 else ""
                return DataError(
                    f"{located(where, row, column)}: {value.strip()!r} is not a number{hint}"
                )
    return DataError(f"{where}: not a table of numbers ({exc})")


def read_episodes(path: Path) -> np.ndarray:
    """``episodes.txt``: one integer episode id per row."""
    where = str(path)
    lines = _non_blank(_lines(path), where)
    for row, line in enumerate(lines):
        if not _INTEGER.fullmatch(line):
            raise DataError(
                f"{located(where, row, 0)}: {line.strip()!r} is not an integer episode id"
            )
    return np.array([int(line) for line in lines], dtype=np.int64)


def read_utterances(path: Path) -> list[tuple[str, ...]]:
    """``utterances.txt``: per row, the utterances heard, separated by tabs (blank: none)."""
    rows = [tuple(line.split("\t")) if line.strip() else () for line in _lines(path)]
    if not rows:
        raise DataError(f"{path} is empty; it needs one row per observation (blank: none)")
    return check_utterances(rows, str(path))


def read_labels(
    path: Path, concepts: Collection[str] | None
) -> tuple[dict[str, list[str]], dict[str, list[str]]]:
    """``labels.csv``: ``(labels, extra)`` columns by name, one value per observation.

    The header row names the columns. With ``concepts`` known, a column named after a concept
    holds its labels and any other column is an extra one kept as is; a column that names a
    concept but for its case, or no column naming a concept at all, is a mistake. Without
    ``concepts``, every column counts as labels.
    """
    where = str(path)
    reader = csv.reader(io.StringIO(_text(path), newline=""))
    header = [name.strip() for name in next(reader, [])]
    if not header:
        raise DataError(f"{where} is empty; it needs a header row naming its columns")
    for column, name in enumerate(header):
        if not name:
            raise DataError(f"{located(where, 0, column)}: empty column name in the header")
        if name in header[:column]:
            raise DataError(f"{located(where, 0, column)}: column {name!r} appears twice")
    if concepts is not None:
        _check_header(header, concepts, where)
    columns: list[list[str]] = [[] for _ in header]
    for record in reader:
        if len(record) != len(header):
            column = min(len(record), len(header))
            raise DataError(
                f"{located(where, reader.line_num - 1, column)}: {len(record)} values, but the "
                f"header names {len(header)} columns"
            )
        for column, value in zip(columns, record, strict=True):
            column.append(value.strip())
    if not columns[0]:
        raise DataError(f"{where} has a header but no rows; it needs one row per observation")
    table = dict(zip(header, columns, strict=True))
    if concepts is None:
        return table, {}
    labels = {name: values for name, values in table.items() if name in concepts}
    return labels, {name: values for name, values in table.items() if name not in concepts}


def _check_header(header: list[str], concepts: Collection[str], where: str) -> None:
    by_case = {c.casefold(): c for c in concepts}
    for column, name in enumerate(header):
        meant = by_case.get(name.casefold())
        if meant is not None and meant != name:
            raise DataError(
                f"{located(where, 0, column)}: column {name!r} names no concept; did you mean "
                f"{meant!r}? (concepts: {', '.join(concepts)})"
            )
    if not set(header) & set(concepts):
        raise DataError(
            f"{where}: no column names a concept (columns: {', '.join(header)}; concepts: "
            f"{', '.join(concepts)}); label columns are named after the concepts they label"
        )
