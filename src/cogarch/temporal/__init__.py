"""The temporal learning module of the paper's §6: transitions between top-level concepts.

- :class:`Transitions`: a Bayesian Markov chain over the top concepts of an episode;
- :class:`Temporal`: it joined to the top concept on the message-passing graph (P6 / P7).

A task's planner reads the learnt transitions (:meth:`cogarch.agent.IntegratedModel.transitions`).
"""

from cogarch.temporal.coupling import Temporal, TemporalModule
from cogarch.temporal.transitions import Transitions, sequence_starts

__all__ = ["Temporal", "TemporalModule", "Transitions", "sequence_starts"]
