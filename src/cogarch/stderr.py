"""A command's stderr carries only cogarch's one-line errors and warnings, and its progress:
C code's banners and notes silenced (:func:`quiet_stderr`), progress bars that give way to an
error (:class:`StderrBars`)."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from types import TracebackType
from typing import TYPE_CHECKING, Self

if TYPE_CHECKING:
    from rich.progress import ProgressColumn

__all__ = ["StderrBars", "quiet_stderr"]


@contextlib.contextmanager
def quiet_stderr() -> Iterator[None]:
    """Send file descriptor 2 (C code's prints too) to the null device for the block."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


class StderrBars:
    """Rich bars on stderr as a context manager, for a command's progress.

    On stderr, so that stdout carries only the command's results. If the command fails, the
    bars are removed (transient) and not printed once more at the end, so that the error is the
    only thing left on stderr (``cogarch``'s one-line errors).
    """

    def __init__(self, *columns: ProgressColumn | str) -> None:
        from rich.console import Console  # rich only when bars are drawn
        from rich.progress import Progress

        self._bars = Progress(*columns, console=Console(stderr=True), transient=False)

    def __enter__(self) -> Self:
        self._bars.start()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if kind is not None:  # the error alone: erase the bars on a terminal, else print none
            if self._bars.console.is_terminal:
                self._bars.live.transient = True
            else:
                self._bars.console.quiet = True
        self._bars.stop()
