"""The simulated robot's sensors: one row of one modality per step.

In the paper's experiment (§4.1) a step gives three sensor modalities: the visual features of the
object handled (``vision``), the motion done (``motion``) and the reward's sign (``reward``,
one-hot). The paper records the motion as a one-hot of the motion chosen; here ``motion`` is
what the arm did, a histogram of the joint angles and velocities of the executed trajectory
(:class:`JointHistogramSensor`), and the paper's one-hot is the sensor ``motion_onehot``. A
sensor reads what happened in a step (:class:`StepFacts`) and returns its row.
:func:`register_sensor` adds one (gripper touch, sound) under the modality's name; a
configuration that names that modality in a concept then gets its rows from the world, with no
edit in the agent, the protocol or the evaluations.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from cogarch.errors import ConfigError, InputError
from cogarch.numerics import largest_remainder
from cogarch.tabletop.names import MOTIONS, REWARD_SIGNS, reward_sign
from cogarch.tabletop.world.arm import CONFIGURATION_RANGE, Execution

if TYPE_CHECKING:
    from cogarch.tabletop.world.env import TabletopEnv

__all__ = [
    "DEFAULT_SENSORS",
    "JointHistogramSensor",
    "LabelledSensor",
    "VELOCITY_EDGES",
    "Sensor",
    "StepFacts",
    "check_sensors",
    "joint_histogram",
    "make_sensor",
    "register_sensor",
    "registered_sensors",
]


_N_ENTRIES = len(CONFIGURATION_RANGE[0])  # 7 arm joints and the gripper
#: Edges of the velocity bins, in units of an entry's nominal speed (fast and slow in either
#: direction, still).
VELOCITY_EDGES = (-0.6, -0.2, 0.2, 0.6)


@dataclass(frozen=True)
class StepFacts:
    """One step as it happened: the toy acted on, the motion, the reward, what was seen."""

    object_id: str
    motion: str
    reward: float
    features: np.ndarray  # visual features of the toy acted on (w^O_t)
    was_holding: bool
    trajectory: (
        np.ndarray
    )  # the arm's recorded configurations (n, 8), cogarch.tabletop.world.arm.execute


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


@runtime_checkable
class LabelledSensor(Sensor, Protocol):
    """A sensor whose rows stand for named values without being one-hots of them: for each
    value in ``labels``, ``label_rows`` holds the row it gives without noise."""

    labels: tuple[str, ...]

    @property
    def label_rows(self) -> np.ndarray:
        """``(len(labels), dim)``: the noise-free row of every value."""
        ...


@dataclass
class JointHistogramSensor:
    """``w^M_t`` as a robot records it: a histogram of the executed trajectory (§4.1's motion).

    For each of the 8 entries of the arm's configuration (7 joints, the gripper's opening), the
    time the trajectory spent in each of ``angle_bins`` equal bins of the entry's range and in
    each of 5 velocity bins (fast and slow in either direction, still; edges at 0.2 and 0.6
    times the entry's nominal speed); every entry weighs the same, and the row is scaled to
    ``counts`` in total, so long and short motions give rows of one size. A step without motion
    (an empty trajectory: pick-up while holding does nothing) gives a row of zeros: no motion
    was sensed. ``repertoire`` holds the nominal recorded trajectory of each motor program (in
    ``labels`` order), whose rows are ``label_rows``: the robot knows its own motor programs.
    """

    execution: Execution
    repertoire: dict[str, np.ndarray]
    angle_bins: int = 12
    counts: int = 160
    labels: tuple[str, ...] = MOTIONS

    @property
    def dim(self) -> int:
        return _N_ENTRIES * (self.angle_bins + len(VELOCITY_EDGES) + 1)

    @property
    def label_rows(self) -> np.ndarray:
        return np.stack([self.histogram(self.repertoire[m]) for m in self.labels])

    def read(self, facts: StepFacts) -> np.ndarray:
        return self.histogram(facts.trajectory)

    def histogram(self, trajectory: np.ndarray) -> np.ndarray:
        """The row (dim,) of a recorded trajectory (n, 8): n >= 2, or 0 for no motion."""
        low, high = CONFIGURATION_RANGE
        return joint_histogram(
            trajectory,
            self.execution.rate,
            self.execution.speeds,
            low,
            high,
            self.angle_bins,
            self.counts,
        )


def joint_histogram(
    trajectory: np.ndarray,
    rate: float,
    speeds: Sequence[float] | np.ndarray,
    low: Sequence[float],
    high: Sequence[float],
    angle_bins: int = 12,
    counts: int = 160,
) -> np.ndarray:
    """:class:`JointHistogramSensor`'s row of a trajectory (n, e) of e entries (joint angles,
    gripper opening) sampled ``rate`` times a second, on plain arrays: ``low`` / ``high`` are
    every entry's range and ``speeds`` its nominal speed (the velocity bins' scale). The row has
    ``e * (angle_bins + 5)`` values summing to ``counts``; an empty trajectory gives zeros."""
    q = np.asarray(trajectory, dtype=np.float64)
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    n_entries = len(low)
    if q.ndim != 2 or q.shape[1] != n_entries or len(q) == 1:
        raise InputError(f"a trajectory is (n >= 2, {n_entries}) or empty, got {q.shape}")
    if len(q) == 0:
        return np.zeros(n_entries * (angle_bins + len(VELOCITY_EDGES) + 1))
    angle = np.clip(((q - low) / (high - low) * angle_bins).astype(np.int64), 0, None)
    angle = np.minimum(angle, angle_bins - 1)
    speed = np.diff(q, axis=0) * rate / np.asarray(speeds, dtype=np.float64)
    velocity = np.searchsorted(VELOCITY_EDGES, speed)  # 0 .. 4 per entry
    parts = [
        _time_shares(angle, angle_bins),
        _time_shares(velocity, len(VELOCITY_EDGES) + 1),
    ]
    row = np.concatenate([np.concatenate(p) for p in zip(*parts, strict=True)])
    return largest_remainder(row * counts / (2 * n_entries), counts).astype(np.float64)


def _time_shares(bins: np.ndarray, n_bins: int) -> list[np.ndarray]:
    """Per column of ``bins`` (samples x entries), the share of samples in each bin."""
    return [np.bincount(column, minlength=n_bins) / len(column) for column in bins.T]


SensorFactory = Callable[["TabletopEnv"], Sensor]

_REGISTRY: dict[str, SensorFactory] = {
    "vision": lambda env: VisionSensor(env.feature_dim),
    "motion": lambda env: JointHistogramSensor(env.execution, env.repertoire),
    "motion_onehot": lambda env: OneHotSensor(MOTIONS, lambda f: f.motion),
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


def check_sensors(names: Sequence[str]) -> None:
    """A ConfigError naming the first of ``names`` the robot has no sensor for, and the known
    ones (checked before a world is built)."""
    for name in names:
        if name not in _REGISTRY:
            raise ConfigError(
                f"the simulated robot has no sensor for modality {name!r}; "
                f"known: {', '.join(registered_sensors())}"
            )


def make_sensor(name: str, env: TabletopEnv) -> Sensor:
    """The sensor of modality ``name`` (ConfigError naming the known ones)."""
    check_sensors([name])
    return _REGISTRY[name](env)
