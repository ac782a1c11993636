"""Numba kernels of the collapsed Gibbs sampler of multimodal LDA (paper §3.1, Eq. A-1).

Layout, chosen for speed: tokens are flat arrays sorted by document and, within a
document, by modality; ``n_wk`` is feature-major ``(V_total, K)`` so the K counts read for one
token are contiguous; ``1 / (N_mk + W_m beta_m)`` is cached per (modality, category) and only the
two entries a move touches are recomputed; the document factor ``(N_jk + alpha) P(z=k | upper)``
times that cached inverse is kept in one length-K buffer per (document, modality) run, so the
inner loop is one multiply-add per category; the random stream is xoshiro256** (fast, seeded
from the caller's numpy generator); no allocation happens per token. The sweep kernel releases
the GIL, so independent MLDAs can sample in parallel threads.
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
    alpha: float,
    prior: np.ndarray,
    prior_offset: int,
    n_sweeps: int,
    update_global: bool,
    rng_state: np.ndarray,
    burn_in: int,
    acc: np.ndarray,
) -> None:
    """Run ``n_sweeps`` sweeps of Eq. A-1 (with the Eq. 10 prior) over tokens ``start:stop``.

    ``P(z_i = k) ∝ (N_jk + α) (N_mkw + β_m) / (N_mk + W_m β_m) · prior[j - prior_offset, k]``,
    every count without token i. Tokens with ``z < 0`` are unassigned: they are added on their
    first visit (sequential initialisation). With ``update_global=False`` the topic–feature counts
    are frozen (recognition, Appendix B) and only ``n_dk`` changes. After every sweep from
    ``burn_in`` on, the rows ``prior_offset:`` of ``n_dk`` are added to ``acc`` (for a posterior
    mean of θ); pass ``burn_in = n_sweeps`` to skip that.
    """
    n_k = n_dk.shape[1]
    n_mod = n_mk.shape[0]
    inv_den = np.empty((n_mod, n_k))
    for m in range(n_mod):
        for k in range(n_k):
            inv_den[m, k] = 1.0 / (n_mk[m, k] + dim[m] * beta[m])
    q = np.empty(n_k)
    cum = np.empty(n_k)
    for sweep in range(n_sweeps):
        cur_doc = -1
        cur_mod = -1
        for i in range(start, stop):
            d = doc[i]
            m = mod[i]
            if d != cur_doc or m != cur_mod:
                cur_doc = d
                cur_mod = m
                for k in range(n_k):
                    q[k] = (n_dk[d, k] + alpha) * prior[d - prior_offset, k] * inv_den[m, k]
            w = feat[i]
            b = beta[m]
            old = z[i]
            q_kept = 0.0
            inv_kept = 0.0
            if old >= 0:
                q_kept = q[old]
                inv_kept = inv_den[m, old]
                n_dk[d, old] -= 1
                if update_global:
                    n_wk[w, old] -= 1
                    n_mk[m, old] -= 1
                    inv_den[m, old] = 1.0 / (n_mk[m, old] + dim[m] * b)
                q[old] = (n_dk[d, old] + alpha) * prior[d - prior_offset, old] * inv_den[m, old]
            total = 0.0
            row = n_wk[w]
            for k in range(n_k):
                total += q[k] * (row[k] + b)
                cum[k] = total
            u = _uniform(rng_state) * total
            new = 0
            while new < n_k - 1 and cum[new] <= u:
                new += 1
            z[i] = new
            n_dk[d, new] += 1
            if update_global:
                n_wk[w, new] += 1
                n_mk[m, new] += 1
            if new == old:  # the usual case once mixed: the counts are back, so are the terms
                inv_den[m, new] = inv_kept
                q[new] = q_kept
                continue
            if update_global:
                inv_den[m, new] = 1.0 / (n_mk[m, new] + dim[m] * b)
            q[new] = (n_dk[d, new] + alpha) * prior[d - prior_offset, new] * inv_den[m, new]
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
    n_dk: np.ndarray, alpha: float, start: int, stop: int, total: float
) -> float:
    """``total`` plus the document terms ``lnΓ(Kα) − lnΓ(N_j + Kα) + Σ_k (lnΓ(N_jk + α) −
    lnΓ(α))`` of documents ``start ≤ j < stop``, added one document after the other."""
    n_k = n_dk.shape[1]
    lg_a = math.lgamma(alpha)
    for d in range(start, stop):
        n_d = 0
        for k in range(n_k):
            c = n_dk[d, k]
            if c > 0:
                total += math.lgamma(c + alpha) - lg_a
                n_d += c
        total += math.lgamma(n_k * alpha) - math.lgamma(n_d + n_k * alpha)
    return total


@njit(cache=True)
def log_joint(
    n_dk: np.ndarray,
    n_wk: np.ndarray,
    offsets: np.ndarray,
    beta: np.ndarray,
    alpha: float,
    first_doc: int,
    frozen: float,
) -> float:
    """Collapsed log joint ``log p(W, Z | α, β)`` (Dirichlet–multinomial, Griffiths & Steyvers).

    ``Σ_m Σ_k [lnΓ(W_m β_m) − lnΓ(N_mk + W_m β_m) + Σ_w (lnΓ(N_mkw + β_m) − lnΓ(β_m))]
    + Σ_j [lnΓ(Kα) − lnΓ(N_j + Kα) + Σ_k (lnΓ(N_jk + α) − lnΓ(α))]``

    The documents before ``first_doc`` are frozen while an online call samples the others, so
    their terms are computed once per call and passed as ``frozen``
    (:func:`accumulate_doc_terms`); the cost of a sweep's log joint then does not grow with the
    documents learnt before.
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
    return accumulate_doc_terms(n_dk, alpha, first_doc, n_dk.shape[0], total) + frozen
