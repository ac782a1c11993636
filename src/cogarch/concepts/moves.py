"""Split and merge moves of whole categories of an MLDA with ``n_categories = "auto"``.

The Gibbs sampler moves one token at a time, and the seating one document at a time
(:meth:`cogarch.concepts.MLDA._seat`); neither can move a whole category. Once documents that
look alike in one modality have formed a category of their own (the instances of one kind of
toy, seen from vision alone when they are seated), a merge with another category that shares
their words lowers the probability of every one of its documents alone, and so never happens
one document at a time; once two motions whose histograms overlap share a category, no single
document is more probable in a new one. These moves change a category at once, scored by the
exact change of the log joint of Eq. A-1's model at the global weights β (``α_k = α₀ β_k``,
docs/nonparametric.md), with ``Σ_k α_k`` unchanged. With ``DM_m(n) = lnΓ(W_m β_m) −
lnΓ(Σ_w n_w + W_m β_m) + Σ_w [lnΓ(n_w + β_m) − lnΓ(β_m)]``, the Dirichlet–multinomial marginal
of a category's counts in modality m:

- **merge** ``b`` into ``a`` (:func:`best_merge`): ``Σ_m [DM_m(N_ma· + N_mb·) − DM_m(N_ma·) −
  DM_m(N_mb·)] + Σ_j [lnΓ(N_ja + N_jb + α_a + α_b) − lnΓ(α_a + α_b) − lnΓ(N_ja + α_a) +
  lnΓ(α_a) − lnΓ(N_jb + α_b) + lnΓ(α_b)]``, α_b going to a;
- **split** ``k`` into ``k`` and an empty ``k'`` (:func:`propose_split`): the same terms the
  other way, each document's part of ``k`` moving as a whole, and ``α_k`` shared in proportion
  to the tokens; the two sides come from restricted Gibbs sweeps over the documents (Jain &
  Neal 2004, :func:`~cogarch.concepts._kernels.split_sweeps`) that read the modalities the
  documents are seated by (``seat_on``), while the gain counts every modality: a concept's
  words, which carry the other concepts' words too, do not propose splits (by verb, by
  reward word) but take part in judging one.

The Eq. 10 message is left out. It is the upper concept's view of these very categories,
learnt from this concept's posteriors (P1 then P2, Fig. 4A), so it holds no evidence for or
against a move: scored as it stands, it would forbid every merge (``N_jb`` times the log odds
of ``b`` against ``a``, about 7 nats a token when the message is sharp); scored merged
(``P_a + P_b``), it would favour every merge by as much. The caller moves the message with
the categories, and the upper concept learns the new ones from the next posterior it is sent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cogarch.concepts._kernels import split_sweeps
from cogarch.concepts.tokens import Tokens
from cogarch.numerics import gammaln

__all__ = ["Split", "best_merge", "propose_split"]


def _dm_gain(parts: np.ndarray, beta: float) -> np.ndarray:
    """``Σ_i DM(parts_i) − DM(Σ_i parts_i)`` for ``parts`` ``(W, ..., n)``, the last axis the
    categories a category is made of (the terms of a split; a merge's gain is its negative)."""
    width = parts.shape[0] * beta
    whole = parts.sum(axis=-1)
    split = gammaln(parts + beta).sum(axis=0) - gammaln(parts.sum(axis=0) + width)
    joined = gammaln(whole + beta).sum(axis=0) - gammaln(whole.sum(axis=0) + width)
    n_extra = parts.shape[-1] - 1
    return split.sum(axis=-1) - joined + n_extra * (gammaln(width) - parts.shape[0] * gammaln(beta))


def best_merge(
    n_dk: np.ndarray,
    n_wk: np.ndarray,
    n_mk: np.ndarray,
    offsets: np.ndarray,
    beta: np.ndarray,
    alpha: np.ndarray,
) -> tuple[int, int, float] | None:
    """The merge ``(into, merged, gain)`` of two categories in use with the largest gain of
    the log joint (module docstring), or ``None`` when fewer than two categories hold tokens.

    ``n_dk`` ``(D, K)``, ``n_wk`` ``(V, K)``, ``n_mk`` ``(M, K)`` are the sampler's counts,
    ``offsets`` the modalities' offsets in the flat feature index, ``beta`` ``β_m`` per
    modality, ``alpha`` ``α_k``. The gain is symmetric; ``into`` is the lower index.
    """
    used = np.flatnonzero(n_mk.sum(axis=0))
    if used.size < 2:
        return None
    gain = np.zeros((used.size, used.size))
    for m, b in enumerate(beta):
        counts = n_wk[offsets[m] : offsets[m + 1]][:, used].astype(np.float64)
        pairs = np.stack(np.broadcast_arrays(counts[:, :, None], counts[:, None, :]), axis=-1)
        gain -= _dm_gain(pairs, b)
    docs = n_dk[:, used].astype(np.float64)
    a = alpha[used]
    pair_alpha = a[:, None] + a[None, :]
    single = (gammaln(docs + a) - gammaln(a)).sum(axis=0)
    pair = (gammaln(docs[:, :, None] + docs[:, None, :] + pair_alpha) - gammaln(pair_alpha)).sum(
        axis=0
    )
    gain += pair - single[:, None] - single[None, :]
    gain[np.tril_indices(used.size)] = -np.inf
    into, merged = np.unravel_index(int(np.argmax(gain)), gain.shape)
    return int(used[into]), int(used[merged]), float(gain[into, merged])


@dataclass(frozen=True)
class Split:
    """A proposed split of a category: the documents whose part of it moves to the empty
    category, the share of its tokens that stays, and the gain of the log joint."""

    moved: np.ndarray
    share: float
    gain: float


def propose_split(
    tokens: Tokens,
    z: np.ndarray,
    category: int,
    empty: int,
    offsets: np.ndarray,
    beta: np.ndarray,
    alpha: np.ndarray,
    split_on: np.ndarray,
    rng: np.random.Generator,
    seed: np.ndarray,
    n_sweeps: int = 5,
) -> Split | None:
    """Split ``category``'s documents into two sides by ``n_sweeps`` restricted Gibbs sweeps
    (on the modalities ``split_on``) from a random start around two random anchor documents,
    and score moving one side to the ``empty`` category (module docstring); ``None`` when
    fewer than two documents hold tokens of ``category``. ``seed`` is the kernel's
    xoshiro256** state."""
    held = np.flatnonzero(z == category)
    n_feat = int(offsets[-1])
    keys, counts = np.unique(
        tokens.doc[held].astype(np.int64) * n_feat + tokens.feat[held], return_counts=True
    )
    bag_doc, bag_feat = keys // n_feat, keys % n_feat
    docs, bag_start = np.unique(bag_doc, return_index=True)
    if docs.size < 2:
        return None
    bag_start = np.append(bag_start, keys.size).astype(np.int64)
    bag_mod = (np.searchsorted(offsets, bag_feat, side="right") - 1).astype(np.int64)
    anchors = rng.choice(docs.size, size=2, replace=False).astype(np.int64)
    side = rng.integers(0, 2, size=docs.size).astype(np.int64)
    side[anchors] = (0, 1)
    entry_side = np.repeat(side, np.diff(bag_start))
    n_w = np.zeros((2, n_feat))
    n_m = np.zeros((2, beta.size))
    np.add.at(n_w, (entry_side, bag_feat), counts)
    np.add.at(n_m, (entry_side, bag_mod), counts)
    dims = np.diff(offsets).astype(np.int64)
    split_sweeps(
        bag_start, bag_feat, bag_mod, counts.astype(np.float64), side, anchors, n_w, n_m, dims,
        beta, split_on, n_sweeps, seed,
    )  # fmt: skip
    gain = sum(
        float(_dm_gain(n_w[:, offsets[m] : offsets[m + 1]].T, b)) for m, b in enumerate(beta)
    )
    part = np.add.reduceat(counts, bag_start[:-1]).astype(np.float64)
    share = float(n_m[0].sum() / part.sum())
    a_k = alpha[category]
    stay, move = a_k * share, a_k * (1.0 - share) + alpha[empty]
    side_alpha = np.where(side == 0, stay, move)
    gain += float(np.sum(gammaln(part + side_alpha) - gammaln(side_alpha)))
    gain -= float(np.sum(gammaln(part + a_k) - gammaln(a_k)))
    return Split(docs[side == 1], share, gain)
