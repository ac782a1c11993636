"""BHMM (paper Appendix C): exact conditional, exact sampler, POS recovery, concept states."""

from __future__ import annotations

import copy
import itertools
import json
from collections import Counter

import numpy as np
import pytest
from scipy.special import gammaln

from cogarch.language import BHMM, Vocabulary, concept_scores, word_information
from cogarch.language._bhmm_kernels import count, gibbs_sweep, state_weights, type_moves
from cogarch.language.bhmm import flatten
from cogarch.tabletop.names import CONCEPTS
from language_grammar import CONCEPT_OF, POS, category_counts, corpus

TINY = [[0, 1, 2], [2, 1], [0, 0, 1, 2]]  # 3 words, 9 tokens


def brute_force_log_joint(sentences, states, n_states, n_words, gamma, delta) -> float:
    """log P(w, s) of the collapsed bigram BHMM, from scratch (Dirichlet–multinomial)."""
    bos, eos = 0, n_states + 1
    trans = np.zeros((n_states + 1, n_states + 1))  # sources BOS..S, outcomes 1..S, EOS
    emit = np.zeros((n_states, n_words))
    for words, tags in zip(sentences, states, strict=True):
        path = [bos, *tags, eos]
        for a, b in itertools.pairwise(path):
            trans[a, b - 1] += 1
        for w, t in zip(words, tags, strict=True):
            emit[t - 1, w] += 1

    def dirichlet_multinomial(rows, alpha):
        k = rows.shape[1]
        return np.sum(
            gammaln(k * alpha) - gammaln(rows.sum(1) + k * alpha)
            + np.sum(gammaln(rows + alpha) - gammaln(alpha), axis=1)
        )  # fmt: skip

    return float(dirichlet_multinomial(trans, gamma) + dirichlet_multinomial(emit, delta))


@pytest.mark.parametrize("seed", range(4))
def test_gibbs_conditional_is_the_ratio_of_joints(seed: int) -> None:
    """A-11 with the repeated-state corrections equals P(s_l = s, rest) / Σ_s' P(s_l = s', rest)."""
    n_states, n_words, gamma, delta = 3, 3, 0.3, 0.2
    rng = np.random.default_rng(seed)
    states = [rng.integers(1, n_states + 1, size=len(s)) for s in TINY]
    j = int(rng.integers(len(TINY)))
    pos = int(rng.integers(len(TINY[j])))
    joint = []
    for s in range(1, n_states + 1):
        states[j][pos] = s
        joint.append(brute_force_log_joint(TINY, states, n_states, n_words, gamma, delta))
    expected = np.exp(np.array(joint) - max(joint))
    expected /= expected.sum()

    words, offsets = flatten(TINY, n_words)
    flat = np.concatenate(states)
    i = offsets[j] + pos
    n_trans, n_out, n_emit, n_state = count(words, offsets, flat, n_states, n_words)
    prev = flat[i - 1] if pos > 0 else 0
    nxt = flat[i + 1] if pos < len(TINY[j]) - 1 else n_states + 1
    for a, b in ((prev, flat[i]), (flat[i], nxt)):  # leave position i out of the counts
        n_trans[a, b] -= 1
        n_out[a] -= 1
    n_emit[flat[i], words[i]] -= 1
    n_state[flat[i]] -= 1
    out = np.zeros(n_states + 1)
    state_weights(prev, nxt, words[i], n_trans, n_out, n_emit, n_state, gamma, delta, out)
    np.testing.assert_allclose(out[1:] / out[1:].sum(), expected, rtol=1e-10)


def test_log_likelihood_is_the_collapsed_joint() -> None:
    model = BHMM(concepts=CONCEPTS, n_states=3, gamma=0.3, delta=0.2, n_iter=5, random_state=0).fit(
        TINY
    )
    expected = brute_force_log_joint(TINY, model.state_sequences_, 3, 3, 0.3, 0.2)
    assert model.log_likelihood_[model.best_sweep_] == pytest.approx(expected, rel=1e-12)
    assert model.best_sweep_ == int(np.argmax(model.log_likelihood_))
    assert len(model.log_likelihood_) == 5


