"""An earlier release of cogarch beside this tree, for benchmarks that report a ratio.

These machines are noisy and differ from each other up to threefold, so a speed figure means
something only against another figure taken in the same invocation on the same machine. A
benchmark given ``--baseline REF`` checks REF out into a temporary git worktree (this
repository's history; nothing is downloaded), runs the same measurement there with that tree's
``src`` first on ``PYTHONPATH`` (the installed dependencies are shared), and prints both figures
and their ratio.

    with checkout("94f26eb") as tree:
        figures = run_json(tree, [BENCHMARKS / "experiment.py", "--json", "--child"])
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent


def is_commit(ref: str) -> bool:
    """Whether ``ref`` names a commit of this repository (to refuse a bad ``--baseline`` before
    any measurement)."""
    found = subprocess.run(
        ["git", "-C", str(REPO), "rev-parse", "--verify", "--quiet", f"{ref}^{{commit}}"],
        capture_output=True,
    )
    return found.returncode == 0


@contextmanager
def checkout(ref: str) -> Iterator[Path]:
    """A temporary worktree of ``ref`` (removed afterwards); its numba caches start cold."""
    with tempfile.TemporaryDirectory(prefix="cogarch-baseline-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(
            ["git", "-C", str(REPO), "worktree", "add", "--detach", "--quiet", str(tree), ref],
            check=True,
        )
        try:
            yield tree
        finally:
            subprocess.run(
                ["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)],
                check=False,
            )


def run_json(tree: Path, args: Sequence[str | Path], timeout: float | None = None) -> Any:
    """Run ``python ARGS`` with ``tree``'s package first on the path; the last stdout line as
    JSON. A failing child stops the benchmark with its stderr's tail."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree / "src"), str(REPO)])}
    done = subprocess.run(
        [sys.executable, *map(str, args)],
        capture_output=True,
        text=True,
        env=env,
        timeout=timeout,
    )
    if done.returncode != 0:
        raise SystemExit(f"{tree}: {' '.join(map(str, args))} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def ratio(new: float, old: float) -> float:
    """``new / old`` rounded for printing (a time ratio below 1 is a speed-up)."""
    return round(new / old, 3) if old else float("nan")
