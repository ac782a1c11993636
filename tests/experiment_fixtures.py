"""One small end-to-end run of the experiment, shared by the experiment, report and CLI tests.

Building the world (pybullet scene and feature codebook) and running the protocol take tens of
seconds even in the small configuration, so the run is done once per test session and its
directory reused, read-only. Under pytest-xdist the workers share it too: the first one to get
the lock runs the experiment in the session's common temporary directory, the others wait and
reuse it. Tests that write (resume, corrupt models) work on their own directories or copies.
"""

from __future__ import annotations

import dataclasses
import fcntl
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from cogarch.agent_config import SamplerConfig
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig

SMALL = ExperimentConfig(
    seed=0,
    episodes=2,
    steps=12,
    agent=dataclasses.replace(
        AGENT,
        sampler=SamplerConfig(
            n_iter=10, n_rounds=2, n_init=1, n_recognition_iter=5, n_recognition_rounds=1
        ),
        language=dataclasses.replace(AGENT.language, n_iter=10),
    ),
    instruction_layouts=0,
)
"""The small configuration: 2 episodes × 12 steps, few sweeps (about 20 s on 2 cores); no
instruction-following evaluation (tests/test_instructions.py runs a small one)."""


@dataclass(frozen=True)
class Run:
    """A finished run: its directory, configuration, results.json and progress events."""

    out: Path
    config: ExperimentConfig
    results: dict[str, Any]
    events: list[tuple[str, dict[str, Any]]]


_RUNS: dict[Path, Run] = {}


def _shared_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's temporary directory common to every xdist worker (or this session's)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


def small_run_dir(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """Run :data:`SMALL` once per session (and across xdist workers); the finished run."""
    out = _shared_root(tmp_path_factory) / "cogarch_small_run"
    if out in _RUNS:
        return _RUNS[out]
    events: list[tuple[str, dict[str, Any]]] = []
    with open(out.parent / "cogarch_small_run.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            done = out / "events.json"
            if done.is_file():  # another worker ran it
                events = [(e, d) for e, d in json.loads(done.read_text())]
            else:
                Experiment(out, SMALL).run(
                    progress=lambda event, **details: events.append((event, details))
                )
                done.write_text(json.dumps(events))
            results = json.loads((out / "results.json").read_text())
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    _RUNS[out] = Run(out, SMALL, results, events)
    return _RUNS[out]


@pytest.fixture(scope="session")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """The shared small run (read-only: copy what a test must change)."""
    return small_run_dir(tmp_path_factory)
