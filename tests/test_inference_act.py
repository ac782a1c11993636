"""Reading a motion off a predicted motion modality (Eq. 1): one-hot rows as in the paper, and
histogram rows through the robot's motor repertoire (``AgentConfig.label_rows``)."""

from __future__ import annotations

import numpy as np
import pytest

import cogarch.agent as agent_module
import cogarch.inference.act as act
from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig
from cogarch.errors import ConfigError, InputError
from cogarch.experience import Episode
from cogarch.inference import label_distribution, motion_distribution
from cogarch.inference.act import mixture_shares
from cogarch.matching import hungarian_accuracy
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.names import MOTIONS, REWARD_SIGNS
from spying import record_keywords

N_BINS = 24


def repertoire() -> np.ndarray:
    """Nominal rows of four motor programs: a shared part (home, the way out and back) and a
    part of their own, 40 counts each."""
    rows = np.zeros((len(MOTIONS), N_BINS))
    rows[:, :4] = 5.0  # shared by every motion
    for m in range(len(MOTIONS)):
        rows[m, 4 + 5 * m : 9 + 5 * m] = 4.0
    return rows


def episode(seed: int, n: int = 60, histogram: bool = True) -> tuple[Episode, np.ndarray]:
    """Steps with a random motion each; the motion row is a noisy execution of its program (or
    the paper's one-hot); vision and reward carry no information."""
    rng = np.random.default_rng(seed)
    motions = rng.integers(len(MOTIONS), size=n)
    rows = repertoire()
    noisy = rows[motions] + rng.uniform(0.0, 1.0, (n, N_BINS))  # execution noise
    draws = np.stack([rng.multinomial(40, noisy[i] / noisy[i].sum()) for i in range(n)])
    motion = np.asarray(
        [draws[i] if histogram else np.eye(len(MOTIONS))[motions[i]] for i in range(n)],
        dtype=np.float64,
    )
    observations = {
        "vision": rng.multinomial(20, np.full(8, 1 / 8), size=n).astype(np.float64),
        "motion": motion,
        "reward": np.eye(len(REWARD_SIGNS))[np.ones(n, dtype=int)],
    }
    return Episode(observations, [()] * n, np.zeros(n)), motions


def model(histogram: bool, seed: int = 0) -> tuple[IntegratedModel, np.ndarray]:
    """A small model without words that learnt one episode; ``histogram``: the motion modality
    is a histogram and the configuration holds the repertoire."""
    concept = {"n_categories": 4, "word_modality": None}
    config = AgentConfig.from_dict(
        {
            "concepts": {
                "object": {**concept, "modalities": {"vision": 100.0}},
                "motion": {**concept, "modalities": {"motion": 100.0}},
                "reward": {**concept, "n_categories": 3, "modalities": {"reward": 100.0}},
            },
            "top": {"n_categories": 6},
            "language": {"enabled": False},
            "sampler": {"n_iter": 30, "n_rounds": 2, "n_init": 2},
            "label_rows": {"motion": repertoire().tolist()} if histogram else {},
            "labels": AGENT.to_dict()["labels"],
            "action": AGENT.to_dict()["action"],
        }
    )
    m = IntegratedModel(["dummy"], config, random_state=seed)
    data, motions = episode(seed + 1, histogram=histogram)
    m.learn_episode(data)
    return m, motions


@pytest.fixture(scope="module")
def histogram_model() -> tuple[IntegratedModel, np.ndarray]:
    return model(histogram=True)


def test_mixture_shares_recover_the_proportions() -> None:
    rng = np.random.default_rng(0)
    components = rng.uniform(0.0, 1.0, (3, 10)) * (rng.uniform(size=(3, 10)) < 0.6)
    q = components / components.sum(axis=1, keepdims=True)
    shares = np.array([[0.7, 0.2, 0.1], [0.0, 0.5, 0.5], [1.0, 0.0, 0.0]])
    found = mixture_shares(shares @ q, components)
    np.testing.assert_allclose(found, shares, atol=2e-3)  # EM creeps to the boundary
    np.testing.assert_allclose(found.sum(axis=1), 1.0)


def test_one_hot_components_give_the_distribution_itself_exactly() -> None:
    """With the paper's one-hot motion, π_k = φ_k bit for bit: Eq. 1 as before."""
    rng = np.random.default_rng(1)
    phi = rng.dirichlet(np.ones(4), size=5)
    assert np.array_equal(mixture_shares(phi, np.eye(4)), phi)
    phi3 = rng.dirichlet(np.ones(3), size=2)  # three values: 1/3 is not exact, ones are
    assert np.array_equal(mixture_shares(phi3, np.eye(3)), phi3)


def test_one_hot_motion_reads_as_before() -> None:
    """``rows=None`` (a one-hot modality) gives Σ_k P(k | z̄) φ_k normalised, as the paper's
    Eq. 1, to the last bit."""
    m, _ = model(histogram=False)
    concepts, action = m.concepts_, m.config.action
    z_bar = np.random.default_rng(2).dirichlet(np.ones(6))
    predicted = concepts.predict_concept("motion", z_bar)
    old = concepts.predict_modality("motion", "motion", predicted)
    assert np.array_equal(motion_distribution(concepts, z_bar, action), old / old.sum())


