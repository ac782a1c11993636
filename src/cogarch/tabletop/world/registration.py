"""The simulated world in Gymnasium's registry: ``gymnasium.make("cogarch/Tabletop-v0")``.

Importing :mod:`cogarch.tabletop.world` registers :data:`ENV_ID` (Gymnasium 1.x has no plugin entry
points, so the import is needed; ``gymnasium.make("cogarch.tabletop.world:cogarch/Tabletop-v0")``
does it by itself). Episodes are cut at the paper's 50 steps (Sec. 4.1: 50 steps per episode) by
Gymnasium's ``TimeLimit``; the environment itself never terminates
(:mod:`cogarch.tabletop.world.env`).
"""

from __future__ import annotations

import gymnasium

__all__ = ["ENV_ID", "register"]

ENV_ID = "cogarch/Tabletop-v0"
EPISODE_STEPS = 50


def register() -> None:
    """Register :class:`~cogarch.tabletop.world.env.TabletopEnv` as :data:`ENV_ID` (once)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(
            id=ENV_ID,
            entry_point="cogarch.tabletop.world.env:TabletopEnv",
            max_episode_steps=EPISODE_STEPS,
        )
