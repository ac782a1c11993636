"""What the robot records in an episode, and how it becomes the modalities of the mMLDA.

One step t gives (paper-notes §2, §5.3): ``w^O_t`` the visual features of the object handled,
``w^M_t`` the motion done (one-hot of 4), ``R_t`` the reward (its sign one-hot of 3 is
``w^R_t``), and what the partner said (0–2 utterances, a bag of words ``w^w_t`` and word
sequences for the BHMM). Ground truth is *not* part of an episode: the robot never sees it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cogarch.names import MOTIONS, REWARD_SIGNS, reward_sign


@dataclass
class Episode:
    """The robot's record of consecutive steps."""

    vision: np.ndarray
    motion: np.ndarray
    reward: np.ndarray
    utterances: list[tuple[str, ...]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.vision = np.asarray(self.vision)
        self.motion = np.asarray(self.motion, dtype=np.int64)
        self.reward = np.asarray(self.reward, dtype=np.float64)
        n = self.vision.shape[0] if self.vision.ndim == 2 else -1
        if n < 1:
            raise ValueError(
                f"vision must be a non-empty (n_steps, dim) array, got {self.vision.shape}"
            )
        if not np.all(np.isfinite(self.vision)) or np.any(self.vision < 0):
            raise ValueError("vision features must be finite and non-negative")
        if self.motion.shape != (n,) or np.any((self.motion < 0) | (self.motion >= len(MOTIONS))):
            raise ValueError(f"motion must be {n} indices in 0..{len(MOTIONS) - 1}")
        if self.reward.shape != (n,) or not np.all(np.isfinite(self.reward)):
            raise ValueError(f"reward must be {n} finite numbers")
        if len(self.utterances) != n:
            raise ValueError(f"utterances must list {n} steps, got {len(self.utterances)}")
        self.utterances = [tuple(str(u) for u in step) for step in self.utterances]

    def __len__(self) -> int:
        return int(self.vision.shape[0])

    @property
    def motion_onehot(self) -> np.ndarray:
        """``w^M``, shape ``(n, 4)``."""
        return np.eye(len(MOTIONS))[self.motion]

    @property
    def reward_onehot(self) -> np.ndarray:
        """``w^R``: the reward's sign (r < 0, r = 0, r > 0) one-hot, shape ``(n, 3)``."""
        index = [REWARD_SIGNS.index(reward_sign(r)) for r in self.reward]
        return np.eye(len(REWARD_SIGNS))[index]

    @staticmethod
    def concatenate(episodes: Sequence[Episode]) -> Episode:
        """All steps of ``episodes`` as one episode (for offline learning)."""
        if not episodes:
            raise ValueError("no episodes to concatenate")
        return Episode(
            np.concatenate([e.vision for e in episodes]),
            np.concatenate([e.motion for e in episodes]),
            np.concatenate([e.reward for e in episodes]),
            [u for e in episodes for u in e.utterances],
        )

    def to_state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """JSON part and arrays part, for checkpoints."""
        return {"utterances": [list(u) for u in self.utterances]}, {
            "vision": self.vision,
            "motion": self.motion,
            "reward": self.reward,
        }

    @classmethod
    def from_state(cls, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> Episode:
        """Inverse of :meth:`to_state`."""
        return cls(arrays["vision"], arrays["motion"], arrays["reward"], meta["utterances"])
