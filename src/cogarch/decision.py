"""From the policy's predicted top concept to an action (paper Eqs. 1–2, Fig. 5B).

``z̄_{t+1}`` is a distribution over the K top concepts (Eq. 4, not sampled). Through the top
MLDA's φ it predicts each lower concept, ``P(z^C | z̄) = Σ_k z̄_k φ^{top,C}_k`` (paper-notes §3.6),
and through the lower MLDA's φ the observation itself.
"""

from __future__ import annotations

import numpy as np

from cogarch.concepts import MultilayerMLDA


def predicted_lower(concepts: MultilayerMLDA, z_bar: np.ndarray, concept: str) -> np.ndarray:
    """``P(z^C | z̄) = Σ_k z̄_k φ^{top,C}_{k,·}``, shape ``(K_C,)``."""
    index = list(concepts.concept_specs_).index(concept)
    return np.asarray(z_bar) @ concepts.top_.phi_[index]


def motion_distribution(concepts: MultilayerMLDA, z_bar: np.ndarray) -> np.ndarray:
    """Eq. 1: ``P(w^M | z̄) = Σ_{z^M} P(w^M | z^M) P(z^M | z̄)``, shape ``(4,)``."""
    spec = concepts.concept_specs_["motion"]
    phi = concepts.lower_["motion"].phi_[spec.modalities.index("motion")]
    p = predicted_lower(concepts, z_bar, "motion") @ phi
    return p / p.sum()


def choose_object(
    concepts: MultilayerMLDA, z_bar: np.ndarray, candidates: np.ndarray
) -> tuple[int, np.ndarray]:
    """Eq. 2: the candidate whose ``ẑ^O_ID`` (vision only) is closest in cosine to ``ẑ^O_t``.

    Returns the index and the cosine similarity of every candidate.
    """
    candidates = np.asarray(candidates)
    if candidates.ndim != 2 or candidates.shape[0] < 1:
        raise ValueError(f"candidates must be a non-empty (n, dim) array, got {candidates.shape}")
    wanted = predicted_lower(concepts, z_bar, "object")
    spec = concepts.concept_specs_["object"]
    data = [candidates if m == "vision" else None for m in spec.modalities]
    seen = concepts.lower_["object"].transform(data)
    cosine = seen @ wanted / (np.linalg.norm(seen, axis=1) * np.linalg.norm(wanted))
    return int(np.argmax(cosine)), cosine
