"""From the policy's predicted top concept to an action (paper Eqs. 1–2, Fig. 5B).

``z̄_{t+1}`` is a distribution over the top concepts (Eq. 4, not sampled). Through the top
concept it predicts each lower concept, ``P(z^C | z̄) = Σ_k z̄_k φ^{top,C}_k`` (Eq. 9), and
through the lower concept the observation itself. Which concepts and modalities choose the motion
and the object is the configuration's :class:`~cogarch.agent_config.ActionConfig`.
"""

from __future__ import annotations

import numpy as np

from cogarch.agent_config import ActionConfig
from cogarch.concepts import MultilayerMLDA
from cogarch.errors import InputError

__all__ = ["choose_object", "motion_distribution"]


def motion_distribution(
    concepts: MultilayerMLDA, z_bar: np.ndarray, action: ActionConfig
) -> np.ndarray:
    """Eq. 1: ``P(w^M | z̄) = Σ_{z^M} P(w^M | z^M) P(z^M | z̄)``, one value per motion, for a
    ``z̄`` of shape ``(K,)`` or a batch ``(n, K)``; mixed with the uniform distribution by
    ``action.motion_exploration`` (ε-greedy exploration; 0, the default, is Eq. 1)."""
    predicted = concepts.predict_concept(action.motion_concept, z_bar)
    p = concepts.predict_modality(action.motion_concept, action.motion_modality, predicted)
    p = p / p.sum(axis=-1, keepdims=True)
    return (1 - action.motion_exploration) * p + action.motion_exploration / p.shape[-1]


def choose_object(
    concepts: MultilayerMLDA, z_bar: np.ndarray, candidates: np.ndarray, action: ActionConfig
) -> tuple[int, np.ndarray]:
    """Eq. 2: the candidate whose ``ẑ^O_ID`` (its own features only) is closest in cosine to
    the predicted ``P(z^O | z̄)``.

    Returns the index and the cosine similarity of every candidate.
    """
    candidates = np.asarray(candidates)
    if candidates.ndim != 2 or candidates.shape[0] < 1:
        raise InputError(f"candidates must be a non-empty (n, dim) array, got {candidates.shape}")
    wanted = concepts.predict_concept(action.object_concept, z_bar)
    seen = concepts.recognize_concept(action.object_concept, {action.object_modality: candidates})
    cosine = seen @ wanted / (np.linalg.norm(seen, axis=1) * np.linalg.norm(wanted))
    return int(np.argmax(cosine)), cosine
