"""Tests of the temporal module (paper §6): transitions between top concepts, the P6 / P7
messages that join them to the top concept, learning with the model, and persistence.

The model tests reuse the planted episodes of ``tests/test_agent.py`` (the desk protocol with
random actions, the simulated partner's rewards and words) and its small configuration.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.errors import ConfigError, InputError, ModelFileError
from cogarch.names import TOP
from cogarch.tabletop.world.partner import LEXICON
from cogarch.temporal import Temporal, Transitions
from test_agent import CONFIG, N_TOP, make_episode, step

ENABLED = CONFIG.with_changes({"temporal": {"enabled": True}})


def one_hot(labels: list[int], k: int = 3, mass: float = 0.9) -> np.ndarray:
    """Posteriors with ``mass`` on each label and the rest spread evenly."""
    p = np.full((len(labels), k), (1 - mass) / (k - 1))
    p[np.arange(len(labels)), labels] = mass
    return p


# ---------------------------------------------------------------------------- Transitions


def test_counts_are_the_assigned_transitions_within_each_sequence():
    t = Transitions(3, gamma=0.5).partial_fit(one_hot([0, 1, 1, 2, 0, 2]), [4, 2])
    expected = np.zeros((3, 3))
    for i, j in [(0, 1), (1, 1), (1, 2), (0, 2)]:  # not 2 -> 0: that crosses the sequences
        expected[i, j] += 1
    np.testing.assert_array_equal(t.counts_, expected)
    assert t.n_sequences_ == 2
    # the posterior mean of each Dirichlet row
    np.testing.assert_allclose(t.transition_[1], (expected[1] + 0.5) / (2 + 1.5))
    np.testing.assert_allclose(t.transition_[2], np.full(3, 1 / 3))  # never left: the prior
    np.testing.assert_allclose(t.transition_.sum(axis=1), 1.0)


def test_online_counting_equals_counting_at_once():
    rng = np.random.default_rng(0)
    posteriors = rng.dirichlet(np.ones(4), size=30)
    lengths = [10, 12, 8]
    at_once = Transitions(4).fit(posteriors, lengths)
    online = Transitions(4)
    start = 0
    for n in lengths:
        online.partial_fit(posteriors[start : start + n], [n])
        start += n
    np.testing.assert_array_equal(online.counts_, at_once.counts_)
    assert online.n_sequences_ == at_once.n_sequences_ == 3


def test_predict_is_the_belief_times_the_transitions():
    t = Transitions(3, gamma=0.1).partial_fit(one_hot([0, 1, 0, 1, 2]), [5])
    belief = np.array([0.2, 0.5, 0.3])
    np.testing.assert_allclose(t.predict(belief), belief @ t.transition_)
    assert t.predict(one_hot([0, 1])).shape == (2, 3)


@pytest.mark.parametrize(
    "posteriors, lengths, match",
    [
        (np.ones((4, 2)), [4], "shape"),
        (-np.ones((4, 3)), [4], "non-negative"),
        (np.ones((4, 3)), [3], "do not split"),
        (np.ones((4, 3)), [4, 0], "do not split"),
    ],
)
def test_bad_posteriors_or_lengths_are_input_errors(posteriors, lengths, match):
    with pytest.raises(InputError, match=match):
        Transitions(3).partial_fit(posteriors, lengths)


def test_transitions_save_and_load(tmp_path):
    t = Transitions(3, gamma=0.2).partial_fit(one_hot([0, 2, 1, 1]), [4])
    t.save(tmp_path / "t")
    loaded = Transitions.load(tmp_path / "t")
    np.testing.assert_array_equal(loaded.counts_, t.counts_)
    assert (loaded.gamma, loaded.n_sequences_) == (0.2, 1)
    meta = json.loads((tmp_path / "t" / "model.json").read_text())
    meta["params"]["n_states"] = 4
    (tmp_path / "t" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ModelFileError, match="counts of shape"):
        Transitions.load(tmp_path / "t")


# ---------------------------------------------------------------------------- P7


def test_prior_predicts_each_step_from_the_step_before():
    t = Transitions(3).partial_fit(one_hot([0, 1, 2, 0, 1, 2]), [6])
    temporal = Temporal(t)
    temporal.stage([2, 2])
    assert temporal.prior(None) is None  # nothing to predict from yet: no message
    theta = one_hot([0, 1, 2, 0])
    prior = temporal.prior(theta)
    np.testing.assert_allclose(prior[[0, 2]], 1 / 3)  # the first step of each sequence
    np.testing.assert_allclose(prior[1], t.predict(theta[0]))
    np.testing.assert_allclose(prior[3], t.predict(theta[2]))
    # the step before the first, when the caller knows it; a tempered message
    tempered = Temporal(t, weight=0.5)
    tempered.stage([1], previous=theta[0])
    expected = np.sqrt(t.predict(theta[0]))
    np.testing.assert_allclose(tempered.prior(None)[0], expected / expected.sum())


def test_an_empty_module_sends_nothing():
    temporal = Temporal(Transitions(3))
    temporal.stage([3], previous=np.ones(3) / 3)
    assert temporal.prior(one_hot([0, 1, 2])) is None


# ---------------------------------------------------------------------------- with the model


@pytest.fixture(scope="module")
def episodes():
    return [make_episode(30, seed)[0] for seed in (1, 2)]


@pytest.fixture(scope="module")
def enabled(episodes) -> IntegratedModel:
    model = IntegratedModel(LEXICON.words, ENABLED, random_state=0)
    for episode in episodes:
        model.learn_episode(episode)
    return model


def test_learnt_online_with_the_model(enabled, episodes):
    counts = enabled.temporal_.transitions.counts_
    assert counts.sum() == sum(len(e) - 1 for e in episodes)
    # the same counts as counting every learnt step's posterior at the end: each step's
    # posterior stays as it was learnt (the online rule)
    again = Transitions(N_TOP).fit(enabled.learnt_posteriors()[TOP], [len(e) for e in episodes])
    np.testing.assert_array_equal(again.counts_, counts)
    assert enabled.transitions() is enabled.temporal_.transitions


def test_disabled_the_transitions_are_counted_from_the_learnt_steps(episodes):
    model = IntegratedModel(LEXICON.words, CONFIG, random_state=0)
    for episode in episodes:
        model.learn_episode(episode)
    assert model.temporal_ is None
    labels = model.learnt_posteriors()[TOP].argmax(axis=1)
    expected = np.zeros((N_TOP, N_TOP))
    start = 0
    for e in episodes:
        rows = np.arange(start, start + len(e) - 1)
        np.add.at(expected, (labels[rows], labels[rows + 1]), 1)
        start += len(e)
    np.testing.assert_array_equal(model.transitions().counts_, expected)


def test_the_prior_reaches_the_top_concept(enabled, episodes):
    """A temporal module sure that every step is followed by concept 0 moves the recognised
    top concept of every step (but the first) to it, from the second recognition round on."""
    certain = Transitions(N_TOP)
    certain.counts_[:, 0] = 1e6
    certain.n_sequences_ = 1
    episode = episodes[0]
    saved = enabled.temporal_  # the fixture is shared: put its module back afterwards
    try:
        sampler = enabled.concepts_.sampler
        enabled.concepts_.sampler = dataclasses.replace(sampler, n_recognition_rounds=2)
        enabled.temporal_ = Temporal(certain, weight=1.0)
        forced = enabled.categorize(episode)[TOP].argmax(axis=1)
        enabled.temporal_ = None
        free = enabled.categorize(episode)[TOP].argmax(axis=1)
    finally:
        enabled.temporal_ = saved
        enabled.concepts_.sampler = sampler
    assert np.all(forced[1:] == 0)
    assert np.mean(free == 0) < 0.5


def test_save_and_load_keep_the_temporal_module(enabled, episodes, tmp_path):
    enabled.save(tmp_path / "model")
    assert (tmp_path / "model" / "temporal" / "model.json").is_file()
    loaded = IntegratedModel.load(tmp_path / "model")
    np.testing.assert_array_equal(
        loaded.temporal_.transitions.counts_, enabled.temporal_.transitions.counts_
    )
    assert loaded.temporal_.weight == enabled.temporal_.weight
    # the random streams were saved too: the same state, with the same prior from before
    previous = enabled.state(step(episodes[0], 0))
    enabled.save(tmp_path / "again")
    loaded = IntegratedModel.load(tmp_path / "again")
    np.testing.assert_array_equal(
        loaded.state(step(episodes[0], 1), previous=previous),
        enabled.state(step(episodes[0], 1), previous=previous),
    )


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"gamma": 0.0}, "temporal.gamma: must be > 0"),
        ({"horizon": 0}, "temporal.horizon: must be >= 1"),
        ({"policy_weight": -1.0}, "temporal.policy_weight: must be >= 0"),
        ({"enabled": "yes"}, "temporal.enabled: must be true or false"),
        ({"steps": 3}, "temporal.steps: unknown key"),
    ],
)
def test_temporal_config_is_validated(changes, match):
    with pytest.raises(ConfigError, match=match):
        CONFIG.with_changes({"temporal": changes})
