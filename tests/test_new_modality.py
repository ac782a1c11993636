"""A new sensor modality for the simulated robot: a world sensor plus a configuration entry.

The gripper's touch is registered here as a sensor (a histogram of how hard the toy feels, from
its category's material and its size), and a configuration adds ``touch`` to the object
concept. The experiment then runs, checkpoints, evaluates and reports with no edit in the agent,
the protocol or the evaluations.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.errors import ConfigError
from cogarch.experience import Episode
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig
from cogarch.tabletop.world.objects import toy
from cogarch.tabletop.world.sensors import StepFacts, register_sensor

HARDNESS = {"stuffed_toy": 0.15, "ball": 0.45, "maraca": 0.7, "spray_can": 0.9}
BINS = 10


class TouchSensor:
    """Pressure felt when the gripper closes: a 10-bin histogram around the toy's hardness."""

    dim = BINS

    def read(self, facts: StepFacts) -> np.ndarray:
        item = toy(facts.object_id)
        hardness = HARDNESS[item.category] + 0.05 * (item.size - 1.0)
        centres = (np.arange(BINS) + 0.5) / BINS
        return np.round(20 * np.exp(-0.5 * ((centres - hardness) / 0.08) ** 2))


register_sensor("touch")(lambda env: TouchSensor())


def _config(seed: int) -> ExperimentConfig:
    agent = AGENT.with_changes(
        {
            "concepts": {
                "object": {
                    "n_categories": 4,
                    "modalities": {"vision": 100.0, "touch": 50.0, "words": 50.0},
                },
                "motion": {"n_categories": 4, "modalities": {"motion": 100.0, "words": 50.0}},
                "reward": {"n_categories": 3, "modalities": {"reward": 100.0, "words": 50.0}},
            },
            "top": {"n_categories": 8},
            "sampler": {"n_iter": 10, "n_rounds": 2, "n_init": 1},
            "language": {"n_states": 10, "n_iter": 10},
            "generation": {"n_samples": 5},
        }
    )
    return ExperimentConfig(seed=seed, episodes=2, steps=12, agent=agent, instruction_layouts=0)


def test_touch_joins_the_object_concept_from_a_sensor_and_a_config_entry(tmp_path) -> None:
    results = Experiment(tmp_path / "run", _config(0)).run()
    assert set(results["concept_accuracy"]["train"]) == {"object", "motion", "reward"}
    saved = json.loads((tmp_path / "run" / "results.json").read_text())
    assert saved["config"]["agent"]["concepts"]["object"]["modalities"]["touch"] == 50.0
    model = IntegratedModel.load(tmp_path / "run" / "model")
    touch = model.episodes_[0].observations["touch"]
    assert touch.shape == (12, BINS) and touch.sum(axis=1).min() > 0
    # The touch modality is learnt: the object concept predicts it from vision alone.
    predicted = model.predict_modalities(Episode({"vision": touch_free(model)}))
    assert predicted["touch"].shape == (12, BINS)
    np.testing.assert_allclose(predicted["touch"].sum(axis=1), 1.0)


def touch_free(model: IntegratedModel) -> np.ndarray:
    """The vision rows of the model's first episode (no touch, no words)."""
    return model.episodes_[0].observations["vision"]


def test_a_modality_without_a_sensor_is_named(tmp_path) -> None:
    smell = {"n_categories": 4, "modalities": {"vision": 100.0, "smell": 10.0, "words": 5.0}}
    agent = AGENT.with_changes({"concepts": {**AGENT.to_dict()["concepts"], "object": smell}})
    config = ExperimentConfig(seed=0, episodes=1, steps=2, agent=agent)
    with pytest.raises(ConfigError, match="no sensor for modality 'smell'; known: .*touch"):
        Experiment(tmp_path / "run", config).run()
