"""Online BHMM (paper §4's online rule; cogarch.language.bhmm ``partial_fit``/``resample``)."""

from __future__ import annotations

import itertools
from collections import Counter

import numpy as np
import pytest

from cogarch.agent_config import SamplerConfig, TopConfig
from cogarch.concepts import ConceptSpec, MultilayerMLDA
from cogarch.errors import InputError
from cogarch.language import BHMM, Language, Vocabulary, concept_scores, word_information
from cogarch.language._bhmm_kernels import count, gibbs_sweep, type_moves
from cogarch.language.bhmm import flatten
from cogarch.tabletop.names import CONCEPTS
from language_grammar import CONCEPT_OF, POS, category_counts, corpus, observations
from test_language_bhmm import brute_force_log_joint

EPISODE = 50  # sentences per online update, as in the paper's episodes


@pytest.fixture(scope="module")
def grammar():
    steps = corpus(400, seed=0)
    vocabulary = Vocabulary.from_sentences(step.text for step in steps)
    sequences = [vocabulary.encode(step.text).ids for step in steps]
    return steps, vocabulary, sequences


def learn_online(model: BHMM, steps, vocabulary, sequences, n_updates: int, check=None) -> BHMM:
    """Episodes of EPISODE sentences, each with the oracle P3C of the data so far."""
    for e in range(n_updates):
        seen = steps[: (e + 1) * EPISODE]
        counts = [category_counts(seen, vocabulary, c) for c in CONCEPTS]
        new = sequences[e * EPISODE : (e + 1) * EPISODE]
        model.partial_fit(new, len(vocabulary), concept_scores(counts))
        model.link_concepts(word_information(counts))
        if check is not None:
            check(model)
    return model


def assert_counts_exact(model: BHMM) -> None:
    words, offsets = flatten([s.tolist() for s in split_words(model)], model.n_words_)
    fresh = count(words, offsets, np.concatenate(model.state_sequences_), model.n_states,
                  model.n_words_)  # fmt: skip
    np.testing.assert_array_equal(model.transition_counts_, fresh[0])
    np.testing.assert_array_equal(model.emission_counts_, fresh[2])
    for kept, recount in zip(model._chain, fresh, strict=True):  # the sampler's own counts
        np.testing.assert_array_equal(kept, recount)


def split_words(model: BHMM) -> list[np.ndarray]:
    return np.split(model._words, model._offsets[1:-1])


def many_to_one(model: BHMM, vocabulary, sequences) -> float:
    gold = np.array([POS[vocabulary.word(w)] for w in np.concatenate(sequences)])
    states = np.concatenate(model.state_sequences_)
    hits = sum(Counter(gold[states == s]).most_common(1)[0][1] for s in set(states.tolist()))
    return hits / gold.size


def test_first_partial_fit_is_fit(grammar) -> None:
    _, vocabulary, sequences = grammar
    fitted = BHMM(concepts=CONCEPTS, n_states=6, n_iter=10, random_state=3).fit(
        sequences[:80], len(vocabulary)
    )
    online = BHMM(concepts=CONCEPTS, n_states=6, n_iter=10, random_state=3).partial_fit(
        sequences[:80], len(vocabulary)
    )
    assert online.log_likelihood_ == fitted.log_likelihood_
    np.testing.assert_array_equal(np.concatenate(online.state_sequences_),
                                  np.concatenate(fitted.state_sequences_))  # fmt: skip


def test_earlier_states_stay_without_rejuvenation(grammar) -> None:
    _, vocabulary, sequences = grammar
    model = BHMM(concepts=CONCEPTS, n_states=8, n_iter=20, n_rejuvenate=0, random_state=1)
    model.fit(sequences[:100], len(vocabulary))
    before = np.concatenate(model.state_sequences_)
    model.partial_fit(sequences[100:150]).resample()
    after = np.concatenate(model.state_sequences_)
    np.testing.assert_array_equal(after[: before.size], before)
    assert model.n_sentences_ == 150 and model.n_new_ == 50
    assert len(model.log_likelihood_) == 20  # the curve of the latest update


