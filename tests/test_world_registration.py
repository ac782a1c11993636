"""The simulated world through Gymnasium's registry (``cogarch/Tabletop-v0``).

``import cogarch.tabletop.world`` registers the environment; ``gymnasium.make`` then builds it with
Gymnasium's usual wrappers (the paper's 50-step episodes as a ``TimeLimit``, the API checker).
The ``module:id`` form makes a fresh interpreter import the package by itself.
"""

from __future__ import annotations

import subprocess
import sys

import gymnasium
import numpy as np
import pytest

import cogarch.tabletop.world
from cogarch.errors import InputError
from cogarch.tabletop.world.env import TabletopEnv


def test_gymnasium_make_builds_the_world():
    env = gymnasium.make(cogarch.tabletop.world.ENV_ID)
    try:
        assert cogarch.tabletop.world.ENV_ID == "cogarch/Tabletop-v0"
        assert isinstance(env.unwrapped, TabletopEnv)
        assert env.spec is not None and env.spec.max_episode_steps == 50
        obs, info = env.reset(seed=0)
        assert env.observation_space.contains(obs) and obs["mask"].sum() == 8
        obs, reward, terminated, truncated, info = env.step(np.array([0, 0]))
        assert env.observation_space.contains(obs) and obs["holding"] == 1
        assert info["motion"] == "pick_up" and info["was_holding"] is False
        assert (terminated, truncated) == (False, False)
        with pytest.raises(InputError, match="action must be two integers"):
            env.step(np.array([0.5, 1.0]))
    finally:
        env.close()


def test_module_prefixed_id_needs_no_import():
    script = (
        "import gymnasium, sys\n"
        "assert 'cogarch' not in sys.modules\n"
        "env = gymnasium.make('cogarch.tabletop.world:cogarch/Tabletop-v0')\n"
        "print(type(env.unwrapped).__name__, env.spec.id)\n"
        "env.close()\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["TabletopEnv", "cogarch/Tabletop-v0"]
