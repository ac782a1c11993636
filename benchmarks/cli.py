"""How fast the command line answers: ``cogarch --help`` and ``cogarch understand RUN SENTENCE``.

Each command is started as a new process, as a user starts it (``python -m cogarch``, the same
command as the console script), ``--runs`` times; the figures are the medians of its wall time
and of its CPU time (user + system: on a machine shared with other work, the steadier of the
two). Each tree reads a run directory made once by its own code (a short experiment: 2
episodes x 12 steps, no instruction evaluation; an older release cannot read a newer model's
configuration), kept in ``--run-dir`` if given. Before the timed runs each tree runs every
command once untimed, so that numba's on-disk cache exists (a fresh checkout compiles its
kernels at its first run).

With ``--baseline REF`` the same commands of commit REF (checked out into a temporary ``git
worktree``: ``benchmarks/baseline.py``; run with its own ``PYTHONPATH``) are timed in the same
invocation, alternating with this tree's runs so that both see the same load, and the ratios
this tree / REF are printed.

    python benchmarks/cli.py [--json] [--baseline REF] [--runs 7] [--run-dir DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

from baseline import checkout, ratio

ROOT = Path(__file__).resolve().parent.parent
SENTENCE = "boru wo nigiru no ha ii ne"
SHORT_RUN = ("--episodes", "2", "--steps", "12", "--instructions", "0")
"""The experiment that makes the run directory: short, its model saved as a full run's."""


def commands(run_dir: Path) -> dict[str, list[str]]:
    """The timed commands by name: their arguments after ``python -m cogarch``."""
    return {"help": ["--help"], "understand": ["understand", str(run_dir), SENTENCE]}


def cogarch(source: Path, args: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds of ``python -m cogarch ARGS`` with ``source`` (a tree's ``src``)
    first on the path; a failing command stops the benchmark with its stderr."""
    env = {**os.environ, "PYTHONPATH": str(source)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "cogarch", *args], env=env, capture_output=True, text=True
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"cogarch {' '.join(args)} ({source}) failed:\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def time_trees(trees: dict[str, Path], runs_in: Path, runs: int) -> dict[str, dict[str, float]]:
    """Median wall and CPU seconds of every command of every tree (``trees``: name → ``src``),
    as ``{tree: {"help_s": .., "help_cpu_s": .., "understand_s": .., ...}}``; each tree's run
    directory is ``runs_in/<tree>`` (made by the tree if missing)."""
    todo = {}
    for tree, source in trees.items():
        run_dir = runs_in / tree
        if not (run_dir / "model").is_dir():
            cogarch(source, ["experiment", "--out", str(run_dir), *SHORT_RUN])
        todo[tree] = commands(run_dir)
        for args in todo[tree].values():  # untimed: numba's cache
            cogarch(source, args)
    names = list(commands(runs_in))
    times: dict[str, dict[str, list[tuple[float, float]]]] = {
        tree: {name: [] for name in names} for tree in trees
    }
    for _ in range(runs):
        for name in names:
            for tree, source in trees.items():
                times[tree][name].append(cogarch(source, todo[tree][name]))
    figures: dict[str, dict[str, float]] = {}
    for tree, by_command in times.items():
        figures[tree] = {}
        for name, pairs in by_command.items():
            figures[tree][f"{name}_s"] = statistics.median(wall for wall, _ in pairs)
            figures[tree][f"{name}_cpu_s"] = statistics.median(cpu for _, cpu in pairs)
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--baseline", metavar="REF", help="also time this commit (git ref)")
    parser.add_argument("--runs", type=int, default=7, help="timed runs of each command")
    parser.add_argument(
        "--run-dir", type=Path, help="keep the trees' run directories here (default: temp)"
    )
    args = parser.parse_args()
    with ExitStack() as stack:
        tmp = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="cogarch-cli-")))
        trees = {"current": ROOT / "src"}
        if args.baseline:
            trees["baseline"] = stack.enter_context(checkout(args.baseline)) / "src"
        figures = time_trees(trees, args.run_dir or tmp, args.runs)
    report: dict[str, object] = {**figures, "runs": args.runs}
    ratios = {}
    if args.baseline:
        ratios = {k: ratio(v, figures["baseline"][k]) for k, v in figures["current"].items()}
        report |= {"baseline_ref": args.baseline, "ratio": ratios}
    if args.json:
        print(json.dumps(report))
        return
    for tree, values in figures.items():
        print(f"{tree:>9}: " + ", ".join(f"{k} {v:.3f}" for k, v in values.items()))
    if ratios:
        print("    ratio: " + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items()))


if __name__ == "__main__":
    main()
