"""Use the architecture on your own robot's records instead of the simulated world.

Each step of an episode is what the robot recorded: a row of every sensor modality (here a
non-negative feature histogram of the object it handled, from any extractor: bag of visual
words, CNN activations; the motor program it ran, one-hot in the order of
``cogarch.tabletop.names.MOTIONS``, and what its arm did, here the same one-hot for brevity where
a robot would give a histogram of its joint trajectory;
the sign of the reward it got, one-hot in the order of ``REWARD_SIGNS``), what the partner said
and the scalar reward. Here a few synthetic steps stand in for real recordings.

    python examples/recorded_data.py
"""

from __future__ import annotations

import dataclasses

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig, TopConfig
from cogarch.experience import Episode
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.names import CATEGORIES, MOTIONS, REWARD_SIGNS, reward_sign

#: A record: (object category, motion, reward, utterance). In a real set-up the category is
#: unknown to the robot; it only shapes the synthetic features below.
RECORDS = [
    ("ball", "pick_up", 0.0, "boru wo tsukame"),
    ("ball", "grasp", 1.0, "boru wo nigiru no ha ii ne"),
    ("ball", "clean_up", 1.0, "boru wo katazukeru no ha ii ne"),
    ("maraca", "pick_up", 0.0, "marakasu wo tsukame"),
    ("maraca", "grasp", -1.0, "marakasu wo nigiru no ha dame desu"),
    ("maraca", "shake", 1.0, "marakasu wo huru no ha ii ne"),
    ("maraca", "clean_up", 1.0, "marakasu wo katazukeru no ha ii ne"),
]


def recorded_episode(rng: np.random.Generator, repeats: int = 6) -> Episode:
    """An episode of ``repeats`` passes over :data:`RECORDS`, with synthetic 32-d features."""
    prototypes = rng.dirichlet(np.full(32, 0.2), size=len(CATEGORIES))
    steps = RECORDS * repeats
    vision = np.stack([rng.multinomial(200, prototypes[CATEGORIES.index(c)]) for c, *_ in steps])
    motion = np.eye(len(MOTIONS))[[MOTIONS.index(m) for _, m, _, _ in steps]]
    signs = [REWARD_SIGNS.index(reward_sign(r)) for _, _, r, _ in steps]
    observations = {
        "vision": vision,
        "motion": motion,
        "motion_onehot": motion,
        "reward": np.eye(len(REWARD_SIGNS))[signs],
    }
    rewards = [r for _, _, r, _ in steps]
    return Episode(observations, [(u,) for *_, u in steps], rewards)


def main(config: AgentConfig | None = None) -> dict[str, str]:
    rng = np.random.default_rng(0)
    words = sorted({w for *_, u in RECORDS for w in u.split()})  # the recogniser's vocabulary
    default = dataclasses.replace(
        AGENT, top=TopConfig(8), language=dataclasses.replace(AGENT.language, n_states=10)
    )
    model = IntegratedModel(words, config or default, 0)
    for _ in range(2):  # online: one learning call per episode (Algorithm 1)
        model.learn_episode(recorded_episode(rng))
    meaning = model.understand("boru wo huru no ha dame desu")[0]
    step = recorded_episode(rng, repeats=1)
    sentence = model.describe({m: rows[5] for m, rows in step.observations.items()})
    out = {
        "understood motion": meaning["motion"].label,
        "understood reward": meaning["reward"].label,
        "robot says": sentence.sentence,
    }
    for key, value in out.items():
        print(f"{key}: {value}")
    return out


if __name__ == "__main__":
    main()
