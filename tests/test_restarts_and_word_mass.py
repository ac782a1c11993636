"""``n_init`` chains of MLDA, and the retained word mass of Eq. 11."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cogarch.agent_config import SamplerConfig, TopConfig
from cogarch.concepts import MLDA, ConceptSpec, MultilayerMLDA
from cogarch.concepts.modules import LowerConceptModule
from cogarch.concepts.tokens import scale_counts
from cogarch.matching import hungarian_accuracy
from planted import check_counts, planted_corpus


class RecordingMLDA(MLDA):
    """An MLDA that records the final log joint of every chain it runs from scratch."""

    def _fixed_chains(self, n_docs: int, sweeps: int, n_chains: int, starts) -> list:
        chains = super()._fixed_chains(n_docs, sweeps, n_chains, starts)
        self.finals = [chain["log_likelihood_"][-1] for chain in chains]
        return chains


def test_n_init_keeps_the_most_probable_chain_and_consistent_counts() -> None:
    planted = planted_corpus(4)
    model = RecordingMLDA(3, weights=[40.0, 15.0], n_iter=15, n_init=4, random_state=0)
    model.fit(planted.X)
    assert len(model.finals) == 4
    assert model.log_likelihood_[-1] == max(model.finals)
    assert len(model.log_likelihood_) == 15  # the kept chain's curve only
    check_counts(model, np.full(60, 55))


def test_the_chains_are_the_same_in_parallel_threads_or_one_after_the_other(monkeypatch) -> None:
    """A fixed K's chains run in threads, their draws taken first in the sequential order."""
    planted = planted_corpus(4)

    def fit() -> RecordingMLDA:
        model = RecordingMLDA(3, weights=[40.0, 15.0], n_iter=15, n_init=4, random_state=0)
        return model.fit(planted.X)

    threaded = fit()
    monkeypatch.setattr("cogarch.concepts.mlda.os.cpu_count", lambda: 1)
    alone = fit()
    assert len(set(threaded.finals)) == 4 and threaded.finals == alone.finals
    np.testing.assert_array_equal(threaded.assignments_()[1], alone.assignments_()[1])
    np.testing.assert_array_equal(threaded.theta_, alone.theta_)


def test_n_init_finds_the_planted_categories_where_single_chains_fail() -> None:
    """Heavy one-feature documents (like the motion one-hot) whose words follow sentence
    templates that merge motions 0 and 1 and split motion 2 make single chains sticky."""
    rng = np.random.default_rng(0)
    labels = np.repeat(np.arange(4), 40)
    templates = np.where(labels <= 1, 0, np.where(labels == 2, 1 + rng.integers(0, 2, 160), 3))
    protos = rng.dirichlet(np.full(16, 0.2), size=4)
    words = np.stack([rng.multinomial(8, protos[t]) for t in templates]).astype(float)
    X = [np.eye(4)[labels], words]

    def accuracy(n_init: int, seed: int) -> float:
        model = MLDA(4, weights=[100.0, 100.0], n_iter=20, n_init=n_init, random_state=seed).fit(X)
        return hungarian_accuracy(labels, model.theta_.argmax(axis=1))

    assert min(accuracy(1, s) for s in range(10)) < 0.9  # some single chain gets stuck
    assert min(accuracy(4, s) for s in range(10)) == 1.0


def test_n_init_is_validated_and_saved(tmp_path) -> None:
    planted = planted_corpus(0)
    with pytest.raises(ValueError, match="n_init"):
        MLDA(3, n_init=0).fit(planted.X)
    model = MLDA(3, weights=[40.0, 15.0], n_iter=3, n_init=2, random_state=0).fit(planted.X)
    model.save(tmp_path / "m")
    assert MLDA.load(tmp_path / "m").n_init == 2


@settings(max_examples=25, deadline=None)
@given(
    rows=st.lists(st.lists(st.integers(0, 9), min_size=5, max_size=5), min_size=1, max_size=6),
    weight=st.floats(1.0, 500.0),
    seed=st.integers(0, 100),
)
def test_retained_mass_rounding(rows: list[list[int]], weight: float, seed: int) -> None:
    X = np.asarray(rows, dtype=float)
    retained = np.random.default_rng(seed).random(X.shape[0])
    counts = scale_counts(X, weight, retained)
    nonempty = X.sum(axis=1) > 0
    np.testing.assert_array_equal(
        counts.sum(axis=1)[nonempty], np.rint(weight * retained)[nonempty]
    )
    assert np.all(counts[~nonempty] == 0) and counts.min(initial=0) >= 0


def _module(retain: bool) -> LowerConceptModule:
    spec = ConceptSpec(2, ("motion", "words"), (20.0, 10.0), "words", retain)
    return LowerConceptModule("motion", spec, MLDA(2, weights=spec.model_weights), 3)


def test_retained_word_mass_keeps_the_share_the_weights_keep() -> None:
    words = np.array([[2.0, 2.0, 0.0], [0.0, 0.0, 5.0], [0.0, 0.0, 0.0]])
    weights = np.array([1.0, 0.0, 0.5])  # word 0 is the concept's, word 1 is not
    kept = _module(True)._weighted([None, words], weights)[1]
    np.testing.assert_array_equal(kept.sum(axis=1), [5, 5, 0])  # 10·(2/4), 10·(2.5/5), empty
    np.testing.assert_array_equal(kept[0], [5, 0, 0])
    plain = _module(True)._weighted([None, words], None)[1]
    np.testing.assert_array_equal(plain.sum(axis=1), [10, 10, 0])
    author = _module(False)._weighted([None, words], weights)[1]  # the MLDA rescales to ω
    np.testing.assert_allclose(author, words * weights)


def test_a_sentence_without_concept_words_gives_no_tokens() -> None:
    words = np.array([[3.0, 1.0, 0.0]])
    kept = _module(True)._weighted([None, words], np.array([0.0, 0.0, 1.0]))[1]
    assert kept.sum() == 0


def test_mlda_weights_leave_prescaled_words_alone() -> None:
    spec = ConceptSpec(2, ("motion", "words"), (20.0, 10.0), "words", True)
    assert spec.model_weights == (20.0, None)
    author = ConceptSpec(2, ("motion", "words"), (20.0, 10.0), "words", False)
    assert author.model_weights == (20.0, 10.0)
    with pytest.raises(ValueError, match="retain_word_mass"):
        ConceptSpec(2, ("motion", "words"), None, "words", True)


def test_multilayer_with_retained_mass_learns_and_round_trips(tmp_path) -> None:
    rng = np.random.default_rng(1)
    motion = np.repeat(np.arange(3), 20)
    words = np.zeros((60, 6))
    words[np.arange(60), motion] = 2.0  # a motion word
    words[:, 3 + rng.integers(0, 3, 60)] += 1.0  # a function word
    concepts = {"motion": ConceptSpec(3, ("motion", "words"), (30.0, 20.0), "words", True)}
    data = {"motion": np.eye(3)[motion], "words": words}
    model = MultilayerMLDA(
        concepts,
        top=TopConfig(n_categories=3, weight=20.0),
        sampler=SamplerConfig(n_rounds=2, n_iter=15, n_init=2),
        random_state=0,
    ).fit(data)
    assert hungarian_accuracy(motion, model.lower_["motion"].theta_.argmax(1)) == 1.0
    model.save(tmp_path / "mm")
    loaded = MultilayerMLDA.load(tmp_path / "mm")
    assert loaded.concept_specs_["motion"].retain_word_mass
    assert loaded.sampler.n_init == 2
