"""What a sweep needs of a task: a configuration, a run, the numbers of a run's results.

A task (:class:`SweepTask`) is a plug-in found by name (:func:`get_task`): registered in code
with :func:`register_task`, or declared by an installed package under the entry-point group
``cogarch.sweep_tasks`` (``name = "module:factory"``, a factory of no arguments), as tokenizers
are (:class:`cogarch.plugins.Registry`). A Ray worker gets the task by that name and the module
of its factory (imported first, so that a registration in code happens there too): only
strings and the configuration's mapping travel to a worker, never a task object.

A task's configuration holds the run's seed as its top-level key ``seed``, which the sweep sets
for each run (:data:`SEED_KEY`); a run is finished once its directory holds ``results.json``
(:data:`RESULTS_FILE`), which the task writes last.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Protocol

from cogarch.errors import InputError
from cogarch.plugins import Registry
from cogarch.results_schema import RESULTS_FILE

__all__ = [
    "ENTRY_POINT_GROUP",
    "RESULTS_FILE",
    "SEED_KEY",
    "Metric",
    "Results",
    "SweepTask",
    "TaskConfig",
    "at",
    "get_task",
    "register_task",
    "registered_tasks",
    "task_module",
]

ENTRY_POINT_GROUP: Final = "cogarch.sweep_tasks"
SEED_KEY: Final = "seed"

Results = Mapping[str, Any]


@dataclass(frozen=True)
class Metric:
    """One number of a run: its key, a label for tables and plots, how to read it from the
    run's results (a ``KeyError``, ``IndexError``, ``TypeError`` or ``ZeroDivisionError`` when
    the results do not hold it), the paper's value (``None`` where the paper gives none)."""

    key: str
    label: str
    read: Callable[[Results], float]
    paper: float | None = None


def at(*keys: str) -> Callable[[Results], float]:
    """A metric's reader: the number at ``keys`` in the results (``at("timing", "total_s")``)."""

    def read(results: Results) -> float:
        value: Any = results
        for key in keys:
            value = value[key]
        return float(value)

    return read


class TaskConfig(Protocol):
    """A task's validated configuration of one run."""

    def to_dict(self) -> dict[str, Any]:
        """The configuration as a mapping of plain values (JSON), :data:`SEED_KEY` among them,
        that :meth:`SweepTask.config` reads back to the same configuration."""
        ...


class SweepTask(Protocol):
    """A task a sweep runs for every condition × seed."""

    metrics: Sequence[Metric]
    """The numbers ``sweep.json`` summarises, in the order shown."""

    def config(self, overrides: Mapping[str, Any]) -> TaskConfig:
        """The task's default configuration with ``overrides`` merged in, validated: a
        :class:`~cogarch.errors.ConfigError` whose message starts with the dotted key at fault
        (``"steps: ..."``, ``"agent.sampler.n_iter: ..."``)."""
        ...

    def run(self, run_dir: Path, config: Mapping[str, Any]) -> None:
        """Run, or resume from what ``run_dir`` holds, the run of ``config`` (a mapping from
        :meth:`TaskConfig.to_dict`); write :data:`RESULTS_FILE` in ``run_dir`` last."""
        ...


_TASKS: Final = Registry[SweepTask](ENTRY_POINT_GROUP, "sweep task", "task", InputError)


def register_task(name: str) -> Callable[[Callable[[], SweepTask]], Callable[[], SweepTask]]:
    """Decorator: make a task factory (a class or function of no arguments) the task ``name``
    of ``cogarch sweep --task``."""
    return _TASKS.register(name)


def registered_tasks() -> tuple[str, ...]:
    """The names of every task registered or declared by an installed package."""
    return _TASKS.names()


def get_task(name: str, module: str | None = None) -> SweepTask:
    """The task ``name`` (one instance per name), after importing ``module`` if given (a Ray
    worker's way to a task registered in code); an InputError naming the known ones."""
    if module is not None:
        importlib.import_module(module)
    return _TASKS.get(name)


def task_module(name: str) -> str:
    """The module of task ``name``'s factory, for :func:`get_task` in another process."""
    return _TASKS.factory(name).__module__
