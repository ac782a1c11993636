"""REINFORCE over the top-level concept (paper Eqs. 4–7, Williams 1992).

The state is the top-concept posterior ``ẑ_t`` (Eq. 3) and the action the next top concept.
With ``ψ(e_k, ẑ) = e_k ⊗ ẑ`` (Eq. 5) the K² parameters λ reshape to a ``(K, K)`` matrix Λ and the
policy is ``π(k | ẑ) = softmax(Λ ẑ)_k`` (Eq. 4). The update (Eqs. 6–7) uses immediate rewards
minus the mean-reward baseline:

    λ ← λ + η Σ_e Σ_t (R_t − b̄) ∇_λ log π(k_t | ẑ_{t−1}),   k_t = argmax ẑ_t,

with the closed-form gradient ``∇_Λ log π(k | ẑ) = (e_k − π(· | ẑ)) ẑᵀ``. The robot takes this
step after every episode, on the transitions of all episodes so far.

Every departure from the printed rule is a parameter whose default is the paper's; docs/tuning.md
measures them:

- ``action_likelihood`` (:meth:`Reinforce.update`): the credit of the action the robot actually
  sampled. The policy's ``z̄`` is not sampled (Eq. 5); what is sampled is the motion, from
  ``P(w^M | z̄) = Σ_k z̄_k P(w^M | k)`` (Eq. 1). Given ``L_tk = P(a_t | k)`` of the action done,
  ``∇_Λ log P(a_t | z̄) = (ρ_t − π) ẑᵀ`` with the responsibilities ``ρ_tk ∝ π_k L_tk``: Eq. 7
  with ``e_{k_t}`` replaced by ``ρ_t``, the exact likelihood-ratio gradient (Williams 1992).
- :class:`Averaging`: the sum over episodes of Eq. 7, or its mean.
- :class:`Start`: each step from the previous λ, or from λ's initial value (Algorithm 1 sets λ
  to a random value before its one update).
- ``entropy_weight`` β: ``β Σ_t ∇_λ H(π(· | ẑ_{t−1}))`` added to Eq. 7, the entropy bonus of
  Williams & Peng (1991), which keeps the softmax away from determinism.
"""

from __future__ import annotations

import os

import numpy as np

from cogarch.agent_config import Averaging, PolicyConfig, Start, section_keywords
from cogarch.errors import InputError, ModelFileError
from cogarch.persistence import (
    as_generator,
    generator_from_state,
    generator_state,
    load_directory,
    save_directory,
)

__all__ = ["Averaging", "Reinforce", "Start"]

_KIND = "Reinforce"


def _softmax(logits: np.ndarray) -> np.ndarray:
    shifted = logits - logits.max(axis=-1, keepdims=True)
    e = np.exp(shifted)
    return e / e.sum(axis=-1, keepdims=True)


