"""Messages between the concepts and the BHMM: P3C, P4C and Eq. 11 (paper-notes §3.4.1, §3.4.3).

P3C (concept → BHMM) is the mutual information between each word and each category of a
concept, computed from the word-modality counts ``N_vk`` of the lower MLDA; it yields the
word → concept map that initialises the BHMM's concept states. P4C (BHMM → concept) is the word
weighting of Eq. 11, ``w^{wC} ∝ w^w P(w^w | s_C)``, which gives each lower MLDA the words of its
own concept. Count matrices are ``(V, K)``, words × categories, as the lower modules send them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cogarch.language.bhmm import BHMM

__all__ = [
    "FUNCTION_WORD",
    "WEIGHTINGS",
    "concept_scores",
    "mutual_information",
    "word_concepts",
    "word_information",
    "word_weights",
]

#: The concept index :func:`word_concepts` gives a word linked to no concept.
FUNCTION_WORD = -1
#: The two normalisations of Eq. 11's ``P(w | s_C)`` (:func:`word_weights`).
WEIGHTINGS = ("state", "word")
_LOG_EPSILON = 1e-8  # the author's ε inside the logarithm of §3.4.1


def _check_counts(counts: np.ndarray) -> np.ndarray:
    n = np.asarray(counts, dtype=np.float64)
    if n.ndim != 2 or not np.all(np.isfinite(n)) or np.any(n < 0):
        raise ValueError("word counts must be a finite, non-negative (V, K) array")
    if n.sum() <= 0:
        raise ValueError("word counts are all zero: the concept has seen no words")
    return n


def mutual_information(counts: np.ndarray) -> np.ndarray:
    """``I(v; k | C)`` for every word v and category k (§3.4.1), shape ``(V, K)``.

    ``counts`` is the ``(V, K)`` word-modality count matrix ``N_vk`` of a lower MLDA. "The
    token is word v" and "the token is in category k" are two binary events with
    ``p11 = N_vk / N``, ``p01 = (N_·k − N_vk) / N``, ``p10 = (N_v· − N_vk) / N``,
    ``p00 = 1 − p11 − p01 − p10``, and ``I = Σ_ab p_ab log(p_ab / (p_a· p_·b) + ε)`` (ε = 1e-8
    as in the author's code; terms with p_ab = 0 are 0).
    """
    p11 = _check_counts(counts) / np.sum(counts)
    p_word = p11.sum(axis=1, keepdims=True)  # P(token is word v)
    p_cat = p11.sum(axis=0, keepdims=True)  # P(token is in category k)
    p10 = p_word - p11  # word v, another category
    p01 = p_cat - p11  # category k, another word
    p00 = 1.0 - p11 - p10 - p01
    info = np.zeros_like(p11)
    for joint, a, b in (
        (p11, p_word, p_cat),
        (p10, p_word, 1.0 - p_cat),
        (p01, 1.0 - p_word, p_cat),
        (p00, 1.0 - p_word, 1.0 - p_cat),
    ):
        joint = np.clip(joint, 0.0, None)
        ratio = np.divide(joint, a * b, out=np.zeros_like(joint), where=joint > 0)
        info += np.where(joint > 0, joint * np.log(ratio + _LOG_EPSILON), 0.0)
    return info


def concept_scores(word_counts: Sequence[np.ndarray], threshold: float = 0.008) -> np.ndarray:
    """P3C: ``score_C(v) = max_k I(v; k | C)`` per word and concept, zero below τ (§3.4.1).

    ``word_counts`` holds one ``(V, K_C)`` count matrix per concept. Returns the
    ``(V, n_concepts)`` scores with every score below ``threshold`` (τ, 0.008 as in the author's
    code) set to 0, i.e. the author's list of (score, concept) pairs with score ≥ τ: the BHMM's
    initialisation (:meth:`BHMM.fit`, ``concept_scores``).
    """
    if not threshold >= 0:
        raise ValueError(f"threshold must be >= 0, got {threshold!r}")
    _check_vocabulary(word_counts)
    scores = np.stack([mutual_information(c).max(axis=1) for c in word_counts], axis=1)
    return np.where(scores >= threshold, scores, 0.0)


def word_concepts(scores: np.ndarray) -> np.ndarray:
    """The word → concept map ``c*(v) = argmax_C score_C(v)``, or :data:`FUNCTION_WORD` (-1).

    ``scores`` comes from :func:`concept_scores` (already thresholded at τ).
    """
    scores = np.asarray(scores)
    return np.where(scores.max(axis=1) > 0, scores.argmax(axis=1), FUNCTION_WORD)


def word_information(word_counts: Sequence[np.ndarray]) -> np.ndarray:
    """How much each word tells about each concept's category, in [0, 1], shape ``(V, C)``.

    ``KL(P(k | v) ‖ P(k)) / log K_C`` from concept C's counts ``N_vk``: the word's share of the
    mutual information between words and categories (``Σ_v P(v) KL(P(k|v) ‖ P(k)) = I(W; K)``),
    as a fraction of the most a word can tell with balanced categories (clipped at 1). Unlike
    the binary-event MI of P3C, it is small for a word that only says "not category k" (a
    particle absent from one kind of sentence) and large for a word that names the category.
    This is what :meth:`BHMM.link_concepts` links states with.
    """
    _check_vocabulary(word_counts)
    columns = []
    for counts in word_counts:
        n = _check_counts(counts)
        if n.shape[1] < 2:
            columns.append(np.zeros(n.shape[0]))
            continue
        p_cat = n.sum(axis=0) / n.sum()
        n_word = n.sum(axis=1, keepdims=True)
        p_cat_given_word = np.divide(n, n_word, out=np.zeros_like(n), where=n_word > 0)
        ratio = np.divide(p_cat_given_word, p_cat, out=np.ones_like(n), where=p_cat_given_word > 0)
        kl = np.sum(p_cat_given_word * np.log(ratio), axis=1)
        columns.append(np.clip(kl / np.log(n.shape[1]), 0.0, 1.0))
    return np.stack(columns, axis=1)


def _check_vocabulary(word_counts: Sequence[np.ndarray]) -> None:
    if len(word_counts) == 0:
        raise ValueError("need the word counts of at least one concept")
    sizes = {np.shape(c)[0] for c in word_counts}
    if len(sizes) != 1:
        raise ValueError(f"the concepts' word counts disagree on the vocabulary size: {sizes}")


def word_weights(
    bhmm: BHMM, concept: str, weighting: str = "state", epsilon: float = 0.01
) -> np.ndarray:
    """P4C: the per-word factor of Eq. 11, ``w^{wC}_v = w^w_v · weight_v``, shape ``(V,)``.

    With S_C the states linked to concept C (``BHMM.states_of``; its designated state and any
    other state :meth:`BHMM.link_concepts` linked to it) and ``N_sv`` the BHMM's emission counts:

    - ``"state"`` (default, the author's code, §3.4.3): the probability that word v is in a
      state of C, ``(Σ_{s∈S_C} N_sv + |S_C| ε) / (Σ_s N_sv + S ε)`` with ε = 0.01 (the sum over
      the S hidden states). Before the BHMM has seen a word, every concept gets the same weight,
      which is Algorithm 1's ``w^{wC} ← w^w``;
    - ``"word"``: the emission probability of Eq. A-10, ``P(v | S_C)``, of the states of C taken
      together, ``(Σ_{s∈S_C} N_sv + δ) / (Σ_{s∈S_C} N_s + Vδ)``.

    Only the relative weights within a sentence matter: the lower MLDA normalises each row.
    """
    if weighting not in WEIGHTINGS:
        raise ValueError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
    if not epsilon > 0:
        raise ValueError(f"epsilon must be > 0, got {epsilon!r}")
    states = bhmm.states_of(concept)
    counts = bhmm.emission_counts_.astype(np.float64)
    in_concept = counts[states].sum(axis=0)
    if weighting == "state":
        total = counts[1 : bhmm.n_states + 1].sum(axis=0)
        return (in_concept + len(states) * epsilon) / (total + bhmm.n_states * epsilon)
    delta = float(bhmm.delta)
    return (in_concept + delta) / (in_concept.sum() + bhmm.n_words_ * delta)
