"""Numba kernels of the collapsed Gibbs sampler of multimodal LDA (paper §3.1, Eq. A-1).

Layout, chosen for speed: tokens are flat arrays sorted by document and, within a
document, by modality; ``n_wk`` is feature-major ``(V_total, K)`` so the K counts read for one
token are contiguous; ``1 / (N_mk + W_m beta_m)`` is cached per (modality, category), and so is
the same with one token fewer, so that taking a token out needs no division and only a move to
another category computes one; the document factor ``(N_jk + alpha) P(z=k | upper)`` times that
cached inverse is kept in one length-K buffer per (document, modality) run, so the inner loop is
one multiply-add per category; the random stream is xoshiro256** (fast, seeded from the
caller's numpy generator); no allocation happens per token. A fixed K and
``n_categories = "auto"`` run separately compiled copies of one sweep body. The sweep kernel
releases the GIL, so independent MLDAs can sample in parallel threads.

The running sum over the categories is added in index order, one term after the other, and the
draw is the first category whose partial sum exceeds ``u · total``: the rounding of that order
decides draws near a boundary, so another summation order (vectorised or blocked) would change
the random stream and with it every result. At a large K that chain of dependent additions and
the search after it are most of what a token costs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _rotl(x: np.uint64, k: int) -> np.uint64:
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@njit(cache=True, inline="always")
def _uniform(state: np.ndarray) -> float:
    """One draw in [0, 1) from the xoshiro256** stream held in ``state`` (4 uint64 words)."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    result = _rotl(s1 * np.uint64(5), 7) * np.uint64(9)
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    return float(result >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True, inline="always")
def _tokens_per_category(n_mk: np.ndarray) -> np.ndarray:
    """``Σ_m N_mk`` per category: zero for an empty one."""
    used = np.zeros(n_mk.shape[1], dtype=np.int64)
    for m in range(n_mk.shape[0]):
        for k in range(n_mk.shape[1]):
            used[k] += n_mk[m, k]
    return used


@njit(cache=True, nogil=True)
def gibbs_sweeps(
    doc: np.ndarray,
    feat: np.ndarray,
    mod: np.ndarray,
    z: np.ndarray,
    start: int,
    stop: int,
    n_dk: np.ndarray,
    n_wk: np.ndarray,
    n_mk: np.ndarray,
    dim: np.ndarray,
    beta: np.ndarray,
    alpha: np.ndarray,
    prior: np.ndarray,
    prior_offset: int,
    n_sweeps: int,
    update_global: bool,
    sparse: bool,
    rng_state: np.ndarray,
    burn_in: int,
    acc: np.ndarray,
) -> None:
    """Run ``n_sweeps`` sweeps of Eq. A-1 (with the Eq. 10 prior) over tokens ``start:stop``.

    ``P(z_i = k) ∝ (N_jk + α_k) (N_mkw + β_m) / (N_mk + W_m β_m) · prior[j - prior_offset, k]``,
    every count without token i; ``α_k`` is the same for every k under the symmetric Dirichlet
    of a fixed K, ``α₀ β_k`` under the weak-limit prior of ``n_categories = "auto"``
    (:mod:`cogarch.concepts.weights`). Tokens with ``z < 0`` are unassigned: they are added on
    their first visit (sequential initialisation). With ``update_global=False`` the
    topic–feature counts are frozen (recognition, Appendix B) and only ``n_dk`` changes. After
    every sweep from ``burn_in`` on, the rows ``prior_offset:`` of ``n_dk`` are added to ``acc``
    (for a posterior mean of θ); pass ``burn_in = n_sweeps`` to skip that.

    ``sparse`` lumps the empty categories (no token in any modality) together: for one of them
    ``N_mkw = N_mk = 0``, so its term is ``q_k β_m`` with ``q_k`` the token-independent factor
    of the current (document, modality) run, and their sum is one number kept up to date as
    categories empty and fill. The loop over categories then runs over the categories in use
    only, and an empty one is picked (by walking the empty ones) only when the draw falls in
    the lump, which is how a new category is opened: the truncation level K_max costs little
    while few categories are in use. Without ``sparse`` (a fixed K) every category is visited
    in index order, as in the dense sampler. Each case runs its own compiled copy of
    :func:`_sweeps` (``sparse`` is a constant there), so a fixed K pays nothing for the lump.
    """
    if sparse:
        _sweeps(
            doc, feat, mod, z, start, stop, n_dk, n_wk, n_mk, dim, beta, alpha, prior,
            prior_offset, n_sweeps, update_global, True, rng_state, burn_in, acc,
        )  # fmt: skip
    else:
        _sweeps(
            doc, feat, mod, z, start, stop, n_dk, n_wk, n_mk, dim, beta, alpha, prior,
            prior_offset, n_sweeps, update_global, False, rng_state, burn_in, acc,
        )  # fmt: skip


