"""The document-level prior over an MLDA's categories, ``θ_j ~ Dir(α_1, …, α_K)``.

- :class:`SymmetricPrior` — a fixed K: ``α_k = α`` for every category (the paper's MLDA,
  Eq. A-1). Nothing in it is learnt.
- :class:`WeakLimitPrior` — ``n_categories = "auto"``: a hierarchical Dirichlet process
  (Teh et al. 2006) in its weak-limit approximation at the truncation level ``K = K_max``
  (Ishwaran & Zarepour 2002; the sampler of Fox et al. 2011): global weights ``β ~ Dir(γ/K, …,
  γ/K)`` and ``θ_j ~ Dir(α₀ β)``, so ``α_k = α₀ β_k``. As K grows this tends to the HDP with
  concentrations γ (how readily a new category opens) and α₀ (how closely a document follows
  β), so K_max is only an upper bound: the categories the data do not support are left empty.
  The paper's §6 names the fixed number of categories as a limitation that Bayesian
  non-parametric models overcome; this is that model.

β is resampled after every sweep by the direct-assignment scheme of Teh et al. (2006, §5.3):
given the token assignments, draw each document's table counts ``m_jk`` (the auxiliary
variables of the Chinese restaurant franchise, :func:`~cogarch.concepts._kernels.table_counts`),
then ``β ~ Dir(γ/K + m_·1, …, γ/K + m_·K)``, its exact conditional under the weak-limit prior.
Both steps are Gibbs steps of the joint ``p(Z, m, β | W)``, so the chain keeps the posterior
invariant. The online rule of the paper (§3.3: earlier documents keep their assignments) is
extended to their table counts: those of the documents frozen by an online call are kept
(their sum), and only the active documents' are redrawn, so a sweep's cost does not grow with
the documents learnt before.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cogarch.concepts._kernels import table_counts
from cogarch.numerics import gammaln

__all__ = ["DocumentPrior", "SymmetricPrior", "WeakLimitPrior"]


class _FrozenDocTerms:
    """``Σ_j [lnΓ(Σα) − lnΓ(N_j + Σα) + Σ_k (lnΓ(N_jk + α_k) − lnΓ(α_k))]`` over the frozen
    documents ``j < first_doc``, from the histogram of their nonzero ``N_jk`` per category
    (at most one entry per distinct count, however many documents share it).

    A frozen document's counts never change, so :meth:`freeze` adds only the documents frozen
    since its last call to the histogram (and keeps each one's ``lnΓ(N_j + Σα)``): an online
    call's set-up then does not grow with the documents learnt before. The histogram's entries
    are integers, so the terms are those of one computed from every frozen document at once.
    """

    def __init__(self, n_categories: int, alpha_sum: float) -> None:
        self._alpha_sum = alpha_sum
        self._clear(n_categories)

    def _clear(self, n_categories: int) -> None:
        """No document frozen."""
        self._times = np.zeros((n_categories, 1), dtype=np.int64)  # [k, N_jk]: documents
        self._log_norms = np.zeros(0)  # lnΓ(N_j + Σα) of each frozen document
        self._k = self._c = self._n = np.zeros(0, dtype=np.int64)
        self._const = 0.0

    def freeze(self, n_dk: np.ndarray, first_doc: int) -> None:
        """The documents before ``first_doc`` are the frozen ones from now on (earlier ones
        included; a smaller ``first_doc`` than before starts the histogram again)."""
        done = self._log_norms.size
        if first_doc < done:
            self._clear(n_dk.shape[1])
            done = 0
        if first_doc == done and done:
            return
        added = n_dk[done:first_doc]
        rows, ks = np.nonzero(added)
        counts = added[rows, ks].astype(np.int64)
        width = max(self._times.shape[1], int(counts.max(initial=0)) + 1)
        if width > self._times.shape[1]:
            grown = np.zeros((self._times.shape[0], width), dtype=np.int64)
            grown[:, : self._times.shape[1]] = self._times
            self._times = grown
        np.add.at(self._times, (ks, counts), 1)
        self._log_norms = np.concatenate(
            [self._log_norms, gammaln(added.sum(axis=1) + self._alpha_sum)]
        )
        self._k, self._c = np.nonzero(self._times)
        self._n = self._times[self._k, self._c]
        self._const = float(first_doc * gammaln(self._alpha_sum) - self._log_norms.sum())

    def value(self, alpha: np.ndarray) -> float:
        a = alpha[self._k]
        return self._const + float(np.sum(self._n * (gammaln(self._c + a) - gammaln(a))))


class SymmetricPrior:
    """``α_k = α`` for each of K categories (a fixed K, the paper's MLDA)."""

    sparse = False

    def __init__(self, n_categories: int, alpha: float) -> None:
        self.alpha = np.full(n_categories, float(alpha))
        self.alpha_sum = n_categories * float(alpha)
        self._frozen_terms = _FrozenDocTerms(n_categories, self.alpha_sum)

    def start_call(self, n_dk: np.ndarray, first_doc: int) -> None:
        """A learning call begins with the documents before ``first_doc`` frozen."""
        self._frozen_terms.freeze(n_dk, first_doc)
        self._frozen = self._frozen_terms.value(self.alpha)

    def frozen_terms(self) -> float:
        """The frozen documents' terms of the log joint (constant within a call)."""
        return self._frozen

    def resample(self, n_dk: np.ndarray, first_doc: int, rng: np.random.Generator) -> None:
        """Nothing to learn."""

    def state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        return {}, {}

    def load_state(self, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        """Nothing saved."""


class WeakLimitPrior:
    """``α_k = α₀ β_k`` with ``β ~ Dir(γ/K, …, γ/K)`` resampled every sweep (module docstring).

    ``alpha`` is α₀, the concentration of a document's θ around β (``Σ_k α_k = α₀``); ``gamma``
    is γ. β starts at its prior mean, ``1/K`` each.
    """

    sparse = True

    def __init__(self, n_categories: int, alpha: float, gamma: float) -> None:
        self.alpha0 = float(alpha)
        self.gamma = float(gamma)
        self.weights = np.full(n_categories, 1.0 / n_categories)
        self.alpha_sum = self.alpha0
        self._frozen_docs = 0
        self._frozen_tables = np.zeros(n_categories, dtype=np.int64)
        self._active_tables = np.zeros(n_categories, dtype=np.int64)
        self._frozen = _FrozenDocTerms(n_categories, self.alpha_sum)

    @property
    def alpha(self) -> np.ndarray:
        """``α_k = α₀ β_k``."""
        return self.alpha0 * self.weights

    @property
    def tables(self) -> np.ndarray:
        """``m_·k``: the table counts β was last drawn from (frozen plus active documents)."""
        return self._frozen_tables + self._active_tables

    def start_call(self, n_dk: np.ndarray, first_doc: int) -> None:
        """A learning call begins: documents before ``first_doc`` are frozen, and the table
        counts of those that were active until now are frozen with them."""
        if first_doc > self._frozen_docs:
            self._frozen_tables = self._frozen_tables + self._active_tables
            self._active_tables = np.zeros_like(self._active_tables)
            self._frozen_docs = first_doc
        self._frozen.freeze(n_dk, first_doc)

    def frozen_terms(self) -> float:
        """The frozen documents' terms of the log joint at the current β."""
        return self._frozen.value(self.alpha)

    def resample(self, n_dk: np.ndarray, first_doc: int, rng: np.random.Generator) -> None:
        """Redraw the active documents' table counts, then β given every document's."""
        seed = rng.integers(1, np.iinfo(np.uint64).max, size=4, dtype=np.uint64, endpoint=True)
        self._active_tables = table_counts(n_dk, self.alpha, first_doc, n_dk.shape[0], seed)
        k = self.weights.size
        weights = rng.dirichlet(self.tables + self.gamma / k)
        # A Gamma(γ/K) draw can underflow to 0 (probability ~1e-15 per draw), and α_k = 0
        # would leave lnΓ(α_k) infinite: keep every weight a normal float.
        weights = np.maximum(weights, np.finfo(np.float64).tiny)
        self.weights = weights / weights.sum()

    def merge(self, into: int, merged: int) -> None:
        """Category ``merged`` has joined ``into``: its weight goes with it, and it keeps the
        smallest normal weight (the next :meth:`resample` redraws every weight)."""
        tiny = np.finfo(np.float64).tiny
        self.weights[into] += self.weights[merged] - tiny
        self.weights[merged] = tiny

    def split(self, category: int, empty: int, share: float) -> None:
        """Category ``category`` has given ``1 − share`` of its tokens to ``empty``: its weight
        is shared the same way."""
        moved = self.weights[category] * (1.0 - share)
        self.weights[category] -= moved
        self.weights[empty] += moved

    def state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """What :meth:`load_state` needs: β and the table counts."""
        arrays = {
            "global_weights": self.weights,
            "frozen_tables": self._frozen_tables,
            "active_tables": self._active_tables,
        }
        return {"frozen_docs": self._frozen_docs}, arrays

    def load_state(self, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        """Restore what :meth:`state` gave (KeyError or ValueError if it does not fit)."""
        k = self.weights.size
        weights = np.asarray(arrays["global_weights"], dtype=np.float64)
        frozen = np.asarray(arrays["frozen_tables"]).astype(np.int64)
        active = np.asarray(arrays["active_tables"]).astype(np.int64)
        if weights.shape != (k,) or frozen.shape != (k,) or active.shape != (k,):
            raise ValueError(f"global weights or table counts are not of length {k}")
        if not np.all(weights > 0) or not np.isclose(weights.sum(), 1.0):
            raise ValueError("global weights must be positive and sum to 1")
        if frozen.min() < 0 or active.min() < 0:
            raise ValueError("negative table counts")
        self.weights, self._frozen_tables, self._active_tables = weights, frozen, active
        self._frozen_docs = int(meta["frozen_docs"])


DocumentPrior = SymmetricPrior | WeakLimitPrior
