"""From the policy's predicted top concept to an action (paper Eqs. 1–2, Fig. 5B).

``z̄_{t+1}`` is a distribution over the top concepts (Eq. 4, not sampled). Through the top
concept it predicts each lower concept, ``P(z^C | z̄) = Σ_k z̄_k φ^{top,C}_k`` (Eq. 9), and
through the lower concept the observation itself. Which concepts and modalities choose the motion
and the object is the configuration's :class:`~cogarch.agent_config.ActionConfig`.

The paper's motion modality is a one-hot of the motion chosen, so Eq. 1's prediction of it is
already a distribution over the motions. A robot that senses its motion as it was executed (a
histogram of joint angles and velocities) predicts histogram bins instead, and
:func:`label_distribution` turns a prediction over a concept's categories into one over the
motor programs the robot knows (their noise-free rows, ``AgentConfig.label_rows``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cogarch.agent_config import ActionConfig
from cogarch.concepts import MultilayerMLDA
from cogarch.errors import InputError

__all__ = ["choose_object", "label_distribution", "motion_distribution"]


def label_distribution(
    concepts: MultilayerMLDA,
    concept: str,
    modality: str,
    posterior: np.ndarray,
    rows: ArrayLike | None = None,
) -> np.ndarray:
    """``P(l | ·) = Σ_k P(z^C = k | ·) P(l | z^C = k)``: from a posterior over the categories
    of ``concept`` to a distribution over the values ``l`` of its labelled ``modality``.

    ``rows`` (L, dim) holds the noise-free row ``n_l`` of each value ``l`` (for the motion: the
    histogram each of the robot's motor programs gives when executed without noise). Which
    value a category stands for is the posterior over the values given that the category
    generated the observation, with a uniform prior on the values:

        P(l | z^C = k) ∝ P(n_l | φ_k) ∝ Π_b φ_kb^{n_lb},

    the multinomial likelihood of value ``l``'s own row under the category's distribution over
    the modality's bins, ``φ_k = P(w^C | z^C = k)``. The outer sum keeps Eq. 1's mixture over
    ``z^C``: exploration comes from ``P(z^C | z̄)``, as in the paper.

    ``rows=None`` means the modality is a one-hot of its values (the paper's ``w^M``, ``w^R``):
    then ``n_l = e_l``, ``P(l | k) = φ_kl`` and the result is ``Σ_k P(k | ·) φ_kl``, Eq. 1 as
    the paper writes it. The rows' total counts set how sharply a category is read as one value
    (a one-hot is one count); rows of equal totals give no value an advantage for its length.

    ``posterior`` is ``(K,)`` or ``(n, K)``; the result ``(L,)`` or ``(n, L)``.
    """
    k = concepts.concept_specs_[concept].n_categories
    phi = concepts.predict_modality(concept, modality, np.eye(k))  # (K, dim): φ_k
    nominal = np.eye(phi.shape[1]) if rows is None else np.asarray(rows, dtype=np.float64)
    if nominal.ndim != 2 or nominal.shape[1] != phi.shape[1]:
        raise InputError(
            f"the {modality} modality has {phi.shape[1]} values per row, but its nominal rows "
            f"have shape {nominal.shape}"
        )
    log_likelihood = np.log(phi) @ nominal.T  # (K, L): log P(n_l | φ_k) up to a constant
    given_category = np.exp(log_likelihood - log_likelihood.max(axis=1, keepdims=True))
    given_category /= given_category.sum(axis=1, keepdims=True)
    p = np.asarray(posterior, dtype=np.float64) @ given_category
    return p / p.sum(axis=-1, keepdims=True)


def motion_distribution(
    concepts: MultilayerMLDA,
    z_bar: np.ndarray,
    action: ActionConfig,
    repertoire: ArrayLike | None = None,
) -> np.ndarray:
    """Eq. 1: ``P(w^M | z̄) = Σ_{z^M} P(w^M | z^M) P(z^M | z̄)``, one value per motion.

    ``repertoire`` holds the noise-free motion row of each motor program, in the order of the
    motions (``None``: the motion modality is a one-hot, the paper's); see
    :func:`label_distribution`.
    """
    predicted = concepts.predict_concept(action.motion_concept, z_bar)
    return label_distribution(
        concepts, action.motion_concept, action.motion_modality, predicted, repertoire
    )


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