@njit(cache=True, inline="always")
def _sweeps(
    doc: np.ndarray,
    feat: np.ndarray,
    mod: np.ndarray,
    z: np.ndarray,
    start: int,
    stop: int,
    n_dk: np.ndarray,
    n_wk: np.ndarray,
    n_mk: np.ndarray,
    dim: np.ndarray,
    beta: np.ndarray,
    alpha: np.ndarray,
    prior: np.ndarray,
    prior_offset: int,
    n_sweeps: int,
    update_global: bool,
    sparse: bool,
    rng_state: np.ndarray,
    burn_in: int,
    acc: np.ndarray,
) -> None:
    """The body of :func:`gibbs_sweeps`, inlined into it once per value of ``sparse``: every
    test of ``sparse`` is then decided at compile time, and without it the loop over the
    categories is the plain ``k = 0 … K-1`` (no indirection through ``live``), which the
    compiler can unroll and vectorise."""
    n_k = n_dk.shape[1]
    n_mod = n_mk.shape[0]
    # inv_den[m, k] = 1 / (N_mk + W_m β_m), and inv_less[m, k] the same with one token fewer
    # (kept for N_mk ≥ 1), so that taking a token out needs no division
    inv_den = np.empty((n_mod, n_k))
    inv_less = np.zeros((n_mod, n_k))
    for m in range(n_mod):
        for k in range(n_k):
            inv_den[m, k] = 1.0 / (n_mk[m, k] + dim[m] * beta[m])
            if n_mk[m, k] > 0:
                inv_less[m, k] = 1.0 / ((n_mk[m, k] - 1) + dim[m] * beta[m])
    # live[:n_live] are the categories visited by the loop; slot[k] is k's place there, or -1
    # for an empty category (sparse only), whose q[k] is then part of ``lump``.
    used = _tokens_per_category(n_mk)
    live = np.empty(n_k, dtype=np.int64)
    slot = np.full(n_k, -1, dtype=np.int64)
    n_live = 0
    for k in range(n_k):
        if not sparse or used[k] > 0:
            live[n_live] = k
            slot[k] = n_live
            n_live += 1
    q = np.empty(n_k)
    cum = np.empty(n_k)
    for sweep in range(n_sweeps):
        cur_doc = -1
        cur_mod = -1
        lump = 0.0
        row_d = 0
        for i in range(start, stop):
            d = doc[i]
            m = mod[i]
            if d != cur_doc or m != cur_mod:
                cur_doc = d
                cur_mod = m
                row_d = d - prior_offset
                lump = 0.0
                for k in range(n_k):
                    q[k] = (n_dk[d, k] + alpha[k]) * prior[row_d, k] * inv_den[m, k]
                    if sparse and slot[k] < 0:
                        lump += q[k]
            w = feat[i]
            b = beta[m]
            old = z[i]
            q_kept = 0.0
            inv_kept = 0.0
            if old >= 0:
                q_kept = q[old]
                inv_kept = inv_den[m, old]
                in_doc = n_dk[d, old] - 1
                n_dk[d, old] = in_doc
                inv_old = inv_kept
                if update_global:
                    n_wk[w, old] -= 1
                    n_mk[m, old] -= 1
                    if sparse:
                        used[old] -= 1
                    inv_old = inv_less[m, old]
                    inv_den[m, old] = inv_old
                q[old] = (in_doc + alpha[old]) * prior[row_d, old] * inv_old
                if sparse and slot[old] < 0:  # recognition: an empty category's factor changed
                    lump += q[old] - q_kept
                elif sparse and update_global and used[old] == 0:  # the category empties
                    n_live -= 1
                    moved = live[n_live]
                    live[slot[old]] = moved
                    slot[moved] = slot[old]
                    slot[old] = -1
                    lump += q[old]
            n_loop = n_live if sparse else n_k
            total = 0.0
            row = n_wk[w]
            for j in range(n_loop):
                k = live[j] if sparse else j
                total += q[k] * (row[k] + b)
                cum[j] = total
            empty_mass = max(lump, 0.0) * b if sparse and n_live < n_k else 0.0
            u = _uniform(rng_state) * ((total + empty_mass) if sparse else total)
            if u < total or empty_mass == 0.0:
                j = 0
                while j < n_loop - 1 and cum[j] <= u:
                    j += 1
                new = live[j] if sparse else j
            else:  # a draw among the empty categories, each by its q[k] β_m
                u = (u - total) / b
                new = -1
                for k in range(n_k):
                    if slot[k] < 0:
                        new = k
                        u -= q[k]
                        if u < 0.0:
                            break
            z[i] = new
            q_before = q[new]
            in_doc = n_dk[d, new] + 1
            n_dk[d, new] = in_doc
            if update_global:
                n_wk[w, new] += 1
                n_mk[m, new] += 1
                if sparse:
                    used[new] += 1
            if new == old:  # the usual case once mixed: the counts are back, so are the terms
                inv_den[m, new] = inv_kept
                q[new] = q_kept
            else:
                if update_global:
                    if old >= 0 and n_mk[m, old] > 0:
                        inv_less[m, old] = 1.0 / ((n_mk[m, old] - 1) + dim[m] * b)
                    inv_less[m, new] = inv_den[m, new]
                    inv_den[m, new] = 1.0 / (n_mk[m, new] + dim[m] * b)
                q[new] = (in_doc + alpha[new]) * prior[row_d, new] * inv_den[m, new]
            if sparse and slot[new] < 0:
                if update_global:  # a category opens
                    lump -= q_before
                    live[n_live] = new
                    slot[new] = n_live
                    n_live += 1
                else:
                    lump += q[new] - q_before
        if sweep >= burn_in:
            for d in range(prior_offset, n_dk.shape[0]):
                for k in range(n_k):
                    acc[d - prior_offset, k] += n_dk[d, k]


