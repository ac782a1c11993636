"""A robot's own records as a dataset directory: :class:`Dataset`, its reader and its writer.

The directory holds one file per modality, ``<modality>.txt`` / ``.csv`` / ``.npy``, one row per
observation (a histogram or count vector, values >= 0), and optionally ``utterances.txt`` (the
utterances heard at each observation, tab-separated), ``episodes.txt`` (an integer episode id
per row; rows of an episode contiguous, ids non-decreasing) and ``labels.csv`` (ground truth by
concept, for evaluation only). examples/tabletop_dataset/README.md describes the format in full.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable, Collection, Iterable, Sized
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, TypeVar

import numpy as np

from cogarch.data.atomic import fresh_directory
from cogarch.data.checks import check_episodes, check_matrix, check_rows, check_utterances
from cogarch.data.files import read_episodes, read_labels, read_matrix, read_utterances
from cogarch.errors import DataError

__all__ = ["Dataset", "modality_files", "read_dataset", "write_dataset"]

UTTERANCES, EPISODES, LABELS = "utterances.txt", "episodes.txt", "labels.csv"
_RESERVED = {Path(name).stem: name for name in (UTTERANCES, EPISODES, LABELS)}
_SUFFIXES = (".txt", ".csv", ".npy")
_EXACT = 2**53  # float64 holds every integer below this exactly
Rows = TypeVar("Rows", bound=Sized)


@dataclass
class Dataset:
    """Observations by modality and, optionally, utterances, episode ids and labels.

    ``observations`` maps a modality to a float64 ``(n_rows, dim)`` array; ``utterances`` has a
    tuple of utterances per row; ``episodes`` an integer id per row; ``labels`` a label per row
    for each labelled concept ("" = unknown) and ``extra`` the other columns of labels.csv.
    Construction checks all of it (a :class:`~cogarch.errors.DataError` names the problem).
    """

    observations: dict[str, np.ndarray]
    utterances: list[tuple[str, ...]] | None = None
    episodes: np.ndarray | None = None
    labels: dict[str, list[str]] | None = None
    extra: dict[str, list[str]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.observations:
            raise DataError("a dataset needs at least one modality")
        self.observations = {
            name: check_matrix(values, f"observations[{name!r}]")
            for name, values in self.observations.items()
        }
        first = next(iter(self.observations))
        n, reference = self.n_rows, f"observations[{first!r}]"
        for name, values in self.observations.items():
            check_rows(values.shape[0], n, f"observations[{name!r}]", reference)
        if self.utterances is not None:
            self.utterances = check_utterances(self.utterances, "utterances")
            check_rows(len(self.utterances), n, "utterances", reference)
        if self.episodes is not None:
            self.episodes = check_episodes(self.episodes, "episodes")
            check_rows(len(self.episodes), n, "episodes", reference)
        for kind, table in (("labels", self.labels or {}), ("extra", self.extra)):
            for name, values in table.items():
                if not isinstance(name, str) or not name or name != name.strip():
                    raise DataError(f"{kind}: column name {name!r} must be a non-blank string")
                check_rows(len(values), n, f"{kind}[{name!r}]", reference)
        both = set(self.labels or {}) & set(self.extra)
        if both:
            raise DataError(f"columns {sorted(both)} are both labels and extra columns")

    @property
    def n_rows(self) -> int:
        """Number of observations."""
        return int(next(iter(self.observations.values())).shape[0])

    @property
    def dims(self) -> dict[str, int]:
        """Each modality's number of columns."""
        return {name: int(values.shape[1]) for name, values in self.observations.items()}

    def episode_slices(self) -> list[slice]:
        """The rows of each episode in order (one slice of every row without episode ids)."""
        if self.episodes is None:
            return [slice(0, self.n_rows)]
        starts = [0, *(np.flatnonzero(np.diff(self.episodes)) + 1).tolist(), self.n_rows]
        return [slice(a, b) for a, b in zip(starts[:-1], starts[1:], strict=True)]


def modality_files(path: str | os.PathLike[str]) -> dict[str, Path]:
    """The modality files of a dataset directory by modality name (sorted by name)."""
    root = Path(path)
    if not root.is_dir():
        raise DataError(f"{root}: no such dataset directory")
    found: dict[str, Path] = {}
    for entry in sorted(root.iterdir()):
        if entry.name.startswith(".") or entry.suffix not in _SUFFIXES or not entry.is_file():
            continue
        if entry.stem in _RESERVED:
            if entry.name != _RESERVED[entry.stem]:
                raise DataError(
                    f"{entry}: the {entry.stem} of a dataset go in {_RESERVED[entry.stem]}"
                )
            continue
        if entry.stem in found:
            raise DataError(
                f"{root}: two files for modality {entry.stem!r} ({found[entry.stem].name} and "
                f"{entry.name}); keep one"
            )
        found[entry.stem] = entry
    return found


