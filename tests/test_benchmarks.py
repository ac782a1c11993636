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