def test_only_rejuvenated_sentences_change(grammar) -> None:
    _, vocabulary, sequences = grammar
    n_iter, n_rejuvenate = 4, 3
    model = BHMM(
        concepts=CONCEPTS, n_states=8, n_iter=n_iter, n_rejuvenate=n_rejuvenate, random_state=2
    )
    model.fit(sequences[:100], len(vocabulary))
    before = model.state_sequences_
    model.partial_fit(sequences[100:150])
    after = model.state_sequences_[:100]
    changed = sum(not np.array_equal(a, b) for a, b in zip(before, after, strict=True))
    assert changed <= n_iter * n_rejuvenate
    eager = BHMM(concepts=CONCEPTS, n_states=8, n_iter=n_iter, n_rejuvenate=100, random_state=2)
    eager.fit(sequences[:100], len(vocabulary)).partial_fit(sequences[100:150])
    assert (
        sum(
            not np.array_equal(a, b)
            for a, b in zip(before, eager.state_sequences_[:100], strict=True)
        )
        > n_iter * n_rejuvenate
    )  # rejuvenating every earlier sentence does move more of them


def test_counts_stay_exact_after_every_update(grammar) -> None:
    steps, vocabulary, sequences = grammar

    def check(model: BHMM) -> None:
        assert_counts_exact(model)
        model.resample(n_iter=3)
        assert_counts_exact(model)

    model = BHMM(concepts=CONCEPTS, n_states=10, n_iter=15, n_rejuvenate=20, random_state=0)
    learn_online(model, steps, vocabulary, sequences, 4, check)
    model.partial_fit([])  # an episode without utterances only rejuvenates
    assert_counts_exact(model)
    assert model.n_new_ == 0 and model.tokens_swept_ > 0


def test_online_recovers_the_planted_grammar_as_well_as_fit(grammar) -> None:
    steps, vocabulary, sequences = grammar
    n = 4 * EPISODE
    online = learn_online(
        BHMM(concepts=CONCEPTS, n_states=10, random_state=0), steps, vocabulary, sequences, 4
    )
    counts = [category_counts(steps[:n], vocabulary, c) for c in CONCEPTS]
    fitted = BHMM(concepts=CONCEPTS, n_states=10, random_state=0)
    fitted.fit(sequences[:n], len(vocabulary), concept_scores(counts))
    fitted.link_concepts(word_information(counts))
    online_score = many_to_one(online, vocabulary, sequences[:n])
    assert online_score >= 0.9
    assert online_score >= many_to_one(fitted, vocabulary, sequences[:n]) - 0.05
    words = np.array([vocabulary.word(w) for w in np.concatenate(sequences[:n])])
    states = np.concatenate(online.state_sequences_)
    for concept, designated in online.concept_states.items():
        mine = np.array([CONCEPT_OF.get(w) == concept for w in words])
        assert np.mean(mine[states == designated]) >= 0.9
        assert np.mean(np.isin(states[mine], online.states_of(concept))) >= 0.95


def test_cost_per_update_is_bounded(grammar) -> None:
    """The tokens swept per update do not grow with the earlier sentences (fit's do)."""
    steps, vocabulary, sequences = grammar
    n_iter, n_rejuvenate = 5, 10
    longest = max(len(s) for s in sequences)
    swept, bounds = [], []

    def record(model: BHMM) -> None:
        new_tokens = sum(len(s) for s in sequences[(model.n_sentences_ - EPISODE) :][:EPISODE])
        swept.append(model.tokens_swept_)
        bounds.append(n_iter * (new_tokens + n_rejuvenate * longest))

    model = BHMM(
        concepts=CONCEPTS, n_states=8, n_iter=n_iter, n_rejuvenate=n_rejuvenate, random_state=0
    )
    learn_online(model, steps, vocabulary, sequences, 8, record)
    assert all(s <= b for s, b in zip(swept[1:], bounds[1:], strict=True))
    assert max(swept[1:]) <= 2 * n_iter * sum(len(s) for s in sequences[:EPISODE]) * 1.3
    all_tokens = sum(len(s) for s in sequences[: 8 * EPISODE])
    refit = BHMM(concepts=CONCEPTS, n_states=8, n_iter=n_iter, random_state=0).fit(
        sequences[: 8 * EPISODE]
    )
    assert refit.tokens_swept_ == n_iter * all_tokens > 3 * max(swept)


def test_same_seed_same_online_result(grammar) -> None:
    steps, vocabulary, sequences = grammar
    runs = [
        learn_online(
            BHMM(concepts=CONCEPTS, n_states=8, n_iter=10, random_state=seed),
            steps,
            vocabulary,
            sequences,
            3,
        )  # fmt: skip
        for seed in (5, 5, np.random.default_rng(5))
    ]
    for other in runs[1:]:
        assert other.log_likelihood_ == runs[0].log_likelihood_
        np.testing.assert_array_equal(np.concatenate(other.state_sequences_),
                                      np.concatenate(runs[0].state_sequences_))  # fmt: skip


