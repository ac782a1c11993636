"""The benchmarks still run against the package as it is (they are not part of the suite's
timing; ``make bench`` runs them at full size): each runs here at its smallest."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


def run_benchmark(name: str, *args: str) -> dict:
    """One benchmark script's ``--json`` figures."""
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / name), *args, "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_teach_benchmark_drives_a_server_through_an_episode():
    figures = run_benchmark("teach.py", "--episodes", "1", "--steps", "3")
    assert figures["click_ms"]["n"] == 2
    assert figures["click_ms"]["median"] > 0
    assert len(figures["learn_s"]) == 1 and figures["learn_s"][0] > 0


def test_datasets_benchmark_scores_a_shape():
    figures = run_benchmark("datasets.py", "--seeds", "2", "--shapes", "rows_20,no_language")
    rows_20 = figures["shapes"]["rows_20"]
    assert rows_20["n_rows"] == 20 and rows_20["seeds"] == [0, 1]
    assert set(rows_20["accuracy"]) == {"action", "thing"}
    assert set(rows_20["understanding"]) == {"action", "thing", "all"}
    assert "understanding" not in figures["shapes"]["no_language"]  # no words, no sentences
    for f in rows_20["accuracy"].values():
        assert f["worst"] <= f["mean"] <= 1.0 and f["worst_seed"] in (0, 1)
        assert f["met"] == (f["worst"] >= 0.95)


def test_experiment_benchmark_books_the_whole_run_to_its_phases():
    figures = run_benchmark(
        "experiment.py", "--episodes", "1", "--steps", "2", "--instruction-layouts", "1"
    )
    phases = figures["phases_s"]
    assert set(phases) == {"world", "acting", "learning", "evaluation", "instructions", "report"}
    assert all(v >= 0 for v in phases.values())
    assert phases["learning"] > 0 and phases["acting"] > 0
    assert abs(sum(phases.values()) - figures["total_s"]) < 0.05 * figures["total_s"]
    assert len(figures["episode_rewards"]) == 1
