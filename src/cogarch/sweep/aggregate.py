"""A sweep's figures: each run's metrics from its ``results.json``, summarised per condition.

Every metric is one number of one run, read from the results by a path, with the paper's value
beside it where the paper gives one (:mod:`cogarch.tabletop.experiment.paper_numbers`). Per condition
and metric, ``sweep.json`` holds the mean, the sample standard deviation (``null`` for one
run), min, max and the value of every seed. A metric a run's results do not hold (an
evaluation of a newer or optional part) is left out for that run.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Final

from cogarch.errors import InputError
from cogarch.persistence import write_atomically
from cogarch.sweep.runner import PLAN_FILE, Sweep
from cogarch.tabletop.experiment.paper_numbers import FIG10B, TABLE1, TABLE2_MODEL1, TABLE2_N
from cogarch.tabletop.names import CONCEPTS

__all__ = ["METRICS", "Metric", "run_metrics", "summarize", "sweep_summary", "write_summary"]

SUMMARY_FILE: Final = "sweep.json"
SUMMARY_VERSION: Final = 1

Results = Mapping[str, Any]


@dataclass(frozen=True)
class Metric:
    """One number of a run: its key, a label for tables and plots, how to read it, the
    paper's value (``None`` where the paper gives no number)."""

    key: str
    label: str
    read: Callable[[Results], float]
    paper: float | None = None


def _path(*keys: str) -> Callable[[Results], float]:
    def read(results: Results) -> float:
        value: Any = results
        for key in keys:
            value = value[key]
        return float(value)

    return read


def _understood(model: str, concept: str) -> Callable[[Results], float]:
    """Table 2: sentences (of 24) whose ``concept`` is predicted right."""

    def read(results: Results) -> float:
        section = results["understanding"][model]
        return float(round(section[concept] * section["n"]))

    return read


def _understood_share(part: str, concept: str) -> Callable[[Results], float]:
    """Table 2, model 1: the share of the sentences heard verbatim in training (``part`` =
    "heard") or never heard ("unheard") whose ``concept`` is predicted right; which sentences
    were heard depends on the run, so their number does too."""

    def read(results: Results) -> float:
        section = results["understanding"]["model1"][part]
        return section[concept] / section["n"]

    return read


def _mean_rewards(first: int, last: int) -> Callable[[Results], float]:
    """Mean reward of training episodes ``first``–``last`` (1-based, Fig. 8); needs them all."""

    def read(results: Results) -> float:
        rewards = results["episode_rewards"][first - 1 : last]
        if len(rewards) < last - first + 1:
            raise KeyError(f"episodes {first}-{last}")
        return sum(rewards) / len(rewards)

    return read


def _late_rewards(results: Results) -> float:
    """Mean reward of the last three training episodes (8–10 in the paper's protocol)."""
    rewards = results["episode_rewards"][-3:]
    return sum(rewards) / len(rewards)


METRICS: Final[tuple[Metric, ...]] = (
    *(
        Metric(
            f"accuracy.{split}.{concept}",
            f"{concept} accuracy, {split}",
            _path("concept_accuracy", split, concept),
            TABLE1[split][concept].value,
        )
        for split in ("train", "test")
        for concept in CONCEPTS
    ),
    *(
        Metric(
            f"accuracy.one_to_one.{concept}",
            f"{concept} accuracy, train, one-to-one naming",
            _path("concept_accuracy", "one_to_one", concept),
        )
        for concept in CONCEPTS
    ),
    *(
        Metric(
            f"accuracy.{kind}.{split}.object",
            f"object accuracy, {split}, {label}",
            _path("object_accuracy", kind, split),
        )
        for kind, label in (("per_pickup", "once per pick-up"), ("vision_only", "vision alone"))
        for split in ("train", "test")
    ),
    Metric("reward.first_two", "reward, episodes 1–2 (mean)", _mean_rewards(1, 2)),
    Metric("reward.last_three", "reward, last 3 episodes (mean)", _late_rewards),
    Metric("reward.test", "reward, test episode", _path("test_episode_reward")),
    *(
        Metric(
            f"understanding.{model}.{concept}",
            f"Table 2 {model}, {concept} (of {TABLE2_N})",
            _understood(model, concept),
            TABLE2_MODEL1[concept].value if model == "model1" else None,
        )
        for model in ("model1", "model2")
        for concept in CONCEPTS
    ),
    *(
        Metric(
            f"understanding.model1.{part}.{concept}",
            f"Table 2 model1, {concept}, share of the sentences {label}",
            _understood_share(part, concept),
        )
        for part, label in (("heard", "heard in training"), ("unheard", "never heard"))
        for concept in CONCEPTS
    ),
    *(
        Metric(
            f"generation.{concept}_correct",
            f"generation, {concept} correct",
            _path("generation", concept, "correct"),
            FIG10B[concept]["correct"].value,
        )
        for concept in ("object", "motion")
    ),
    Metric("generation.grammatical", "generation, grammatical", _path("generation", "grammatical")),
    *(
        Metric(
            f"instructions.{m}",
            f"instructions followed, {label}",
            _path("instructions", m, "success"),
        )
        for m, label in (("planner", "planner"), ("baseline", "policy alone"))
    ),
    Metric("time.total_s", "run time (s)", _path("timing", "total_s")),
)
"""The metrics of ``sweep.json`` and ``sweep.html``, in the order shown."""


def run_metrics(results: Results) -> dict[str, float]:
    """The metrics one run's results hold."""
    out = {}
    for metric in METRICS:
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


def sweep_summary(sweep: Sweep) -> dict[str, Any]:
    """Read every finished run of ``sweep``'s plan; the content of ``sweep.json``."""
    plan = sweep.saved_plan()
    if plan is None:
        raise InputError(f"{sweep.out} holds no sweep (no {PLAN_FILE})")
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
            results = json.loads((sweep.run_dir(name, seed) / "results.json").read_text())
            for key, value in run_metrics(results).items():
                per_metric.setdefault(key, {})[seed] = value
        conditions[name] = {
            "finished": finished,
            "unfinished": unfinished,
            "metrics": {
                m.key: summarize(per_metric[m.key]) for m in METRICS if m.key in per_metric
            },
        }
    return {
        "version": SUMMARY_VERSION,
        "seeds": list(plan.seeds),
        "metrics": {m.key: {"label": m.label, "paper": m.paper} for m in METRICS},
        "conditions": conditions,
        "failed": [
            {"condition": key.rsplit("/", 1)[0], "seed": int(key.rsplit("/", 1)[1]), "error": e}
            for key, e in errors.items()
        ],
    }


def write_summary(sweep: Sweep) -> dict[str, Any]:
    """Write ``sweep.json`` atomically; its content."""
    summary = sweep_summary(sweep)
    write_atomically(sweep.out / SUMMARY_FILE, json.dumps(summary, indent=1).encode())
    return summary
