"""REINFORCE (paper Eqs. 4–7): gradient, update direction, learning a bandit, persistence, and
the departures from the printed rule (credit of the action done, averaging, start, entropy)."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.policy import Reinforce
from cogarch.policy.reinforce import Averaging, Start


def _log_pi(weights: np.ndarray, state: np.ndarray, action: int) -> float:
    logits = weights @ state
    return float(logits[action] - np.log(np.exp(logits - logits.max()).sum()) - logits.max())


def _numeric_gradient(objective, weights: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    numeric = np.zeros_like(weights)
    for index in np.ndindex(weights.shape):
        w = weights.copy()
        w[index] += eps
        up = objective(w)
        w[index] -= 2 * eps
        numeric[index] = (up - objective(w)) / (2 * eps)
    return numeric


def _batch(k: int, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    states = rng.dirichlet(np.ones(k), size=n)
    return states, np.eye(k)[rng.integers(0, k, size=n)], rng.normal(size=n)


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
    numeric = _numeric_gradient(objective, before)
    policy.update(states, nexts, rewards)
    np.testing.assert_allclose((policy.weights_ - before) / 0.5, numeric, atol=1e-7)


def _softmax_rows(logits: np.ndarray) -> np.ndarray:
    e = np.exp(logits - logits.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def test_motion_credit_is_the_likelihood_ratio_gradient_of_the_action_done() -> None:
    """With ``L_tk = P(a_t | k)`` the step is η Σ_t (R_t − b̄) ∇ log Σ_k π_k L_tk: REINFORCE on
    the action the robot sampled from Eq. 1 (here 3 motions under 5 top concepts)."""
    rng = np.random.default_rng(4)
    policy = Reinforce(n_states=5, learning_rate=0.5, init_scale=0.5, random_state=2)
    states, nexts, rewards = _batch(5, 6, seed=5)
    motion_of = rng.dirichlet(np.ones(3), size=5)  # P(motion | top concept k)
    likelihood = motion_of[:, rng.integers(0, 3, size=6)].T
    advantage = rewards - rewards.mean()

    def objective(w: np.ndarray) -> float:
        p_action = (_softmax_rows(states @ w.T) * likelihood).sum(axis=1)
        return float(advantage @ np.log(p_action))

    before = policy.weights_.copy()
    numeric = _numeric_gradient(objective, before)
    policy.update(states, nexts, rewards, action_likelihood=likelihood)
    np.testing.assert_allclose((policy.weights_ - before) / 0.5, numeric, atol=1e-7)
    with pytest.raises(ValueError, match="disagree"):
        policy.update(states, nexts, rewards, action_likelihood=likelihood[:3])


def test_entropy_bonus_is_the_gradient_of_the_policy_entropy() -> None:
    """β > 0 adds β Σ_t ∇ H(π(· | ẑ_{t−1})) to Eq. 7 (Williams & Peng 1991)."""
    policy = Reinforce(
        n_states=4, learning_rate=0.5, init_scale=1.0, entropy_weight=0.3, random_state=3
    )
    states, nexts, rewards = _batch(4, 5, seed=6)
    advantage = rewards - rewards.mean()

    def objective(w: np.ndarray) -> float:
        pi = _softmax_rows(states @ w.T)
        log_likelihood = np.log(pi[np.arange(5), nexts.argmax(axis=1)])
        return float(advantage @ log_likelihood - 0.3 * (pi * np.log(pi)).sum())

    before = policy.weights_.copy()
    numeric = _numeric_gradient(objective, before)
    policy.update(states, nexts, rewards)
    np.testing.assert_allclose((policy.weights_ - before) / 0.5, numeric, atol=1e-7)


def _trap(action_likelihood: bool) -> list[float]:
    """The trap the experiment fell into: holding a shaken spray can (state 0), the policy picks
    top concept 1 with π ≈ 0.99, in which shaking it (+1) and cleaning it up (+1) were merged, so
    Eq. 1 from it shakes 98 % of the time. Shaking again pays 0 and lands in concept 0; cleaning
    up pays 1 and lands in concept 1; concept 2 cleans up (99 %). Each round learns 49 steps.
    Returns the share of clean-ups in every round."""
    k, rng = 4, np.random.default_rng(0)
    motion_of = np.array([[0.99, 0.01], [0.98, 0.02], [0.01, 0.99], [0.5, 0.5]])  # shake, clean
    policy = Reinforce(k, learning_rate=1.0, random_state=0)
    policy.weights_[1, 0] = 6.0
    state, shares = np.eye(k)[0], []
    for _ in range(12):
        motions = rng.random(49) < policy.policy(state) @ motion_of[:, 1]  # True: clean up
        rewards = motions.astype(float)
        nexts = np.eye(k)[np.where(motions, 1, 0)]
        likelihood = motion_of[:, motions.astype(int)].T if action_likelihood else None
        policy.update(np.tile(state, (49, 1)), nexts, rewards, action_likelihood=likelihood)
        shares.append(float(rewards.mean()))
    return shares


def test_crediting_the_motion_done_escapes_the_trap_where_eq7_stays() -> None:
    """Eq. 7's label reinforces the trap: a failed shake is labelled concept 0, and its negative
    advantage raises every other logit in proportion to π, i.e. concept 1's; the rare clean-up
    is labelled concept 1 as well. Crediting the motion done moves π to concept 2."""
    printed, motion = _trap(False), _trap(True)
    assert max(printed) < 0.15 and np.mean(printed[-4:]) < 0.1
    assert np.mean(motion[-4:]) > 0.9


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
    assert loaded.learning_rate == a.learning_rate and loaded.averaging is Averaging.SUM
    other = Reinforce(6, averaging="episodes", start="initial", entropy_weight=0.5, random_state=7)
    other.update(np.eye(6), np.eye(6)[::-1], np.arange(6.0))
    other.save(tmp_path / "other")
    again = Reinforce.load(tmp_path / "other")
    assert (again.averaging, again.start, again.entropy_weight) == ("episodes", "initial", 0.5)
    np.testing.assert_array_equal(again.initial_weights_, other.initial_weights_)
    # a policy saved before the initial weights were kept (it stepped from the previous λ)
    arrays = np.load(tmp_path / "policy" / "arrays.npz")
    np.savez(tmp_path / "policy" / "arrays.npz", weights=arrays["weights"])
    np.testing.assert_array_equal(Reinforce.load(tmp_path / "policy").weights_, a.weights_)


def test_averaging_over_episodes_keeps_the_step_as_episodes_accumulate() -> None:
    """Eq. 7's sum over the episodes learnt so far, or its mean: the same transitions of 5
    episodes move λ a fifth as far averaged as summed, and one episode alike."""
    states, nexts, rewards = _batch(4, 20, seed=1)
    steps = {}
    for averaging in Averaging:
        for n in (1, 5):
            policy = Reinforce(4, averaging=averaging, random_state=0)
            before = policy.weights_.copy()
            policy.update(states, nexts, rewards, n_episodes=n)
            steps[averaging, n] = policy.weights_ - before
    np.testing.assert_allclose(steps[Averaging.EPISODES, 1], steps[Averaging.SUM, 1])
    np.testing.assert_allclose(steps[Averaging.SUM, 5], steps[Averaging.SUM, 1])
    np.testing.assert_allclose(steps[Averaging.EPISODES, 5], steps[Averaging.SUM, 1] / 5)
    with pytest.raises(ValueError, match="n_episodes"):
        Reinforce(4, random_state=0).update(states, nexts, rewards, n_episodes=0)


def test_start_initial_steps_from_the_initial_weights_every_time() -> None:
    """Algorithm 1 read literally: λ set to its initial value, then one step of Eq. 6, so after
    any history λ is the initial value plus one step on the latest batch."""
    first, second = _batch(4, 10, seed=2), _batch(4, 10, seed=3)
    refit = Reinforce(4, start=Start.INITIAL, init_scale=0.3, random_state=0)
    fresh = Reinforce(4, init_scale=0.3, random_state=0)
    refit.update(*first).update(*second)
    fresh.update(*second)
    np.testing.assert_allclose(refit.weights_, fresh.weights_)
    accumulated = Reinforce(4, init_scale=0.3, random_state=0).update(*first).update(*second)
    assert not np.allclose(accumulated.weights_, fresh.weights_)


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
