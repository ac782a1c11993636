"""MLDA Gibbs throughput against tomotopy's LDAModel on a corpus of the paper's scale (§4.1).

500 documents; a 4096-dimensional vision modality and a 50-word modality, 1000 tokens each per
document (1,000,000 tokens). Both samplers start from a random assignment, use α = β = 1, run
the same number of sweeps on one core, and only the sweeps are timed; the two alternate over
several runs and the medians are compared, so machine noise hits both alike. tomotopy sees the
same tokens as one vocabulary of 4146 words (plain LDA is MLDA with one modality; the per-token
work is the same). Our timing includes the log-likelihood we record after every sweep.

    python benchmarks/mlda_throughput.py [--sweeps 10] [--repeats 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

import numpy as np

from cogarch.concepts import MLDA

N_DOCS, DIMS, TOKENS = 500, (4096, 50), 1000


def corpus(seed: int = 0) -> list[np.ndarray]:
    """Planted-category histograms at the paper's scale (4 categories, sparse prototypes)."""
    rng = np.random.default_rng(seed)
    labels = rng.integers(0, 4, size=N_DOCS)
    blocks = []
    for dim in DIMS:
        protos = rng.dirichlet(np.full(dim, 0.05), size=4)
        blocks.append(np.stack([rng.multinomial(TOKENS, protos[c]) for c in labels]))
    return blocks


def ours(X: list[np.ndarray], k: int) -> Callable[[int], float]:
    """A timer of our sweeps: the model starts at random (the fit's one sweep compiles)."""
    model = MLDA(k, n_iter=1, random_state=0).fit(X)
    n_tokens = sum(int(b.sum()) for b in X)

    def run(sweeps: int) -> float:
        start = time.perf_counter()
        model.resample(n_iter=sweeps)
        return n_tokens * sweeps / (time.perf_counter() - start)

    return run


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
        start = time.perf_counter()
        model.train(sweeps, workers=1, parallel=tp.ParallelScheme.NONE)
        return n_tokens * sweeps / (time.perf_counter() - start)

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweeps", type=int, default=10, help="sweeps per timed run")
    parser.add_argument("--repeats", type=int, default=5, help="alternating runs per sampler")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    X = corpus()
    results = {}
    for k in (4, 24):
        timers = {"ours": ours(X, k), "tomotopy": tomotopy_rate(X, k)}
        rates: dict[str, list[float]] = {name: [] for name in timers}
        for _ in range(args.repeats):  # alternate, so machine noise hits both alike
            for name, timer in timers.items():
                rates[name].append(timer(args.sweeps))
        a, b = float(np.median(rates["ours"])), float(np.median(rates["tomotopy"]))
        results[f"K{k}"] = {"ours": a, "tomotopy": b, "ratio": a / b}
    if args.json:
        print(json.dumps(results))
        return
    for key, row in results.items():
        print(
            f"{key}: ours {row['ours'] / 1e6:.1f} M tokens/s, tomotopy "
            f"{row['tomotopy'] / 1e6:.1f} M tokens/s, ratio {row['ratio']:.2f}"
        )


if __name__ == "__main__":
    main()
