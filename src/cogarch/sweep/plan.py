"""What a sweep runs: a task's named conditions × seeds, each a full configuration of it.

A grid file (TOML or JSON) holds one table ``conditions``; each condition is a table of
overrides of the task's configuration (:meth:`~cogarch.sweep.task.SweepTask.config`, all of it
but its ``seed``), merged key by key onto the sweep's base (the task's whole configuration with the
command's overrides)::

    [conditions.model1]                # the defaults

    [conditions.model2.agent.language] # the robot without its language module
    enabled = false

Every condition is validated when the plan is made, so a bad key or value fails before a run
starts, as one :class:`~cogarch.errors.ConfigError` naming the file, the condition and the key.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

from cogarch.config import load_mapping, merge_mapping
from cogarch.errors import ConfigError, InputError
from cogarch.sweep.task import SEED_KEY, get_task

__all__ = ["DEFAULT_CONDITION", "SweepPlan", "load_grid", "parse_seeds"]

DEFAULT_CONDITION: Final = "default"
"""The one condition of a sweep without a grid file: the base configuration."""

_NAME: Final = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
"""A condition's name is a directory name: letters, digits, ``_ . -``, at most 64 characters."""

_SEED_PART: Final = re.compile(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?")


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"100-109"``, ``"0,2,5-7"`` → the seeds in the order given; an InputError names a bad
    part, a descending range or a repeated seed."""
    seeds: list[int] = []
    for part in text.split(","):
        match = _SEED_PART.fullmatch(part)
        if match is None:
            raise InputError(f"--seeds: {part.strip()!r} is not a seed or a range like 100-109")
        first = int(match.group(1))
        last = int(match.group(2)) if match.group(2) is not None else first
        if last < first:
            raise InputError(f"--seeds: the range {first}-{last} runs backwards")
        seeds.extend(range(first, last + 1))
    repeated = sorted({s for s in seeds if seeds.count(s) > 1})
    if repeated:
        raise InputError(f"--seeds: seed {repeated[0]} is given twice")
    return tuple(seeds)


def load_grid(path: str | Path) -> dict[str, dict[str, Any]]:
    """The conditions of a grid file: name → overrides (checked in :meth:`SweepPlan.make`)."""
    data = load_mapping(path)
    unknown = sorted(set(data) - {"conditions"})
    if unknown:
        raise ConfigError(f"{path}: {unknown[0]}: unknown key; a grid file holds [conditions]")
    conditions = data.get("conditions")
    if not isinstance(conditions, Mapping) or not conditions:
        raise ConfigError(f"{path}: conditions: must be a table of at least one condition")
    for name, overrides in conditions.items():
        if not _NAME.fullmatch(name):
            raise ConfigError(
                f"{path}: conditions.{name}: a condition's name is letters, digits and _ . - "
                "(it names a directory)"
            )
        if not isinstance(overrides, Mapping):
            raise ConfigError(f"{path}: conditions.{name}: must be a table of overrides")
        if SEED_KEY in overrides:
            raise ConfigError(f"{path}: conditions.{name}.seed: seeds come from --seeds")
    return {name: dict(overrides) for name, overrides in conditions.items()}


@dataclass(frozen=True)
class SweepPlan:
    """The task, the seeds and, per condition, the task's whole configuration but the seed."""

    task: str
    seeds: tuple[int, ...]
    conditions: dict[str, dict[str, Any]]

    @classmethod
    def make(
        cls,
        task: str,
        seeds: tuple[int, ...],
        grid: Mapping[str, Mapping[str, Any]] | None = None,
        *,
        base: Mapping[str, Any] | None = None,
        source: str = "grid",
    ) -> SweepPlan:
        """Each condition of ``grid`` merged key by key onto the whole configuration of the
        task with the ``base`` overrides (:meth:`~cogarch.sweep.task.SweepTask.config`), and
        validated: a ConfigError naming ``source``, the condition and the key (a bad ``base``
        names its key alone), an InputError for an unknown task. No grid is the one condition
        ``default``."""
        runner = get_task(task)
        whole = runner.config(base or {}).to_dict()
        grid = {DEFAULT_CONDITION: {}} if grid is None else grid
        conditions = {}
        for name, overrides in grid.items():
            try:
                config = runner.config(merge_mapping(whole, overrides)).to_dict()
            except ConfigError as exc:
                raise ConfigError(f"{source}: conditions.{name}.{exc}") from None
            if SEED_KEY not in config:
                raise TypeError(f"task {task!r}: its configuration has no {SEED_KEY!r}")
            del config[SEED_KEY]
            conditions[name] = config
        return cls(task, tuple(seeds), conditions)

    def config(self, condition: str, seed: int) -> dict[str, Any]:
        """The task's configuration of one run, as a mapping."""
        return {**self.conditions[condition], SEED_KEY: seed}

    def runs(self) -> list[tuple[str, int]]:
        """Every (condition, seed), conditions in the grid's order, seeds in the given order."""
        return [(name, seed) for name in self.conditions for seed in self.seeds]

    def to_dict(self) -> dict[str, Any]:
        return {"task": self.task, "seeds": list(self.seeds), "conditions": self.conditions}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], task: str | None = None) -> SweepPlan:
        """The plan as :meth:`to_dict` wrote it; one without a task (written before plans named
        their task) is read as a plan of ``task`` (a ``KeyError`` without one)."""
        named = data["task"] if task is None or "task" in data else task
        return cls(str(named), tuple(int(s) for s in data["seeds"]), dict(data["conditions"]))