@njit(cache=True)
def accumulate_counts(
    doc: np.ndarray,
    feat: np.ndarray,
    mod: np.ndarray,
    z: np.ndarray,
    n_dk: np.ndarray,
    n_wk: np.ndarray,
    n_mk: np.ndarray,
    sign: int,
) -> None:
    """Add (``sign=1``) or remove (``sign=-1``) the assigned tokens' counts."""
    for i in range(doc.shape[0]):
        k = z[i]
        if k >= 0:
            n_dk[doc[i], k] += sign
            n_wk[feat[i], k] += sign
            n_mk[mod[i], k] += sign


@njit(cache=True)
def accumulate_doc_terms(
    n_dk: np.ndarray, alpha: np.ndarray, alpha_sum: float, start: int, stop: int, total: float
) -> float:
    """``total`` plus the document terms ``lnΓ(Σ_k α_k) − lnΓ(N_j + Σ_k α_k) + Σ_k (lnΓ(N_jk +
    α_k) − lnΓ(α_k))`` of documents ``start ≤ j < stop``, added one document after the other.

    ``alpha_sum`` is ``Σ_k α_k``, passed rather than summed (``Kα`` for a fixed K)."""
    n_k = n_dk.shape[1]
    lg_a = np.empty(n_k)
    for k in range(n_k):
        lg_a[k] = math.lgamma(alpha[k])
    lg_sum = math.lgamma(alpha_sum)
    for d in range(start, stop):
        n_d = 0
        for k in range(n_k):
            c = n_dk[d, k]
            if c > 0:
                total += math.lgamma(c + alpha[k]) - lg_a[k]
                n_d += c
        total += lg_sum - math.lgamma(n_d + alpha_sum)
    return total


@njit(cache=True)
def log_joint(
    n_dk: np.ndarray,
    n_wk: np.ndarray,
    offsets: np.ndarray,
    beta: np.ndarray,
    alpha: np.ndarray,
    alpha_sum: float,
    first_doc: int,
    frozen: float,
) -> float:
    """Collapsed log joint ``log p(W, Z | α, β)`` (Dirichlet–multinomial, Griffiths & Steyvers).

    ``Σ_m Σ_k [lnΓ(W_m β_m) − lnΓ(N_mk + W_m β_m) + Σ_w (lnΓ(N_mkw + β_m) − lnΓ(β_m))]
    + Σ_j [lnΓ(Σ_k α_k) − lnΓ(N_j + Σ_k α_k) + Σ_k (lnΓ(N_jk + α_k) − lnΓ(α_k))]``

    The documents before ``first_doc`` are frozen while an online call samples the others, so
    their terms are computed by the caller and passed as ``frozen`` (once per call for a fixed
    K, :func:`accumulate_doc_terms`; from their count histogram under the weak-limit prior,
    whose ``α_k`` change every sweep); the cost of a sweep's log joint then does not grow with
    the documents learnt before.
    """
    n_k = n_dk.shape[1]
    total = 0.0
    for m in range(offsets.shape[0] - 1):
        b = beta[m]
        width = offsets[m + 1] - offsets[m]
        lg_b = math.lgamma(b)
        for k in range(n_k):
            n_mk = 0
            for w in range(offsets[m], offsets[m + 1]):
                c = n_wk[w, k]
                if c > 0:
                    total += math.lgamma(c + b) - lg_b
                    n_mk += c
            total += math.lgamma(width * b) - math.lgamma(n_mk + width * b)
    return accumulate_doc_terms(n_dk, alpha, alpha_sum, first_doc, n_dk.shape[0], total) + frozen


