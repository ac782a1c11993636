"""The results of ``cogarch teach`` (kind ``"teach"``): every episode a person taught and what
the robot said it knows after learning it (:class:`EpisodeReport`).

:class:`~cogarch.tabletop.teach.session.Session` builds an :class:`EpisodeReport` after each
episode, keeps it in its database and writes :class:`TeachResults`
(:func:`cogarch.results_schema.write_results`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from cogarch.results_schema import Results, register_results
from cogarch.schema.codec import from_json, to_json
from cogarch.tabletop.teach.knowledge import DeskToy

__all__ = ["EpisodeReport", "TeachResults"]


@dataclass(frozen=True)
class EpisodeReport:
    """One episode taught by a person and what the robot said it knows after learning it."""

    episode: int
    """The episode, counted from 1."""
    reward: float
    """The rewards the person gave in the episode, summed (Fig. 8's measure)."""
    questions: int
    """How often the robot asked "kore ha nani?" (its object concept being uncertain)."""
    unknown_words: list[str]
    """Words the person said that the robot does not know (left out of what it heard)."""
    learn_s: float
    """Seconds of online learning (Algorithm 1) after the episode."""
    sentence: str | None
    """The robot's sentence (Fig. 5D) about the episode's last step (None without a grammar)."""
    confidence: float | None
    """The product over the lower concepts of the largest posterior for that step (Fig. 5A)."""
    desk: list[DeskToy] = field(default_factory=list)
    """The object category of every toy on the desk after learning."""

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON holds it."""
        return to_json(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "episode report") -> EpisodeReport:
        """A report from its JSON mapping (a DataError naming ``source`` and the bad key)."""
        report: EpisodeReport = from_json(cls, data, source)
        return report


@register_results
@dataclass(frozen=True, kw_only=True)
class TeachResults(Results):
    """The results of ``cogarch teach``: a person as the partner of the paper's protocol."""

    kind: Literal["teach"] = "teach"
    """What wrote the file: ``cogarch teach``."""
    config: dict[str, Any]
    """The session's TeachConfig (seed, steps_per_episode, ask_entropy, agent)."""
    episodes: list[EpisodeReport]
    """Every episode learnt so far, in order."""
