"""A Bayesian Markov chain over the top-level concepts of an episode (paper §6).

The paper's §6 proposes "another BHMM as a temporal learning module", whose transitions between
the robot's states would let the Viterbi algorithm plan action sequences toward a goal state. In
this architecture the hidden state of that BHMM is the top-level concept ``z_t`` itself, and the
mMLDA infers it at every step (Eq. 3: ``ẑ_t = P(z_t | w_obs,t)``). What is left to learn is the
transition distribution, with a symmetric Dirichlet prior on each of its rows:

    A_i ~ Dirichlet(γ, …, γ),    z_{t+1} | z_t = i ~ Categorical(A_i).

Since the state is inferred at every step, the sufficient statistics are counted exactly rather
than sampled: with ``k_t = argmax ẑ_t``, the concept the step is assigned to (the action label
of Eq. 7), ``N_ij`` is the number of steps ``t`` of an episode with ``k_t = i`` and
``k_{t+1} = j``, and the posterior mean of each row is ``(N_ij + γ) / (N_i· + Kγ)``. (Expected
counts ``Σ_t ẑ_{t,i} ẑ_{t+1,j}`` would spread the α-smoothing of every ``ẑ_t``, a few per cent
of its mass, over transitions that never happened, which then look possible to the planner.)
Counts only grow, so learning is online (one episode at a time) and exact: learning ten
episodes one by one gives the same counts as learning them at once.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from cogarch.agent_config import TemporalConfig
from cogarch.errors import InputError, ModelFileError
from cogarch.persistence import load_directory, save_directory

__all__ = ["Transitions", "sequence_starts"]

_KIND = "Transitions"


def sequence_starts(lengths: Sequence[int], n_rows: int) -> np.ndarray:
    """The first row of each sequence of ``lengths`` (which must add up to ``n_rows``)."""
    lengths = np.asarray(lengths, dtype=np.int64).reshape(-1)
    if np.any(lengths < 1) or int(lengths.sum()) != n_rows:
        raise InputError(
            f"sequence lengths {lengths.tolist()} do not split the {n_rows} rows into sequences"
        )
    return np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)


class Transitions:
    """Transitions between the K top concepts, learnt from per-step posteriors (module docstring).

    Parameters
    ----------
    n_states:
        K, the number of top-level concepts.
    gamma:
        γ, the concentration of the symmetric Dirichlet prior of every row of the transition
        matrix: an unseen transition from a state seen n times gets ``γ / (n + Kγ)``.
    """

    def __init__(self, n_states: int, *, gamma: float = TemporalConfig.gamma) -> None:
        if n_states < 1:
            raise InputError(f"n_states must be >= 1, got {n_states}")
        if not gamma > 0:
            raise InputError(f"gamma must be > 0, got {gamma!r}")
        self.n_states = n_states
        self.gamma = gamma
        self.counts_ = np.zeros((n_states, n_states))
        self.n_sequences_ = 0

    def _check(self, posteriors: np.ndarray) -> np.ndarray:
        p = np.asarray(posteriors, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != self.n_states:
            raise InputError(f"posteriors must have shape (n, {self.n_states}), got {p.shape}")
        if not np.all(np.isfinite(p)) or np.any(p < 0):
            raise InputError("posteriors must be finite and non-negative")
        return p

    def partial_fit(self, posteriors: np.ndarray, lengths: Sequence[int]) -> Transitions:
        """Add the transitions within each sequence: ``posteriors`` are the ``(n, K)`` top
        posteriors of consecutive steps, ``lengths`` split them into episodes."""
        p = self._check(posteriors)
        starts = sequence_starts(lengths, p.shape[0])
        follows = np.ones(p.shape[0], dtype=bool)
        follows[starts] = False  # a sequence's first step follows no step of its own
        rows = np.flatnonzero(follows)
        k = p.argmax(axis=1)
        counts = np.zeros_like(self.counts_)
        np.add.at(counts, (k[rows - 1], k[rows]), 1.0)
        self.counts_ = self.counts_ + counts
        self.n_sequences_ += len(starts)
        return self

    def fit(self, posteriors: np.ndarray, lengths: Sequence[int]) -> Transitions:
        """Forget every count, then :meth:`partial_fit`."""
        self.counts_ = np.zeros((self.n_states, self.n_states))
        self.n_sequences_ = 0
        return self.partial_fit(posteriors, lengths)

    @property
    def transition_(self) -> np.ndarray:
        """``P(z_{t+1} = j | z_t = i)``, the posterior mean of each Dirichlet row, ``(K, K)``."""
        smoothed = self.counts_ + self.gamma
        return smoothed / smoothed.sum(axis=1, keepdims=True)

    def predict(self, posteriors: np.ndarray) -> np.ndarray:
        """The next step's top concept, ``P(z_{t+1} | ẑ_t) = Σ_i ẑ_{t,i} A_i``, per row."""
        p = self._check(np.atleast_2d(posteriors))
        out = p @ self.transition_
        out /= out.sum(axis=1, keepdims=True)
        return out.reshape(np.shape(posteriors))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save as a model directory (``model.json`` + ``arrays.npz``), atomically."""
        meta = {
            "params": {"n_states": self.n_states, "gamma": float(self.gamma)},
            "n_sequences": self.n_sequences_,
        }
        save_directory(path, _KIND, meta, {"counts": self.counts_})

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Transitions:
        """Load what :meth:`save` wrote (ModelFileError for a corrupt or foreign directory)."""
        meta, arrays = load_directory(path, _KIND)
        try:
            model = cls(**meta["params"])
            counts = np.asarray(arrays["counts"], dtype=np.float64)
            n_sequences = int(meta["n_sequences"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"{path}: corrupt Transitions model ({exc})") from exc
        if counts.shape != (model.n_states, model.n_states) or not np.all(counts >= 0):
            raise ModelFileError(f"{path}: counts of shape {counts.shape} or negative")
        model.counts_, model.n_sequences_ = counts, n_sequences
        return model