def test_sampler_draws_from_the_exact_posterior() -> None:
    """Gibbs sweeps + word-type swaps visit every state assignment as often as P(s | w) says."""
    sentences, n_states, n_words, gamma, delta = [[0, 1], [1, 1, 0]], 3, 2, 0.5, 0.5
    configs = list(itertools.product(range(1, n_states + 1), repeat=5))
    log_p = np.array(
        [
            brute_force_log_joint(sentences, [c[:2], c[2:]], n_states, n_words, gamma, delta)
            for c in configs
        ]
    )
    exact = np.exp(log_p - log_p.max())
    exact /= exact.sum()

    words, offsets = flatten(sentences, n_words)
    is_first, is_last = np.isin(np.arange(5), offsets[:-1]), np.isin(np.arange(5), offsets[1:] - 1)
    positions = np.argsort(words, kind="stable")
    word_offsets = np.searchsorted(words[positions], np.arange(n_words + 1))
    rng = np.random.default_rng(0)
    states = rng.integers(1, n_states + 1, size=5)
    n_trans, n_out, n_emit, n_state = count(words, offsets, states, n_states, n_words)
    visits = Counter()
    for _ in range(30000):
        gibbs_sweep(words, offsets, np.arange(2), states, n_trans, n_out, n_emit, n_state,
                    gamma, delta, rng.random(5))  # fmt: skip
        type_moves(words, is_first, is_last, positions, word_offsets, states, n_trans, n_out,
                   n_emit, n_state, gamma, delta, rng.random((n_words, 2, 3)))  # fmt: skip
        visits[tuple(states)] += 1
    recount = count(words, offsets, states, n_states, n_words)
    for kept, fresh in zip((n_trans, n_out, n_emit, n_state), recount, strict=True):
        np.testing.assert_array_equal(kept, fresh)  # the incremental counts stay exact
    empirical = np.array([visits[c] for c in configs]) / 30000
    assert 0.5 * np.abs(empirical - exact).sum() < 0.03  # total variation distance


@pytest.fixture(scope="module")
def grammar_fit():
    steps = corpus(200, seed=0)
    vocabulary = Vocabulary.from_sentences(step.text for step in steps)
    sequences = [vocabulary.encode(step.text).ids for step in steps]
    counts = [category_counts(steps, vocabulary, c) for c in CONCEPTS]
    model = BHMM(concepts=CONCEPTS, n_states=10, random_state=0)
    model.fit(sequences, len(vocabulary), concept_scores(counts))
    model.link_concepts(word_information(counts))
    return vocabulary, sequences, model


def test_states_recover_the_parts_of_speech(grammar_fit) -> None:
    vocabulary, sequences, model = grammar_fit
    gold = np.array([POS[vocabulary.word(w)] for w in np.concatenate(sequences)])
    states = np.concatenate(model.state_sequences_)
    many_to_one = sum(Counter(gold[states == s]).most_common(1)[0][1] for s in set(states))
    assert many_to_one / gold.size >= 0.9


def test_concept_states_hold_the_concept_words(grammar_fit) -> None:
    vocabulary, sequences, model = grammar_fit
    words = np.array([vocabulary.word(w) for w in np.concatenate(sequences)])
    states = np.concatenate(model.state_sequences_)
    for concept, designated in model.concept_states.items():
        mine = np.array([CONCEPT_OF.get(w) == concept for w in words])
        in_designated = states == designated
        assert np.mean(mine[in_designated]) >= 0.9  # the designated state holds C's words
        assert np.mean(np.isin(states[mine], model.states_of(concept))) >= 0.95  # and C's words
    assert model.states_of("reward")[0] == model.concept_states["reward"] == 3


def test_estimates_are_distributions(grammar_fit) -> None:
    _, _, model = grammar_fit
    hidden = slice(1, model.n_states + 1)
    np.testing.assert_allclose(model.emission_[hidden].sum(axis=1), 1.0)
    np.testing.assert_allclose(model.transition_[: model.n_states + 1].sum(axis=1), 1.0)
    assert np.all(model.transition_[:, 0] == 0) and np.all(model.transition_[model.eos] == 0)


