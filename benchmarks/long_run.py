"""Learning time per episode over a long online run: does it stay flat as the data grows?

Runs the paper's protocol for 100 training episodes (``cogarch experiment --episodes 100 --seed
5``, through :class:`cogarch.tabletop.experiment.protocol.Experiment`) in a fresh directory and
prints the learning seconds per episode (``timing.learn_s_per_episode`` of ``results.json``) at
episodes 10 and 100 and their ratio (target ≤ 1.5: the online BHMM and MLDAs sample only the
new data and a bounded number of earlier sentences per sweep). Each figure is the median of the
five episodes ending there, as single episodes vary with the machine's load; the single values
are printed too. Also the batch start's cost: the most expensive of the episodes after which
the concepts are re-learnt (``sampler.refit_episodes``, the first one learnt from scratch
aside) against the median of the five online episodes after them (target ≤ 1.5:
``sampler.refit_sweeps = "scaled"``), and the run's Table 2 (``understanding.model1``) and
generation summary. A run takes several minutes.

    python benchmarks/long_run.py [--episodes 100] [--seed 5] [--bhmm online|refit] [--out DIR]
        [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig

TARGET_RATIO = 1.5
EARLY = 10  # the episode compared with the last one
WINDOW = 5  # episodes in each median


def figures(results: dict[str, Any], wall_s: float, refit_episodes: int) -> dict[str, Any]:
    """The benchmark's numbers from a run's ``results.json``."""
    learn = results["timing"]["learn_s_per_episode"]
    last = len(learn)
    need = max(EARLY, refit_episodes + WINDOW)
    if last < need:
        raise SystemExit(f"need at least {need} episodes, the run has {last}")
    batch = max(learn[1:refit_episodes], default=0.0)
    online = statistics.median(learn[refit_episodes : refit_episodes + WINDOW])

    def window(episode: int) -> float:
        return statistics.median(learn[max(0, episode - WINDOW) : episode])

    early, late = window(EARLY), window(last)
    understanding = results["understanding"]["model1"]
    generation = results["generation"]
    return {
        "episodes": last,
        "seed": results["seed"],
        "total_s": round(wall_s, 1),
        f"learn_s_episode_{EARLY}": round(early, 3),
        f"learn_s_episode_{last}": round(late, 3),
        "ratio": round(late / early, 3),
        "target_ratio": TARGET_RATIO,
        "batch_start_s_max": round(batch, 3),
        "batch_start_ratio": round(batch / online, 3),
        "single_episode_s": {EARLY: round(learn[EARLY - 1], 3), last: round(learn[-1], 3)},
        "understanding_model1": {
            c: f"{round(understanding[c] * understanding['n'])}/{understanding['n']}"
            for c in ("object", "motion", "reward")
        },
        "generation": {
            "grammatical": f"{generation['grammatical']}/{generation['n']}",
            **{
                c: "{correct}/{wrong}/{missing}".format(**generation[c])
                for c in ("object", "motion", "reward")
            },
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: temp)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--bhmm",
        choices=("online", "refit"),
        default="online",
        help="learn the BHMM online (language.online = true) or refit it on every sentence",
    )
    args = parser.parse_args()
    agent = AGENT.with_changes({"language": {"online": args.bhmm == "online"}})
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "run"
        start = time.perf_counter()
        config = ExperimentConfig(seed=args.seed, episodes=args.episodes, agent=agent)
        results = Experiment(out, config).run()
        wall = time.perf_counter() - start
        found = {"bhmm": args.bhmm, **figures(results, wall, agent.sampler.refit_episodes)}
    if args.json:
        print(json.dumps(found))
        return
    verdict = "ok" if found["ratio"] <= TARGET_RATIO else "MISSED"
    for episode in (EARLY, found["episodes"]):
        seconds = found[f"learn_s_episode_{episode}"]
        print(f"learning s/episode at episode {episode}: {seconds:.3f}")
    print(f"ratio: {found['ratio']:.2f}   (target <= {TARGET_RATIO:g}: {verdict})")
    batch = "ok" if found["batch_start_ratio"] <= TARGET_RATIO else "MISSED"
    print(
        f"batch start: {found['batch_start_s_max']:.3f} s at most, "
        f"{found['batch_start_ratio']:.2f} x the online episodes after it ({batch})"
    )
    print("Table 2 (model 1):", json.dumps(found["understanding_model1"]))
    print("generation (correct/wrong/missing):", json.dumps(found["generation"]))


if __name__ == "__main__":
    main()
