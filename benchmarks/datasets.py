"""Every dataset shape a lab has, learnt as ``cogarch learn`` learns it, over many seeds.

The shapes are the planted datasets of tests/dataset_shapes.py (:mod:`cogarch.data.planted`):
no language module, words for some concepts only, the paper's concept names as plain sensors,
one concept alone, six concepts, dense features of very different scales, 20 rows and 20,000,
English, romanized Japanese, kana and kanji. For every shape and seed the planted dataset
(drawn with that seed) is written as a dataset directory with its ``agent.toml`` and learnt
by :func:`cogarch.data.learn.learn` with that seed; then

- **accuracy**: ``learn``'s Hungarian-matched accuracy of every concept (Table 1's measure)
  against the planted categories;
- **understanding**: 100 planted sentences (drawn as the rows' utterances, without noise or
  word errors), each understood by the learnt run (Fig. 5C): per concept, the share of the
  sentences naming it whose understood category is the planted one, and ``all``, the share
  of sentences right on every concept they name (:func:`cogarch.data.planted.understood`).

Each figure is reported as mean, sd and the worst seed, against the targets (0.95 each). The
20,000-row shape runs on ``--large-seeds`` seeds (30–70 s each on one core).

    python benchmarks/datasets.py [--seeds 10] [--large-seeds 3] [--large-rows 20000]
        [--shapes name,name] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from cogarch.agent import IntegratedModel  # noqa: E402
from cogarch.data.learn import learn  # noqa: E402
from cogarch.data.planted import AGENT_FILE, plant, understood  # noqa: E402
from cogarch.language import UnknownWordsWarning  # noqa: E402
from dataset_shapes import SHAPES  # noqa: E402

TARGET = 0.95
N_SENTENCES = 100
LARGE = "rows_large"


def one_run(name: str, seed: int, n_rows: int | None) -> dict:
    """Learn the shape's planted dataset of ``seed``; its accuracies and understanding."""
    planted = plant(SHAPES[name].spec(n_rows), seed)
    with tempfile.TemporaryDirectory() as tmp:
        data = planted.write(Path(tmp) / "data")
        began = time.perf_counter()
        results = learn(data, data / AGENT_FILE, Path(tmp) / "run", seed=seed)
        seconds = time.perf_counter() - began
        out = {"accuracy": results["concept_accuracy"], "learn_s": seconds}
        if planted.dataset.utterances is not None:
            model = IntegratedModel.load(Path(tmp) / "run" / "model")
            sentences = planted.sentences(N_SENTENCES, seed + 1000)
            out["understanding"] = understood(model, sentences)
    out["n_rows"] = planted.spec.n_rows
    return out


def summary(by_seed: dict[int, dict[str, float]]) -> dict[str, dict]:
    """Per key: mean, sd (population), the worst value and its seed, and the target met."""
    keys = next(iter(by_seed.values()))
    out = {}
    for key in keys:
        values = {seed: figures[key] for seed, figures in by_seed.items()}
        worst = min(values, key=values.__getitem__)
        out[key] = {
            "mean": float(np.mean(list(values.values()))),
            "sd": float(np.std(list(values.values()))),
            "worst": values[worst],
            "worst_seed": worst,
            "met": values[worst] >= TARGET,
        }
    return out


def shape_figures(name: str, seeds: list[int], n_rows: int | None) -> dict:
    runs = {seed: one_run(name, seed, n_rows) for seed in seeds}
    first = next(iter(runs.values()))
    figures = {
        "n_rows": first["n_rows"],
        "seeds": seeds,
        "learn_s_mean": float(np.mean([r["learn_s"] for r in runs.values()])),
        "accuracy": summary({s: r["accuracy"] for s, r in runs.items()}),
    }
    if "understanding" in first:
        figures["understanding"] = summary({s: r["understanding"] for s, r in runs.items()})
    return figures


def _line(kind: str, figures: dict) -> str:
    parts = [
        f"{key} {f['mean']:.3f} ± {f['sd']:.3f} (worst {f['worst']:.3f}, seed {f['worst_seed']})"
        for key, f in figures.items()
    ]
    return f"  {kind}: " + "; ".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--large-seeds", type=int, default=3)
    parser.add_argument("--large-rows", type=int, default=20000)
    parser.add_argument("--shapes", default=",".join(SHAPES))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    warnings.simplefilter("ignore", UnknownWordsWarning)
    names = args.shapes.split(",")
    unknown = sorted(set(names) - set(SHAPES))
    if unknown:
        parser.error(f"unknown shapes {unknown}; known: {', '.join(SHAPES)}")
    began = time.perf_counter()
    shapes = {}
    for name in names:
        large = name == LARGE
        seeds = list(range(args.large_seeds if large else args.seeds))
        shapes[name] = shape_figures(name, seeds, args.large_rows if large else None)
        if not args.json:
            figures = shapes[name]
            print(f"{name} ({figures['n_rows']} rows, seeds 0-{seeds[-1]}, "
                  f"learn {figures['learn_s_mean']:.1f} s a seed)")  # fmt: skip
            print(_line("accuracy", figures["accuracy"]))
            if "understanding" in figures:
                print(_line("understanding", figures["understanding"]))
    met = all(
        f["met"]
        for figures in shapes.values()
        for kind in ("accuracy", "understanding")
        for f in figures.get(kind, {}).values()
    )
    total = time.perf_counter() - began
    if args.json:
        print(json.dumps({"shapes": shapes, "targets_met": met, "total_s": total}))
    else:
        print(f"targets (>= {TARGET} on every seed) {'met' if met else 'MISSED'}; {total:.0f} s")


if __name__ == "__main__":
    main()
