"""The temporal module on the message-passing graph (paper §6; SERKET, Nakamura et al. 2018).

:class:`Temporal` joins a :class:`~cogarch.temporal.Transitions` model to the top concept of the
mMLDA as a :class:`~cogarch.concepts.Coupling`, by two messages that the paper's P1–P5 do not
have:

- ``P6`` (top → temporal): ``ẑ_t``, the top concept's posterior of every step of the call;
- ``P7`` (temporal → top): the prior of each step's top concept, the prediction from the step
  before, ``P(z_t | ẑ_{t−1}) = Σ_i ẑ_{t−1,i} A_i``, raised to ``weight`` and renormalised
  (``weight`` < 1 tempers it); the top multiplies it into its Gibbs conditional as the lower
  concepts do with P2C (Eq. 10).

The first step of a sequence has no step before it, unless the caller gives one (``previous``:
the robot's state of the step before, when it recognises one step at a time); without it, that
step's prior is uniform. The module updates after the top when learning (so the top reads the
prior from the second round on) and before the lower concepts in recognition. The transitions
are learnt from each episode's posteriors once its learning call is over (:meth:`learn`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from cogarch.agent_config import TemporalConfig
from cogarch.errors import InputError, InternalError
from cogarch.graph import Message, Module, Phase, Port
from cogarch.temporal.transitions import Transitions, sequence_starts

__all__ = ["Temporal", "TemporalModule"]


class TemporalModule(Module):
    """The transitions on the graph: in ``top`` (``ẑ`` of the rows, P6), out ``prior`` (P7)."""

    def __init__(self, temporal: Temporal, name: str = "temporal") -> None:
        self.name = name
        self.temporal = temporal
        k = temporal.transitions.n_states
        self.inputs = {"top": Port("top", "categorical", (None, k), required=False)}
        self.outputs = {"prior": Port("prior", "categorical", (None, k))}

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        theta = inbox["top"].data if "top" in inbox else None
        prior = self.temporal.prior(theta)
        return {} if prior is None else {"prior": prior}


class Temporal:
    """The temporal module as a coupling of the mMLDA (module docstring).

    Parameters
    ----------
    transitions:
        The learnt (or still empty) :class:`Transitions` over the top concepts.
    weight:
        The exponent of the P7 prior message (1 = the prediction itself; the default is
        :class:`~cogarch.agent_config.TemporalConfig`'s ``prior_weight``).
    """

    def __init__(
        self, transitions: Transitions, *, weight: float = TemporalConfig.prior_weight
    ) -> None:
        if not weight > 0:
            raise InputError(f"weight must be > 0, got {weight!r}")
        self.transitions = transitions
        self.weight = weight
        self._lengths: list[int] = []
        self._previous: np.ndarray | None = None

    def stage(self, lengths: Sequence[int], previous: np.ndarray | None = None) -> None:
        """Say how the rows of the next graph run split into sequences (episodes), and the state
        of the step before the first row, if known."""
        if any(int(n) < 1 for n in lengths) or not lengths:
            raise InputError(f"sequence lengths must be >= 1, got {list(lengths)}")
        self._lengths = [int(n) for n in lengths]
        self._previous = None if previous is None else np.asarray(previous, dtype=np.float64)

    def prior(self, theta: np.ndarray | None) -> np.ndarray | None:
        """P7 for the staged rows, given the top's latest posteriors of them (``None`` before the
        top's first update); ``None`` when nothing is known to predict from."""
        if not self._lengths:
            raise InternalError("the temporal module has no sequences staged (call stage first)")
        n = sum(self._lengths)
        starts = sequence_starts(self._lengths, n)
        k = self.transitions.n_states
        prior = np.ones((n, k))
        known = False
        if self.transitions.n_sequences_ and theta is not None:
            follows = np.ones(n, dtype=bool)
            follows[starts] = False
            rows = np.flatnonzero(follows)
            prior[rows] = self.transitions.predict(theta[rows - 1])
            known = rows.size > 0
        if self.transitions.n_sequences_ and self._previous is not None:
            prior[0] = self.transitions.predict(self._previous)
            known = True
        if not known:
            return None
        prior = prior**self.weight
        return prior / prior.sum(axis=1, keepdims=True)

    def learn(self, posteriors: np.ndarray, lengths: Sequence[int]) -> None:
        """Count the transitions of an episode's steps, after its learning call (online)."""
        self.transitions.partial_fit(posteriors, lengths)

    # ------------------------------------------------------------------ Coupling protocol
    def modules(self, phase: Phase | str) -> Sequence[Module]:
        """The one temporal module, in either phase."""
        del phase
        return [TemporalModule(self)]

    def edges(self) -> Sequence[tuple[str, str, str]]:
        """P6 (top posterior → temporal) and P7 (temporal prior → top)."""
        return [("P6", "top.posterior", "temporal.top"), ("P7", "temporal.prior", "top.prior")]

    def schedule(self, phase: Phase | str) -> Sequence[str]:
        """The temporal module updates after the top (learning) or before the lower modules."""
        del phase
        return ["temporal"]
