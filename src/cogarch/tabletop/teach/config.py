"""The settings of a teaching session (a person as the partner of the paper's §4.1 protocol)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cogarch.agent_config import AgentConfig
from cogarch.config import bounded, check, from_mapping, to_mapping
from cogarch.tabletop.agent import AGENT, onto_agent, reading
from cogarch.tabletop.world.lexicon import check_language

__all__ = ["TeachConfig"]


@dataclass(frozen=True)
class TeachConfig:
    """A teaching session: the seed, the episode length, when the robot asks, the language,
    the agent.

    ``steps_per_episode``: steps before the robot learns online (the paper's episodes have 50;
    a person tires sooner). ``ask_entropy``: the robot asks "kore ha nani?" ("what is this?")
    when the entropy (nats) of its object concept for the toy it just picked up is above this;
    ``ln 4 ≈ 1.39`` is the most a 4-category concept can have, so a larger value never asks.
    ``language``: the person's language, a lexicon of :mod:`cogarch.tabletop.world.lexicon`
    (``"ja"``, ``"en"``): the robot's words, its question and the page's hints; the agent's
    tokenizer follows it (:func:`~cogarch.tabletop.agent.reading`).
    """

    seed: int = bounded(0, low=0)
    steps_per_episode: int = bounded(10, low=2)
    ask_entropy: float = bounded(1.0, low=0.0)
    language: str = "ja"
    agent: AgentConfig = field(default_factory=lambda: AGENT)

    def __post_init__(self) -> None:
        check(self)
        check_language(self.language)
        object.__setattr__(self, "agent", reading(self.agent, self.language))

    def to_dict(self) -> dict[str, Any]:
        return to_mapping(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TeachConfig:
        """Build from a mapping (``agent`` a mapping too: changes to the tabletop robot,
        :func:`~cogarch.agent_config.merge_agent`); a bad key is a ConfigError."""
        return from_mapping(cls, onto_agent(data))
