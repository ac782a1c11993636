"""The whole default experiment, timed: wall time by phase, decision time, memory.

Runs ``cogarch experiment`` with the paper's protocol (10 episodes × 50 steps, the test
episode, models 1 and 2 offline, every evaluation and the report) in a fresh directory and
prints the total wall time and its phases, the median decision time and the peak resident
memory, with the paper's headline results beside the targets. The phases are timed from the
run's progress events:

- ``world``: building the world (desk, camera, codebook) and the model;
- ``acting``: the training and test episodes' steps (perception, decisions, the partner);
- ``learning``: online learning after each episode (Algorithm 1);
- ``evaluation``: offline models 1 and 2 and every evaluation of the paper;
- ``instructions``: instruction following (§6, beyond the paper);
- ``report``: writing the model, results.json and the report.

With ``--baseline REF`` the same run is made first with the release REF, checked out into a
temporary git worktree (``benchmarks/baseline.py``), then with this tree, and the ratios of
this tree's times to REF's are printed (below 1: faster). Before each timed run an untimed
two-step run fills that tree's numba cache, so neither pays for compiling.

    python benchmarks/experiment.py [--seed 0] [--out DIR] [--json] [--baseline REF]
        [--episodes N --steps N --instruction-layouts N]
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from baseline import checkout, ratio, run_json

TARGETS = {"total_s": 120.0, "decision_ms_median": 10.0, "peak_rss_mb": 2048.0}
PHASES = ("world", "acting", "learning", "evaluation", "instructions", "report")


def _phase_of(kind: str, name: str) -> str:
    """The benchmark's phase for a progress event of the protocol."""
    if kind in ("episode", "step") or name == "test episode":
        return "acting"
    if name.startswith("learning"):
        return "learning"
    if name.startswith("offline") or name == "evaluation":
        return "evaluation"
    return name if name in PHASES else "world"


class PhaseClock:
    """A progress callback that books the wall time between events to the protocol's phases."""

    def __init__(self) -> None:
        self.seconds = dict.fromkeys(PHASES, 0.0)
        self.phase = "world"
        self.last = time.perf_counter()

    def __call__(self, kind: str, **fields: Any) -> None:
        now = time.perf_counter()
        self.seconds[self.phase] += now - self.last
        self.phase, self.last = _phase_of(kind, str(fields.get("name", ""))), now

    def finish(self, instructions_s: float) -> dict[str, float]:
        """The phases, once the run has returned: the last phase's time is the instructions'
        (results.json's own figure) and, after them, the report's."""
        self(kind="phase", name="report")
        tail = self.seconds["instructions"] + self.seconds["report"]
        self.seconds["instructions"] = instructions_s
        self.seconds["report"] = tail - instructions_s
        return {k: round(v, 2) for k, v in self.seconds.items()}


def _experiment_class() -> tuple[type, type]:
    """``Experiment`` and ``ExperimentConfig`` of whichever release is on the path (the
    tabletop task moved into ``cogarch.tabletop`` after release 94f26eb)."""
    try:
        from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig
    except ImportError:
        from cogarch.experiment.protocol import Experiment, ExperimentConfig
    return Experiment, ExperimentConfig


def measure(seed: int, out: Path | None, protocol: dict[str, int]) -> dict[str, Any]:
    """One timed run (after an untimed warm-up) and its headline figures; ``protocol``
    overrides the default protocol's sizes (the tests' small runs)."""
    experiment, config = _experiment_class()
    with tempfile.TemporaryDirectory() as tmp:
        warm = config(seed=seed, episodes=1, steps=2, instruction_layouts=1, instruction_steps=2)
        experiment(Path(tmp) / "warm", warm).run()
        out = out or Path(tmp) / "run"
        clock = PhaseClock()
        start = time.perf_counter()
        results = experiment(out, config(seed=seed, **protocol)).run(progress=clock)
        wall = time.perf_counter() - start
    return {
        "total_s": wall,
        "phases_s": clock.finish(results["timing"]["instructions_s"]),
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


def compare(baseline: dict[str, Any], current: dict[str, Any]) -> dict[str, float]:
    """This tree's times over the baseline's: the whole run, each phase, a decision."""
    ratios = {"total_s": ratio(current["total_s"], baseline["total_s"])}
    for phase in PHASES:
        ratios[phase] = ratio(current["phases_s"][phase], baseline["phases_s"][phase])
    ratios["decision_ms_median"] = ratio(
        current["decision_ms_median"], baseline["decision_ms_median"]
    )
    return ratios


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: temp)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--baseline", metavar="REF", help="also run release REF; print ratios")
    parser.add_argument("--episodes", type=int, default=None, help="(tests) fewer episodes")
    parser.add_argument("--steps", type=int, default=None, help="(tests) fewer steps")
    parser.add_argument(
        "--instruction-layouts", type=int, default=None, help="(tests) fewer instruction layouts"
    )
    args = parser.parse_args()
    sizes = ("episodes", "steps", "instruction_layouts")
    protocol = {k: getattr(args, k) for k in sizes if getattr(args, k)}
    if args.baseline:
        child = [Path(__file__), "--json", "--seed", str(args.seed)]
        child += [a for k, v in protocol.items() for a in (f"--{k.replace('_', '-')}", str(v))]
        with checkout(args.baseline) as tree:
            before = run_json(tree, child)
        after = run_json(Path(__file__).resolve().parent.parent, child)
        figures = {"baseline": args.baseline, "before": before, "after": after}
        figures["ratio"] = compare(before, after)
    else:
        figures = measure(args.seed, args.out, protocol)
    if args.json:
        print(json.dumps(figures))
        return
    shown = figures.get("after", figures)
    for key, target in TARGETS.items():
        verdict = "ok" if shown[key] <= target else "MISSED"
        print(f"{key:>20}: {shown[key]:9.1f}   (target <= {target:g}: {verdict})")
    if args.baseline:
        print(f"{'':>20}  {args.baseline:>9}  {'this tree':>9}  ratio")
        for key in PHASES:
            row = (figures["before"]["phases_s"][key], shown["phases_s"][key])
            print(f"{key:>20}: {row[0]:9.1f}  {row[1]:9.1f}  {figures['ratio'][key]:.3f}")
        print(
            f"{'total':>20}: {figures['before']['total_s']:9.1f}  {shown['total_s']:9.1f}  "
            f"{figures['ratio']['total_s']:.3f}"
        )
    json.dump({k: v for k, v in shown.items() if k not in TARGETS}, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
