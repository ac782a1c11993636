"""Sentence generation (Fig. 5D, Appendix D): observation → concepts → states → words."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.concepts import MultilayerMLDA
from cogarch.language import Language, describe, word_bigram
from language_grammar import corpus, observations, parse, trained


@pytest.fixture(scope="module")
def described():
    _, language, model, _ = trained(True)
    steps = corpus(30, seed=50)
    return steps, describe(model, language, observations(steps, seed=200), random_state=0)


def test_sentences_are_grammatical_and_describe_the_observation(described) -> None:
    steps, descriptions = described
    parses = [parse(list(d.words)) for d in descriptions]
    assert sum(p is not None for p in parses) == len(steps)  # grammatical
    truths = [(s.category, s.motion, s.sign) for s in steps]
    named_right = [
        p is not None and all(said in (None, true) for said, true in zip(p, t, strict=True))
        for p, t in zip(parses, truths, strict=True)
    ]
    assert np.mean(named_right) >= 0.9  # nothing wrong is said
    assert np.mean([p == t for p, t in zip(parses, truths, strict=True)]) >= 0.8  # all named


def test_description_carries_states_and_score(described) -> None:
    _, descriptions = described
    for d in descriptions:
        assert d.sentence == " ".join(d.words)
        assert d.states[0] == 0 and len(d.states) == len(d.words) + 2
        assert np.isfinite(d.score)


def test_same_seed_same_sentences(tmp_path) -> None:
    """Two copies of a saved model (same generator state) describe identically."""
    _, language, model, _ = trained(True)
    model.save(tmp_path / "mmlda")
    language.save(tmp_path / "language")
    data = observations(corpus(5, seed=51), seed=201)
    runs = [
        describe(
            MultilayerMLDA.load(tmp_path / "mmlda"),
            Language.load(tmp_path / "language"),
            data,
            random_state=3,
        )
        for _ in range(2)
    ]
    assert runs[0] == runs[1]


def test_word_bigram_is_normalised() -> None:
    log_p = word_bigram([np.array([0, 1]), np.array([1])], n_words=2)
    np.testing.assert_allclose(np.exp(log_p).sum(axis=1), 1.0)
    assert np.argmax(log_p[2]) in (0, 1) and log_p[0, 1] > log_p[0, 0]  # BOS row, 0 → 1


def test_bad_requests_are_clear_errors() -> None:
    _, language, model, _ = trained(True)
    _, model2_language, model2, _ = trained(False)
    data = observations(corpus(2, seed=52), seed=202)
    with pytest.raises(ValueError, match="learnt BHMM"):
        describe(model2, model2_language, data)
    with pytest.raises(ValueError, match="must not contain 'words'"):
        describe(model, language, {**data, "words": np.ones((2, len(language.vocabulary)))})
    with pytest.raises(ValueError, match=">= 1"):
        describe(model, language, data, n_samples=0)
