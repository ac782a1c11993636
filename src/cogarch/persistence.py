"""Atomic model directories: ``model.json`` + ``arrays.npz`` (docs/architecture.md).

Every saved model is a directory holding a JSON document (format version, kind, hyperparameters,
vocabularies, random-generator state) and one ``.npz`` archive of arrays. :func:`save_directory`
writes both into a fresh temporary directory beside the target, then swaps it into place with
renames, so a crash at any moment leaves either the previous model or the new one, never a mix.
:func:`load_directory` checks the kind and the format version and turns every kind of damage into
a :class:`~cogarch.errors.ModelFileError` that names the path. No pickle is used anywhere
(``allow_pickle=False``).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.errors import InputError, ModelFileError

FORMAT_VERSION = 1
_META = "model.json"
_ARRAYS = "arrays.npz"


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as handle:
        os.fsync(handle.fileno())


def write_atomically(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same directory and ``os.replace``.

    A reader sees either the previous file or the complete new one; the temporary file is removed
    if anything fails. Missing parent directories are created. Returns the path.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            os.fchmod(handle.fileno(), 0o644)
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def save_directory(
    path: str | os.PathLike[str],
    kind: str,
    meta: dict[str, Any],
    arrays: dict[str, np.ndarray],
    children: Mapping[str, Callable[[Path], None]] | None = None,
) -> Path:
    """Write ``meta`` and ``arrays`` as the model directory ``path``, atomically.

    ``children`` maps a sub-directory name to a function that saves a part model there (e.g. the
    lower MLDAs of an mMLDA); they are written inside the same temporary directory, so the whole
    tree appears at once. The previous content of ``path`` stays intact until the new one is
    complete.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    try:
        document = {"format_version": FORMAT_VERSION, "kind": kind, **meta}
        # In the order given, not sorted: a configuration's concepts are an ordered mapping
        # (the order of the schedule and of the random streams spawned for them), so that a
        # model learnt anew from a loaded model's configuration is the model it was.
        (tmp / _META).write_text(json.dumps(document, indent=1))
        with open(tmp / _ARRAYS, "wb") as handle:
            np.savez(handle, **arrays)
        _fsync_file(tmp / _META)
        _fsync_file(tmp / _ARRAYS)
        for name, save_child in (children or {}).items():
            save_child(tmp / name)
        _swap_into_place(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target


def _swap_into_place(tmp: Path, target: Path) -> None:
    """Replace ``target`` by ``tmp`` with renames (the old directory is removed last)."""
    if not target.exists():
        os.replace(tmp, target)
        return
    old = target.with_name(f".{target.name}.old-{os.getpid()}")
    if old.exists():
        shutil.rmtree(old)
    os.replace(target, old)
    try:
        os.replace(tmp, target)
    except BaseException:
        os.replace(old, target)  # put the previous model back before reporting the failure
        raise
    shutil.rmtree(old, ignore_errors=True)


def load_directory(
    path: str | os.PathLike[str], kind: str
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read a model directory written by :func:`save_directory` for ``kind``.

    Raises :class:`~cogarch.errors.ModelFileError` naming the path for a missing, corrupt,
    foreign or wrong-version model.
    """
    source = Path(path)
    meta_file, array_file = source / _META, source / _ARRAYS
    if not meta_file.is_file() or not array_file.is_file():
        raise ModelFileError(f"{source}: not a saved {kind} (missing {_META} or {_ARRAYS})")
    try:
        meta = json.loads(meta_file.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{meta_file}: corrupt model file ({exc})") from exc
    if not isinstance(meta, dict):
        raise ModelFileError(f"{meta_file}: corrupt model file (not a JSON object)")
    if meta.get("kind") != kind:
        raise ModelFileError(f"{source}: holds a {meta.get('kind')!r}, not a {kind!r}")
    if meta.get("format_version") != FORMAT_VERSION:
        raise ModelFileError(
            f"{source}: format version {meta.get('format_version')!r} is not supported "
            f"(this cogarch reads version {FORMAT_VERSION})"
        )
    try:
        with np.load(array_file, allow_pickle=False) as archive:
            arrays = {name: archive[name] for name in archive.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise ModelFileError(f"{array_file}: corrupt array file ({exc})") from exc
    return meta, arrays


def generator_state(rng: np.random.Generator) -> dict[str, Any]:
    """The JSON-serialisable state of a numpy generator (so a loaded model continues its stream)."""
    return rng.bit_generator.state


def generator_from_state(state: dict[str, Any]) -> np.random.Generator:
    """Rebuild a generator saved by :func:`generator_state`."""
    try:
        bit_generator = getattr(np.random, state["bit_generator"])()
        bit_generator.state = state
    except (AttributeError, KeyError, TypeError, ValueError) as exc:
        raise ModelFileError(f"corrupt random-generator state ({exc})") from exc
    return np.random.Generator(bit_generator)


def as_generator(random_state: int | np.random.Generator | None) -> np.random.Generator:
    """The run's generator: from an int seed or None, or the generator itself (threaded through)."""
    if isinstance(random_state, np.random.Generator):
        return random_state
    if random_state is None or isinstance(random_state, int | np.integer):
        return np.random.default_rng(random_state)
    raise InputError(
        f"random_state must be an int, a numpy Generator or None, got {random_state!r}"
    )
