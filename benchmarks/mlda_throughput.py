"""MLDA Gibbs throughput against tomotopy's LDAModel on a corpus of the paper's scale.

500 documents; a 4096-dimensional vision modality and a 50-word modality, 1000 tokens each per
document (1,000,000 tokens). Both samplers start from a random assignment, use α = β = 1, run
the same number of sweeps on one core, and only the sweeps are timed, in CPU time of the
process (a machine shared with other work then slows neither by the time it spends elsewhere);
the two alternate over several runs and the medians are compared, so the remaining noise
(caches shared with that work) hits both alike. tomotopy sees the same tokens as one vocabulary
of 4146 words (plain LDA is MLDA with one modality; the per-token work is the same). Our timing
includes the log-likelihood we record after every sweep.

The ``auto`` case times ``n_categories = "auto"`` (the weak-limit HDP prior truncated at
K_max = 20, with the global weights redrawn every sweep) against our fixed K = 4 on the same
corpus, alternating in the same way: the price of not knowing K. Each timed call of ``--sweeps``
sweeps is one ``MLDA.resample``, which under ``"auto"`` first offers every category a split and
tries the merges (``cogarch.concepts.moves``): their cost is spread over the call's sweeps
(100 in the agent's learning calls, ``--sweeps 100``).

``--baseline REF`` also times the fixed-K cases with the code of the commit REF (checked out in
a temporary ``git worktree``; its model runs in a child process on the same corpus), in the same
alternation, and prints its rate and ours over it. The output names the CPU (``/proc/cpuinfo``)
and the instruction set tomotopy chose.

    python benchmarks/mlda_throughput.py [--sweeps 10] [--repeats 5] [--case auto] [--json]
                                         [--baseline REF]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from baseline import checkout, is_commit
from cogarch.concepts import MLDA

N_DOCS, DIMS, TOKENS = 500, (4096, 50), 1000
K_MAX = 20
CASES = ("K4", "K24", "auto")


def corpus(seed: int = 0) -> list[np.ndarray]:
    """Planted-category histograms at the paper's scale (4 categories, sparse prototypes)."""
    rng = np.random.default_rng(seed)
    labels = rng.integers(0, 4, size=N_DOCS)
    blocks = []
    for dim in DIMS:
        protos = rng.dirichlet(np.full(dim, 0.05), size=4)
        blocks.append(np.stack([rng.multinomial(TOKENS, protos[c]) for c in labels]))
    return blocks


def ours(X: list[np.ndarray], k: int | str) -> tuple[Callable[[int], float], MLDA]:
    """A timer of our learning calls, and its model: it starts at random (under ``"auto"``,
    from the seating of :meth:`MLDA._seat`); the fit's one sweep compiles."""
    extra = {"max_categories": K_MAX} if k == "auto" else {}  # a baseline may predate "auto"
    model = MLDA(k, n_iter=1, n_init=1, random_state=0, **extra).fit(X)
    n_tokens = sum(int(b.sum()) for b in X)

    def run(sweeps: int) -> float:
        start = time.process_time()
        model.resample(n_iter=sweeps)
        return n_tokens * sweeps / (time.process_time() - start)

    return run, model


