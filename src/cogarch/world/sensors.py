"""The simulated robot's sensors: one row of one modality per step.

In the paper's experiment (§4.1) a step gives three sensor modalities: the visual features of the
object handled (``vision``), the motion done (``motion``, one-hot) and the reward's sign
(``reward``, one-hot). A sensor reads what happened in a step (:class:`StepFacts`) and returns
its row. :func:`register_sensor` adds one (gripper touch, sound) under the modality's name; a
configuration that names that modality in a concept then gets its rows from the world, with no
edit in the agent, the protocol or the evaluations.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from cogarch.errors import ConfigError
from cogarch.names import MOTIONS, REWARD_SIGNS, reward_sign

if TYPE_CHECKING:
    from cogarch.world.env import TabletopEnv

__all__ = [
    "DEFAULT_SENSORS",
    "Sensor",
    "StepFacts",
    "make_sensor",
    "register_sensor",
    "registered_sensors",
]


@dataclass(frozen=True)
class StepFacts:
    """One step as it happened: the toy acted on, the motion, the reward, what was seen."""

    object_id: str
    motion: str
    reward: float
    features: np.ndarray  # visual features of the toy acted on (w^O_t)
    was_holding: bool


class Sensor(Protocol):
    """A modality of the robot: ``dim`` values per step, non-negative."""

    dim: int

    def read(self, facts: StepFacts) -> np.ndarray:
        """The step's row, shape ``(dim,)``."""
        ...


@dataclass
class VisionSensor:
    """``w^O_t``: the bag-of-features histogram of the toy acted on (§4.1)."""

    dim: int

    def read(self, facts: StepFacts) -> np.ndarray:
        return np.asarray(facts.features, dtype=np.float64)


@dataclass
class OneHotSensor:
    """A one-hot row of a named value (the motion done, the reward's sign)."""

    labels: tuple[str, ...]
    value: Callable[[StepFacts], str]

    @property
    def dim(self) -> int:
        return len(self.labels)

    def read(self, facts: StepFacts) -> np.ndarray:
        row = np.zeros(self.dim)
        row[self.labels.index(self.value(facts))] = 1.0
        return row


SensorFactory = Callable[["TabletopEnv"], Sensor]

_REGISTRY: dict[str, SensorFactory] = {
    "vision": lambda env: VisionSensor(env.feature_dim),
    "motion": lambda env: OneHotSensor(MOTIONS, lambda f: f.motion),
    "reward": lambda env: OneHotSensor(REWARD_SIGNS, lambda f: reward_sign(f.reward)),
}

#: The paper's three sensor modalities.
DEFAULT_SENSORS: tuple[str, ...] = ("vision", "motion", "reward")


def register_sensor(name: str) -> Callable[[SensorFactory], SensorFactory]:
    """Decorator: ``factory(env) -> Sensor`` gives the world a modality called ``name``."""

    def register(factory: SensorFactory) -> SensorFactory:
        _REGISTRY[name] = factory
        return factory

    return register


def registered_sensors() -> tuple[str, ...]:
    """The modalities the simulated robot can sense."""
    return tuple(sorted(_REGISTRY))


def make_sensor(name: str, env: TabletopEnv) -> Sensor:
    """The sensor of modality ``name`` (ConfigError naming the known ones)."""
    if name not in _REGISTRY:
        raise ConfigError(
            f"the simulated robot has no sensor for modality {name!r}; "
            f"known: {', '.join(registered_sensors())}"
        )
    return _REGISTRY[name](env)
