"""Bayesian HMM of Goldwater & Griffiths (2007), bigram version (paper §3.4.2).

Model. A sentence is BOS w_1 … w_L EOS. Hidden states s_l ∈ {1..S} are parts of speech; state 0
is BOS and state S + 1 is EOS, both fixed. Every state i ∈ {BOS, 1..S} has a successor
distribution π_i ~ Dir(γ) over the T = S + 1 outcomes {1..S, EOS}; every hidden state s has an
emission distribution ψ_s ~ Dir(δ) over the V words. π and ψ are integrated out: the sampler
works on the states alone (collapsed Gibbs, Eq. A-11 *with* the repeated-state corrections that
the author's code omits), and the reported estimates are the posterior means

- transitions ``P(j | i) = (N_ij + γ) / (N_i· + Tγ)``,
- emissions (Eq. A-10) ``P(w | s) = (N_sw + δ) / (N_s + Vδ)``.

Sampler. Each sweep is one pass of the token-level Gibbs update A-11, then ``n_type_moves``
Metropolis–Hastings proposals per word type that swap two states on all tokens of the type
(:func:`~cogarch.language._bhmm_kernels.type_moves`). Both leave the same posterior invariant;
the second lets the chain leave the P3C initialisation when P3C put a whole particle into a
concept state, which single-token moves cannot undo (measured on the test grammar, five seeds:
many-to-one accuracy 0.41–0.66 without, 0.95–1.0 with). ``n_type_moves=0`` is the plain Gibbs
sampler.

Concept states. States 1..C (C = 3: object, motion, reward) are linked to the concepts
(paper §3.4.2, "Three of the states are linked to the concepts"). The word → concept
scores of P3C (§3.4.1) are used "as an initial value": a word with positive scores starts in
the state of a concept drawn with probability proportional to its scores, every other word in a
uniformly random state. The states are exchangeable in the model, so the sampler may move a
concept's words to another state; :meth:`BHMM.link_concepts` then relabels the states so that
state c + 1 is the one that carries the most information about concept c, and links further
states to the concept they are informative about (a concept's words may need several states,
e.g. when they are followed by different particles). ``state_concepts_`` records the links.

Which sample. After every sweep the collapsed joint ``log P(w, s)`` is recorded
(``log_likelihood_``); the model keeps the sample with the highest joint — the author's code
keeps its highest-likelihood sample too — i.e. the best posterior mode found, not the last
sample (a single Gibbs sample of a mixing chain would be noisier). The next update starts from
the kept sample.

Online learning (§4 of the paper: the latent variables inferred from the data of earlier
episodes are fixed, Gibbs sampling is applied to the new data). :meth:`BHMM.partial_fit` adds
new sentences to a fitted model: the earlier sentences keep their states and their counts, the
new sentences' states are initialised from the counts (a word never heard before from P3C), and
each sweep samples the new sentences plus ``n_rejuvenate`` earlier sentences drawn at random
for that sweep (rejuvenation, so that states given while the concepts were still poor can still
change), always with the counts of every sentence. :meth:`BHMM.resample` continues the same
update warm (a later message-passing round of Algorithm 1). An update thus costs ``n_iter`` ×
(new + rejuvenated tokens) whatever the number of earlier sentences; a first
:meth:`~BHMM.partial_fit` is :meth:`~BHMM.fit`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from cogarch.agent_config import LanguageConfig, section_keywords
from cogarch.errors import ConfigError, InputError, ModelFileError, NotFittedError
from cogarch.language._bhmm_kernels import count, gibbs_sweep, initialise, type_moves
from cogarch.numerics import gammaln
from cogarch.persistence import (
    as_generator,
    generator_from_state,
    generator_state,
    load_directory,
    save_directory,
)

__all__ = ["BHMM", "BOS", "FUNCTION_STATE"]

#: Index of the sentence-begin state; the sentence-end state is ``n_states + 1``.
BOS = 0
#: The concept index of a state linked to no concept (``BHMM.state_concepts_``).
FUNCTION_STATE = -1
_KIND = "BHMM"


def flatten(
    sequences: Sequence[Sequence[int]], n_words: int, allow_empty: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Word-id sentences → flat ``(words, offsets)`` arrays; :class:`InputError` for bad input."""
    if isinstance(sequences, np.ndarray | str) or not isinstance(sequences, Sequence):
        raise InputError("sequences must be a list of word-id sequences")
    if len(sequences) == 0:
        if allow_empty:
            return np.zeros(0, dtype=np.int64), np.zeros(1, dtype=np.int64)
        raise InputError("no sentences to learn from")
    rows = []
    for j, sentence in enumerate(sequences):
        row = np.asarray(sentence)
        if row.ndim != 1 or row.size == 0:
            raise InputError(f"sentence {j} must be a non-empty 1-D sequence of word ids")
        if not np.issubdtype(row.dtype, np.integer):
            raise InputError(f"sentence {j} must hold integer word ids, got dtype {row.dtype}")
        if row.min() < 0 or row.max() >= n_words:
            raise InputError(f"sentence {j} has word ids outside 0..{n_words - 1}")
        rows.append(row.astype(np.int64))
    offsets = np.concatenate([[0], np.cumsum([r.size for r in rows])]).astype(np.int64)
    return np.concatenate(rows), offsets