def tomotopy_rate(X: list[np.ndarray], k: int) -> Callable[[int], float]:
    """A timer of tomotopy.LDAModel sweeps: one worker, α = η = 1, no α optimisation."""
    import tomotopy as tp

    model = tp.LDAModel(k=k, alpha=1.0, eta=1.0, seed=0)
    model.optim_interval = 0
    names = [f"v{v}" for v in range(sum(DIMS))]
    offsets = np.concatenate([[0], np.cumsum(DIMS)])
    n_tokens = 0
    for j in range(N_DOCS):
        words: list[str] = []
        for m, block in enumerate(X):
            for v in np.flatnonzero(block[j]):
                words.extend([names[offsets[m] + v]] * int(block[j, v]))
        n_tokens += len(words)
        model.add_doc(words)
    model.train(0, workers=1)  # builds the random start

    def run(sweeps: int) -> float:
        start = time.process_time()
        model.train(sweeps, workers=1, parallel=tp.ParallelScheme.NONE)
        return n_tokens * sweeps / (time.process_time() - start)

    return run


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``; the platform's processor string elsewhere)."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def baseline_rate(tree: Path, k: int) -> tuple[Callable[[int], float], subprocess.Popen]:
    """A timer of the baseline's learning calls: this script in ``--serve`` mode, importing the
    package from ``tree``; it times each call itself and answers on its stdout."""
    env = os.environ | {"PYTHONPATH": str(tree / "src")}
    child = subprocess.Popen(
        [sys.executable, __file__, "--serve", str(k)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tree,
    )
    assert child.stdin is not None and child.stdout is not None
    if child.stdout.readline().strip() != "ready":
        raise RuntimeError(f"the baseline in {tree} did not start")

    def run(sweeps: int) -> float:
        child.stdin.write(f"{sweeps}\n")
        child.stdin.flush()
        return float(child.stdout.readline())

    return run, child


def serve(k: int) -> None:
    """The child of :func:`baseline_rate`: a timer of ``ours`` answering one request a line."""
    run, _ = ours(corpus(), k)
    print("ready", flush=True)
    for line in sys.stdin:
        print(run(int(line)), flush=True)


def medians(timers: dict[str, Callable[[int], float]], sweeps: int, repeats: int) -> dict:
    """The median rate of each timer over ``repeats`` runs, alternating between them so that
    machine noise hits all alike."""
    rates: dict[str, list[float]] = {name: [] for name in timers}
    for _ in range(repeats):
        for name, timer in timers.items():
            rates[name].append(timer(sweeps))
    return {name: float(np.median(r)) for name, r in rates.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweeps", type=int, default=10, help="sweeps per timed run")
    parser.add_argument("--repeats", type=int, default=5, help="alternating runs per sampler")
    parser.add_argument("--case", choices=CASES, action="append", help="a case (default: all)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--baseline", metavar="REF", help="also time commit REF's kernel")
    parser.add_argument("--serve", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve is not None:
        serve(args.serve)
        return
    if args.baseline and not is_commit(args.baseline):
        parser.error(f"--baseline {args.baseline}: not a commit of this repository")
    import tomotopy as tp

    X = corpus()
    results: dict[str, dict | str] = {"cpu": cpu_name(), "tomotopy_isa": tp.isa}
    if args.baseline:
        results["baseline_ref"] = args.baseline
    with contextlib.ExitStack() as stack:
        tree = stack.enter_context(checkout(args.baseline)) if args.baseline else None
        for case in args.case or CASES:
            if case == "auto":
                fixed, _ = ours(X, 4)
                auto, model = ours(X, "auto")
                rate = medians({"K4": fixed, "auto": auto}, args.sweeps, args.repeats)
                results[case] = rate | {
                    "slowdown": rate["K4"] / rate["auto"],
                    "in_use": model.n_categories_in_use_,
                    "holding_tokens": model.n_categories_holding_tokens_,
                }
                continue
            k = int(case[1:])
            timers = {"ours": ours(X, k)[0], "tomotopy": tomotopy_rate(X, k)}
            if tree is not None:
                timers["baseline"], child = baseline_rate(tree, k)
                stack.callback(child.wait)
                stack.callback(child.stdin.close)
            rate = medians(timers, args.sweeps, args.repeats)
            row = rate | {"ratio": rate["ours"] / rate["tomotopy"]}
            if tree is not None:
                row["over_baseline"] = rate["ours"] / rate["baseline"]
            results[case] = row
    if args.json:
        print(json.dumps(results))
        return
    print(f"CPU: {results['cpu']} (tomotopy isa {results['tomotopy_isa']})")
    for key in args.case or CASES:
        row = results[key]
        if key == "auto":
            print(
                f"auto (K_max {K_MAX}): {row['auto'] / 1e6:.1f} M tokens/s against "
                f"{row['K4'] / 1e6:.1f} M tokens/s at K = 4, {row['slowdown']:.2f}x slower; "
                f"{row['in_use']} categories in use ({row['holding_tokens']} hold tokens)"
            )
            continue
        line = (
            f"{key}: ours {row['ours'] / 1e6:.1f} M tokens/s, tomotopy "
            f"{row['tomotopy'] / 1e6:.1f} M tokens/s, ratio {row['ratio']:.2f}"
        )
        if "baseline" in row:
            line += (
                f"; {args.baseline} {row['baseline'] / 1e6:.1f} M tokens/s, "
                f"ours / {args.baseline} {row['over_baseline']:.2f}"
            )
        print(line)


if __name__ == "__main__":
    main()