def test_histogram_categories_read_as_their_motor_programs(histogram_model) -> None:
    m, motions = histogram_model
    concepts = m.concepts_
    rows = np.asarray(m.config.label_rows["motion"])
    per_category = label_distribution(concepts, "motion", "motion", np.eye(4), rows)
    assert per_category.shape == (4, len(MOTIONS))
    np.testing.assert_allclose(per_category.sum(axis=1), 1.0)
    learnt = m.learnt_posteriors()["motion"].argmax(axis=1)
    assert hungarian_accuracy(motions, learnt) >= 0.95  # the planted programs are found
    # Each category reads as the program whose executions it holds (the noise, spread over
    # every bin, reads as a little of every program).
    for k in range(4):
        held = np.bincount(motions[learnt == k], minlength=4)
        assert per_category[k].argmax() == held.argmax() and per_category[k].max() > 0.7
    # Eq. 1 through the repertoire: a distribution over the four motions.
    p = motion_distribution(concepts, np.full(6, 1 / 6), m.config.action, rows)
    assert p.shape == (len(MOTIONS),) and p.sum() == pytest.approx(1.0)


def test_the_agent_acts_through_its_repertoire(histogram_model) -> None:
    """Holding, the agent draws its motion from Eq. 1 read through ``label_rows``."""
    m, _ = histogram_model
    z_bar = np.random.default_rng(3).dirichlet(np.ones(6))
    rows = np.asarray(m.config.label_rows["motion"])
    expected = motion_distribution(m.concepts_, z_bar, m.config.action, rows)
    drawn = [m.act(z_bar, None, holding=True) for _ in range(400)]
    assert {index for index, _ in drawn} == {0}
    counts = np.bincount([motion for _, motion in drawn], minlength=len(MOTIONS))
    np.testing.assert_allclose(counts / 400, expected, atol=0.08)
    with pytest.raises(InputError, match="nominal rows"):
        label_distribution(m.concepts_, "motion", "motion", np.eye(4), np.eye(4))


def test_label_rows_round_trip_and_are_validated() -> None:
    rows = repertoire().tolist()
    config = AGENT.with_changes({"label_rows": {"motion": rows}})
    again = AgentConfig.from_dict(config.to_dict())
    assert again == config and np.array_equal(np.asarray(again.label_rows["motion"]), rows)
    with pytest.raises(ConfigError, match=r"label_rows.motion: needs one row per label \(4\)"):
        AGENT.with_changes({"label_rows": {"motion": rows[:3]}})
    with pytest.raises(ConfigError, match="non-negative"):
        AGENT.with_changes({"label_rows": {"motion": [[-1.0] * 4] * 4}})
    with pytest.raises(ConfigError, match="one length"):
        AGENT.with_changes({"label_rows": {"motion": [[1.0], [1.0, 2.0], [1.0], [1.0]]}})
    with pytest.raises(ConfigError, match="has no labels"):
        AGENT.with_changes({"label_rows": {"touch": [[1.0]]}})


def test_motion_credit_reads_a_sensed_motion_through_the_repertoire(monkeypatch) -> None:
    """REINFORCE's credit of the motion done (``policy.credit = "action"``) with the motion
    sensed as a histogram: a step's likelihood under every top concept is its histogram's
    mixture of the motor programs through Eq. 1's table, and a step that sensed no motion
    (a pick-up while holding) has the same likelihood under every concept, so it credits none."""
    m, _ = model(histogram=True)
    data, _ = episode(seed=7, n=20)
    data.observations["motion"][5] = 0.0  # nothing moved
    seen = record_keywords(monkeypatch, m.policy_, "update")
    m.learn_episode(data)
    rows = np.asarray(m.config.label_rows["motion"])
    table = motion_distribution(m.concepts_, np.eye(6), m.config.action, rows)  # (K, L)
    done = np.concatenate([e.observations["motion"][1:] for e in m.episodes_])
    likelihood = seen["action_likelihood"]
    assert likelihood.shape == (len(done), 6)
    still = done.sum(axis=1) == 0
    assert still.sum() == 1
    np.testing.assert_allclose(likelihood[still], 1.0 / len(MOTIONS))
    moved = done[~still] / done[~still].sum(axis=1, keepdims=True)
    # each episode's mixture is found by its own EM, to within EM's tolerance of this one's
    expected = mixture_shares(moved, rows) @ table.T
    np.testing.assert_allclose(likelihood[~still], expected, rtol=0.0, atol=1e-6)


def test_each_episodes_sensed_motions_are_read_once(monkeypatch) -> None:
    """The motion credit reads every earlier episode's motions as the mixture found when that
    episode was first credited: each later update solves only the new episode's steps (a
    refit's re-learning of the policy, one update per episode, none), so the cost of the
    update does not grow with the steps learnt; a loaded model reads them the same way."""
    m, _ = model(histogram=True)
    solved: list[int] = []
    real = agent_module.mixture_shares
    monkeypatch.setattr(
        agent_module, "mixture_shares", lambda rows, q: solved.append(len(rows)) or real(rows, q)
    )
    for seed in (7, 8, 9):
        m.learn_episode(episode(seed, n=20)[0])
    assert solved == [19, 19, 19]


def test_a_concepts_shares_are_remembered_read_only_and_exact(monkeypatch) -> None:
    """label_distribution's shares of a frozen concept are solved once: the same φ and rows
    (equal arrays, not the same objects) give the remembered, read-only result."""
    rng = np.random.default_rng(7)
    phi = rng.dirichlet(np.ones(6), size=3)
    rows = rng.integers(0, 4, size=(4, 6)).astype(float) + np.eye(4, 6)
    calls = []
    monkeypatch.setattr(act, "mixture_shares", lambda p, r: calls.append(1) or mixture_shares(p, r))
    first = act._category_shares(phi, rows)
    again = act._category_shares(phi.copy(), rows.copy())
    assert len(calls) == 1 and again is first and not first.flags.writeable
    assert np.array_equal(first, mixture_shares(phi, rows))
    changed = phi.copy()
    changed[0] = changed[0][::-1]
    act._category_shares(changed, rows)
    assert len(calls) == 2