@njit(cache=True)
def table_counts(
    n_dk: np.ndarray, alpha: np.ndarray, start: int, stop: int, rng_state: np.ndarray
) -> np.ndarray:
    """``m_k = Σ_j m_jk`` over documents ``start ≤ j < stop``: the auxiliary table counts of the
    HDP's direct-assignment sampler (Teh et al. 2006, §5.3).

    Given ``N_jk`` tokens in category k and the document prior ``α_k = α₀ β_k``, the number of
    tables is distributed as the number of occupied tables of a Chinese restaurant with
    concentration ``α_k`` after ``N_jk`` customers (Antoniak 1974): ``m_jk = Σ_{i<N_jk}
    Bernoulli(α_k / (α_k + i))``. One uniform draw per token.
    """
    n_k = n_dk.shape[1]
    out = np.zeros(n_k, dtype=np.int64)
    for d in range(start, stop):
        for k in range(n_k):
            c = n_dk[d, k]
            if c > 0:
                a = alpha[k]
                tables = 1
                for i in range(1, c):
                    if _uniform(rng_state) * (a + i) < a:
                        tables += 1
                out[k] += tables
    return out


@njit(cache=True)
def seat_documents(
    runs: np.ndarray,
    doc: np.ndarray,
    feat: np.ndarray,
    mod: np.ndarray,
    z: np.ndarray,
    n_dk: np.ndarray,
    n_wk: np.ndarray,
    n_mk: np.ndarray,
    dim: np.ndarray,
    beta: np.ndarray,
    alpha: np.ndarray,
    prior: np.ndarray,
    prior_offset: int,
    seat_on: np.ndarray,
    rng_state: np.ndarray,
) -> None:
    """Assign each document's tokens as one block to a category drawn from its exact conditional
    among the single-category blocks, given every other document (the start of a chain under
    ``n_categories = "auto"``).

    ``runs`` is ``(n, 2)``: the token range of each document to seat, in the order to seat them.
    A document's assigned tokens (``z >= 0``) first leave the counts, so that calling this again
    re-seats every document given the others. Document j goes to k with probability ∝
    ``p(all of j's tokens in k | the others)`` = ``Γ(N_j + α_k) / Γ(α_k) · prior[j, k]^{N_j} ·
    Π_m DM(j's modality-m bag | N_mk·)``, the Dirichlet–multinomial predictive of its bag under
    k's counts (for an empty category, under the prior alone), the product over the modalities m
    with ``seat_on[m]`` (the others are seated with the rest of the document but do not
    decide). This is the collapsed Gibbs step of a Dirichlet-process mixture of documents (Neal
    2000, algorithm 3), one sweep over the documents: a document opens a category when no
    category in use explains it, and a category that loses its last document closes. A
    token-by-token sequential start decides a document's category by its first token, which for
    documents of hundreds of tokens opens a category for almost every document.
    """
    n_k = n_dk.shape[1]
    n_mod = n_mk.shape[0]
    used = _tokens_per_category(n_mk)
    extra_w = np.zeros(n_wk.shape[0], dtype=np.int64)
    extra_m = np.zeros(n_mod, dtype=np.int64)
    score = np.empty(n_k)
    for r in range(runs.shape[0]):
        a, b_end = runs[r, 0], runs[r, 1]
        if b_end <= a:
            continue
        d = doc[a]
        for i in range(a, b_end):
            k = z[i]
            if k >= 0:
                n_dk[d, k] -= 1
                n_wk[feat[i], k] -= 1
                n_mk[mod[i], k] -= 1
                used[k] -= 1
                z[i] = -1
        p = d - prior_offset
        n_j = b_end - a
        empty = 0.0  # log-likelihood of the bag under an empty category (no counts)
        for k in range(n_k):
            score[k] = 0.0
        for i in range(a, b_end):
            w, m = feat[i], mod[i]
            if not seat_on[m]:
                continue
            b = beta[m]
            den_empty = extra_m[m] + dim[m] * b
            empty += math.log(extra_w[w] + b) - math.log(den_empty)
            for k in range(n_k):
                if used[k] > 0:
                    score[k] += math.log(n_wk[w, k] + extra_w[w] + b) - math.log(
                        n_mk[m, k] + extra_m[m] + dim[m] * b
                    )
            extra_w[w] += 1
            extra_m[m] += 1
        best = -math.inf
        for k in range(n_k):
            like = score[k] if used[k] > 0 else empty
            if prior[p, k] > 0.0:
                s = (
                    like
                    + math.lgamma(n_j + alpha[k])
                    - math.lgamma(alpha[k])
                    + n_j * math.log(prior[p, k])
                )
            else:
                s = -math.inf
            score[k] = s
            if s > best:
                best = s
        total = 0.0
        for k in range(n_k):
            score[k] = math.exp(score[k] - best)
            total += score[k]
        u = _uniform(rng_state) * total
        chosen = -1
        for k in range(n_k):
            if score[k] > 0.0:
                chosen = k  # the last possible one, should rounding leave u unspent
                if u < score[k]:
                    break
                u -= score[k]
        for i in range(a, b_end):
            w, m = feat[i], mod[i]
            extra_w[w] = 0
            extra_m[m] = 0
            z[i] = chosen
            n_dk[d, chosen] += 1
            n_wk[w, chosen] += 1
            n_mk[m, chosen] += 1
        used[chosen] += n_j


