"""The robot of the paper's experiment as a configuration of the platform's agent (Fig. 4).

Three lower concepts (object, motion, reward), each its sensor plus the words, under a top
concept of 24 categories (the :class:`~cogarch.agent_config.TopConfig` default); the motion and
the reward's sign are labelled modalities; the robot takes a toy by picking it up (Fig. 5B) and
reads its partner's Japanese with the ``"japanese"`` tokenizer; a partner of another language
is read with that language's tokenizer (:func:`reading`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Final

from cogarch.agent_config import (
    ActionConfig,
    AgentConfig,
    ConceptConfig,
    LanguageConfig,
    merge_agent,
)
from cogarch.tabletop.names import MOTIONS, REWARD_SIGNS
from cogarch.tabletop.world.lexicon import LANGUAGES, lexicon

__all__ = ["AGENT", "PAPER_CONCEPTS", "onto_agent", "reading"]

#: Fig. 4's lower concepts: ω = 100 for sensors, 50 for words (the paper does not give them).
#: The motion concept's words weigh 10: with the motion sensed as a joint histogram, words at
#: 50, where the nouns outnumber the verbs, pulled the motion concept to a partition that
#: merges grasp with shake (train accuracy 0.72 against 0.92 at 10 on the tuning seeds 0-4;
#: docs/tuning.md, "Batch start of the concepts").
#: The motion concept reads two sensors: what the arm did (``motion``, the joint histogram of
#: the executed trajectory) and the motor program the robot ran (``motion_onehot``, the
#: paper's record of the motion chosen, §3.1.1: an efference copy, which any robot has of its
#: own commands). A pick-up chosen while holding moves nothing; the command still says what
#: the robot did (docs/world.md, "The motion sensed"). The command weighs 50, half the
#: histogram: on two short tuning runs (seeds 0, 1; 4 episodes of 30 steps) it took Table 1's
#: motion from 0.63 / 0.90 to 1.00 / 1.00.
PAPER_CONCEPTS: Final = {
    "object": ConceptConfig(4, {"vision": 100.0, "words": 50.0}),
    "motion": ConceptConfig(4, {"motion": 100.0, "motion_onehot": 50.0, "words": 10.0}),
    "reward": ConceptConfig(3, {"reward": 100.0, "words": 50.0}),
}

#: The tabletop robot: the paper's concepts, labelled motion and reward, Eqs. 1–2 through the
#: motion and object concepts, the words read as Japanese.
AGENT: Final = AgentConfig(
    concepts=PAPER_CONCEPTS,
    # The paper's start of the language coupling (Algorithm 1: every concept reads every word
    # from the first round): the reported figures are this start's. Learning the concepts from
    # their sensors first and from their linked words after (``restart_on_links``, the
    # platform's default, docs/small_data.md) helped on three short tuning runs but has not
    # been measured on full runs over the tuning and reporting seeds.
    language=LanguageConfig(tokenizer="japanese", restart_on_links=False),
    action=ActionConfig(
        motion_concept="motion",
        motion_modality="motion",
        object_concept="object",
        object_modality="vision",
        take_motion="pick_up",
    ),
    labels={"motion": MOTIONS, "motion_onehot": MOTIONS, "reward": REWARD_SIGNS},
)


def reading(agent: AgentConfig, language: str) -> AgentConfig:
    """``agent`` reading a partner who speaks ``language``: a tokenizer of one of the partner's
    languages (:data:`~cogarch.tabletop.world.lexicon.LANGUAGES`) becomes the tokenizer of
    ``language``; a tokenizer of another package is the user's choice and is kept."""
    tokenizer = lexicon(language).tokenizer
    tokenizers = {lexicon(other).tokenizer for other in LANGUAGES}
    if agent.language.tokenizer in tokenizers and agent.language.tokenizer != tokenizer:
        return agent.with_changes({"language": {"tokenizer": tokenizer}})
    return agent


def onto_agent(data: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` (a task configuration's mapping) with its ``agent`` table read as changes to
    :data:`AGENT`, merged as every configuration file is
    (:func:`~cogarch.agent_config.merge_agent`)."""
    agent = data.get("agent", {})
    if not isinstance(agent, Mapping):
        return dict(data)  # not a table: from_mapping names the bad key
    return {**data, "agent": merge_agent(AGENT.to_dict(), dict(agent))}
