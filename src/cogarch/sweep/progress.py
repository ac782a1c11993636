"""The sweep's progress on stderr: one rich bar, and a line per run as its outcome arrives."""

from __future__ import annotations

from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn

from cogarch.stderr import StderrBars
from cogarch.sweep.runner import RunOutcome

__all__ = ["SweepProgress"]


class SweepProgress(StderrBars):
    """``with SweepProgress(total) as p: p.started(...); p.outcome(o)`` for each run."""

    def __init__(self, total: int) -> None:
        super().__init__(
            TextColumn("sweep"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("{task.description}"),
        )
        self._task = self._bars.add_task("starting Ray", total=total)

    def started(self, to_run: int, skipped: int) -> None:
        note = f"; {skipped} finished before, skipped" if skipped else ""
        self._bars.update(self._task, description=f"{to_run} to run{note}")

    def outcome(self, outcome: RunOutcome) -> None:
        run = f"{outcome.condition}/{outcome.seed}"
        if outcome.status == "failed":
            where = "" if outcome.error_file is None else f" (traceback: {outcome.error_file})"
            self._bars.console.print(
                f"[red]failed[/red] {escape(run)}: {escape(outcome.error + where)}",
                soft_wrap=True,  # one line, the path whole
            )
        elif outcome.status == "finished":
            self._bars.console.print(f"finished {escape(run)} in {outcome.seconds:.0f} s")
        self._bars.advance(self._task)