def read_dataset(
    path: str | os.PathLike[str],
    modalities: Iterable[str] | None = None,
    concepts: Collection[str] | None = None,
) -> Dataset:
    """Read a dataset directory.

    ``modalities``: the modalities to read (each must have a file; other files are ignored);
    ``None`` reads every modality file found.
    ``concepts``: the concept names of the configuration, which tell label columns from extra
    ones in labels.csv (see :func:`~cogarch.data.files.read_labels`).
    """
    root = Path(path)
    files = modality_files(root)
    names = list(files) if modalities is None else list(dict.fromkeys(modalities))
    missing = [name for name in names if name not in files]
    if missing:
        expected = " or ".join(f"{missing[0]}{s}" for s in _SUFFIXES)
        raise DataError(
            f"{root}: no file for modality {missing[0]!r} (expected {expected}); modality files "
            f"found: {', '.join(files) or 'none'}"
        )
    if not names:
        raise DataError(f"{root}: no modality file (<modality>.txt, .csv or .npy)")
    observations = {name: read_matrix(files[name]) for name in names}
    longest = max(names, key=lambda name: observations[name].shape[0])  # names what is missing
    reference, n = files[longest], observations[longest].shape[0]
    for name in names:
        check_rows(observations[name].shape[0], n, str(files[name]), reference.name)
    utterances = _optional(root / UTTERANCES, read_utterances, n, reference)
    episodes = _optional(root / EPISODES, read_episodes, n, reference)
    labels, extra = None, {}
    if (root / LABELS).is_file():
        labels, extra = read_labels(root / LABELS, concepts)
        rows = len(next(iter((labels or extra).values())))
        check_rows(rows, n, f"{root / LABELS} (after the header)", reference.name)
    if episodes is not None:
        check_episodes(episodes, str(root / EPISODES))
    return Dataset(observations, utterances, episodes, labels, extra)


def _optional(path: Path, read: Callable[[Path], Rows], n: int, reference: Path) -> Rows | None:
    """``read(path)`` if the file exists, with as many rows as the modality files."""
    if not path.is_file():
        return None
    values = read(path)
    check_rows(len(values), n, str(path), reference.name)
    return values


def _table(values: np.ndarray, delimiter: str) -> str:
    integral = bool(np.all(values == np.round(values)) and values.max() < _EXACT)
    buffer = io.StringIO()
    if integral:
        np.savetxt(buffer, values.astype(np.int64), fmt="%d", delimiter=delimiter)
    else:
        np.savetxt(buffer, values, fmt="%.17g", delimiter=delimiter)
    return buffer.getvalue()


def write_dataset(
    dataset: Dataset,
    path: str | os.PathLike[str],
    fmt: Literal["txt", "csv", "npy"] = "txt",
) -> Path:
    """Write ``dataset`` as a dataset directory that :func:`read_dataset` reads back equal.

    Modalities go in ``<modality>.<fmt>`` (integers written as such, other values with 17
    significant digits, so they read back exactly). The directory appears whole or not at all;
    an existing non-empty ``path`` is refused with a :class:`~cogarch.errors.DataError`.
    """
    if fmt not in ("txt", "csv", "npy"):
        raise DataError(f"unknown modality file format {fmt!r}; use txt, csv or npy")
    with fresh_directory(path, DataError) as tmp:
        for name, values in dataset.observations.items():
            if fmt == "npy":
                np.save(tmp / f"{name}.npy", values, allow_pickle=False)
            else:
                text = _table(values, "," if fmt == "csv" else " ")
                (tmp / f"{name}.{fmt}").write_text(text, encoding="utf-8", newline="\n")
        if dataset.utterances is not None:
            text = "".join("\t".join(row) + "\n" for row in dataset.utterances)
            (tmp / UTTERANCES).write_text(text, encoding="utf-8", newline="\n")
        if dataset.episodes is not None:
            text = "".join(f"{int(e)}\n" for e in dataset.episodes)
            (tmp / EPISODES).write_text(text, encoding="utf-8", newline="\n")
        columns = {**(dataset.labels or {}), **dataset.extra}
        if columns:
            buffer = io.StringIO()
            writer = csv.writer(buffer, lineterminator="\n")
            writer.writerow(columns)
            writer.writerows(zip(*columns.values(), strict=True))
            (tmp / LABELS).write_text(buffer.getvalue(), encoding="utf-8", newline="\n")
    return Path(path)