@njit(cache=True)
def split_sweeps(
    bag_start: np.ndarray,
    bag_feat: np.ndarray,
    bag_mod: np.ndarray,
    bag_count: np.ndarray,
    side: np.ndarray,
    anchors: np.ndarray,
    n_w: np.ndarray,
    n_m: np.ndarray,
    dim: np.ndarray,
    beta: np.ndarray,
    split_on: np.ndarray,
    n_sweeps: int,
    rng_state: np.ndarray,
) -> None:
    """Restricted Gibbs sweeps that split one category's documents into two sides (the launch
    of a split move, Jain & Neal 2004).

    Document j's part of the category is a bag: entries ``bag_start[j]:bag_start[j + 1]`` of
    ``bag_feat`` (flat feature index), ``bag_mod`` and ``bag_count``. ``side[j]`` (0 or 1) is
    where it is; ``n_w`` ``(2, V)`` and ``n_m`` ``(2, M)`` hold each side's counts. Each sweep
    takes every document but the two ``anchors`` (which stay on sides 0 and 1) out of its side
    and puts it on a side drawn in proportion to the Dirichlet–multinomial predictive of its
    bag there (as in :func:`seat_documents`, over the modalities m with ``split_on[m]``).
    """
    n_docs = bag_start.size - 1
    n_mod = dim.size
    score = np.zeros(2)
    in_mod = np.zeros(n_mod)
    for _ in range(n_sweeps):
        for j in range(n_docs):
            if j == anchors[0] or j == anchors[1]:
                continue
            s = side[j]
            a, b_end = bag_start[j], bag_start[j + 1]
            in_mod[:] = 0.0
            for e in range(a, b_end):
                n_w[s, bag_feat[e]] -= bag_count[e]
                n_m[s, bag_mod[e]] -= bag_count[e]
                in_mod[bag_mod[e]] += bag_count[e]
            for c in range(2):
                total = 0.0
                for e in range(a, b_end):
                    if not split_on[bag_mod[e]]:
                        continue
                    w, b = bag_feat[e], beta[bag_mod[e]]
                    total += math.lgamma(n_w[c, w] + bag_count[e] + b) - math.lgamma(n_w[c, w] + b)
                for m in range(n_mod):
                    if not split_on[m]:
                        continue
                    wb = dim[m] * beta[m]
                    total -= math.lgamma(n_m[c, m] + in_mod[m] + wb) - math.lgamma(n_m[c, m] + wb)
                score[c] = total
            p1 = 1.0 / (1.0 + math.exp(min(score[0] - score[1], 700.0)))
            s = 1 if _uniform(rng_state) < p1 else 0
            side[j] = s
            for e in range(a, b_end):
                n_w[s, bag_feat[e]] += bag_count[e]
                n_m[s, bag_mod[e]] += bag_count[e]