@pytest.mark.parametrize("seed", [4, "generator"])
def test_save_load_mid_stream_continues_identically(tmp_path, grammar, seed) -> None:
    steps, vocabulary, sequences = grammar
    random_state = np.random.default_rng(4) if seed == "generator" else seed
    model = BHMM(
        concepts=CONCEPTS, n_states=8, n_iter=10, n_rejuvenate=15, random_state=random_state
    )
    learn_online(model, steps, vocabulary, sequences, 2)
    model.save(tmp_path / "bhmm")
    loaded = BHMM.load(tmp_path / "bhmm")
    assert loaded.n_new_ == model.n_new_ == EPISODE
    for m in (model, loaded):
        m.resample(n_iter=4)
        m.partial_fit(sequences[2 * EPISODE : 3 * EPISODE])
    assert loaded.log_likelihood_ == model.log_likelihood_
    np.testing.assert_array_equal(np.concatenate(loaded.state_sequences_),
                                  np.concatenate(model.state_sequences_))  # fmt: skip


def test_sampling_a_subset_draws_from_its_exact_conditional() -> None:
    """Gibbs + type moves on sentence 1 alone visit its states as P(s_1 | s_0, w) says."""
    sentences, n_states, n_words, gamma, delta = [[0, 1, 1], [1, 1, 0]], 3, 2, 0.5, 0.5
    fixed = (1, 2, 2)
    configs = list(itertools.product(range(1, n_states + 1), repeat=3))
    log_p = np.array(
        [
            brute_force_log_joint(sentences, [fixed, c], n_states, n_words, gamma, delta)
            for c in configs
        ]
    )
    exact = np.exp(log_p - log_p.max())
    exact /= exact.sum()
    words, offsets = flatten(sentences, n_words)
    is_first, is_last = np.isin(np.arange(6), offsets[:-1]), np.isin(np.arange(6), offsets[1:] - 1)
    positions = 3 + np.argsort(words[3:], kind="stable")  # the tokens of sentence 1, by word
    word_offsets = np.searchsorted(words[positions], np.arange(n_words + 1))
    rng = np.random.default_rng(0)
    states = np.array([*fixed, 3, 3, 3])
    n_trans, n_out, n_emit, n_state = count(words, offsets, states, n_states, n_words)
    visits = Counter()
    for _ in range(30000):
        gibbs_sweep(words, offsets, np.array([1]), states, n_trans, n_out, n_emit, n_state,
                    gamma, delta, rng.random(3))  # fmt: skip
        type_moves(words, is_first, is_last, positions, word_offsets, states, n_trans, n_out,
                   n_emit, n_state, gamma, delta, rng.random((n_words, 2, 3)))  # fmt: skip
        visits[tuple(states[3:])] += 1
    assert tuple(states[:3]) == fixed
    recount = count(words, offsets, states, n_states, n_words)
    for kept, fresh in zip((n_trans, n_out, n_emit, n_state), recount, strict=True):
        np.testing.assert_array_equal(kept, fresh)
    empirical = np.array([visits[c] for c in configs]) / 30000
    assert 0.5 * np.abs(empirical - exact).sum() < 0.03  # total variation distance


# ---------------------------------------------------------------------- the language module
SPEC = {
    "object": ConceptSpec(4, ("vision", "words"), (20.0, 10.0)),
    "motion": ConceptSpec(4, ("motion", "words"), (20.0, 10.0)),
    "reward": ConceptSpec(3, ("reward", "words"), (20.0, 10.0)),
}


def mmlda(seed: int = 0) -> MultilayerMLDA:
    sampler = SamplerConfig(n_rounds=3, n_iter=10, n_init=1)
    return MultilayerMLDA(
        SPEC, top=TopConfig(weight=20.0), sampler=sampler, random_state=seed, n_jobs=1
    )


def learn_episodes(language: Language, model: MultilayerMLDA, steps, episodes) -> None:
    """Episodes of 30 steps, one utterance each, learnt online (Algorithm 1, 3 rounds)."""
    for e in episodes:
        episode = steps[e * 30 : (e + 1) * 30]
        words = language.learn([[s.text] for s in episode])
        model.partial_fit({**observations(episode, seed=e), "words": words}, couplings=[language])