def _tokens(offsets: np.ndarray, sentences: np.ndarray) -> np.ndarray:
    """The token indices of ``sentences``, sentence by sentence."""
    starts = offsets[sentences]
    lengths = offsets[sentences + 1] - starts
    ends = np.cumsum(lengths)
    return np.arange(ends[-1] if ends.size else 0) + np.repeat(starts - (ends - lengths), lengths)


def _boundaries(offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(is_first, is_last)``: which tokens begin and which end their sentence."""
    is_first = np.zeros(offsets[-1] - offsets[0], dtype=np.bool_)
    is_first[offsets[:-1] - offsets[0]] = True
    is_last = np.zeros_like(is_first)
    is_last[offsets[1:] - offsets[0] - 1] = True
    return is_first, is_last


class BHMM:
    """Bigram Bayesian HMM with concept-linked states (paper §3.4.2), learnt online.

    The defaults are :class:`~cogarch.agent_config.LanguageConfig`'s (:meth:`from_config`).

    Parameters (keyword-only)
    -------------------------
    n_states:
        S, the number of hidden states (24 in the paper), not counting BOS and EOS.
    gamma:
        γ, the symmetric Dirichlet parameter of every successor distribution. ``None`` takes the
        author's 0.1 / (S + 2).
    delta:
        δ, the symmetric Dirichlet parameter (per word) of every emission distribution (A-10).
    n_iter:
        Sweeps per :meth:`fit`, :meth:`partial_fit` and :meth:`resample` (100: "each module was
        updated 100 times").
    n_type_moves:
        Word-type swap proposals per word and sweep (0: token-level Gibbs only).
    n_rejuvenate:
        Earlier sentences resampled in each sweep of an online update, drawn anew (uniformly,
        without replacement) every sweep. The default, 50, is one episode of the paper's
        protocol (50 steps, at most one utterance each): a sweep then costs at most about twice
        the new sentences' tokens, while over the 5 rounds × 100 sweeps of an episode every
        earlier sentence is still resampled 500 · 50 / n_earlier times on average (5 times per
        episode after 100 episodes), so the states given while the concepts were poor (P3C of
        the first episodes) keep being revised. 0 is the strict online rule of §4: earlier
        states never change.
    concepts:
        Names of the concepts linked to states 1, 2, … (object, motion, reward).
    random_state:
        Seed or generator; the same seed gives identical results. :meth:`fit` starts from it,
        the online updates continue the stream of the last :meth:`fit`.
    """

    def __init__(
        self,
        *,
        n_states: int = LanguageConfig.n_states,
        gamma: float | None = LanguageConfig.gamma,
        delta: float = LanguageConfig.delta,
        n_iter: int = LanguageConfig.n_iter,
        n_type_moves: int = LanguageConfig.n_type_moves,
        n_rejuvenate: int = LanguageConfig.n_rejuvenate,
        concepts: Sequence[str] = (),
        random_state: int | np.random.Generator | None = None,
    ) -> None:
        self.n_states = n_states
        self.gamma = gamma
        self.delta = delta
        self.n_iter = n_iter
        self.n_type_moves = n_type_moves
        self.n_rejuvenate = n_rejuvenate
        self.concepts = concepts
        self.random_state = random_state

    @classmethod
    def from_config(
        cls,
        config: LanguageConfig,
        concepts: Sequence[str],
        random_state: int | np.random.Generator | None = None,
    ) -> BHMM:
        """The BHMM of a language configuration, its states linked to ``concepts``."""
        return cls(concepts=concepts, random_state=random_state, **section_keywords(cls, config))

    # ------------------------------------------------------------------ parameters
    @property
    def gamma_(self) -> float:
        """The γ in use (the author's 0.1 / (S + 2) when ``gamma`` is ``None``)."""
        return 0.1 / (self.n_states + 2) if self.gamma is None else float(self.gamma)

    @property
    def eos(self) -> int:
        """Index of the sentence-end state."""
        return int(self.n_states) + 1

    @property
    def concept_states(self) -> dict[str, int]:
        """The designated state of each concept, in order from 1 (the paper's object, motion and
        reward concepts: states 1, 2 and 3)."""
        return {name: i + 1 for i, name in enumerate(self.concepts)}

    @property
    def is_fitted(self) -> bool:
        """Whether the model holds a sample (after :meth:`fit` or a first :meth:`partial_fit`)."""
        return hasattr(self, "state_concepts_")

    @property
    def n_sentences_(self) -> int:
        """Number of sentences learnt."""
        self._check_fitted()
        return len(self._offsets) - 1

    @property
    def n_new_(self) -> int:
        """Number of sentences of the latest update (sampled in every sweep of it)."""
        self._check_fitted()
        return self.n_sentences_ - self._first_new

    @property
    def state_sequences_(self) -> list[np.ndarray]:
        """The kept state sequence of every sentence learnt (copies)."""
        self._check_fitted()
        return np.split(self._states.copy(), self._offsets[1:-1])

    def states_of(self, concept: str) -> np.ndarray:
        """Every state linked to ``concept`` (its designated state first)."""
        self._check_fitted()
        if concept not in self.concepts:
            raise InputError(f"unknown concept {concept!r}; expected one of {list(self.concepts)}")
        return np.flatnonzero(self.state_concepts_ == list(self.concepts).index(concept))

    def _check_params(self) -> None:
        if int(self.n_states) != self.n_states or self.n_states < 1:
            raise ConfigError(f"n_states must be an integer >= 1, got {self.n_states!r}")
        if len(set(self.concepts)) != len(self.concepts) or len(self.concepts) > self.n_states:
            raise ConfigError(
                f"concepts must be distinct and at most n_states={self.n_states}, "
                f"got {list(self.concepts)}"
            )
        if not self.gamma_ > 0 or not self.delta > 0:
            raise ConfigError(f"gamma and delta must be > 0, got {self.gamma!r}, {self.delta!r}")
        for name in ("n_iter", "n_type_moves", "n_rejuvenate"):
            value, least = getattr(self, name), 1 if name == "n_iter" else 0
            if int(value) != value or value < least:
                raise ConfigError(f"{name} must be an integer >= {least}, got {value!r}")

    # ------------------------------------------------------------------ learning
    def fit(
        self,
        sequences: Sequence[Sequence[int]],
        n_words: int | None = None,
        concept_scores: np.ndarray | None = None,
    ) -> BHMM:
        """Learn the states of ``sequences`` (word-id sentences) from scratch by Gibbs (A-11).

        ``n_words`` is the vocabulary size V (default: largest id + 1). ``concept_scores`` is
        the P3C initialisation (§3.4.1, :func:`~cogarch.language.coupling.concept_scores`): a
        ``(V, len(concepts))`` non-negative array, zero where a word is not linked to a concept.
        Only the designated states are linked to the concepts until :meth:`link_concepts`.
        """
        self._check_params()
        if n_words is None:
            n_words = 1 + max((int(np.max(s)) for s in sequences if len(s)), default=-1)
        words, offsets = flatten(sequences, n_words)
        scores = self._check_scores(concept_scores, n_words)
        rng = as_generator(self.random_state)
        states = self._p3c_states(words, scores, rng)
        uniform_state = rng.integers(1, self.n_states + 1, size=words.size)
        states = np.where(states > 0, states, uniform_state)
        self._rng = rng
        self.n_words_ = int(n_words)
        self._set_chain(words, offsets, states, first_new=0)
        self.state_concepts_ = np.full(self.n_states + 2, FUNCTION_STATE)
        self.state_concepts_[1 : len(self.concepts) + 1] = np.arange(len(self.concepts))
        self._sweep(self.n_iter)
        return self

    def partial_fit(
        self,
        new_sequences: Sequence[Sequence[int]],
        n_words: int | None = None,
        concept_scores: np.ndarray | None = None,
    ) -> BHMM:
        """Online update (§4): learn ``new_sequences``, the earlier sentences' states stay.

        The new sentences' states are drawn in order from their conditionals given the counts
        of every sentence so far (:func:`~cogarch.language._bhmm_kernels.initialise`), except
        that a word no earlier sentence holds starts in a concept state as P3C says, like in
        :meth:`fit`; then ``n_iter`` sweeps (Gibbs and type moves) sample the new sentences and
        ``n_rejuvenate`` earlier ones drawn at random per sweep, with the counts of all. An
        empty ``new_sequences`` only rejuvenates. On an unfitted model this is :meth:`fit`.
        """
        if not self.is_fitted:
            return self.fit(new_sequences, n_words, concept_scores)
        self._check_params()
        if n_words is not None and n_words != self.n_words_:
            raise InputError(f"n_words={n_words} but the model was learnt with {self.n_words_}")
        words, offsets = flatten(new_sequences, self.n_words_, allow_empty=True)
        scores = self._check_scores(concept_scores, self.n_words_)
        heard = self._chain[2].sum(axis=0) > 0
        states = self._p3c_states(words, np.where(heard[:, None], 0.0, scores), self._rng)
        n_old, n_old_tokens = self.n_sentences_, self._words.size
        self._words = np.concatenate([self._words, words])
        self._offsets = np.concatenate([self._offsets, n_old_tokens + offsets[1:]])
        self._states = np.concatenate([self._states, states])
        if words.size:
            is_first, is_last = _boundaries(offsets)
            self._is_first = np.concatenate([self._is_first, is_first])
            self._is_last = np.concatenate([self._is_last, is_last])
        self._first_new = n_old
        new = np.arange(n_old, self.n_sentences_)
        initialise(
            self._words, self._offsets, new, self._states, *self._chain,
            self.gamma_, float(self.delta), self._rng.random(words.size),
        )  # fmt: skip
        self._sweep(self.n_iter)
        return self

    def resample(self, n_iter: int | None = None) -> BHMM:
        """Continue the latest update warm: ``n_iter`` more sweeps (default ``self.n_iter``).

        A later message-passing round of Algorithm 1: the same sentences are sampled as in the
        latest :meth:`fit` or :meth:`partial_fit` (with new rejuvenated ones), from the kept
        sample.
        """
        self._check_fitted()
        n_iter = self.n_iter if n_iter is None else n_iter
        if int(n_iter) != n_iter or n_iter < 1:
            raise InputError(f"n_iter must be an integer >= 1, got {n_iter!r}")
        self._sweep(int(n_iter))
        return self

    def _sweep(self, n_iter: int) -> None:
        """``n_iter`` sweeps over the new sentences plus rejuvenated earlier ones; keep the best.

        ``tokens_swept_`` counts the positions the Gibbs sweeps sampled (the cost of the update).
        """
        words, offsets, states, chain = self._words, self._offsets, self._states, self._chain
        rng, n_words = self._rng, self.n_words_
        gamma, delta = self.gamma_, float(self.delta)
        new = np.arange(self._first_new, self.n_sentences_)
        n_rejuvenate = min(int(self.n_rejuvenate), self._first_new)
        best_states, best_chain = states.copy(), tuple(c.copy() for c in chain)
        best_joint, self.best_sweep_, self.tokens_swept_ = -np.inf, 0, 0
        self.log_likelihood_: list[float] = []
        sentences, tokens, by_word = new, _tokens(offsets, new), None
        for sweep in range(n_iter):
            if n_rejuvenate:
                earlier = rng.choice(self._first_new, n_rejuvenate, replace=False, shuffle=False)
                sentences = np.concatenate([np.sort(earlier), new])
                tokens, by_word = _tokens(offsets, sentences), None
            gibbs_sweep(words, offsets, sentences, states, *chain, gamma, delta,
                        rng.random(tokens.size))  # fmt: skip
            self.tokens_swept_ += tokens.size
            if self.n_type_moves:
                if by_word is None:
                    positions = tokens[np.argsort(words[tokens], kind="stable")]
                    by_word = positions, np.searchsorted(words[positions], np.arange(n_words + 1))
                type_moves(
                    words, self._is_first, self._is_last, *by_word, states, *chain, gamma, delta,
                    rng.random((n_words, self.n_type_moves, 3)),
                )  # fmt: skip
            self.log_likelihood_.append(self._log_joint(chain[0], chain[2]))
            if self.log_likelihood_[-1] > best_joint:
                best_joint, self.best_sweep_ = self.log_likelihood_[-1], sweep
                np.copyto(best_states, states)
                for kept, current in zip(best_chain, chain, strict=True):
                    np.copyto(kept, current)
        np.copyto(states, best_states)
        for current, kept in zip(chain, best_chain, strict=True):
            np.copyto(current, kept)
        self._publish()

    def link_concepts(
        self, information: np.ndarray, threshold: float = LanguageConfig.link_threshold
    ) -> BHMM:
        """Relabel and link the states to the concepts by the information their words carry.

        ``information[v, c] ∈ [0, 1]`` says how much word v tells about the category of concept
        c, as a fraction of the most a word can tell
        (:func:`~cogarch.language.coupling.word_information`). A state's information about c is
        the mean over its tokens, ``ρ_c(s) = Σ_v N_sv information[v, c] / N_s``.

        1. The designated state of each concept (state c + 1) becomes the state whose tokens
           carry the most information about it in total, ``Σ_v N_sv information[v, c]``, one
           state per concept (Hungarian method), among the states that no other concept
           claims: a state claims ``argmax_c ρ_c(s)`` when that is ≥ ``threshold`` (the rule of
           step 2), and may only be designated to that concept. The states are relabelled
           accordingly, which does not change the joint (the states are exchangeable).
        2. Every other state is linked to ``argmax_c ρ_c(s)`` if that is ≥ ``threshold``, and is
           a function-word state otherwise.

        Without the claim in step 1, a concept whose words say little yet (one whose sensor
        carries no information, before its words are weighted) is designated whichever state
        carries the most information about its still arbitrary categories, which may be a
        second state of another concept's words (a concept's nouns spread over two states):
        that concept then loses half its words, and the first keeps learning from words that
        are not its own (docs/small_data.md).
        """
        self._check_fitted()
        shape = (self.n_words_, len(self.concepts))
        info = np.asarray(information, dtype=np.float64)
        if info.shape != shape:
            raise InputError(f"information has shape {info.shape}, expected {shape}")
        if not np.all((info >= 0) & (info <= 1)):
            raise InputError("information must lie in [0, 1]")
        if not 0 <= threshold <= 1:
            raise InputError(f"threshold must lie in [0, 1], got {threshold!r}")
        hidden = slice(1, self.n_states + 1)
        mass = self.emission_counts_[hidden] @ info  # (S, C): information carried by a state
        n_tokens = self.emission_counts_[hidden].sum(axis=1, keepdims=True)
        rho = np.divide(mass, n_tokens, out=np.zeros_like(mass), where=n_tokens > 0)
        claims = np.where(rho.max(axis=1) >= threshold, rho.argmax(axis=1), FUNCTION_STATE)
        concepts = np.arange(len(self.concepts))
        other = (claims[:, None] != FUNCTION_STATE) & (claims[:, None] != concepts[None, :])
        # a state claimed by another concept ranks below every unclaimed one
        score = np.where(other, mass - mass.max() - 1.0, mass)
        from scipy.optimize import linear_sum_assignment  # a heavy import: here, when used

        _, chosen = linear_sum_assignment(score.T, maximize=True)
        rest = np.setdiff1d(np.arange(self.n_states), chosen)
        order = np.concatenate([[BOS], 1 + chosen, 1 + rest, [self.eos]])
        self._states = np.argsort(order)[self._states]  # new label of old state order[i] is i
        n_trans, n_out, n_emit, n_state = self._chain
        self._chain = (n_trans[np.ix_(order, order)], n_out[order], n_emit[order], n_state[order])
        self._publish()
        linked = claims[order[hidden] - 1]
        linked[: len(self.concepts)] = concepts
        self.state_concepts_ = np.concatenate([[FUNCTION_STATE], linked, [FUNCTION_STATE]])
        return self

    def _check_scores(self, scores: np.ndarray | None, n_words: int) -> np.ndarray:
        shape = (n_words, len(self.concepts))
        if scores is None:
            return np.zeros(shape)
        arr = np.asarray(scores, dtype=np.float64)
        if arr.shape != shape:
            raise InputError(f"concept_scores has shape {arr.shape}, expected {shape}")
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise InputError("concept_scores must be finite and non-negative")
        return arr

    def _p3c_states(
        self, words: np.ndarray, scores: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:
        """P3C initialisation (§3.4.2): a word with scores → a concept state ∝ score, else 0."""
        cumulative = np.cumsum(scores[words], axis=1)
        total = cumulative[:, -1]
        drawn = rng.random(words.size) * total
        concept_state = 1 + np.minimum(
            (cumulative <= drawn[:, None]).sum(axis=1), len(self.concepts) - 1
        )
        return np.where(total > 0, concept_state, 0).astype(np.int64)

    def _log_joint(self, n_trans: np.ndarray, n_emit: np.ndarray) -> float:
        """Collapsed joint ``log P(w, s)`` (Dirichlet–multinomial, §3.4.2's model)."""
        s, gamma, delta = self.n_states, self.gamma_, float(self.delta)
        trans = n_trans[: s + 1, 1:]  # sources BOS, 1..S; outcomes 1..S, EOS
        emit = n_emit[1 : s + 1]
        t_gamma, v_delta = trans.shape[1] * gamma, emit.shape[1] * delta
        return float(
            np.sum(gammaln(t_gamma) - gammaln(trans.sum(axis=1) + t_gamma))
            + np.sum(gammaln(trans + gamma) - gammaln(gamma))
            + np.sum(gammaln(v_delta) - gammaln(emit.sum(axis=1) + v_delta))
            + np.sum(gammaln(emit + delta) - gammaln(delta))
        )

    def _set_chain(
        self, words: np.ndarray, offsets: np.ndarray, states: np.ndarray, first_new: int
    ) -> None:
        """Start the sampler on a state assignment: the sentences from ``first_new`` are new."""
        self._words, self._offsets, self._states = words, offsets, states
        self._is_first, self._is_last = _boundaries(offsets)
        self._chain = count(words, offsets, states, self.n_states, self.n_words_)
        self._first_new = first_new

    def _publish(self) -> None:
        """Copy the counts of the kept sample out and compute the estimates from them."""
        s, gamma, delta = self.n_states, self.gamma_, float(self.delta)
        n_trans, _, n_emit, _ = self._chain
        self.transition_counts_ = n_trans.copy()
        self.emission_counts_ = n_emit.copy()
        self.transition_ = np.zeros(n_trans.shape)
        trans = n_trans[: s + 1, 1:] + gamma
        self.transition_[: s + 1, 1:] = trans / trans.sum(axis=1, keepdims=True)
        self.emission_ = np.zeros(n_emit.shape)
        emit = n_emit[1 : s + 1] + delta
        self.emission_[1 : s + 1] = emit / emit.sum(axis=1, keepdims=True)

    def _check_fitted(self) -> None:
        if not self.is_fitted:
            raise NotFittedError("this BHMM is not fitted yet; call fit first")

    # ------------------------------------------------------------------ persistence
    def get_params(self) -> dict[str, Any]:
        """The constructor parameters, JSON-able (a generator ``random_state`` becomes None)."""
        seed = self.random_state if isinstance(self.random_state, int | np.integer) else None
        return {
            "n_states": int(self.n_states),
            "gamma": None if self.gamma is None else float(self.gamma),
            "delta": float(self.delta),
            "n_iter": int(self.n_iter),
            "n_type_moves": int(self.n_type_moves),
            "n_rejuvenate": int(self.n_rejuvenate),
            "concepts": list(self.concepts),
            "random_state": None if seed is None else int(seed),
        }

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory (``model.json`` + ``arrays.npz``), atomically.

        A generator ``random_state`` is saved as its state (``"rng"``), and so is the stream the
        online updates draw from (``"chain_rng"``, when it is not that generator), so that a
        loaded model's next :meth:`fit`, :meth:`partial_fit` or :meth:`resample` draws the same
        numbers as the original's would (a resumed experiment must end like an uninterrupted
        one). Which sentences the latest update sampled is saved too.
        """
        self._check_fitted()
        rng = self.random_state
        meta: dict[str, Any] = {
            "params": self.get_params(),
            "rng": generator_state(rng) if isinstance(rng, np.random.Generator) else None,
            "chain_rng": None if self._rng is rng else generator_state(self._rng),
            "n_words": self.n_words_,
            "first_new": int(self._first_new),
            "best_sweep": int(self.best_sweep_),
            "tokens_swept": int(self.tokens_swept_),
            "log_likelihood": [float(v) for v in self.log_likelihood_],
        }
        arrays = {
            "words": self._words,
            "offsets": self._offsets,
            "states": self._states,
            "state_concepts": self.state_concepts_,
        }
        save_directory(path, _KIND, meta, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> BHMM:
        """Load a model saved by :meth:`save`; a corrupt or foreign model raises an error."""
        meta, arrays = load_directory(path, _KIND)
        try:
            model = cls(**meta["params"])
            if meta.get("rng") is not None:  # absent in models saved before it was recorded
                model.random_state = generator_from_state(meta["rng"])
            chain_rng = meta.get("chain_rng")
            model._rng = (
                as_generator(model.random_state)
                if chain_rng is None
                else generator_from_state(chain_rng)
            )
            model._check_params()
            n_all, n_words = model.n_states + 2, int(meta["n_words"])
            words, offsets = arrays["words"].astype(np.int64), arrays["offsets"].astype(np.int64)
            states = arrays["states"].astype(np.int64)
            lengths = np.diff(offsets)
            if offsets[0] != 0 or offsets[-1] != words.size or np.any(lengths < 1):
                raise ValueError("sentence offsets do not match the words")
            if states.shape != words.shape or words.min() < 0 or words.max() >= n_words:
                raise ValueError("words or states do not match n_words")
            if states.min() < 1 or states.max() > model.n_states:
                raise ValueError("states out of range")
            state_concepts = arrays["state_concepts"].astype(np.int64)
            if state_concepts.shape != (n_all,) or not np.all(
                (state_concepts >= FUNCTION_STATE) & (state_concepts < len(model.concepts))
            ):
                raise ValueError("state_concepts do not match n_states and concepts")
            first_new = int(meta.get("first_new", 0))
            if not 0 <= first_new < len(offsets):
                raise ValueError(f"first_new={first_new} outside the {len(lengths)} sentences")
            model.n_words_ = n_words
            model.best_sweep_ = int(meta["best_sweep"])
            model.tokens_swept_ = int(meta.get("tokens_swept", 0))
            model.log_likelihood_ = [float(v) for v in meta["log_likelihood"]]
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise ModelFileError(f"{path}: corrupt BHMM model ({exc})") from exc
        model._set_chain(words, offsets, states, first_new)
        model._publish()
        model.state_concepts_ = state_concepts
        return model
