"""Progress bars on stderr (rich): the experiment's episodes, steps and learning phases."""

from __future__ import annotations

from typing import Any

from rich.progress import BarColumn, ProgressColumn, Task, TextColumn, TimeElapsedColumn
from rich.text import Text

from cogarch.stderr import StderrBars


class CountColumn(ProgressColumn):
    """``completed/total`` of a bar that has a total; nothing for one that has none (a phase)."""

    def render(self, task: Task) -> Text:
        return Text("" if task.total is None else f"{task.completed:.0f}/{task.total:.0f}")


class RichProgress(StderrBars):
    """A :data:`~cogarch.tabletop.experiment.protocol.Progress` callback drawing the experiment's
    bars: episodes, steps and the learning phases."""

    def __init__(self, episodes: int, steps: int) -> None:
        super().__init__(
            TextColumn("{task.description:<28}"),
            BarColumn(),
            CountColumn(),
            TimeElapsedColumn(),
        )
        self._episodes = self._bars.add_task("episodes", total=episodes + 1)
        self._steps = self._bars.add_task("steps", total=steps)
        self._phase = self._bars.add_task("starting", total=None)

    def __call__(self, event: str, **details: Any) -> None:
        if event == "step":
            self._bars.advance(self._steps)
        elif event == "episode":
            self._bars.update(self._episodes, completed=details["index"])
            self._bars.reset(self._steps)
            self._bars.update(self._phase, description=f"episode {details['index'] + 1}")
        elif event == "phase":
            total = self._bars.tasks[0].total
            if details["name"] == "test episode":
                self._bars.update(self._episodes, completed=total - 1)
                self._bars.reset(self._steps)
            elif details["name"].startswith("offline"):  # every episode is done
                self._bars.update(self._episodes, completed=total)
            self._bars.update(self._phase, description=details["name"])
