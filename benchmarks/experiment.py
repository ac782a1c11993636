"""The whole default experiment, timed: wall time, decision time, memory.

Runs ``cogarch experiment`` with the paper's protocol (10 episodes × 50 steps, the test
episode, models 1 and 2 offline, every evaluation and the report) in a fresh directory and
prints the total wall time (and, within it, the instruction-following evaluation of §6, which
is beyond the paper), the median decision time and the peak resident memory, with the paper's
headline results beside the targets.

    python benchmarks/experiment.py [--seed 0] [--out DIR] [--json]
"""

from __future__ import annotations

import argparse
import json
import resource
import tempfile
import time
from pathlib import Path

from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig

TARGETS = {"total_s": 120.0, "decision_ms_median": 10.0, "peak_rss_mb": 2048.0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: temp)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "run"
        start = time.perf_counter()
        results = Experiment(out, ExperimentConfig(seed=args.seed)).run()
        wall = time.perf_counter() - start
    figures = {
        "total_s": wall,
        "instructions_s": results["timing"]["instructions_s"],
        "decision_ms_median": results["timing"]["decision_ms_median"],
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "learn_s_per_episode": results["timing"]["learn_s_per_episode"],
        "concept_accuracy": results["concept_accuracy"],
        "episode_rewards": results["episode_rewards"],
        "test_episode_reward": results["test_episode_reward"],
        "understanding": {
            k: {c: v[c] for c in ("object", "motion", "reward")}
            for k, v in results["understanding"].items()
        },
        "generation": {
            k: results["generation"][k] for k in ("n", "grammatical", "object", "motion", "reward")
        },
    }
    if args.json:
        print(json.dumps(figures))
        return
    for key, target in TARGETS.items():
        verdict = "ok" if figures[key] <= target else "MISSED"
        print(f"{key:>20}: {figures[key]:9.1f}   (target <= {target:g}: {verdict})")
    print(json.dumps({k: v for k, v in figures.items() if k not in TARGETS}, indent=1))


if __name__ == "__main__":
    main()
