"""Make examples/tabletop_dataset/: a few episodes of the simulated world as a dataset directory.

A random policy acts in :class:`~cogarch.tabletop.world.TabletopEnv` (not holding: pick up a random
object on the desk; holding: a random one of the four motions), following the step rule of
:func:`cogarch.tabletop.experiment.protocol.run_episode`: the vision row of a step is the features
of the object handled. The data files of the directory are replaced (each atomically); its
README.md and agent.toml are kept.

    python scripts/make_example_dataset.py [--out DIR] [--episodes 4] [--steps 30] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

from cogarch.data import Dataset, write_dataset
from cogarch.tabletop.experiment.protocol import make_world
from cogarch.tabletop.names import MOTIONS, REWARD_SIGNS, reward_sign

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "examples" / "tabletop_dataset"


def simulate(episodes: int, steps: int, seed: int) -> Dataset:
    """``episodes`` × ``steps`` steps of a random policy in the world built with ``seed``."""
    rng = np.random.default_rng(seed)
    env = make_world(seed)
    obs, _ = env.reset(seed=seed)
    vision, motions, signs, utterances, ids = [], [], [], [], []
    truth: dict[str, list[str]] = {"object": [], "motion": [], "reward": [], "object_id": []}
    try:
        for episode in range(1, episodes + 1):
            for _ in range(steps):
                holding = bool(obs["holding"])
                n_candidates = int(obs["mask"].sum())
                action = (
                    (0, int(rng.integers(len(MOTIONS))))
                    if holding
                    else (int(rng.integers(n_candidates)), MOTIONS.index("pick_up"))
                )
                before = obs
                obs, reward, _, _, info = env.step(np.asarray(action, dtype=np.int64))
                vision.append(before["held"] if holding else obs["held"])
                motions.append(MOTIONS.index(info["motion"]))
                signs.append(REWARD_SIGNS.index(reward_sign(float(reward))))
                utterances.append(tuple(info["utterances"]))
                ids.append(episode)
                for key, value in (
                    ("object", info["category"]),
                    ("motion", info["motion"]),
                    ("reward", info["reward_sign"]),
                    ("object_id", info["object_id"]),
                ):
                    truth[key].append(value)
    finally:
        env.close()
    object_id = truth.pop("object_id")
    return Dataset(
        observations={
            "vision": np.stack(vision),
            "motion": np.eye(len(MOTIONS))[motions],
            "reward": np.eye(len(REWARD_SIGNS))[signs],
        },
        utterances=utterances,
        episodes=np.asarray(ids),
        labels=truth,
        extra={"object_id": object_id},
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    dataset = simulate(args.episodes, args.steps, args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=args.out.parent) as tmp:
        written = write_dataset(dataset, Path(tmp) / "dataset")
        for path in sorted(written.iterdir()):
            os.replace(path, args.out / path.name)
            print(f"{args.out / path.name}: {(args.out / path.name).stat().st_size} bytes")


if __name__ == "__main__":
    main()
