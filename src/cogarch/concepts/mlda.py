"""Multimodal LDA by collapsed Gibbs sampling (Nakamura et al. 2009; paper §3.1–3.3).

Generative model (Eq. A-1's model): ``θ_j ~ Dir(α)``; for each modality m and token i of
document j, ``z ~ Mult(θ_j)``, ``w ~ Mult(φ^m_z)``; ``φ^m_k ~ Dir(β_m)``. One category variable
is shared by every modality, so a document's words and its vision predict each other.

The paper's extensions are here too: a document-level prior message ``P(z | upper)`` multiplied
into every token's conditional (Eq. 10), online learning in which earlier documents keep their
assignments (the paper's online rule, §3.3), and recognition with frozen topic–feature counts
(Appendix B) that also predicts missing modalities.

``n_categories = "auto"`` replaces the fixed K by a weak-limit hierarchical Dirichlet process
truncated at ``max_categories`` (:mod:`cogarch.concepts.weights`; the paper's §6 names the fixed
K as the limitation that Bayesian non-parametric models overcome): the categories the data do
not support stay empty, and :attr:`MLDA.n_categories_in_use_` says how many are used.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from cogarch.agent_config import ConceptConfig, SamplerConfig, section_keywords
from cogarch.concepts._kernels import accumulate_counts, gibbs_sweeps, log_joint, seat_documents
from cogarch.concepts.base import register_concept_model
from cogarch.concepts.moves import best_merge, propose_split
from cogarch.concepts.tokens import Tokens, check_histograms, scale_counts, tokenize
from cogarch.concepts.weights import DocumentPrior, SymmetricPrior, WeakLimitPrior
from cogarch.errors import InputError, ModelFileError, NotFittedError
from cogarch.names import AUTO
from cogarch.persistence import (
    as_generator,
    generator_from_state,
    generator_state,
    load_directory,
    save_directory,
)

_KIND = "MLDA"
_NO_ACC = np.zeros((0, 0))  # the kernel's θ accumulator, unused while learning


def _kernel_seed(rng: np.random.Generator) -> np.ndarray:
    """A fresh xoshiro256** state for the kernel, drawn from the model's generator."""
    return rng.integers(1, np.iinfo(np.uint64).max, size=4, dtype=np.uint64, endpoint=True)