class Reinforce:
    """Softmax policy over K top concepts with the Kronecker features of Eq. 5.

    The defaults are :class:`~cogarch.agent_config.PolicyConfig`'s (:meth:`from_config`).

    Parameters
    ----------
    n_states:
        K, the number of top-level concepts (24 in the paper).
    learning_rate:
        η of Eq. 6 (the paper does not give it; docs/tuning.md measures the default).
    init_scale:
        Standard deviation of λ's random initialisation (Algorithm 1 initialises λ at random).
    averaging:
        :class:`Averaging` of the sum over episodes in Eq. 7.
    start:
        :class:`Start` of each step of Eq. 6.
    entropy_weight:
        β of the entropy bonus (0: Eq. 7 as printed).
    random_state:
        Seed or generator.
    """

    def __init__(
        self,
        n_states: int,
        *,
        learning_rate: float = PolicyConfig.learning_rate,
        init_scale: float = PolicyConfig.init_scale,
        averaging: Averaging | str = PolicyConfig.averaging,
        start: Start | str = PolicyConfig.start,
        entropy_weight: float = PolicyConfig.entropy_weight,
        random_state: int | np.random.Generator | None = None,
    ) -> None:
        if n_states < 1:
            raise InputError(f"n_states must be >= 1, got {n_states}")
        if not learning_rate > 0:
            raise InputError(f"learning_rate must be > 0, got {learning_rate}")
        if not entropy_weight >= 0:
            raise InputError(f"entropy_weight must be >= 0, got {entropy_weight}")
        self.n_states = n_states
        self.learning_rate = learning_rate
        self.init_scale = init_scale
        self.averaging = Averaging(averaging)
        self.start = Start(start)
        self.entropy_weight = entropy_weight
        self.random_state = random_state
        self._rng = as_generator(random_state)
        self.reinitialise()

    @classmethod
    def from_config(
        cls,
        n_states: int,
        config: PolicyConfig,
        random_state: int | np.random.Generator | None = None,
    ) -> Reinforce:
        """The policy of a configuration over ``n_states`` top concepts (``credit`` is the
        caller's: it says which ``action_likelihood`` :meth:`update` is given)."""
        return cls(n_states, random_state=random_state, **section_keywords(cls, config))

    def reinitialise(self) -> Reinforce:
        """λ drawn afresh from the policy's stream (Algorithm 1 initialises λ at random); the
        draw is kept as the start of ``start = "initial"`` steps."""
        k = self.n_states
        self.weights_ = self._rng.normal(0.0, self.init_scale, size=(k, k))
        self.initial_weights_ = self.weights_.copy()
        return self

    def _check_states(self, states: np.ndarray, name: str) -> np.ndarray:
        arr = np.asarray(states, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[1] != self.n_states:
            raise InputError(f"{name} must have shape (n, {self.n_states}), got {arr.shape}")
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise InputError(f"{name} must be finite and non-negative")
        return arr

    def policy(self, state: np.ndarray) -> np.ndarray:
        """``π(· | ẑ)`` (Eq. 4) for a state ``(K,)`` or a batch ``(n, K)``: it is ``z̄_{t+1}``."""
        arr = np.asarray(state, dtype=np.float64)
        batch = self._check_states(arr.reshape(-1, self.n_states), "state")
        out = _softmax(batch @ self.weights_.T)
        return out.reshape(arr.shape)

    def update(
        self,
        states: np.ndarray,
        next_states: np.ndarray,
        rewards: np.ndarray,
        n_episodes: int = 1,
        action_likelihood: np.ndarray | None = None,
    ) -> Reinforce:
        """One REINFORCE step (Eqs. 6–7) on a batch of transitions from ``n_episodes`` episodes.

        ``states[i]`` is ``ẑ_{t−1}``, ``next_states[i]`` is ``ẑ_t`` (its argmax is the action
        ``k_t``), ``rewards[i]`` is the immediate reward ``R_t``. The baseline ``b̄`` is the mean
        reward of the batch (Eq. 6). ``action_likelihood[i, k]``, when given, is the probability
        of the action done at that step under top concept ``k`` (Eq. 1's ``P(w^M | k)`` of the
        motion done); the step then credits it through the responsibilities ``ρ`` instead of
        ``k_t`` (the module docstring).
        """
        if n_episodes < 1:
            raise InputError(f"n_episodes must be >= 1, got {n_episodes}")
        prev = self._check_states(states, "states")
        nxt = self._check_states(next_states, "next_states")
        r = np.asarray(rewards, dtype=np.float64)
        if prev.shape != nxt.shape or r.shape != (prev.shape[0],):
            raise InputError(
                f"states {prev.shape}, next_states {nxt.shape} and rewards {r.shape} disagree"
            )
        if prev.shape[0] == 0:
            raise InputError("update needs at least one transition")
        if not np.all(np.isfinite(r)):
            raise InputError("rewards must be finite")
        base = self.weights_ if self.start is Start.PREVIOUS else self.initial_weights_
        pi = _softmax(prev @ base.T)
        target = self._credit(pi, nxt, action_likelihood)
        grad = ((target - pi) * (r - r.mean())[:, None]).T @ prev
        if self.entropy_weight:
            log_pi = np.log(np.maximum(pi, np.finfo(float).tiny))
            entropy = -(pi * log_pi).sum(axis=1, keepdims=True)
            grad += self.entropy_weight * (-pi * (log_pi + entropy)).T @ prev
        if self.averaging is Averaging.EPISODES:
            grad /= n_episodes
        self.weights_ = base + self.learning_rate * grad
        return self

    def _credit(
        self, pi: np.ndarray, next_states: np.ndarray, likelihood: np.ndarray | None
    ) -> np.ndarray:
        """What ``∇ log`` of the action is taken of: ``e_{k_t}`` (Eq. 7), or ``ρ ∝ π ⊙ L``."""
        if likelihood is None:
            return np.eye(self.n_states)[next_states.argmax(axis=1)]
        likelihood = self._check_states(likelihood, "action_likelihood")
        if likelihood.shape != pi.shape:
            raise InputError(f"action_likelihood {likelihood.shape} and states {pi.shape} disagree")
        joint = pi * likelihood
        total = joint.sum(axis=1, keepdims=True)
        if np.any(total <= 0):
            raise InputError("action_likelihood gives an action done probability 0 everywhere")
        return joint / total

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory (``model.json`` + ``arrays.npz``), atomically."""
        meta = {
            "params": {
                "n_states": self.n_states,
                "learning_rate": self.learning_rate,
                "init_scale": self.init_scale,
                "averaging": self.averaging.value,
                "start": self.start.value,
                "entropy_weight": self.entropy_weight,
            },
            "rng": generator_state(self._rng),
        }
        arrays = {"weights": self.weights_, "initial_weights": self.initial_weights_}
        save_directory(path, _KIND, meta, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Reinforce:
        """Load a policy saved by :meth:`save` (ModelFileError if corrupt or foreign)."""
        meta, arrays = load_directory(path, _KIND)
        try:
            model = cls(**meta["params"])
            # after the constructor, which draws the initial weights from its generator
            model._rng = model.random_state = generator_from_state(meta["rng"])
            weights = np.asarray(arrays["weights"], dtype=np.float64)
            if "initial_weights" in arrays:
                initial = np.asarray(arrays["initial_weights"], dtype=np.float64)
            elif model.start is Start.PREVIOUS:  # saved before Start existed; never read
                initial = weights.copy()
            else:
                raise KeyError("initial_weights")
        except (KeyError, TypeError) as exc:
            raise ModelFileError(f"{path}: corrupt Reinforce model ({exc})") from exc
        if weights.shape != (model.n_states, model.n_states) or initial.shape != weights.shape:
            raise ModelFileError(f"{path}: weights have shape {weights.shape}, {initial.shape}")
        model.weights_, model.initial_weights_ = weights, initial
        return model
