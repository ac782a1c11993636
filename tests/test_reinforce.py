"""REINFORCE (paper Eqs. 4–7): gradient, update direction, learning a bandit, persistence."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.policy import Reinforce


def _log_pi(weights: np.ndarray, state: np.ndarray, action: int) -> float:
    logits = weights @ state
    return float(logits[action] - np.log(np.exp(logits - logits.max()).sum()) - logits.max())


def test_update_is_the_closed_form_gradient_step_checked_by_finite_differences() -> None:
    """Eqs. 6–7: λ moves by η Σ_t (R_t − b̄) ∇ log π(k_t | ẑ_{t−1}), with b̄ the mean reward."""
    rng = np.random.default_rng(3)
    policy = Reinforce(n_states=5, learning_rate=0.5, init_scale=0.5, random_state=1)
    states = rng.dirichlet(np.ones(5), size=3)
    nexts = np.eye(5)[[2, 0, 4]]
    rewards = np.array([1.0, -1.0, 0.5])
    advantage = rewards - rewards.mean()

    def objective(w: np.ndarray) -> float:
        rows = zip(advantage, states, nexts, strict=True)
        return sum(a * _log_pi(w, s, int(n.argmax())) for a, s, n in rows)

    before = policy.weights_.copy()
    numeric = np.zeros_like(before)
    eps = 1e-6
    for i in range(5):
        for j in range(5):
            w = before.copy()
            w[i, j] += eps
            up = objective(w)
            w[i, j] -= 2 * eps
            numeric[i, j] = (up - objective(w)) / (2 * eps)
    policy.update(states, nexts, rewards)
    np.testing.assert_allclose((policy.weights_ - before) / 0.5, numeric, atol=1e-7)


def test_policy_is_a_distribution_for_single_and_batched_states() -> None:
    policy = Reinforce(n_states=4, init_scale=1.0, random_state=0)
    state = np.array([0.1, 0.2, 0.3, 0.4])
    pi = policy.policy(state)
    assert pi.shape == (4,) and np.isclose(pi.sum(), 1.0) and np.all(pi > 0)
    batch = policy.policy(np.stack([state, state[::-1]]))
    np.testing.assert_allclose(batch[0], pi)


def test_update_raises_the_probability_of_rewarded_transitions() -> None:
    policy = Reinforce(n_states=3, learning_rate=0.5, random_state=0)
    s = np.array([[1.0, 0.0, 0.0]] * 4)
    nxt = np.eye(3)[[1, 2, 1, 2]]
    before = policy.policy(s[0])
    policy.update(s, nxt, np.array([1.0, -1.0, 1.0, -1.0]))
    after = policy.policy(s[0])
    assert after[1] > before[1] and after[2] < before[2]


def test_learns_a_contextual_bandit() -> None:
    """From state i the rewarded next concept is (i + 1) mod K; the policy must find it."""
    k, rng = 4, np.random.default_rng(0)
    policy = Reinforce(n_states=k, learning_rate=0.2, random_state=0)
    for _ in range(60):
        states = np.eye(k)[rng.integers(0, k, size=50)]
        actions = np.array([rng.choice(k, p=policy.policy(s)) for s in states])
        rewards = (actions == (states.argmax(1) + 1) % k).astype(float)
        policy.update(states, np.eye(k)[actions], rewards)
    best = policy.policy(np.eye(k)).argmax(axis=1)
    np.testing.assert_array_equal(best, (np.arange(k) + 1) % k)


def test_same_seed_same_parameters_and_save_load_round_trip(tmp_path) -> None:
    a, b = Reinforce(6, random_state=7), Reinforce(6, random_state=7)
    np.testing.assert_array_equal(a.weights_, b.weights_)
    a.update(np.eye(6), np.eye(6)[::-1], np.arange(6.0))
    a.save(tmp_path / "policy")
    loaded = Reinforce.load(tmp_path / "policy")
    np.testing.assert_array_equal(loaded.weights_, a.weights_)
    assert loaded.learning_rate == a.learning_rate


@pytest.mark.parametrize(
    ("states", "next_states", "rewards", "message"),
    [
        (np.ones((2, 3)), np.ones((2, 3)), np.zeros(2), "shape"),
        (np.ones((2, 4)), np.ones((3, 4)), np.zeros(2), "disagree"),
        (np.ones((2, 4)), np.ones((2, 4)), np.array([0.0, np.nan]), "finite"),
        (-np.ones((2, 4)), np.ones((2, 4)), np.zeros(2), "non-negative"),
    ],
)
def test_bad_input_is_named(states, next_states, rewards, message) -> None:
    with pytest.raises(ValueError, match=message):
        Reinforce(4, random_state=0).update(states, next_states, rewards)
    with pytest.raises(ValueError, match="n_states"):
        Reinforce(0)
