"""Canonical names of the tabletop task (results.json, the CLI, the object catalogue).

Index order matters: a one-hot motion vector w^M has ``MOTIONS[i]`` at index ``i`` and a one-hot
reward vector w^R has ``REWARD_SIGNS[i]`` at index ``i`` (r < 0, r = 0, r > 0).
"""

from typing import Final

CATEGORIES: Final = ("stuffed_toy", "ball", "maraca", "spray_can")
MOTIONS: Final = ("pick_up", "grasp", "shake", "clean_up")
REWARD_SIGNS: Final = ("negative", "zero", "positive")
CONCEPTS: Final = ("object", "motion", "reward")
GROUPS: Final = ("data1", "data2", "test")


def reward_sign(reward: float) -> str:
    """Map a scalar reward to its sign name (the three cases of w^R)."""
    if reward < 0:
        return "negative"
    if reward > 0:
        return "positive"
    return "zero"
