"""Run a sweep's experiments as Ray tasks, one per (condition, seed), streaming the outcomes.

Each task runs exactly what ``cogarch experiment`` runs (:class:`~cogarch.tabletop.experiment.protocol.
Experiment` with the run's :class:`~cogarch.tabletop.experiment.protocol.ExperimentConfig`), in its own run
directory ``DIR/runs/<condition>/<seed>/``, with BLAS, OpenMP and numba limited to one thread:
the seed is the run's own, so a run's ``results.json`` is the same alone, in a sweep, on one
worker or many (timings aside). A task always resumes from its checkpoints, so a killed sweep
run again with ``--resume`` continues each unfinished run where it stopped and skips the finished
ones.

Without an address, a local Ray starts with ``workers`` CPUs and stops at the end; with one, the
sweep joins that cluster, whose nodes must have cogarch installed and see ``DIR`` (a shared file
system). A run that raises is reported with its error; the others go on.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Literal

from cogarch.errors import InputError
from cogarch.persistence import write_atomically
from cogarch.stderr import quiet_stderr
from cogarch.sweep.plan import SweepPlan

__all__ = ["PLAN_FILE", "RunOutcome", "Sweep", "execute_run"]

PLAN_FILE: Final = "sweep-plan.json"
ERRORS_FILE: Final = "sweep-errors.json"
RUNS_DIR: Final = "runs"

ONE_THREAD: Final = {
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}
"""Set in every Ray worker before it imports numpy: one thread per task, the tasks fill the
cores (and BLAS threads only slow the model's small products down: docs/world.md)."""

Status = Literal["finished", "skipped", "failed"]


@dataclass(frozen=True)
class RunOutcome:
    """How one (condition, seed) ended: finished now, finished before (skipped) or failed."""

    condition: str
    seed: int
    status: Status
    seconds: float = 0.0
    error: str = ""


def execute_run(run_dir: str, config: dict[str, Any]) -> tuple[float, str]:
    """The body of one task: run (or resume) the experiment in ``run_dir``; (seconds, error),
    the error empty when the run finished. Any exception of the run is its error."""
    from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig

    start = time.perf_counter()
    try:
        Experiment(run_dir, ExperimentConfig.from_dict(config)).run(resume=True)
    except Exception as exc:  # noqa: BLE001 - a failing run is reported, the sweep goes on
        return time.perf_counter() - start, f"{type(exc).__name__}: {exc}"
    return time.perf_counter() - start, ""


class Sweep:
    """A sweep's directory: its plan, its run directories and the errors of failed runs."""

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)

    def run_dir(self, condition: str, seed: int) -> Path:
        return self.out / RUNS_DIR / condition / str(seed)

    def is_finished(self, condition: str, seed: int) -> bool:
        return (self.run_dir(condition, seed) / "results.json").is_file()

    def saved_plan(self) -> SweepPlan | None:
        path = self.out / PLAN_FILE
        if not path.is_file():
            return None
        try:
            return SweepPlan.from_dict(json.loads(path.read_text()))
        except (ValueError, KeyError, TypeError) as exc:
            raise InputError(f"{path}: not a sweep plan ({exc})") from None

    def errors(self) -> dict[str, str]:
        """``"<condition>/<seed>"`` → the error of each run whose last attempt failed."""
        path = self.out / ERRORS_FILE
        return json.loads(path.read_text()) if path.is_file() else {}

    def start(self, plan: SweepPlan, resume: bool) -> None:
        """Write the plan; refuse a directory holding another sweep (or, without ``resume``,
        any sweep)."""
        if self.out.exists() and not self.out.is_dir():
            raise InputError(f"--out {self.out} is a file; give a directory")
        saved = self.saved_plan()
        if saved is not None and not resume:
            raise InputError(f"{self.out} already holds a sweep; use --resume or another --out")
        if saved is not None and saved != plan:
            raise InputError(
                f"{self.out} holds a sweep of other seeds or conditions; resume it with the same "
                "--seeds, --grid, --agent, --episodes and --steps, or use another --out"
            )
        if saved is None:
            write_atomically(self.out / PLAN_FILE, json.dumps(plan.to_dict(), indent=1).encode())

    def record(self, outcome: RunOutcome) -> None:
        """Keep the error of a failed run (and forget it once the run finishes)."""
        errors = self.errors()
        key = f"{outcome.condition}/{outcome.seed}"
        if outcome.status == "failed":
            errors[key] = outcome.error
        elif errors.pop(key, None) is None:
            return
        write_atomically(self.out / ERRORS_FILE, json.dumps(errors, indent=1).encode())

    def execute(
        self,
        plan: SweepPlan,
        *,
        address: str | None = None,
        workers: int | None = None,
        on_start: Callable[[int, int], None] = lambda todo, skipped: None,
    ) -> Iterator[RunOutcome]:
        """Run every unfinished run of ``plan`` on Ray, yielding outcomes as they arrive (the
        skipped, finished runs first); ``on_start(to_run, skipped)`` is called once Ray is up."""
        todo = []
        skipped = []
        for condition, seed in plan.runs():
            if self.is_finished(condition, seed):
                skipped.append(RunOutcome(condition, seed, "skipped"))
            else:
                todo.append((condition, seed))
        if not todo:
            on_start(0, len(skipped))
            yield from skipped
            return
        ray = _start_ray(address, workers)
        try:
            on_start(len(todo), len(skipped))
            yield from skipped
            limit = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
            task = ray.remote(num_cpus=1, max_retries=0)(execute_run)
            pending: dict[Any, tuple[str, int]] = {}
            while todo or pending:
                while todo and len(pending) < limit:
                    condition, seed = todo.pop(0)
                    config = plan.config(condition, seed).to_dict()
                    ref = task.remote(str(self.run_dir(condition, seed)), config)
                    pending[ref] = (condition, seed)
                (done,), _ = ray.wait(list(pending), num_returns=1)
                condition, seed = pending.pop(done)
                try:
                    seconds, error = ray.get(done)
                except ray.exceptions.RayError as exc:  # the worker died (killed, out of memory)
                    seconds, error = 0.0, f"{type(exc).__name__}: {exc}"
                status: Status = "failed" if error else "finished"
                outcome = RunOutcome(condition, seed, status, seconds, error)
                self.record(outcome)
                yield outcome
        finally:
            ray.shutdown()


def _start_ray(address: str | None, workers: int | None) -> Any:
    """Start a local Ray with ``workers`` CPUs (the machine's cores by default), quietly, or
    join the cluster at ``address``; the ``ray`` module."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage report sent
    # Ray lowers its workers' priority by default: a run in a sweep gets the priority of the
    # same run alone (``cogarch experiment``).
    os.environ.setdefault("RAY_worker_niceness", "0")
    import logging

    import ray

    options: dict[str, Any] = {
        "runtime_env": {"env_vars": dict(ONE_THREAD)},
        "log_to_driver": False,
        "logging_level": logging.ERROR,
        "include_dashboard": False,
    }
    if address is None:
        options["num_cpus"] = workers or os.cpu_count() or 1
    else:
        del options["include_dashboard"]
        options["address"] = address
    try:
        with quiet_stderr():  # its C++ core's notes (a new authentication token, say)
            ray.init(**options)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        where = "start a local Ray" if address is None else f"join the Ray cluster at {address}"
        raise InputError(f"cannot {where}: {exc}") from None
    return ray
