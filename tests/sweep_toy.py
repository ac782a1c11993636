"""A sweep task that knows nothing of the tabletop, for tests/test_sweep_task.py.

A run writes ``results.json`` with ``score`` = ``scale`` × (seed + 1) and, for an even seed,
``even.score`` (a metric some runs lack); with ``fail`` set it raises instead. It also records
whether its process had imported the tabletop task, which a sweep of this task must not need.
Registered as ``"toy"`` on import: a Ray worker imports this module to find it.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

from cogarch.config import bounded, check, from_mapping, to_mapping
from cogarch.persistence import write_atomically
from cogarch.sweep.task import RESULTS_FILE, Metric, at, register_task

NAME: Final = "toy"
FAILURE: Final = "the toy run fails on purpose"


@dataclass(frozen=True)
class ToyConfig:
    seed: int = bounded(0, low=0)
    scale: float = bounded(1.0, low=0)
    fail: bool = False

    def __post_init__(self) -> None:
        check(self)

    def to_dict(self) -> dict[str, Any]:
        return to_mapping(self)


def fail_on_purpose() -> None:
    raise RuntimeError(FAILURE)


@register_task(NAME)
class ToyTask:
    metrics = (
        Metric("score", "score", at("score"), paper=2.0),
        Metric("even.score", "score of an even seed", at("even", "score")),
        Metric("never", "a number no run writes", at("never")),
    )

    def config(self, overrides: Mapping[str, Any]) -> ToyConfig:
        return from_mapping(ToyConfig, overrides)

    def run(self, run_dir: Path, config: Mapping[str, Any]) -> None:
        toy = self.config(config)
        if toy.fail:
            fail_on_purpose()
        score = toy.scale * (toy.seed + 1)
        results: dict[str, Any] = {
            "score": score,
            "tabletop_imported": "cogarch.tabletop" in sys.modules,
        }
        if toy.seed % 2 == 0:
            results["even"] = {"score": -score}
        write_atomically(run_dir / RESULTS_FILE, json.dumps(results).encode())
