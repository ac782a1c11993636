"""What a sweep runs: named conditions × seeds, each a full experiment configuration.

A grid file (TOML or JSON) holds one table ``conditions``; each condition is a table of
overrides of the experiment's configuration (:class:`~cogarch.tabletop.experiment.protocol.
ExperimentConfig` without its ``seed``: ``agent``, ``episodes``, ``steps`` and whatever else the
protocol takes), merged key by key onto the sweep's base::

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
from cogarch.tabletop.experiment.protocol import ExperimentConfig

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
        if "seed" in overrides:
            raise ConfigError(f"{path}: conditions.{name}.seed: seeds come from --seeds")
    return {name: dict(overrides) for name, overrides in conditions.items()}


@dataclass(frozen=True)
class SweepPlan:
    """The seeds and, per condition, the whole experiment configuration but for the seed."""

    seeds: tuple[int, ...]
    conditions: dict[str, dict[str, Any]]

    @classmethod
    def make(
        cls,
        seeds: tuple[int, ...],
        base: ExperimentConfig,
        grid: Mapping[str, Mapping[str, Any]] | None = None,
        source: str = "grid",
    ) -> SweepPlan:
        """Merge each condition of ``grid`` onto ``base`` and validate it (ConfigError naming
        ``source``, the condition and the key); no grid is the one condition ``default``."""
        grid = {DEFAULT_CONDITION: {}} if grid is None else grid
        base_mapping = base.to_dict()
        del base_mapping["seed"]
        conditions = {}
        for name, overrides in grid.items():
            merged = merge_mapping(base_mapping, overrides)
            try:
                config = ExperimentConfig.from_dict({**merged, "seed": 0})
            except ConfigError as exc:
                raise ConfigError(f"{source}: conditions.{name}.{exc}") from None
            conditions[name] = {k: v for k, v in config.to_dict().items() if k != "seed"}
        return cls(tuple(seeds), conditions)

    def config(self, condition: str, seed: int) -> ExperimentConfig:
        """The experiment configuration of one run."""
        return ExperimentConfig.from_dict({**self.conditions[condition], "seed": seed})

    def runs(self) -> list[tuple[str, int]]:
        """Every (condition, seed), conditions in the grid's order, seeds in the given order."""
        return [(name, seed) for name in self.conditions for seed in self.seeds]

    def to_dict(self) -> dict[str, Any]:
        return {"seeds": list(self.seeds), "conditions": self.conditions}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SweepPlan:
        """The plan as :meth:`to_dict` wrote it."""
        return cls(tuple(int(s) for s in data["seeds"]), dict(data["conditions"]))
