"""Sentence generation from an observation (paper Fig. 5D, §3.5, Appendix D).

For one observation (every sensor modality, e.g. w^O, w^M, w^R), without words:

1. **Concepts by message passing.** The mMLDA recognises ``P(z^C | obs)`` for every lower
   concept C (Appendix B; the inference is done by message passing, as the paper stresses).
2. **Word scores per state.** With ``k̂_C = argmax_k P(z^C = k | obs)``, a state s linked to
   concept C (``BHMM.state_concepts_``: its designated state and the other states linked to it)
   scores word v by ``P(s | v) P(z^C = k̂_C | obs) P(v | z^C = k̂_C)``: ``P(s | v)`` the
   state-normalised BHMM weight of §3.4.3, ``P(v | k)`` the word modality's prediction by
   concept C given category k (φ of MLDA_C). A
   function-word state scores v by ``P(s | v)``. The ``n_best`` best words of each state are kept.
3. **State sequences** are drawn from the BHMM transitions from BOS until EOS. The authors' code
   draws each transition ``n_draws = 10`` times and keeps the most frequent state; that nearly
   always follows the most frequent transition, so a rarer sentence form that the observation
   needs ("X wo tsukame" for a pick-up) is hardly ever proposed (measured on the test grammar:
   about half of the sentences describe the observation fully, against 27–30 of 30 with plain
   sampling). The default is therefore plain sampling (``n_draws = 1``) with more samples.
4. **Words by Viterbi** over the n-best lists, maximising
   ``Σ_l log score_{s_l}(w_l) + log P_bg(w_l | w_{l−1})`` (BOS and EOS included), where P_bg is
   the word bigram of the training sentences with additive smoothing 0.001.
5. **The best of ``n_samples``** (30; the author's code draws 10). A sentence's score is its
   Viterbi score plus the log probability of its state sequence; shorter sentences are
   credited, as in the author's code, with ``(maxLen − len) ×`` the mean score per word over the
   samples, and the best is kept.

The settings (``n_best``, ``n_samples``, ``n_draws``, ``max_length``) are the configuration's
:class:`~cogarch.agent_config.GenerationConfig`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from cogarch.agent_config import GenerationConfig
from cogarch.concepts import MultilayerMLDA
from cogarch.errors import InputError
from cogarch.language.bhmm import BHMM, BOS
from cogarch.language.coupling import Language
from cogarch.persistence import as_generator

__all__ = ["Description", "describe", "word_bigram"]


@dataclass(frozen=True)
class Description:
    """A generated sentence, its BHMM state sequence and its (length-corrected) score."""

    sentence: str
    words: tuple[str, ...]
    states: tuple[int, ...]
    score: float


def word_bigram(sequences: list[np.ndarray], n_words: int, smoothing: float = 0.001) -> np.ndarray:
    """``log P_bg(w' | w)`` of the sentences, ``(V + 2, V + 2)``; index V is BOS, V + 1 is EOS.

    Counts of consecutive words (with BOS and EOS) plus ``smoothing`` in every cell, each row
    normalised (§3.5 step 4).
    """
    bos, eos = n_words, n_words + 1
    counts = np.zeros((n_words + 2, n_words + 2))
    for sequence in sequences:
        path = np.concatenate([[bos], sequence, [eos]])
        np.add.at(counts, (path[:-1], path[1:]), 1.0)
    counts += smoothing
    return np.log(counts / counts.sum(axis=1, keepdims=True))


def _state_word_scores(
    model: MultilayerMLDA, bhmm: BHMM, posterior: Mapping[str, np.ndarray], epsilon: float
) -> np.ndarray:
    """``log score_s(v)`` of step 2 for every hidden state (rows 1..S; BOS/EOS rows unused)."""
    counts = bhmm.emission_counts_[1 : bhmm.n_states + 1].astype(np.float64)
    p_state = (counts + epsilon) / (counts.sum(axis=0) + bhmm.n_states * epsilon)
    log_scores = np.full(bhmm.emission_counts_.shape, -np.inf)
    log_scores[1 : bhmm.n_states + 1] = np.log(p_state)
    for c, concept in enumerate(bhmm.concepts):
        spec = model.concept_specs_[concept]
        k = int(np.argmax(posterior[concept]))
        chosen = np.eye(spec.n_slots)[k]
        p_word = model.predict_modality(concept, str(spec.word_modality), chosen)
        linked = np.flatnonzero(bhmm.state_concepts_ == c)
        log_scores[linked] += np.log(posterior[concept][k]) + np.log(p_word)[None, :]
    return log_scores


def _state_path(bhmm: BHMM, n_draws: int, max_length: int, rng: np.random.Generator) -> list:
    """Step 3: BOS → … → EOS by the transitions, keeping the mode of ``n_draws`` draws."""
    path = [BOS]
    while len(path) <= max_length:
        draws = rng.multinomial(n_draws, bhmm.transition_[path[-1]])
        path.append(int(np.argmax(draws)))
        if path[-1] == bhmm.eos:
            return path
    return [*path, bhmm.eos]


def _viterbi(
    states: list, log_scores: np.ndarray, bigram: np.ndarray, n_best: int
) -> tuple[list, float]:
    """Step 4: the best words for the hidden states of ``states`` (BOS … EOS)."""
    bos, eos = bigram.shape[0] - 2, bigram.shape[0] - 1
    hidden = states[1:-1]
    candidates = [np.argsort(-log_scores[s], kind="stable")[:n_best] for s in hidden]
    score = bigram[bos, candidates[0]] + log_scores[hidden[0], candidates[0]]
    back = []
    for s, prev, cur in zip(hidden[1:], candidates, candidates[1:], strict=False):
        total = score[:, None] + bigram[np.ix_(prev, cur)]
        back.append(np.argmax(total, axis=0))
        score = total.max(axis=0) + log_scores[s, cur]
    score = score + bigram[candidates[-1], eos]
    best = [int(np.argmax(score))]
    for pointers in reversed(back):
        best.append(int(pointers[best[-1]]))
    words = [int(c[i]) for c, i in zip(candidates, reversed(best), strict=True)]
    return words, float(score.max())


def describe(
    model: MultilayerMLDA,
    language: Language,
    observations: Mapping[str, np.ndarray],
    n_best: int = GenerationConfig.n_best,
    n_samples: int = GenerationConfig.n_samples,
    n_draws: int = GenerationConfig.n_draws,
    max_length: int = GenerationConfig.max_length,
    random_state: int | np.random.Generator | None = None,
    posterior: Mapping[str, np.ndarray] | None = None,
) -> list[Description]:
    """One sentence per observation (Fig. 5D), by the steps of the module docstring.

    ``observations`` maps the mMLDA's sensor modalities (``vision``, ``motion``, ``reward`` in
    the paper's set-up) to ``(n, dim)`` arrays; words must not be given. ``language`` is a learnt
    model-1 module. ``posterior``: the concepts' posteriors of the observations (step 1), when
    the caller has recognised them already.
    """
    bhmm = language.bhmm
    if bhmm is None or not hasattr(bhmm, "state_concepts_"):
        raise InputError("generation needs a learnt BHMM (model 1 with a fitted language module)")
    if observations.get(language.modality) is not None:
        raise InputError(f"observations for generation must not contain {language.modality!r}")
    if min(n_best, n_samples, n_draws, max_length) < 1:
        raise InputError("n_best, n_samples, n_draws and max_length must be >= 1")
    rng = as_generator(random_state)
    if posterior is None:
        posterior = model.transform(dict(observations))
    bigram = word_bigram(language.sequences_, len(language.vocabulary))
    descriptions = []
    n_rows = len(next(iter(posterior.values())))
    for j in range(n_rows):
        log_scores = _state_word_scores(
            model, bhmm, {c: posterior[c][j] for c in bhmm.concepts}, language.epsilon
        )
        samples = []
        for _ in range(n_samples):
            states = _state_path(bhmm, n_draws, max_length, rng)
            if len(states) < 3:
                continue  # BOS → EOS: an empty sentence
            words, score = _viterbi(states, log_scores, bigram, n_best)
            score += float(np.sum(np.log(bhmm.transition_[states[:-1], states[1:]])))
            samples.append((words, states, score))
        if not samples:
            raise InputError("the BHMM produced only empty sentences; is it learnt?")
        per_word = sum(s for _, _, s in samples) / sum(len(w) for w, _, _ in samples)
        longest = max(len(w) for w, _, _ in samples)
        words, states, score = max(
            ((w, st, s + (longest - len(w)) * per_word) for w, st, s in samples),
            key=lambda sample: sample[2],
        )
        text = tuple(language.vocabulary.decode(words))
        descriptions.append(Description(" ".join(text), text, tuple(states), score))
    return descriptions