def test_same_seed_same_result() -> None:
    fits = [
        BHMM(concepts=CONCEPTS, n_states=4, n_iter=10, random_state=7).fit(TINY * 5)
        for _ in range(2)
    ]
    assert fits[0].log_likelihood_ == fits[1].log_likelihood_
    for a, b in zip(fits[0].state_sequences_, fits[1].state_sequences_, strict=True):
        np.testing.assert_array_equal(a, b)
    generator_fit = BHMM(
        concepts=CONCEPTS, n_states=4, n_iter=10, random_state=np.random.default_rng(7)
    )
    assert generator_fit.fit(TINY * 5).log_likelihood_ == fits[0].log_likelihood_


def test_fit_twice_with_an_int_seed_is_the_same_model() -> None:
    model = BHMM(concepts=CONCEPTS, n_states=4, n_iter=10, random_state=7)
    first = copy.deepcopy(model.fit(TINY * 5))
    model.partial_fit(TINY)  # the online updates draw on the stream of the fit ...
    model.fit(TINY * 5)  # ... and the next fit starts from the seed again
    assert model.log_likelihood_ == first.log_likelihood_
    for a, b in zip(model.state_sequences_, first.state_sequences_, strict=True):
        np.testing.assert_array_equal(a, b)


def test_save_load_round_trip(tmp_path, grammar_fit) -> None:
    _, _, model = grammar_fit
    model.save(tmp_path / "bhmm")
    loaded = BHMM.load(tmp_path / "bhmm")
    np.testing.assert_array_equal(loaded.emission_counts_, model.emission_counts_)
    np.testing.assert_array_equal(loaded.transition_, model.transition_)
    np.testing.assert_array_equal(loaded.state_concepts_, model.state_concepts_)
    assert loaded.log_likelihood_ == model.log_likelihood_
    assert not list(tmp_path.glob(".bhmm.tmp-*"))  # written through a temporary directory


def test_corrupt_or_foreign_model_is_a_clear_error(tmp_path, grammar_fit) -> None:
    _, _, model = grammar_fit
    model.save(tmp_path / "m")
    meta_file = tmp_path / "m" / "model.json"
    meta = json.loads(meta_file.read_text())
    meta_file.write_text(json.dumps({**meta, "format_version": 99}))
    with pytest.raises(ValueError, match="format version"):
        BHMM.load(tmp_path / "m")
    meta_file.write_text(json.dumps({**meta, "n_words": 3}))
    with pytest.raises(ValueError, match="corrupt BHMM"):
        BHMM.load(tmp_path / "m")
    (tmp_path / "m" / "arrays.npz").write_bytes(b"garbage")
    meta_file.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="corrupt"):
        BHMM.load(tmp_path / "m")
    with pytest.raises(ValueError, match="not a saved"):
        BHMM.load(tmp_path / "nothing")


@pytest.mark.parametrize(
    ("kwargs", "fit_args", "message"),
    [
        ({}, ([],), "no sentences"),
        ({}, ([[0, 1], []],), "sentence 1"),
        ({}, ([[0, 5]], 3), "outside"),
        ({}, ([[0, 1.5]],), "integer"),
        ({}, ([[0, 1]], 2, np.ones((3, 3))), "shape"),
        ({"concepts": CONCEPTS}, ([[0, 1]], 2, -np.ones((2, 3))), "non-negative"),
        ({"n_states": 0}, ([[0]],), "n_states"),
        ({"n_states": 2, "concepts": CONCEPTS}, ([[0]],), "at most"),
        ({"delta": 0.0}, ([[0]],), "delta"),
        ({"n_iter": 0}, ([[0]],), "n_iter"),
        ({"n_type_moves": -1}, ([[0]],), "n_type_moves"),
        ({"n_rejuvenate": -1}, ([[0]],), "n_rejuvenate"),
    ],
)
def test_bad_input_is_a_clear_error(kwargs, fit_args, message) -> None:
    with pytest.raises(ValueError, match=message):
        BHMM(**kwargs).fit(*fit_args)


def test_constructor_is_keyword_only() -> None:
    with pytest.raises(TypeError):
        BHMM(24)  # type: ignore[misc]


def test_unfitted_model_is_a_clear_error(tmp_path) -> None:
    with pytest.raises(ValueError, match="not fitted"):
        BHMM(concepts=CONCEPTS).save(tmp_path / "m")
    with pytest.raises(ValueError, match="not fitted"):
        BHMM(concepts=CONCEPTS).states_of("object")