def test_language_learns_online_and_keeps_earlier_utterances(grammar) -> None:
    steps, vocabulary, _ = grammar
    language, model = (
        Language(
            vocabulary,
            bhmm=BHMM(concepts=CONCEPTS, n_iter=10, n_rejuvenate=0, random_state=0),
            refit_episodes=0,
        ),
        mmlda(),
    )
    learn_episodes(language, model, steps, [0])
    first = np.concatenate(language.bhmm.state_sequences_)
    learn_episodes(language, model, steps, [1])
    bhmm = language.bhmm
    later = np.concatenate(bhmm.state_sequences_)[: first.size]
    # link_concepts may relabel the states: the earlier tokens' partition is unchanged
    pairs = set(zip(first.tolist(), later.tolist(), strict=True))
    assert len(pairs) == len({a for a, _ in pairs}) == len({b for _, b in pairs})
    assert bhmm.n_sentences_ == 60 and bhmm.n_new_ == 30
    assert bhmm.tokens_swept_ == 10 * sum(len(s) for s in language.sequences_[30:])
    assert len(language.log_likelihood_) == 6  # one update per round


def test_language_refits_from_scratch_when_not_online(grammar) -> None:
    steps, vocabulary, _ = grammar
    language = Language(
        vocabulary, bhmm=BHMM(concepts=CONCEPTS, n_iter=10, random_state=0), online=False
    )
    learn_episodes(language, mmlda(), steps, [0, 1])
    n_tokens = sum(len(s) for s in language.sequences_)
    assert language.bhmm.tokens_swept_ == 10 * n_tokens  # every round sweeps everything
    assert len(language.log_likelihood_) == 6


def test_language_save_load_mid_stream_continues_identically(tmp_path, grammar) -> None:
    steps, vocabulary, _ = grammar
    language = Language(
        vocabulary,
        bhmm=BHMM(concepts=CONCEPTS, n_iter=10, n_rejuvenate=10, random_state=0),
        refit_episodes=0,
    )
    learn_episodes(language, mmlda(), steps, [0])
    language.save(tmp_path / "language")
    loaded = Language.load(tmp_path / "language")
    assert loaded.online and loaded.weighting == language.weighting == "state"
    episode = steps[30:60]
    counts = [np.ones((len(vocabulary), k)) + np.arange(len(vocabulary))[:, None] % (k + 1)
              for k in (4, 4, 3)]  # fmt: skip
    posteriors = [np.full((30, k), 1.0 / k) for k in (4, 4, 3)]
    for lang in (language, loaded):
        lang.learn([[s.text] for s in episode])
        for _ in range(2):
            lang.fit_bhmm(counts, posteriors)
    assert loaded.log_likelihood_ == language.log_likelihood_
    for concept in language.concepts:
        np.testing.assert_array_equal(loaded.word_weights(concept), language.word_weights(concept))


def test_the_first_refit_episodes_refit_then_the_online_rule_takes_over(grammar) -> None:
    """o-LDA's batch initialisation: episodes 1–2 re-learn everything in every round, exactly
    as the refit module does; from episode 3 only the new sentences are swept."""
    steps, vocabulary, _ = grammar

    def language(**kwargs) -> Language:
        bhmm = BHMM(concepts=CONCEPTS, n_iter=10, n_rejuvenate=0, random_state=0)
        return Language(vocabulary, bhmm=bhmm, **kwargs)

    batch, refit = language(refit_episodes=2), language(online=False)
    batch_model, refit_model = mmlda(), mmlda()
    learn_episodes(batch, batch_model, steps, [0, 1])
    learn_episodes(refit, refit_model, steps, [0, 1])
    assert batch.log_likelihood_ == refit.log_likelihood_
    for concept in batch.concepts:
        np.testing.assert_array_equal(batch.word_weights(concept), refit.word_weights(concept))
    first = np.concatenate(batch.bhmm.state_sequences_)
    learn_episodes(batch, batch_model, steps, [2])
    n_new = sum(len(s) for s in batch.sequences_[60:])
    assert batch.bhmm.tokens_swept_ == 10 * n_new  # online now: the new sentences only
    later = np.concatenate(batch.bhmm.state_sequences_)[: first.size]
    pairs = set(zip(first.tolist(), later.tolist(), strict=True))
    assert len(pairs) == len({a for a, _ in pairs}) == len({b for _, b in pairs})


def test_refit_episodes_must_be_a_count(grammar) -> None:
    _, vocabulary, _ = grammar
    with pytest.raises(InputError, match="refit_episodes must be >= 0"):
        Language(vocabulary, bhmm=BHMM(concepts=CONCEPTS), refit_episodes=-1)