@register_concept_model("mlda")
class MLDA:
    """Multimodal LDA (paper §3.1) with the Eq. 10 prior message and online learning.

    Every default is the configuration's: :class:`~cogarch.agent_config.SamplerConfig`'s,
    ``max_categories`` :class:`~cogarch.agent_config.ConceptConfig`'s.

    Parameters
    ----------
    n_categories:
        K, the number of categories, or ``"auto"``: a weak-limit HDP prior truncated at
        ``max_categories`` (:class:`~cogarch.concepts.weights.WeakLimitPrior`), which leaves
        the categories the data do not need empty.
    weights:
        ω_m per modality: each row of modality m is normalised and scaled to ``ω_m`` tokens
        (largest-remainder rounding). ``None`` uses the counts as they are (integers only).
    alpha, beta:
        Dirichlet hyperparameters (α = β = 1, Serket's choice). ``beta`` may be a list, one
        per modality. With ``"auto"``, ``alpha`` is the document concentration α₀ (``Σ_k α_k =
        α₀``, where a fixed K has ``Kα``).
    n_iter:
        Gibbs sweeps per learning call (100 in the paper).
    n_recognition_iter:
        Gibbs sweeps for :meth:`transform` (20 in the paper, Appendix B).
    n_init:
        Independent chains :meth:`fit` runs from random starts, keeping the one with the
        highest final log joint (like k-means' ``n_init``). Documents of hundreds of tokens
        make collapsed Gibbs sticky: a chain can end with two categories merged and another
        split, far below the right mode in probability, and a few chains find it reliably.
    random_state:
        Seed or generator; the same seed gives identical results. With an int, every
        :meth:`fit` starts from it (the same data give the same model); a generator is drawn
        on, so a second fit continues its stream.
    max_categories:
        K_max, the truncation level under ``"auto"`` (every posterior then has K_max columns,
        most of them near zero); unused with a fixed K.
    gamma:
        γ, the concentration of the global weights under ``"auto"``: larger opens new
        categories more readily.
    seat_on:
        Under ``"auto"``, the modalities (indices) whose likelihood decides the category of a
        document when it is seated (:meth:`_seat`); ``None``, all. The mMLDA leaves a concept's
        words out: before Eq. 11 has told which words are the concept's, a sentence's other
        words would open a category per combination of them.
    seat_sweeps:
        Under ``"auto"``, the sweeps of the document-level Gibbs sampler that seats the
        documents before the token sampler runs (:meth:`_seat`): from a random partition of
        the documents over the ``max_categories`` when a chain starts, and from the first
        seating of the new documents in an online step. One sweep from an empty model is a
        greedy sequential seating, which merges documents that share features (:meth:`_seat`).
    split_merge:
        Under ``"auto"``, whether :meth:`resample` first splits and merges categories where
        that makes the corpus more probable (:mod:`cogarch.concepts.moves`), when it samples
        every document (learning from scratch, not an online step).
    """

    def __init__(
        self,
        n_categories: int | str,
        *,
        weights: Sequence[float | None] | None = None,
        alpha: float = SamplerConfig.alpha,
        beta: float | Sequence[float] = SamplerConfig.beta,
        n_iter: int = SamplerConfig.n_iter,
        random_state: int | np.random.Generator | None = None,
        n_recognition_iter: int = SamplerConfig.n_recognition_iter,
        n_init: int = SamplerConfig.n_init,
        max_categories: int = ConceptConfig.max_categories,
        gamma: float = SamplerConfig.gamma,
        seat_on: Sequence[int] | None = None,
        seat_sweeps: int = SamplerConfig.seat_sweeps,
        split_merge: bool = SamplerConfig.split_merge,
    ) -> None:
        self.n_categories = n_categories
        self.weights = weights
        self.alpha = alpha
        self.beta = beta
        self.n_iter = n_iter
        self.random_state = random_state
        self.n_recognition_iter = n_recognition_iter
        self.n_init = n_init
        self.max_categories = max_categories
        self.gamma = gamma
        self.seat_on = seat_on
        self.seat_sweeps = seat_sweeps
        self.split_merge = split_merge

    @classmethod
    def from_settings(
        cls,
        n_categories: int | str,
        weights: Sequence[float | None] | None,
        sampler: SamplerConfig,
        random_state: int | np.random.Generator | None = None,
        max_categories: int = ConceptConfig.max_categories,
        seat_on: Sequence[int] | None = None,
    ) -> MLDA:
        """An MLDA with the mMLDA's shared sampler settings (the concept registry's factory)."""
        return cls(
            n_categories,
            weights=weights,
            random_state=random_state,
            max_categories=max_categories,
            seat_on=seat_on,
            **section_keywords(cls, sampler),
        )

    @property
    def auto(self) -> bool:
        """Whether the number of categories is found (``n_categories = "auto"``)."""
        return isinstance(self.n_categories, str) and self.n_categories == AUTO

    @property
    def n_slots(self) -> int:
        """The categories the model holds, the width of every posterior and message: K, or
        the truncation level ``max_categories`` under ``"auto"``."""
        return int(self.max_categories if self.auto else self.n_categories)

    # ------------------------------------------------------------------ validation & set-up
    def _check_params(self, n_modalities: int) -> None:
        k = self.n_categories
        if not self.auto and (isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1):
            raise InputError(f"n_categories must be an integer >= 1 or {AUTO!r}, got {k!r}")
        k_max = self.max_categories
        if isinstance(k_max, bool) or not isinstance(k_max, int | np.integer) or k_max < 1:
            raise InputError(f"max_categories must be an integer >= 1, got {k_max!r}")
        if not self.gamma > 0:
            raise InputError(f"gamma must be > 0, got {self.gamma!r}")
        if self.seat_on is not None and (
            not len(self.seat_on) or not all(0 <= m < n_modalities for m in self.seat_on)
        ):
            raise InputError(
                f"seat_on must name modalities 0..{n_modalities - 1}, got {self.seat_on!r}"
            )
        if not self.alpha > 0:
            raise InputError(f"alpha must be > 0, got {self.alpha!r}")
        if np.ndim(self.beta) and np.shape(self.beta) != (n_modalities,):
            raise InputError(f"beta has {np.size(self.beta)} values for {n_modalities} modalities")
        betas = np.broadcast_to(np.asarray(self.beta, dtype=np.float64), (n_modalities,))
        if not np.all(betas > 0):
            raise InputError(f"beta must be > 0, got {self.beta!r}")
        if self.weights is not None:
            if np.ndim(self.weights) != 1:
                raise InputError(f"weights must be a list, one per modality, got {self.weights!r}")
            if len(self.weights) != n_modalities:
                raise InputError(
                    f"weights has {len(self.weights)} values for {n_modalities} modalities"
                )
            if not all(w is None or w > 0 for w in self.weights):
                raise InputError(f"weights must be > 0, got {self.weights!r}")
        if min(self.n_iter, self.n_recognition_iter, self.n_init, self.seat_sweeps) < 1:
            raise InputError("n_iter, n_recognition_iter, n_init and seat_sweeps must be >= 1")

    def _counts(self, X: Sequence[np.ndarray | None]) -> list[np.ndarray | None]:
        weights = self.weights if self.weights is not None else [None] * len(X)
        return [None if b is None else scale_counts(b, w) for b, w in zip(X, weights, strict=True)]

    def _check_prior(self, prior: np.ndarray | None, n_docs: int) -> np.ndarray:
        """The Eq. 10 message as a ``(n_docs, K)`` array (uniform when absent)."""
        if prior is None:
            return np.ones((n_docs, self.n_slots))
        arr = np.asarray(prior, dtype=np.float64)
        if arr.shape != (n_docs, self.n_slots):
            raise InputError(
                f"prior message has shape {arr.shape}, expected {(n_docs, self.n_slots)}"
            )
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise InputError("prior message must be finite and non-negative")
        if np.any(arr.sum(axis=1) <= 0):
            raise InputError("prior message has a row that sums to zero")
        return arr / arr.sum(axis=1, keepdims=True)

    # ------------------------------------------------------------------ learning
    def fit(
        self,
        X: Sequence[np.ndarray],
        prior: np.ndarray | None = None,
        n_iter: int | None = None,
        start: np.ndarray | None = None,
    ) -> MLDA:
        """Learn from scratch on ``X`` (list of ``(n_docs, dim_m)`` arrays) from a random start
        (under ``"auto"``, from documents seated one by one, :meth:`_seat`): ``n_init`` chains
        of ``n_iter`` sweeps each (``self.n_iter`` by default), the most probable kept.

        ``start`` (``(n_docs, K)`` non-negative rows, e.g. an earlier model's posteriors of the
        same documents, uniform rows for new ones) is a warm start that replaces the random
        restarts: one chain, whose tokens start in categories drawn from their document's row
        (under ``"auto"``, each document as one block, then seated)."""
        X_checked, n_docs = check_histograms(X, None, allow_missing=False)
        self._check_params(len(X_checked))
        self._set_dims([b.shape[1] for b in X_checked])
        self.beta_ = np.broadcast_to(
            np.asarray(self.beta, dtype=np.float64), (len(X_checked),)
        ).copy()
        self._rng = as_generator(self.random_state)
        self._tokens = tokenize(self._counts(X_checked), self.offsets_, 0)
        self._buffers: tuple[np.ndarray, ...] | None = None  # :meth:`_set_active_tokens`
        self._first_active_doc = 0
        self._first_active_token = 0
        self._prior = self._check_prior(prior, n_docs)
        starts = None if start is None else self._check_start(start, n_docs)
        sweeps = self.n_iter if n_iter is None else n_iter
        if sweeps < 1:
            raise InputError(f"n_iter must be >= 1 to learn from scratch, got {sweeps}")
        n_chains = self.n_init if starts is None else 1
        chains = [] if self.auto else self._fixed_chains(n_docs, sweeps, n_chains, starts)
        for _ in range(n_chains if self.auto else 0):
            self._start(n_docs, starts)
            self._sweep(sweeps)
            chains.append(self._chain())
        # The first of the most probable, as a sequential loop keeping a strictly better one.
        best = max(chains, key=lambda chain: chain["log_likelihood_"][-1])
        self.__dict__.update(best)
        return self

    def _check_start(self, start: np.ndarray, n_docs: int) -> np.ndarray:
        """A warm start's rows (:meth:`fit`) as a checked ``(n_docs, K)`` float array."""
        rows = np.asarray(start, dtype=np.float64)
        if rows.shape != (n_docs, self.n_slots):
            raise InputError(
                f"start must have shape {(n_docs, self.n_slots)} (documents, categories), "
                f"got {rows.shape}"
            )
        if not np.all(np.isfinite(rows)) or np.any(rows < 0) or np.any(rows.sum(axis=1) <= 0):
            raise InputError("start rows must be finite, non-negative and not all zero")
        return rows

    def _categories(self, docs: np.ndarray, starts: np.ndarray | None) -> np.ndarray:
        """A category (int32) for each entry of ``docs``: uniformly random, or drawn from the
        document's row of ``starts`` (by inverting its cumulative sum at a uniform draw)."""
        if starts is None:
            return self._rng.integers(0, self.n_slots, size=docs.size).astype(np.int32)
        cumulative = np.cumsum(starts, axis=1)
        u = self._rng.random(docs.size) * cumulative[docs, -1]
        chosen = (cumulative[docs] <= u[:, None]).sum(axis=1)
        return np.minimum(chosen, self.n_slots - 1).astype(np.int32)

    def _fixed_chains(
        self, n_docs: int, sweeps: int, n_chains: int, starts: np.ndarray | None
    ) -> list[dict[str, Any]]:
        """``n_chains`` chains of a fixed K from random assignments (:meth:`_categories`), in
        parallel threads (the kernel releases the GIL).

        Every chain's draws (its start, then a kernel seed per sweep) are taken from the
        model's generator first, chain after chain, in the order a sequential loop takes them,
        so the chains are those of that loop whatever the number of threads. Under ``"auto"``
        the weights β are redrawn between sweeps from the same generator, so those chains
        stay sequential (:meth:`fit`).
        """
        draws = []
        for _ in range(n_chains):
            z = self._categories(self._tokens.doc, starts)
            draws.append((z, [_kernel_seed(self._rng) for _ in range(sweeps)]))

        def run(z: np.ndarray, seeds: list[np.ndarray]) -> dict[str, Any]:
            chain = self._counted(z, n_docs) | {"_doc_prior": self._new_document_prior()}
            chain["log_likelihood_"] = []
            self._sweep_chain(chain, len(seeds), iter(seeds).__next__)
            return chain

        workers = min(n_chains, os.cpu_count() or 1)
        if workers == 1:
            return [run(*d) for d in draws]
        with ThreadPoolExecutor(workers, thread_name_prefix="cogarch-chain") as pool:
            return list(pool.map(lambda d: run(*d), draws))

    def _set_dims(self, dims: Sequence[int]) -> None:
        """The modalities' dimensions and their offsets in the flat feature index."""
        self.dims_ = np.asarray(dims, dtype=np.int64)
        self.offsets_ = np.concatenate([[0], np.cumsum(self.dims_)]).astype(np.int64)

    def _recount(self, n_docs: int) -> None:
        """``N_jk``, ``N_mkw``, ``N_mk`` from the tokens' assignments ``_z``."""
        self.__dict__.update(self._counted(self._z, n_docs))

    def _counted(self, z: np.ndarray, n_docs: int) -> dict[str, np.ndarray]:
        """Assignments ``z`` of the tokens and their counts ``N_jk``, ``N_mkw``, ``N_mk``."""
        t, k = self._tokens, self.n_slots
        n_dk = np.zeros((n_docs, k), dtype=np.int32)
        n_wk = np.zeros((int(self.offsets_[-1]), k), dtype=np.int32)
        n_mk = np.zeros((len(self.dims_), k), dtype=np.int32)
        accumulate_counts(t.doc, t.feat, t.mod, z, n_dk, n_wk, n_mk, 1)
        return {"_z": z, "_n_dk": n_dk, "_n_wk": n_wk, "_n_mk": n_mk}

    def _new_document_prior(self) -> DocumentPrior:
        if self.auto:
            return WeakLimitPrior(self.n_slots, self.alpha, self.gamma)
        return SymmetricPrior(self.n_slots, self.alpha)

    def _start(self, n_docs: int, starts: np.ndarray | None) -> None:
        """The start of a chain under ``"auto"``: a random partition of the documents over the
        categories (uniform, or from ``starts``, :meth:`_categories`), each document one
        block, which :meth:`_seat` then samples (a fixed K starts from random assignments of
        the tokens, :meth:`_fixed_chains`)."""
        self._doc_prior = self._new_document_prior()
        self.log_likelihood_: list[float] = []
        blocks = self._categories(np.arange(n_docs), starts)
        self._z = blocks[self._tokens.doc]
        self._recount(n_docs)
        self._seat()

    def _seat(self) -> None:
        """``seat_sweeps`` sweeps of the document-level Gibbs sampler over the active documents:
        in random order, each document leaves its category and is seated again as one block in
        a category drawn from its conditional given the others
        (:func:`~cogarch.concepts._kernels.seat_documents`); β is redrawn before every sweep
        but the first (:class:`WeakLimitPrior`), as before a token sweep.

        Unassigned documents (an online step's new ones) are seated from their conditional in
        the first sweep. Started from an empty model, that sweep alone is greedy: the first
        documents open categories and later ones that share half their features join them,
        so histograms with a common part (the joints every motion leaves still) all end in one
        category; from a random partition over K_max categories the sweeps merge categories
        instead, as a document moves to a category that explains it and a category that loses
        its last document closes. Left to the token sampler, a random start over K_max keeps
        most of them (its moves are one token at a time), and a token-by-token start lets each
        document's first token decide.
        """
        t, first, prior = self._tokens, self._first_active_doc, self._doc_prior
        docs = np.arange(first, self._n_dk.shape[0])
        bounds = np.stack(
            [np.searchsorted(t.doc, docs, "left"), np.searchsorted(t.doc, docs, "right")], axis=1
        ).astype(np.int64)
        prior.start_call(self._n_dk, first)
        for sweep in range(self.seat_sweeps):
            if sweep:
                prior.resample(self._n_dk, first, self._rng)
            seat_documents(
                bounds[self._rng.permutation(docs.size)], t.doc, t.feat, t.mod, self._z,
                self._n_dk, self._n_wk, self._n_mk, self.dims_, self.beta_, prior.alpha,
                self._prior, first, self._seat_mask(), _kernel_seed(self._rng),
            )  # fmt: skip

    def _seat_mask(self) -> np.ndarray:
        """Which modalities' likelihood seats a document (``seat_on``; all by default)."""
        mask = np.zeros(len(self.dims_), dtype=np.bool_)
        mask[list(range(len(self.dims_)) if self.seat_on is None else self.seat_on)] = True
        return mask

    def _chain(self) -> dict[str, Any]:
        """The state of the current chain (to keep the best of ``n_init``)."""
        keys = ("_z", "_n_dk", "_n_wk", "_n_mk", "_doc_prior", "log_likelihood_")
        return {key: getattr(self, key) for key in keys}

    def partial_fit(
        self,
        X_new: Sequence[np.ndarray],
        prior: np.ndarray | None = None,
        n_iter: int | None = None,
        start: np.ndarray | None = None,
    ) -> MLDA:
        """Online step: freeze every document seen so far and learn the new ones.

        The earlier documents keep their assignments (their counts stay in the model); only the
        tokens of ``X_new`` are sampled, ``n_iter`` sweeps (``self.n_iter`` by default),
        starting from a sequential initialisation under the current counts (under ``"auto"``,
        each new document seated as a block, which opens a category for a document that none
        in use explains; ``n_iter = 0`` then leaves them seated, for :meth:`resample` to
        sample). ``theta_`` then covers every document; its earlier rows do not change.
        The first call learns from scratch (:meth:`fit`, with the warm ``start`` if given; a
        later call has no use for one).
        """
        if not hasattr(self, "_tokens"):
            return self.fit(X_new, prior, n_iter, start)
        if start is not None:
            raise InputError("start is a warm start of learning from scratch; this MLDA is fitted")
        X_checked, n_new = check_histograms(X_new, self.dims_, allow_missing=False)
        n_old = self._n_dk.shape[0]
        new = tokenize(self._counts(X_checked), self.offsets_, n_old)
        self._first_active_doc = n_old
        self._first_active_token = self._tokens.size
        self._set_active_tokens(new, np.full(new.size, -1, dtype=np.int32))
        self._n_dk = np.vstack([self._n_dk, np.zeros((n_new, self.n_slots), np.int32)])
        self._prior = self._check_prior(prior, n_new)
        if self.auto:
            self._seat()
        self._sweep(self.n_iter if n_iter is None else n_iter)
        return self

    def resample(self, prior: np.ndarray | None = None, n_iter: int | None = None) -> MLDA:
        """Continue sampling the active documents (warm start) under a new prior message.

        This is the lower-MLDA update of Eq. 10 inside a message-passing round: the sampler state
        is kept, only the message changes. Under ``"auto"`` with ``split_merge``, categories are
        first split and merged (:meth:`_revise_categories`) when every document is learnt.
        """
        self._check_fitted()
        self._prior = self._check_prior(prior, self.n_active_docs_)
        if self.auto and self.split_merge and self._first_active_doc == 0:
            self._revise_categories(move_message=prior is not None)
        self._sweep(self.n_iter if n_iter is None else n_iter)
        return self

    def _revise_categories(self, move_message: bool) -> None:
        """One proposed split of every category in use, kept where it raises the log joint at
        the current β (:func:`~cogarch.concepts.moves.propose_split`); then merges of two
        categories while one raises it, the best first (:func:`~cogarch.concepts.moves.best_merge`).

        Neither the token sampler nor the seating moves a whole category, so categories that
        one modality formed when the documents were seated (vision tells the instances of a
        kind of toy apart) stay apart even when the others (the words, once Eq. 11 has weighted
        them) make one category more probable, and two motions whose histograms overlap stay
        together once they share a category. With ``move_message``, the upper concept's
        message moves with the categories: a merged category gets ``P(a) + P(b)``, both parts
        of a split one its ``P(k)`` (the message is that concept's view of these categories;
        :mod:`cogarch.concepts.moves`), and the upper concept learns the new categories from
        the next posterior it is sent; without a message there is nothing to move (a uniform
        one would favour a merged category twofold). These are moves of the search, as the
        seating is, not Gibbs steps: the sweeps that follow sample from where they leave the
        chain. They relabel earlier documents too, so they run only when every document is
        being learnt (the later rounds of learning from scratch), never in an online step.
        """
        t = self._tokens
        for category in np.flatnonzero(self._n_mk.sum(axis=0)):
            empty = np.flatnonzero(self._n_mk.sum(axis=0) == 0)
            if not empty.size:
                break
            split = propose_split(
                t, self._z, int(category), int(empty[0]), self.offsets_, self.beta_,
                self._doc_prior.alpha, self._seat_mask(), self._rng, _kernel_seed(self._rng),
            )  # fmt: skip
            if split is None or split.gain <= 0.0:
                continue
            self._move_tokens((self._z == category) & np.isin(t.doc, split.moved), empty[0])
            self._doc_prior.split(int(category), int(empty[0]), split.share)
            if move_message:
                self._prior[:, empty[0]] = self._prior[:, category]
        while True:
            best = best_merge(
                self._n_dk, self._n_wk, self._n_mk, self.offsets_, self.beta_,
                self._doc_prior.alpha,
            )  # fmt: skip
            if best is None or best[2] <= 0.0:
                return
            into, merged, _ = best
            self._move_tokens(self._z == merged, into)
            self._doc_prior.merge(into, merged)
            if move_message:
                self._prior[:, into] += self._prior[:, merged]
                self._prior[:, merged] = 0.0

    def _move_tokens(self, which: np.ndarray, category: int) -> None:
        """Assign the tokens ``which`` (a mask) to ``category``, and their counts with them."""
        t, moved = self._tokens, np.flatnonzero(which)
        counts = (self._n_dk, self._n_wk, self._n_mk)
        accumulate_counts(t.doc[moved], t.feat[moved], t.mod[moved], self._z[moved], *counts, -1)
        self._z[moved] = category
        accumulate_counts(t.doc[moved], t.feat[moved], t.mod[moved], self._z[moved], *counts, 1)

    def replace_modality(self, m: int, X_m: np.ndarray) -> MLDA:
        """Replace modality ``m`` of the active documents by ``X_m`` (warm start).

        Used for Eq. 11's re-weighted words and for the top MLDA's inputs, which change a little
        every message-passing round. In each (document, feature) cell the first
        ``min(old, new)`` tokens keep their assignments; surplus old tokens leave the counts and
        extra new tokens are unassigned, to be initialised sequentially on the next sweep.
        """
        self._check_fitted()
        if not 0 <= m < len(self.dims_):
            raise InputError(f"modality index {m} out of range for {len(self.dims_)} modalities")
        dim = int(self.dims_[m])
        X_checked, n = check_histograms([X_m], [dim], allow_missing=False)
        if n != self.n_active_docs_:
            raise InputError(f"modality {m} data has {n} documents, expected {self.n_active_docs_}")
        weight = None if self.weights is None else self.weights[m]
        new_counts = scale_counts(X_checked[0], weight)
        a, t, d0 = self._first_active_token, self._tokens, self._first_active_doc
        idx = np.flatnonzero(t.mod[a:] == m) + a
        cell = (t.doc[idx].astype(np.int64) - d0) * dim + (t.feat[idx] - self.offsets_[m])
        order = np.argsort(cell, kind="stable")
        idx, cell = idx[order], cell[order]
        rank = np.arange(idx.size) - np.searchsorted(cell, cell)
        keep_mask = rank < new_counts.ravel()[cell]
        drop = idx[~keep_mask]
        accumulate_counts(
            t.doc[drop], t.feat[drop], t.mod[drop], self._z[drop],
            self._n_dk, self._n_wk, self._n_mk, -1,
        )  # fmt: skip
        kept_counts = np.bincount(cell[keep_mask], minlength=new_counts.size)
        extra = new_counts - kept_counts.reshape(new_counts.shape)
        counts: list[np.ndarray | None] = [None] * len(self.dims_)
        counts[m] = extra
        added = tokenize(counts, self.offsets_, d0)
        survivors = np.setdiff1d(np.arange(a, t.size), drop, assume_unique=True)
        doc = np.concatenate([t.doc[survivors], added.doc])
        mod = np.concatenate([t.mod[survivors], added.mod])
        feat = np.concatenate([t.feat[survivors], added.feat])
        z = np.concatenate([self._z[survivors], np.full(added.size, -1, dtype=np.int32)])
        order = np.argsort(doc.astype(np.int64) * len(self.dims_) + mod, kind="stable")
        self._set_active_tokens(Tokens(doc[order], feat[order], mod[order]), z[order])
        return self

    def _set_active_tokens(self, active: Tokens, z: np.ndarray) -> None:
        """The tokens from ``_first_active_token`` on become ``active``, assigned ``z``.

        The token arrays and ``_z`` are views of buffers that grow by doubling, so an online
        call and every :meth:`replace_modality` rewrite only the active tokens: the frozen ones
        before them stay in place instead of being copied at each call (a copy that grew with
        the documents learnt)."""
        a, t = self._first_active_token, self._tokens
        n = a + active.size
        buffers = getattr(self, "_buffers", None)
        if buffers is None or buffers[0].size < n:
            size = max(n, 2 * (0 if buffers is None else buffers[0].size))
            grown = tuple(np.empty(size, dtype=np.int32) for _ in range(4))
            for buffer, current in zip(grown, (t.doc, t.feat, t.mod, self._z), strict=True):
                buffer[:a] = current[:a]
            self._buffers = buffers = grown
        for buffer, part in zip(buffers, (active.doc, active.feat, active.mod, z), strict=True):
            buffer[a:n] = part
        self._tokens = Tokens(buffers[0][:n], buffers[1][:n], buffers[2][:n])
        self._z = buffers[3][:n]

    def _sweep(self, n_sweeps: int) -> None:
        """Run the kernel over the active tokens, recording the log joint after each sweep.

        That is ``log p(W, Z)``, under ``"auto"`` ``log p(W, Z | β)`` at the global weights β,
        which are redrawn before each sweep (:class:`WeakLimitPrior`), so that the first sweep
        after the documents are seated already uses weights that fit them. The density
        ``p(β)`` is left out: the weights of the empty categories are draws from
        ``Gamma(γ/K)``, often below 1e-30, and ``ln p(β)`` would rank chains by how small
        those happened to be.
        """
        self._sweep_chain(vars(self), n_sweeps, lambda: _kernel_seed(self._rng))

    def _sweep_chain(
        self, chain: dict[str, Any], n_sweeps: int, seed: Callable[[], np.ndarray]
    ) -> None:
        """``n_sweeps`` sweeps of the active tokens on the assignments and counts of ``chain``
        (this model's own, or a chain of :meth:`_fixed_chains`), each recorded in its
        ``log_likelihood_``; before each, the document prior's weights are redrawn (nothing to
        draw for a fixed K), then ``seed()`` gives the kernel's seed."""
        t, first, prior = self._tokens, int(self._first_active_doc), chain["_doc_prior"]
        n_dk, n_wk, n_mk = chain["_n_dk"], chain["_n_wk"], chain["_n_mk"]
        prior.start_call(n_dk, first)
        for _ in range(n_sweeps):
            prior.resample(n_dk, first, self._rng)
            gibbs_sweeps(
                t.doc, t.feat, t.mod, chain["_z"], self._first_active_token, t.size,
                n_dk, n_wk, n_mk, self.dims_, self.beta_, prior.alpha,
                self._prior, first, 1, True, prior.sparse, seed(), 1, _NO_ACC,
            )  # fmt: skip
            chain["log_likelihood_"].append(
                log_joint(
                    n_dk,
                    n_wk,
                    self.offsets_,
                    self.beta_,
                    prior.alpha,
                    prior.alpha_sum,
                    first,
                    prior.frozen_terms(),
                )  # fmt: skip
            )

    def _check_fitted(self) -> None:
        if not hasattr(self, "_tokens"):
            raise NotFittedError("this MLDA is not fitted yet; call fit first")

    # ------------------------------------------------------------------ learnt state
    @property
    def n_docs_(self) -> int:
        """Number of documents seen."""
        self._check_fitted()
        return int(self._n_dk.shape[0])

    @property
    def n_active_docs_(self) -> int:
        """Documents of the latest learning call (the ones still being sampled)."""
        return self.n_docs_ - self._first_active_doc

    @property
    def n_categories_in_use_(self) -> int:
        """The categories in use: those that hold the most tokens of at least one document
        learnt (its category, the argmax of θ_j). A category can hold a few tokens of
        documents that are another's; :attr:`n_categories_holding_tokens_` counts those too."""
        self._check_fitted()
        return int(np.unique(self.theta_.argmax(axis=1)).size)

    @property
    def n_categories_holding_tokens_(self) -> int:
        """The categories that hold at least one token (at most ``n_slots``)."""
        self._check_fitted()
        return int(np.count_nonzero(self._n_mk.sum(axis=0)))

    @property
    def global_weights_(self) -> np.ndarray:
        """β, the weight of each category in the corpus: ``"auto"``'s learnt global weights
        (:class:`WeakLimitPrior`), ``1/K`` each for a fixed K."""
        self._check_fitted()
        return self._doc_prior.alpha / self._doc_prior.alpha_sum

    def summary(self) -> str:
        """One line: the categories in use out of those held, the modalities, the documents."""
        self._check_fitted()
        held = f"of at most {self.n_slots} (auto)" if self.auto else f"of {self.n_slots}"
        return (
            f"MLDA: {self.n_categories_in_use_} categories in use {held} "
            f"({self.n_categories_holding_tokens_} hold tokens), {len(self.dims_)} modalities, "
            f"{self.n_docs_} documents"
        )

    @property
    def theta_(self) -> np.ndarray:
        """``θ_jk = (N_jk + α_k) / (N_j + Σ_k α_k)`` for every document seen (``α_k = α`` for a
        fixed K, ``α₀ β_k`` under ``"auto"``)."""
        self._check_fitted()
        return self._theta(self._n_dk)

    @property
    def active_theta_(self) -> np.ndarray:
        """``θ`` of the documents of the latest learning call (Eq. 8's ``ẑ^C``)."""
        self._check_fitted()
        return self._theta(self._n_dk[self._first_active_doc :])

    def posterior(self, latest: bool = False) -> np.ndarray:
        """``θ`` of every document learnt, or of the latest learning call's only."""
        return self.active_theta_ if latest else self.theta_

    def _theta(self, n_dk: np.ndarray) -> np.ndarray:
        n = n_dk.astype(np.float64) + self._doc_prior.alpha
        return n / n.sum(axis=1, keepdims=True)

    @property
    def phi_(self) -> list[np.ndarray]:
        """``φ_mkw = (N_mkw + β_m) / (N_mk + W_m β_m)``, one ``(K, dim_m)`` array per modality."""
        return [
            (c + b) / (c.sum(axis=1, keepdims=True) + c.shape[1] * b)
            for c, b in zip(self.feature_counts_, self.beta_, strict=True)
        ]

    @property
    def feature_counts_(self) -> list[np.ndarray]:
        """``N_mkw``, one ``(K, dim_m)`` integer array per modality (for P3C, §3.4.1)."""
        self._check_fitted()
        return [self.modality_counts(m) for m in range(len(self.dims_))]

    def modality_counts(self, m: int) -> np.ndarray:
        """``N_mkw`` of modality ``m`` alone, ``(K, dim_m)``."""
        self._check_fitted()
        return self._n_wk[self.offsets_[m] : self.offsets_[m + 1]].T.astype(np.int64)

    def assignments_(self) -> tuple[Tokens, np.ndarray]:
        """The token arrays and their category assignments (copies)."""
        self._check_fitted()
        t = self._tokens
        return Tokens(t.doc.copy(), t.feat.copy(), t.mod.copy()), self._z.copy()

    # ------------------------------------------------------------------ recognition
    def transform(
        self,
        X: Sequence[np.ndarray | None],
        prior: np.ndarray | None = None,
        n_iter: int | None = None,
    ) -> np.ndarray:
        """``P(z | observed modalities)`` for new documents (Appendix B), shape ``(n, K)``.

        The topic–feature counts are frozen; tokens of the observed modalities (``None`` marks a
        missing one) start from a sequential initialisation and are resampled ``n_iter`` sweeps
        (``n_recognition_iter`` by default). The estimate averages ``θ`` over the second half of
        the sweeps, which lowers its variance at no extra cost; a document with no observed
        token gets the prior.
        """
        self._check_fitted()
        X_checked, n = check_histograms(X, self.dims_, allow_missing=True)
        if n is None:
            if prior is None:
                raise InputError("every modality is missing and no prior message is given")
            n = np.shape(prior)[0]
        prior_arr = self._check_prior(prior, n)
        sweeps = self.n_recognition_iter if n_iter is None else n_iter
        if sweeps < 1:
            raise InputError(f"n_iter must be >= 1, got {sweeps}")
        t = tokenize(self._counts(X_checked), self.offsets_, 0)
        z = np.full(t.size, -1, dtype=np.int32)
        n_dk = np.zeros((n, self.n_slots), dtype=np.int32)
        keep_from = sweeps // 2
        acc = np.zeros((n, self.n_slots))
        alpha = self._doc_prior.alpha
        gibbs_sweeps(
            t.doc, t.feat, t.mod, z, 0, t.size, n_dk, self._n_wk, self._n_mk,
            self.dims_, self.beta_, alpha, prior_arr, 0, sweeps, False, self._doc_prior.sparse,
            _kernel_seed(self._rng), keep_from, acc,
        )  # fmt: skip
        theta = acc / (sweeps - keep_from) + alpha
        theta /= theta.sum(axis=1, keepdims=True)
        empty = n_dk.sum(axis=1) == 0
        theta[empty] = prior_arr[empty]
        return theta

    def predict_modality(self, m: int, posterior: np.ndarray) -> np.ndarray:
        """``P(w^m = v | ·) = Σ_k φ_mkv posterior_k`` (Appendix B step 5), shape ``(n, dim_m)``.

        ``posterior`` is ``(n, K)`` (or ``(K,)``), e.g. from :meth:`transform` or a message.
        """
        self._check_fitted()
        if not 0 <= m < len(self.dims_):
            raise InputError(f"modality index {m} out of range for {len(self.dims_)} modalities")
        posterior = np.asarray(posterior, dtype=np.float64)
        if posterior.shape[-1] != self.n_slots:
            raise InputError(
                f"posterior has {posterior.shape[-1]} categories, the model {self.n_slots}"
            )
        return posterior @ self.phi_[m]

    # ------------------------------------------------------------------ persistence
    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        self._check_fitted()
        weights = self.weights
        if weights is not None:  # a modality without a weight (None) keeps its raw counts
            weights = [None if w is None else float(w) for w in weights]
        meta = {
            "params": {
                "n_categories": AUTO if self.auto else int(self.n_categories),
                "max_categories": int(self.max_categories),
                "gamma": float(self.gamma),
                "seat_on": None if self.seat_on is None else [int(m) for m in self.seat_on],
                "seat_sweeps": int(self.seat_sweeps),
                "split_merge": bool(self.split_merge),
                "weights": weights,
                "alpha": float(self.alpha),
                "beta": self.beta_.tolist(),
                "n_iter": int(self.n_iter),
                "n_recognition_iter": int(self.n_recognition_iter),
                "n_init": int(self.n_init),
            },
            "dims": self.dims_.tolist(),
            "n_docs": self.n_docs_,
            "first_active_doc": int(self._first_active_doc),
            "first_active_token": int(self._first_active_token),
            "log_likelihood": [float(v) for v in self.log_likelihood_],
            "rng": generator_state(self._rng),
        }
        prior_meta, prior_arrays = self._doc_prior.state()
        meta["document_prior"] = prior_meta
        t = self._tokens
        arrays = {"doc": t.doc, "feat": t.feat, "mod": t.mod, "z": self._z, "prior": self._prior}
        return meta, arrays | prior_arrays

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory (``model.json`` + ``arrays.npz``), atomically."""
        meta, arrays = self._state()
        save_directory(path, _KIND, meta, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> MLDA:
        """Load a model saved by :meth:`save`; corrupt or foreign directories raise ValueError."""
        meta, arrays = load_directory(path, _KIND)
        try:
            return cls._from_state(meta, arrays)
        except (KeyError, TypeError, IndexError, ValueError) as exc:
            raise ModelFileError(f"{path}: corrupt MLDA model ({exc})") from exc

    @classmethod
    def _from_state(cls, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> MLDA:
        params = meta["params"]
        model = cls(**params)
        model.beta_ = np.asarray(params["beta"], dtype=np.float64)
        model._set_dims(meta["dims"])
        model._rng = generator_from_state(meta["rng"])
        tokens = Tokens(
            arrays["doc"].astype(np.int32),
            arrays["feat"].astype(np.int32),
            arrays["mod"].astype(np.int32),
        )
        z = arrays["z"].astype(np.int32)
        model._check_params(len(model.dims_))
        n_docs, k = int(meta["n_docs"]), model.n_slots
        if z.shape != tokens.doc.shape or tokens.feat.shape != tokens.doc.shape:
            raise InputError("token arrays disagree in length")
        if tokens.size and (
            tokens.doc.min() < 0
            or tokens.doc.max() >= n_docs
            or tokens.feat.min() < 0
            or tokens.feat.max() >= model.offsets_[-1]
            or z.min() < -1
            or z.max() >= k
            or tokens.mod.min() < 0
            or tokens.mod.max() >= len(model.dims_)
        ):
            # Negative indices would silently wrap around in the numba kernels.
            raise InputError("token arrays out of range")
        model._tokens, model._z = tokens, z
        model._recount(n_docs)
        model._first_active_doc = int(meta["first_active_doc"])
        model._first_active_token = int(meta["first_active_token"])
        model._prior = np.asarray(arrays["prior"], dtype=np.float64)
        model._doc_prior = model._new_document_prior()
        model._doc_prior.load_state(meta.get("document_prior", {}), arrays)
        model.log_likelihood_ = [float(v) for v in meta["log_likelihood"]]
        return model
