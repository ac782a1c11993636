"""The paper's experiment as a sweep task (:class:`~cogarch.sweep.task.SweepTask`).

``cogarch sweep`` (``--task tabletop``, the default) runs :class:`~cogarch.tabletop.experiment.
protocol.Experiment` for every condition × seed, as ``cogarch experiment`` runs it; a condition
overrides the :class:`~cogarch.tabletop.experiment.protocol.ExperimentConfig` (``agent`` holds
changes to the tabletop robot, :data:`~cogarch.tabletop.agent.AGENT`). Its metrics read the
experiment's ``results.json`` (:mod:`cogarch.tabletop.experiment.results`) with the paper's numbers
beside them (:mod:`cogarch.tabletop.experiment.paper_numbers`): Table 1's accuracies, Fig. 8's
rewards, Table 2's understood sentences, Fig. 10B's generated ones, the instructions of §6 and
the run's time. Registered as ``tabletop`` when imported, and declared under that name in the
entry-point group ``cogarch.sweep_tasks`` (pyproject.toml), as the Japanese tokenizer is.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Final

from cogarch.sweep.task import Metric, Results, at, register_task
from cogarch.tabletop.experiment.paper_numbers import FIG10B, TABLE1, TABLE2_MODEL1, TABLE2_N
from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig
from cogarch.tabletop.names import CONCEPTS

__all__ = ["METRICS", "TabletopTask"]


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


def _instructions_understood(results: Results) -> float:
    """§6: the instructions (16 in the default evaluation) read as the object and motion they
    name."""
    section = results["instructions"]
    return float(round(section["understood"] * len(section["sentences"])))


METRICS: Final[tuple[Metric, ...]] = (
    *(
        Metric(
            f"accuracy.{split}.{concept}",
            f"{concept} accuracy, {split}",
            at("concept_accuracy", split, concept),
            TABLE1[split][concept].value,
        )
        for split in ("train", "test")
        for concept in CONCEPTS
    ),
    *(
        Metric(
            f"accuracy.one_to_one.{concept}",
            f"{concept} accuracy, train, one-to-one naming",
            at("concept_accuracy", "one_to_one", concept),
        )
        for concept in CONCEPTS
    ),
    *(
        Metric(
            f"accuracy.{kind}.{split}.object",
            f"object accuracy, {split}, {label}",
            at("object_accuracy", kind, split),
        )
        for kind, label in (("per_pickup", "once per pick-up"), ("vision_only", "vision alone"))
        for split in ("train", "test")
    ),
    *(
        Metric(
            f"motion_accuracy.moved.{split}",
            f"motion accuracy, {split}, steps where the arm moved",
            at("motion_accuracy", "moved", split),
        )
        for split in ("train", "test")
    ),
    Metric("reward.first_two", "reward, episodes 1–2 (mean)", _mean_rewards(1, 2)),
    Metric("reward.last_three", "reward, last 3 episodes (mean)", _late_rewards),
    Metric("reward.test", "reward, test episode", at("test_episode_reward")),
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
            f"understanding.online.{concept}",
            f"Table 2 online model (reads the instructions), {concept} (of {TABLE2_N})",
            _understood("online", concept),
        )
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
            at("generation", concept, "correct"),
            FIG10B[concept]["correct"].value,
        )
        for concept in ("object", "motion")
    ),
    Metric(
        "generation.reward_correct",
        "generation, reward correct",
        at("generation", "reward", "correct"),
    ),
    Metric("generation.grammatical", "generation, grammatical", at("generation", "grammatical")),
    Metric("instructions.understood", "instructions understood (of 16)", _instructions_understood),
    *(
        Metric(
            f"instructions.{m}",
            f"instructions followed, {label}",
            at("instructions", m, "success"),
        )
        for m, label in (("planner", "planner"), ("baseline", "policy alone"))
    ),
    Metric("time.total_s", "run time (s)", at("timing", "total_s")),
)
"""The metrics of ``sweep.json`` and ``sweep.html``, in the order shown."""


@register_task("tabletop")
class TabletopTask:
    """The experiment of ``cogarch experiment``, one run per condition and seed."""

    metrics: tuple[Metric, ...] = METRICS

    def config(self, overrides: Mapping[str, Any]) -> ExperimentConfig:
        """The protocol's defaults with ``overrides`` (``agent``: changes to the robot)."""
        return ExperimentConfig.from_dict(dict(overrides))

    def run(self, run_dir: Path, config: Mapping[str, Any]) -> None:
        """The run of ``config`` in ``run_dir``, resumed from its last checkpoint if it has
        one (§4, :meth:`~cogarch.tabletop.experiment.protocol.Experiment.run`)."""
        Experiment(run_dir, self.config(config)).run(resume=True)
