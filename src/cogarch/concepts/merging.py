"""Merging two categories of an MLDA with ``n_categories = "auto"`` when that makes the
corpus more probable.

The Gibbs sampler moves one token at a time, and the seating one document at a time
(:meth:`cogarch.concepts.MLDA._seat`); neither can move a whole category. Once documents that
look alike in one modality have formed a category of their own (the instances of one kind
of toy, seen from vision alone when they are seated), a merge with another category that
shares their words lowers the probability of every one of its documents alone, and so never
happens one document at a time. This module scores all merges at once.

For categories ``a`` and ``b`` the change of the log joint of Eq. A-1's model at the global
weights β (``α_k = α₀ β_k``, docs/nonparametric.md) when every token of ``b`` moves to ``a``
(``α_a`` becoming ``α_a + α_b``, so that ``Σ_k α_k`` is unchanged) is the sum of

- the topic–feature term, per modality m: ``DM(N_ma· + N_mb·) − DM(N_ma·) − DM(N_mb·)`` with
  ``DM(n) = lnΓ(W_m β_m) − lnΓ(Σ_w n_w + W_m β_m) + Σ_w [lnΓ(n_w + β_m) − lnΓ(β_m)]``, the
  Dirichlet–multinomial marginal of a category's counts;
- the document term: ``Σ_j [lnΓ(N_ja + N_jb + α_a + α_b) − lnΓ(α_a + α_b) − lnΓ(N_ja + α_a) +
  lnΓ(α_a) − lnΓ(N_jb + α_b) + lnΓ(α_b)]``.

The Eq. 10 message is left out. It is the upper concept's view of these very categories,
learnt from this concept's posteriors (P1 then P2, Fig. 4A), so it holds no evidence for or
against a merge: scored as it stands, it would forbid every merge (``N_jb`` times the log odds
of ``b`` against ``a``, about 7 nats a token when the message is sharp); scored merged
(``P_a + P_b``), it would favour every merge by as much. The caller merges the message with
the categories, and the upper concept learns the merged category from the next posterior it
is sent.
"""

from __future__ import annotations

import numpy as np
from scipy.special import gammaln

__all__ = ["best_merge"]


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
        width = counts.shape[0] * b
        single = gammaln(counts + b).sum(axis=0) - gammaln(counts.sum(axis=0) + width)
        pair = gammaln(counts[:, :, None] + counts[:, None, :] + b).sum(axis=0)
        totals = counts.sum(axis=0)
        pair -= gammaln(totals[:, None] + totals[None, :] + width)
        gain += pair - single[:, None] - single[None, :]
        gain += counts.shape[0] * gammaln(b) - gammaln(width)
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
