"""What the robot records in an episode: observations keyed by modality, speech and rewards.

One step t gives one row of every sensor modality (in the paper's experiment, §4.1: ``w^O_t``
the visual features of the object handled, ``w^M_t`` the motion done, ``w^R_t`` the sign of the
reward), what the partner said (zero or more utterances, which the language module turns into
the word modality) and the scalar reward ``R_t`` that REINFORCE learns from (Eq. 6; absent for
recorded data without rewards). Ground truth is *not* part of an episode: the robot never sees
it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cogarch.errors import DataError

__all__ = ["Episode"]


@dataclass
class Episode:
    """The robot's record of consecutive steps.

    ``observations`` maps a modality name to its ``(n_steps, dim)`` non-negative rows;
    ``utterances`` holds the utterances heard at each step; ``reward`` the scalar reward of each
    step, or ``None``.
    """

    observations: dict[str, np.ndarray]
    utterances: list[tuple[str, ...]] = field(default_factory=list)
    reward: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.observations, Mapping) or not self.observations:
            raise DataError("an episode needs at least one modality of observations")
        rows = {}
        for name, block in self.observations.items():
            arr = np.asarray(block, dtype=np.float64)
            if arr.ndim != 2 or arr.shape[0] < 1:
                raise DataError(f"modality {name!r} must be a non-empty (n_steps, dim) array")
            if not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise DataError(f"modality {name!r} must be finite and non-negative")
            rows[str(name)] = arr
        sizes = {name: a.shape[0] for name, a in rows.items()}
        if len(set(sizes.values())) != 1:
            raise DataError(f"modalities disagree in their number of steps: {sizes}")
        self.observations = rows
        n = len(self)
        if not self.utterances:
            self.utterances = [()] * n
        if len(self.utterances) != n:
            raise DataError(f"utterances must list {n} steps, got {len(self.utterances)}")
        self.utterances = [tuple(str(u) for u in step) for step in self.utterances]
        if self.reward is not None:
            self.reward = np.asarray(self.reward, dtype=np.float64)
            if self.reward.shape != (n,) or not np.all(np.isfinite(self.reward)):
                raise DataError(f"reward must be {n} finite numbers")

    def __len__(self) -> int:
        return int(next(iter(self.observations.values())).shape[0])

    @property
    def modalities(self) -> tuple[str, ...]:
        """The modalities recorded."""
        return tuple(self.observations)

    @staticmethod
    def concatenate(episodes: Sequence[Episode]) -> Episode:
        """All steps of ``episodes`` as one episode (for offline learning)."""
        if not episodes:
            raise DataError("no episodes to concatenate")
        names = episodes[0].modalities
        if any(e.modalities != names for e in episodes):
            raise DataError("episodes disagree in their modalities")
        with_reward = [e.reward is not None for e in episodes]
        return Episode(
            {m: np.concatenate([e.observations[m] for e in episodes]) for m in names},
            [u for e in episodes for u in e.utterances],
            np.concatenate([e.reward for e in episodes]) if all(with_reward) else None,
        )

    def to_state(self, prefix: str = "") -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """JSON part and arrays part (names starting with ``prefix``), for checkpoints."""
        arrays = {f"{prefix}obs_{m}": block for m, block in self.observations.items()}
        if self.reward is not None:
            arrays[f"{prefix}reward"] = self.reward
        meta = {
            "utterances": [list(u) for u in self.utterances],
            "modalities": list(self.modalities),
        }
        return meta, arrays

    @classmethod
    def from_state(
        cls, meta: dict[str, Any], arrays: Mapping[str, np.ndarray], prefix: str = ""
    ) -> Episode:
        """Inverse of :meth:`to_state`."""
        observations = {m: arrays[f"{prefix}obs_{m}"] for m in meta["modalities"]}
        return cls(observations, meta["utterances"], arrays.get(f"{prefix}reward"))
