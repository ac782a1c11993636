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

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from cogarch.agent_config import ActionConfig
from cogarch.concepts import MultilayerMLDA
from cogarch.errors import InputError

__all__ = ["choose_object", "label_distribution", "mixture_shares", "motion_distribution"]


def label_distribution(
    concepts: MultilayerMLDA,
    concept: str,
    modality: str,
    posterior: np.ndarray,
    rows: ArrayLike | None = None,
) -> np.ndarray:
    """``P(l | ·) = Σ_k P(z^C = k | ·) π_kl``: from a posterior over the categories of
    ``concept`` to a distribution over the values ``l`` of its labelled ``modality``.

    ``π_kl`` is the share of value ``l`` in category ``k``, Eq. 1's ``P(w^M = l | z^M = k)``
    when the modality is a one-hot of the values. When it is not (a motion sensed as a
    histogram of joint angles), ``rows`` (L, dim) holds the noise-free row ``n_l`` of each
    value (the histogram each of the robot's motor programs gives), and a category is read as a
    mixture of them: the category emits a bin by choosing a value ``l`` with probability
    ``π_kl`` and a bin from ``q_l = n_l / Σ_b n_lb``, and ``π_k`` is the mixture that explains
    the category's distribution over the bins ``φ_k = P(w^C | z^C = k)`` best,

        π_k = argmax_π  Σ_b φ_kb log Σ_l π_l q_lb     (= argmin KL(φ_k ‖ Σ_l π_l q_l)),

    found by EM for mixture proportions with the components fixed (bins that no value's row
    covers are left out). A category made of one motor program's executions gets that program;
    one that mixes several gets their shares, so Eq. 1's sampling still explores as it does
    over a one-hot. ``rows=None`` means the modality is a one-hot of its values (the paper's
    ``w^M``, ``w^R``): then the components are disjoint, EM stops at ``π_k = φ_k`` after one
    step, and the result is ``Σ_k P(k | ·) φ_kl``, Eq. 1 as the paper writes it.

    ``posterior`` is ``(K,)`` or ``(n, K)``; the result ``(L,)`` or ``(n, L)``.
    """
    k = concepts.concept_specs_[concept].n_slots
    phi = concepts.predict_modality(concept, modality, np.eye(k))  # (K, dim): φ_k
    nominal = np.eye(phi.shape[1]) if rows is None else np.asarray(rows, dtype=np.float64)
    if nominal.ndim != 2 or nominal.shape[1] != phi.shape[1]:
        raise InputError(
            f"the {modality} modality has {phi.shape[1]} values per row, but its nominal rows "
            f"have shape {nominal.shape}"
        )
    p = np.asarray(posterior, dtype=np.float64) @ _category_shares(phi, nominal)
    return p / p.sum(axis=-1, keepdims=True)


def _category_shares(phi: np.ndarray, nominal: np.ndarray) -> np.ndarray:
    """:func:`mixture_shares` of a concept's categories, remembered for the last few models
    (by the bytes of ``φ`` and of the rows): a frozen model asks for the same ``φ`` at every
    step it plans or recognises (the instruction evaluation, thousands of times), and the EM
    costs milliseconds where the look-up costs microseconds. The result is read-only."""
    phi = np.ascontiguousarray(phi, dtype=np.float64)
    nominal = np.ascontiguousarray(nominal, dtype=np.float64)
    return _remembered_shares(phi.tobytes(), phi.shape, nominal.tobytes(), nominal.shape)


@lru_cache(maxsize=16)
def _remembered_shares(
    phi: bytes, phi_shape: tuple[int, ...], rows: bytes, rows_shape: tuple[int, ...]
) -> np.ndarray:
    """:func:`_category_shares` of the arrays given by their bytes and shapes (the key)."""
    shares = mixture_shares(
        np.frombuffer(phi).reshape(phi_shape), np.frombuffer(rows).reshape(rows_shape)
    )
    shares.setflags(write=False)
    return shares


def mixture_shares(
    phi: np.ndarray, rows: np.ndarray, max_iter: int = 1000, tol: float = 1e-7
) -> np.ndarray:
    """``π`` (K, L): for every distribution ``φ_k`` (row of ``phi``, (K, dim)), the
    maximum-likelihood proportions of the fixed components ``q_l = rows_l / Σ rows_l`` in it,
    by EM until no share moves by more than ``tol``.

    ``φ_k`` is restricted to the bins some component covers (and renormalised if that drops
    any). The update ``π_l ← π_l Σ_b φ_b q_lb / Σ_l' π_l' q_l'b`` does not depend on the scale
    of ``π``, so it starts from ones: for disjoint one-hot components the first step gives
    ``π = φ`` exactly and the second confirms it.
    """
    q = rows / rows.sum(axis=1, keepdims=True)  # (L, dim)
    covered = q.sum(axis=0) > 0.0
    q, target = q[:, covered], phi[:, covered]
    if not covered.all():
        target = target / target.sum(axis=1, keepdims=True)
    shares = np.ones((len(phi), len(q)))
    for _ in range(max_iter):
        updated = shares * ((target / (shares @ q)) @ q.T)  # E and M steps in one
        done = np.abs(updated - shares).max() <= tol
        shares = updated
        if done:
            break
    return shares


def motion_distribution(
    concepts: MultilayerMLDA,
    z_bar: np.ndarray,
    action: ActionConfig,
    repertoire: ArrayLike | None = None,
) -> np.ndarray:
    """Eq. 1: ``P(w^M | z̄) = Σ_{z^M} P(w^M | z^M) P(z^M | z̄)``, one value per motion, for a
    ``z̄`` of shape ``(K,)`` or a batch ``(n, K)``; mixed with the uniform distribution by
    ``action.motion_exploration`` (ε-greedy exploration; 0, the default, is Eq. 1).

    ``repertoire`` holds the noise-free motion row of each motor program, in the order of the
    motions (``None``: the motion modality is a one-hot, the paper's); see
    :func:`label_distribution`.
    """
    predicted = concepts.predict_concept(action.motion_concept, z_bar)
    p = label_distribution(
        concepts, action.motion_concept, action.motion_modality, predicted, repertoire
    )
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
