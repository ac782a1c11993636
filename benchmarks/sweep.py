"""Parallel efficiency of ``cogarch sweep`` on a local Ray, against the same runs alone.

In one invocation: a warm-up run (numba's cache, not timed); each seed run alone with ``cogarch
experiment`` one after the other; then ``cogarch sweep`` of the same seeds with ``--workers``
workers, timed as a whole command (Ray start-up and shutdown, the summary and its page
included). Prints

- ``efficiency``: the sum of the runs' times alone over (workers × the sweep's wall time) —
  1.0 is perfect use of the workers;
- ``efficiency_first_seed``: 2 × the first seed's time alone over the sweep's wall time, for 4
  seeds on 2 workers (the definition used when the runs take equal time);

target ≥ 0.8 on a 2-core machine. Every figure comes from processes started here; the machine's
other load shows in both sides alike only if it is steady, so run it on a quiet machine.

    python benchmarks/sweep.py [--seeds 0-3] [--workers 2] [--episodes 10] [--steps 50] [--json]
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cogarch.sweep.plan import parse_seeds

TARGET = 0.8
COGARCH = Path(sys.executable).parent / "cogarch"


def timed(*args: str | Path) -> float:
    """Wall seconds of one ``cogarch`` command (which must succeed)."""
    start = time.perf_counter()
    subprocess.run([str(COGARCH), *map(str, args)], check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-3")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    protocol = ("--episodes", str(args.episodes), "--steps", str(args.steps))
    root = Path(tempfile.mkdtemp(prefix="cogarch-sweep-bench-"))
    try:
        timed("experiment", "--out", root / "warm-up", "--episodes", "1", "--steps", "2")
        alone = {s: timed("experiment", "--out", root / f"alone-{s}", "--seed", str(s), *protocol)
                 for s in seeds}  # fmt: skip
        sweep_s = timed(
            "sweep", "--out", root / "sweep", "--seeds", args.seeds,
            "--workers", str(args.workers), *protocol,
        )  # fmt: skip
    finally:
        shutil.rmtree(root, ignore_errors=True)
    first = alone[seeds[0]]
    figures = {
        "seeds": list(seeds),
        "workers": args.workers,
        "alone_s": {str(s): round(t, 1) for s, t in alone.items()},
        "sweep_s": round(sweep_s, 1),
        "efficiency": round(sum(alone.values()) / (args.workers * sweep_s), 3),
        "efficiency_first_seed": round(len(seeds) / args.workers * first / sweep_s, 3),
        "target": TARGET,
    }
    if args.json:
        print(json.dumps(figures))
        return
    print(f"alone: {figures['alone_s']} s; sweep of {len(seeds)} seeds on {args.workers} workers: "
          f"{figures['sweep_s']} s")  # fmt: skip
    print(f"parallel efficiency {figures['efficiency']} (first seed's time: "
          f"{figures['efficiency_first_seed']}); target >= {TARGET}")  # fmt: skip


if __name__ == "__main__":
    main()
