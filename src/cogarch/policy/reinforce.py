"""REINFORCE over the top-level concept (paper Eqs. 4–7, Williams 1992).

The state is the top-concept posterior ``ẑ_t`` (Eq. 3) and the action the next top concept.
With ``ψ(e_k, ẑ) = e_k ⊗ ẑ`` (Eq. 5) the K² parameters λ reshape to a ``(K, K)`` matrix Λ and the
policy is ``π(k | ẑ) = softmax(Λ ẑ)_k`` (Eq. 4). The update (Eqs. 6–7) uses immediate rewards
minus the mean-reward baseline:

    λ ← λ + η Σ_e Σ_t (R_t − b̄) ∇_λ log π(k_t | ẑ_{t−1}),   k_t = argmax ẑ_t,

with the closed-form gradient ``∇_Λ log π(k | ẑ) = (e_k − π(· | ẑ)) ẑᵀ``.
"""

from __future__ import annotations

import os

import numpy as np

from cogarch.errors import InputError, ModelFileError
from cogarch.persistence import (
    as_generator,
    generator_from_state,
    generator_state,
    load_directory,
    save_directory,
)

_KIND = "Reinforce"


def _softmax(logits: np.ndarray) -> np.ndarray:
    shifted = logits - logits.max(axis=-1, keepdims=True)
    e = np.exp(shifted)
    return e / e.sum(axis=-1, keepdims=True)


class Reinforce:
    """Softmax policy over K top concepts with the Kronecker features of Eq. 5.

    Parameters
    ----------
    n_states:
        K, the number of top-level concepts (24 in the paper).
    learning_rate:
        η of Eq. 6 (the paper does not give it; :class:`~cogarch.agent_config.PolicyConfig`
        takes 1.0, measured in docs/tuning.md).
    init_scale:
        Standard deviation of λ's random initialisation (Algorithm 1 initialises λ at random).
    random_state:
        Seed or generator.
    """

    def __init__(
        self,
        n_states: int = 24,
        *,
        learning_rate: float = 0.1,
        init_scale: float = 0.01,
        random_state: int | np.random.Generator | None = None,
    ) -> None:
        if n_states < 1:
            raise InputError(f"n_states must be >= 1, got {n_states}")
        if not learning_rate > 0:
            raise InputError(f"learning_rate must be > 0, got {learning_rate}")
        self.n_states = n_states
        self.learning_rate = learning_rate
        self.init_scale = init_scale
        self.random_state = random_state
        self._rng = as_generator(random_state)
        self.reinitialise()

    def reinitialise(self) -> Reinforce:
        """λ drawn afresh from the policy's stream (Algorithm 1 initialises λ at random)."""
        k = self.n_states
        self.weights_ = self._rng.normal(0.0, self.init_scale, size=(k, k))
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

    def update(self, states: np.ndarray, next_states: np.ndarray, rewards: np.ndarray) -> Reinforce:
        """One REINFORCE step (Eqs. 6–7) on a batch of transitions.

        ``states[i]`` is ``ẑ_{t−1}``, ``next_states[i]`` is ``ẑ_t`` (its argmax is the action
        ``k_t``), ``rewards[i]`` is the immediate reward ``R_t``. The baseline ``b̄`` is the mean
        reward of the batch (Eq. 6).
        """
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
        advantage = r - r.mean()
        actions = nxt.argmax(axis=1)
        pi = _softmax(prev @ self.weights_.T)
        onehot = np.eye(self.n_states)[actions]
        grad = ((onehot - pi) * advantage[:, None]).T @ prev
        self.weights_ = self.weights_ + self.learning_rate * grad
        return self

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory (``model.json`` + ``arrays.npz``), atomically."""
        meta = {
            "params": {
                "n_states": self.n_states,
                "learning_rate": self.learning_rate,
                "init_scale": self.init_scale,
            },
            "rng": generator_state(self._rng),
        }
        save_directory(path, _KIND, meta, {"weights": self.weights_})

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Reinforce:
        """Load a policy saved by :meth:`save` (ModelFileError if corrupt or foreign)."""
        meta, arrays = load_directory(path, _KIND)
        try:
            model = cls(**meta["params"])
            # after the constructor, which draws the initial weights from its generator
            model._rng = model.random_state = generator_from_state(meta["rng"])
            weights = np.asarray(arrays["weights"], dtype=np.float64)
        except (KeyError, TypeError) as exc:
            raise ModelFileError(f"{path}: corrupt Reinforce model ({exc})") from exc
        if weights.shape != (model.n_states, model.n_states):
            raise ModelFileError(f"{path}: weights have shape {weights.shape}")
        model.weights_ = weights
        return model
