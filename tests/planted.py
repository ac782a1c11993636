"""Synthetic multimodal data with planted categories, for the concept-formation tests, and
the checks of a sampler's counts.

Every generator here is seeded, so a test that uses it is deterministic. Categories are planted
as sparse prototypes (a few features carry most of the mass, the rest a little background noise),
documents are multinomial draws from their category's prototype, and recovery is scored by the
Hungarian-matched accuracy (:func:`cogarch.matching.hungarian_accuracy`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from cogarch.concepts import MLDA


def prototypes(
    rng: np.random.Generator, n_categories: int, dim: int, per_category: int, noise: float = 0.02
) -> tuple[np.ndarray, list[np.ndarray]]:
    """``(K, dim)`` feature distributions; category k owns ``per_category`` disjoint features.

    Returns the distributions and, per category, the indices of the features it owns.
    """
    if n_categories * per_category > dim:
        raise ValueError("not enough features for disjoint prototypes")
    order = rng.permutation(dim)
    owned = [np.sort(order[k * per_category : (k + 1) * per_category]) for k in range(n_categories)]
    probs = np.full((n_categories, dim), noise / dim)
    for k, feats in enumerate(owned):
        probs[k, feats] += (1.0 - noise) / per_category
    return probs / probs.sum(axis=1, keepdims=True), owned


def draw(rng: np.random.Generator, probs: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    """One integer histogram of ``n`` draws per document from its category's distribution."""
    return np.stack([rng.multinomial(n, probs[k]) for k in labels]).astype(np.float64)


@dataclass
class Planted:
    """A planted single-layer corpus: modalities ``X``, labels, each category's owned features."""

    X: list[np.ndarray]
    labels: np.ndarray
    owned: list[list[np.ndarray]]  # owned[m][k]: features of modality m that category k owns


def planted_corpus(
    seed: int,
    n_docs: int = 60,
    n_categories: int = 3,
    dims: tuple[int, ...] = (12, 9),
    per_category: tuple[int, ...] = (4, 3),
    draws: tuple[int, ...] = (40, 15),
    labels: np.ndarray | None = None,
) -> Planted:
    """Documents of ``n_categories`` planted categories over len(dims) modalities.

    Modality 0 plays "vision", modality 1 "words". The labels cycle through the categories unless
    given.
    """
    rng = np.random.default_rng(seed)
    if labels is None:
        labels = np.arange(n_docs) % n_categories
    X, owned = [], []
    for dim, per, n in zip(dims, per_category, draws, strict=True):
        probs, feats = prototypes(rng, n_categories, dim, per)
        X.append(draw(rng, probs, labels, n))
        owned.append(feats)
    return Planted(X, np.asarray(labels), owned)


def redraw(planted: Planted, seed: int, labels: np.ndarray, draws: tuple[int, ...]) -> Planted:
    """Fresh documents from the same prototypes as ``planted`` (owned features only, no noise)."""
    rng = np.random.default_rng(seed)
    X = []
    for m, n in enumerate(draws):
        dim = planted.X[m].shape[1]
        probs = np.full((len(planted.owned[m]), dim), 0.02 / dim)
        for k, feats in enumerate(planted.owned[m]):
            probs[k, feats] += 0.98 / len(feats)
        X.append(draw(rng, probs / probs.sum(axis=1, keepdims=True), labels, n))
    return Planted(X, np.asarray(labels), planted.owned)


# ---------------------------------------------------------------------- multilayer corpus
#: The planted joint categories (object, motion, reward) of the multilayer corpus: six of the
#: 4 × 4 × 3 combinations, chosen so that no lower category is confounded with another concept's.
JOINT = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 0], [0, 2, 1], [1, 3, 2]])
N_OBJECT, N_MOTION, N_REWARD = 4, 4, 3
#: Word ids: object words 0..3, motion words 4..7, reward words 8..10, one filler word 11.
VOCABULARY = N_OBJECT + N_MOTION + N_REWARD + 1


@dataclass
class PlantedEpisode:
    """A multilayer corpus: ``data`` keyed by modality, and the planted labels per level."""

    data: dict[str, np.ndarray]
    joint: np.ndarray  # index into JOINT
    object: np.ndarray
    motion: np.ndarray
    reward: np.ndarray
    vision_owned: list[np.ndarray]


def multilayer_corpus(
    seed: int, repeats: int = 8, joint: np.ndarray | None = None
) -> PlantedEpisode:
    """Documents of the planted joint categories: vision histograms, one-hot motion and reward,
    and a bag of words naming the object, the motion and the reward (plus filler noise)."""
    rng = np.random.default_rng(seed)
    if joint is None:
        joint = np.repeat(np.arange(len(JOINT)), repeats)
        joint = joint[rng.permutation(joint.size)]
    obj, mot, rew = JOINT[joint].T
    vision_probs, owned = prototypes(np.random.default_rng(1234), N_OBJECT, 16, 4)
    vision = draw(rng, vision_probs, obj, 40)
    motion = np.eye(N_MOTION)[mot]
    reward = np.eye(N_REWARD)[rew]
    word_probs = np.zeros((joint.size, VOCABULARY))
    word_probs[np.arange(joint.size), obj] = 0.3
    word_probs[np.arange(joint.size), N_OBJECT + mot] = 0.3
    word_probs[np.arange(joint.size), N_OBJECT + N_MOTION + rew] = 0.3
    word_probs[:, -1] = 0.1
    words = np.stack([rng.multinomial(12, p) for p in word_probs]).astype(np.float64)
    data = {"vision": vision, "motion": motion, "reward": reward, "words": words}
    return PlantedEpisode(data, joint, obj, mot, rew, owned)


def check_counts(model: MLDA, token_mass: np.ndarray | None = None) -> None:
    """The sampler's count arrays agree with its token assignments (paper Appendix A's N).

    N_jk, N_mkw, N_mk are non-negative, equal a recount of the assigned tokens, N_mk = Σ_w N_mkw
    within each modality, Σ_j N_jk = Σ_m N_mk, and (if given) every document holds its token mass.
    """
    n_dk, n_wk, n_mk = model._n_dk, model._n_wk, model._n_mk
    assert n_dk.min() >= 0 and n_wk.min() >= 0 and n_mk.min() >= 0
    tokens, z = model.assignments_()
    assert z.max(initial=-1) < model.n_slots
    on = z >= 0
    recount_dk = np.zeros_like(n_dk)
    recount_wk = np.zeros_like(n_wk)
    recount_mk = np.zeros_like(n_mk)
    np.add.at(recount_dk, (tokens.doc[on], z[on]), 1)
    np.add.at(recount_wk, (tokens.feat[on], z[on]), 1)
    np.add.at(recount_mk, (tokens.mod[on], z[on]), 1)
    np.testing.assert_array_equal(n_dk, recount_dk)
    np.testing.assert_array_equal(n_wk, recount_wk)
    np.testing.assert_array_equal(n_mk, recount_mk)
    for m in range(len(model.dims_)):
        block = n_wk[model.offsets_[m] : model.offsets_[m + 1]]
        np.testing.assert_array_equal(block.sum(axis=0), n_mk[m])
    np.testing.assert_array_equal(n_dk.sum(axis=0), n_mk.sum(axis=0))
    if token_mass is not None:
        np.testing.assert_array_equal(n_dk.sum(axis=1), token_mass)
