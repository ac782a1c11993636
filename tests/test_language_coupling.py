"""Coupling of the BHMM and the mMLDA (paper Eq. 11, Algorithm 1, Appendix C)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cogarch.agent_config import SamplerConfig, TopConfig
from cogarch.concepts import ConceptSpec, MultilayerMLDA
from cogarch.language import (
    BHMM,
    Language,
    Vocabulary,
    Weighting,
    concept_scores,
    mutual_information,
    word_concepts,
    word_information,
    word_weights,
)
from cogarch.language.coupling import FUNCTION_WORD
from cogarch.tabletop.names import CONCEPTS
from language_grammar import CONCEPT_OF, corpus, observations, trained

COUNTS = np.array([[30.0, 0.0], [0.0, 20.0], [10.0, 10.0], [5.0, 4.0]])  # (V, K)


def binary_mi(n: np.ndarray, v: int, k: int) -> float:
    """I(v; k) of the 2 × 2 table "token is word v" × "token is in category k", by hand."""
    total = n.sum()
    table = np.array([[n[v, k], n[v].sum() - n[v, k]], [n[:, k].sum() - n[v, k], 0.0]], dtype=float)
    table[1, 1] = total - table.sum()
    p = table / total
    rows, cols = p.sum(axis=1), p.sum(axis=0)
    return sum(
        p[a, b] * math.log(p[a, b] / (rows[a] * cols[b]) + 1e-8)
        for a in range(2)
        for b in range(2)
        if p[a, b] > 0
    )


def test_mutual_information_is_the_binary_event_mi() -> None:
    mi = mutual_information(COUNTS)
    for v in range(4):
        for k in range(2):
            assert mi[v, k] == pytest.approx(binary_mi(COUNTS, v, k), abs=1e-9)
    assert mi[0].max() > mi[3].max() > 0  # a category-specific word tells more
    independent = np.outer([3.0, 1.0], [2.0, 2.0])
    np.testing.assert_allclose(mutual_information(independent), 0.0, atol=1e-7)


def test_concept_scores_threshold_and_map() -> None:
    other = COUNTS[:, ::-1] * [[1.0, 0.1]]  # a second concept
    scores = concept_scores([COUNTS, other], threshold=0.05)
    assert scores.shape == (4, 2)
    assert np.all((scores == 0) | (scores >= 0.05))
    expected = np.stack([mutual_information(c).max(axis=1) for c in (COUNTS, other)], axis=1)
    np.testing.assert_allclose(scores, np.where(expected >= 0.05, expected, 0))
    concepts = word_concepts(scores)
    assert concepts[3] == FUNCTION_WORD and concepts[0] == np.argmax(expected[0])
    with pytest.raises(ValueError, match="vocabulary size"):
        concept_scores([COUNTS, COUNTS[:3]])
    with pytest.raises(ValueError, match="non-negative"):
        concept_scores([-COUNTS])
    with pytest.raises(ValueError, match="all zero"):
        concept_scores([0 * COUNTS])


def test_word_information_is_the_share_of_category_uncertainty_removed() -> None:
    info = word_information([COUNTS])[:, 0]
    assert info[0] == pytest.approx(1.0) and info[1] == pytest.approx(1.0)  # names a category
    assert info[2] == pytest.approx(0.0, abs=1e-2)  # as uncertain as the prior (0.55 / 0.45)
    assert info[3] < 0.05
    assert np.all(word_information([np.c_[COUNTS.sum(1)]]) == 0)  # one category: nothing


@pytest.fixture(scope="module")
def fitted_bhmm() -> BHMM:
    _, language, _, _ = trained(True)
    return language.bhmm


def test_word_weights_state_and_word_normalisation(fitted_bhmm: BHMM) -> None:
    counts = fitted_bhmm.emission_counts_.astype(float)
    hidden = counts[1 : fitted_bhmm.n_states + 1]
    states = fitted_bhmm.states_of("object")
    expected = (counts[states].sum(0) + len(states) * 0.01) / (hidden.sum(0) + 24 * 0.01)
    np.testing.assert_allclose(word_weights(fitted_bhmm, "object"), expected)
    emission = word_weights(fitted_bhmm, "object", weighting=Weighting.WORD)
    assert emission.sum() == pytest.approx(1.0)
    np.testing.assert_array_equal(word_weights(fitted_bhmm, "object", weighting="word"), emission)
    with pytest.raises(ValueError, match="weighting"):
        word_weights(fitted_bhmm, "object", weighting="both")
    with pytest.raises(ValueError, match="unknown concept"):
        word_weights(fitted_bhmm, "colour")


def test_each_concept_gets_its_own_words(fitted_bhmm: BHMM) -> None:
    """P4C: after Algorithm 1 every word weighs most in the concept it names."""
    _, language, _, _ = trained(True)
    weights = {c: language.word_weights(c) for c in language.concepts}
    for word, concept in CONCEPT_OF.items():
        # "tsukame" is only said for a pick-up, which is always rewarded 0: it names both
        allowed = ("motion", "reward") if word == "tsukame" else (concept,)
        v = language.vocabulary.word_id(word)
        assert max(weights[c][v] for c in allowed) > 0.9, word
        assert sum(weights[c][v] > 0.1 for c in language.concepts) == 1, word
    for particle in ("wo", "no", "ha"):
        v = language.vocabulary.word_id(particle)
        assert all(weights[c][v] < 0.1 for c in language.concepts), particle


def test_algorithm1_runs_the_bhmm_every_round_and_reweights_the_words() -> None:
    _, language, model, _ = trained(True)
    # lower → top → BHMM, n rounds
    assert len(language.log_likelihood_) == model.sampler.n_rounds
    _, language2, model2, _ = trained(False)
    assert language2.modules("learn") == [] and language2.edges() == []
    assert language2.log_likelihood_ == []

    def object_word_share(mmlda: MultilayerMLDA) -> float:
        words = mmlda.lower_["object"].feature_counts_[1].sum(axis=0)  # word modality N_kv
        ids = [language.vocabulary.word_id(w) for w, c in CONCEPT_OF.items() if c == "object"]
        return words[ids].sum() / words.sum()

    assert object_word_share(model) > 0.8 > 0.4 > object_word_share(model2)  # w^{wO} vs w^w


def test_online_episodes_accumulate() -> None:
    steps = corpus(60, seed=3)
    vocabulary = Vocabulary.from_sentences(s.text for s in steps)
    bhmm = BHMM(concepts=CONCEPTS, n_iter=20, random_state=0)
    language = Language(vocabulary, bhmm=bhmm, refit_episodes=0)
    spec = {
        "object": ConceptSpec(4, ("vision", "words"), (20.0, 10.0)),
        "motion": ConceptSpec(4, ("motion", "words"), (20.0, 10.0)),
        "reward": ConceptSpec(3, ("reward", "words"), (20.0, 10.0)),
    }
    sampler = SamplerConfig(n_rounds=2, n_iter=10, n_init=1)
    model = MultilayerMLDA(
        spec, top=TopConfig(weight=20.0), sampler=sampler, random_state=0, n_jobs=1
    )
    for episode in (steps[:30], steps[30:]):
        documents = [[s.text] for s in episode]
        documents[0] = []  # a step without an utterance
        data = {**observations(episode, seed=1), "words": language.learn(documents)}
        model.partial_fit(data, couplings=[language])
    assert len(language.sequences_) == 58 and language.bags_.shape == (60, len(vocabulary))
    assert all(p.shape[0] == 60 for p in language.posteriors_.values())
    assert len(language.log_likelihood_) == 4


def test_same_seed_same_learning() -> None:
    runs = [trained.__wrapped__(True, seed=1, n_steps=60) for _ in range(2)]
    (_, first, model_a, _), (_, second, model_b, _) = runs
    assert first.log_likelihood_ == second.log_likelihood_
    np.testing.assert_array_equal(first.bhmm.state_concepts_, second.bhmm.state_concepts_)
    np.testing.assert_array_equal(model_a.top_.theta_, model_b.top_.theta_)


def test_language_save_load(tmp_path) -> None:
    _, language, _, _ = trained(True)
    language.save(tmp_path / "language")
    loaded = Language.load(tmp_path / "language")
    assert loaded.vocabulary == language.vocabulary
    for concept in language.concepts:
        np.testing.assert_array_equal(loaded.word_weights(concept), language.word_weights(concept))
    assert [s.tolist() for s in loaded.sequences_] == [s.tolist() for s in language.sequences_]
    np.testing.assert_array_equal(loaded.posteriors_["reward"], language.posteriors_["reward"])
    _, model2_language, _, _ = trained(False)
    model2_language.save(tmp_path / "model2")
    assert Language.load(tmp_path / "model2").bhmm is None

    meta_file = tmp_path / "language" / "model.json"
    meta = json.loads(meta_file.read_text())
    meta_file.write_text(json.dumps({**meta, "vocabulary": {"words": ["a", "a"]}}))
    with pytest.raises(ValueError, match="corrupt language module"):
        Language.load(tmp_path / "language")
    meta_file.write_text(json.dumps({**meta, "kind": "BHMM"}))
    with pytest.raises(ValueError, match="not a 'Language'"):
        Language.load(tmp_path / "language")


def test_bad_language_configuration() -> None:
    vocabulary = Vocabulary(["boru"])
    with pytest.raises(ValueError, match="the vocabulary is empty: a BHMM needs words"):
        Language(Vocabulary(), bhmm=BHMM(concepts=CONCEPTS))
    assert Language(Vocabulary()).concepts == ()  # concepts without words need none
    with pytest.raises(ValueError, match="weighting"):
        Language(vocabulary, bhmm=BHMM(concepts=CONCEPTS), weighting="both")
    with pytest.raises(TypeError):
        Language(vocabulary, BHMM(concepts=CONCEPTS))  # type: ignore[misc]
    with pytest.raises(ValueError, match="list of utterances"):
        Language(vocabulary).learn(["boru"])
    with pytest.raises(ValueError, match="no BHMM"):
        Language(vocabulary).word_weights("object")
