"""Directories that appear whole or not at all (the dataset writer and ``learn``'s run directory).

:func:`fresh_directory` hands out a temporary sibling of the target to fill; when the block ends
without an exception the sibling is renamed to the target in one step, otherwise it is removed.
A reader therefore never sees a half-written dataset or run, and a failed run leaves nothing.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from cogarch.errors import CogarchError

__all__ = ["fresh_directory"]


def _check_free(target: Path, error: type[CogarchError]) -> None:
    if target.exists() and (not target.is_dir() or any(target.iterdir())):
        raise error(f"{target} already exists and is not an empty directory; choose another one")


@contextmanager
def fresh_directory(target: str | os.PathLike[str], error: type[CogarchError]) -> Iterator[Path]:
    """Yield a temporary directory beside ``target``; rename it to ``target`` at the end.

    ``target`` must not exist or be an empty directory, else ``error`` is raised naming it
    (checked again just before the rename, in case another process filled it meanwhile).
    """
    path = Path(target)
    _check_free(path, error)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.tmp-", dir=path.parent))
    try:
        tmp.chmod(0o755)
        yield tmp
        _check_free(path, error)
        if path.exists():
            path.rmdir()
        os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
