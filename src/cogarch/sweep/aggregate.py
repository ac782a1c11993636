"""A sweep's figures: each run's metrics from its ``results.json``, summarised per condition.

The metrics are the sweep task's (:attr:`~cogarch.sweep.task.SweepTask.metrics`): each one
number of one run, read from the results, with the paper's value beside it where the paper
gives one. Per condition and metric, ``sweep.json`` holds the mean, the sample standard
deviation (``null`` for one run), min, max and the value of every seed. A metric a run's
results do not hold (an evaluation of a newer or optional part) is left out for that run.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any, Final

from cogarch.errors import InputError
from cogarch.persistence import write_atomically
from cogarch.sweep.runner import PLAN_FILE, Sweep
from cogarch.sweep.task import RESULTS_FILE, Metric, Results, get_task

__all__ = ["run_metrics", "summarize", "sweep_summary", "write_summary"]

SUMMARY_FILE: Final = "sweep.json"
SUMMARY_VERSION: Final = 1


def run_metrics(results: Results, metrics: Sequence[Metric]) -> dict[str, float]:
    """The ``metrics`` one run's results hold."""
    out = {}
    for metric in metrics:
        try:
            out[metric.key] = metric.read(results)
        except (KeyError, IndexError, TypeError, ZeroDivisionError):
            continue
    return out


def summarize(values: Mapping[int, float]) -> dict[str, Any]:
    """Mean, sample sd (``None`` for one value), min, max and the values by seed."""
    numbers = list(values.values())
    mean = sum(numbers) / len(numbers)
    sd = (
        math.sqrt(sum((v - mean) ** 2 for v in numbers) / (len(numbers) - 1))
        if len(numbers) > 1
        else None
    )
    return {
        "mean": mean,
        "sd": sd,
        "min": min(numbers),
        "max": max(numbers),
        "n": len(numbers),
        "values": {str(seed): v for seed, v in values.items()},
    }


def sweep_summary(sweep: Sweep, task: str | None = None) -> dict[str, Any]:
    """Read every finished run of ``sweep``'s plan by its task's metrics; the content of
    ``sweep.json``. ``task``: as :meth:`~cogarch.sweep.runner.Sweep.saved_plan` takes it."""
    plan = sweep.saved_plan(task)
    if plan is None:
        raise InputError(f"{sweep.out} holds no sweep (no {PLAN_FILE})")
    metrics = get_task(plan.task).metrics
    errors = sweep.errors()
    conditions: dict[str, Any] = {}
    for name in plan.conditions:
        per_metric: dict[str, dict[int, float]] = {}
        finished, unfinished = [], []
        for seed in plan.seeds:
            if not sweep.is_finished(name, seed):
                unfinished.append(seed)
                continue
            finished.append(seed)
            results = json.loads((sweep.run_dir(name, seed) / RESULTS_FILE).read_text())
            for key, value in run_metrics(results, metrics).items():
                per_metric.setdefault(key, {})[seed] = value
        conditions[name] = {
            "finished": finished,
            "unfinished": unfinished,
            "metrics": {
                m.key: summarize(per_metric[m.key]) for m in metrics if m.key in per_metric
            },
        }
    return {
        "version": SUMMARY_VERSION,
        "seeds": list(plan.seeds),
        "metrics": {m.key: {"label": m.label, "paper": m.paper} for m in metrics},
        "conditions": conditions,
        "failed": [_failure(sweep, key, error) for key, error in errors.items()],
    }


def _failure(sweep: Sweep, key: str, error: str) -> dict[str, Any]:
    """A failed run of ``sweep-errors.json``: its condition, seed, one-line error and the path,
    relative to the sweep's directory, of its traceback (``None`` if it left none)."""
    condition, seed = key.rsplit("/", 1)
    where = sweep.error_file(condition, int(seed))
    traceback = None if where is None else where.relative_to(sweep.out).as_posix()
    return {"condition": condition, "seed": int(seed), "error": error, "traceback": traceback}


def write_summary(sweep: Sweep, task: str | None = None) -> dict[str, Any]:
    """Write ``sweep.json`` atomically (:func:`sweep_summary`); its content."""
    summary = sweep_summary(sweep, task)
    write_atomically(sweep.out / SUMMARY_FILE, json.dumps(summary, indent=1).encode())
    return summary
