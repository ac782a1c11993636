"""Run a sweep's runs as Ray tasks, one per (condition, seed), streaming the outcomes.

Each Ray task runs the sweep task's run (:meth:`~cogarch.sweep.task.SweepTask.run`) with the
run's configuration, in its own run
directory ``DIR/runs/<condition>/<seed>/``, with BLAS, OpenMP and numba limited to one thread:
the seed is the run's own, so a run's ``results.json`` is the same alone, in a sweep, on one
worker or many (timings aside). A run always resumes from what its directory holds, so a killed
sweep run again with ``--resume`` continues each unfinished run where it stopped and skips the
finished ones.

Without an address, a local Ray starts with ``workers`` CPUs and stops at the end; with one, the
sweep joins that cluster, whose nodes must have cogarch (and the task's package) installed and
see ``DIR`` (a shared file system). A run that raises is reported with a one-line error
(``sweep-errors.json``) and leaves its traceback in ``error.txt`` in its run directory; the
others go on.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Literal

from cogarch.errors import InputError
from cogarch.persistence import write_atomically
from cogarch.stderr import quiet_stderr
from cogarch.sweep.plan import SweepPlan
from cogarch.sweep.task import RESULTS_FILE, get_task, task_module

__all__ = ["ERROR_FILE", "PLAN_FILE", "RunOutcome", "Sweep", "execute_run"]

PLAN_FILE: Final = "sweep-plan.json"
ERRORS_FILE: Final = "sweep-errors.json"
ERROR_FILE: Final = "error.txt"
"""In a failed run's directory: the full traceback (or the death of its worker)."""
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
    """How one (condition, seed) ended: finished now, finished before (skipped) or failed (its
    one-line error, and the file that keeps its traceback when one could be written)."""

    condition: str
    seed: int
    status: Status
    seconds: float = 0.0
    error: str = ""
    error_file: Path | None = None


def one_line(exc: BaseException) -> str:
    """``"Type: message"`` on one line (the message's whitespace runs made single spaces)."""
    return " ".join(f"{type(exc).__name__}: {exc}".split())


def keep_error(run_dir: Path, text: str) -> str:
    """Write ``text`` to the run's :data:`ERROR_FILE` atomically; ``""``, or why it could not
    be written (the run's directory is a file, say) as a note for the one-line error."""
    try:
        write_atomically(run_dir / ERROR_FILE, text.encode("utf-8"))
    except OSError as exc:
        return f" (no {ERROR_FILE} kept: {one_line(exc)})"
    return ""


def execute_run(task: str, module: str, run_dir: str, config: dict[str, Any]) -> tuple[float, str]:
    """The body of one Ray task: run (or resume) the run of ``config`` in ``run_dir`` by the
    sweep task ``task`` (whose factory is in ``module``); (seconds, error), the error empty
    when the run finished. Any exception of the run is its error, its traceback kept in the
    run's :data:`ERROR_FILE` (removed when the run is tried again)."""
    start = time.perf_counter()
    directory = Path(run_dir)
    try:
        (directory / ERROR_FILE).unlink(missing_ok=True)
        get_task(task, module).run(directory, config)
    except Exception as exc:  # noqa: BLE001 - a failing run is reported, the sweep goes on
        note = keep_error(directory, traceback.format_exc())
        return time.perf_counter() - start, one_line(exc) + note
    return time.perf_counter() - start, ""


class Sweep:
    """A sweep's directory: its plan, its run directories and the errors of failed runs."""

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)

    def run_dir(self, condition: str, seed: int) -> Path:
        return self.out / RUNS_DIR / condition / str(seed)

    def is_finished(self, condition: str, seed: int) -> bool:
        return (self.run_dir(condition, seed) / RESULTS_FILE).is_file()

    def error_file(self, condition: str, seed: int) -> Path | None:
        """The traceback a failed run left, if it left one."""
        path = self.run_dir(condition, seed) / ERROR_FILE
        return path if path.is_file() else None

    def saved_plan(self, task: str | None = None) -> SweepPlan | None:
        """The plan the directory holds, if any. ``task``: the task expected (an InputError if
        the plan names another), and that of a plan written before plans named their task."""
        path = self.out / PLAN_FILE
        if not path.is_file():
            return None
        try:
            data = json.loads(path.read_text())
            if task is None and "task" not in data:
                raise InputError(f"{path} names no task (made before plans did): give its task")
            plan = SweepPlan.from_dict(data, task)
        except InputError:
            raise
        except (ValueError, KeyError, TypeError) as exc:
            raise InputError(f"{path}: not a sweep plan ({type(exc).__name__}: {exc})") from None
        if task is not None and plan.task != task:
            raise InputError(f"{self.out} holds a sweep of the task {plan.task!r}, not {task!r}")
        return plan

    def errors(self) -> dict[str, str]:
        """``"<condition>/<seed>"`` → the error of each run whose last attempt failed."""
        path = self.out / ERRORS_FILE
        return json.loads(path.read_text()) if path.is_file() else {}

    def start(self, plan: SweepPlan, resume: bool) -> None:
        """Write the plan; refuse a directory holding another sweep (or, without ``resume``,
        any sweep)."""
        if self.out.exists() and not self.out.is_dir():
            raise InputError(f"--out {self.out} is a file; give a directory")
        saved = self.saved_plan(plan.task)
        if saved is not None and not resume:
            raise InputError(f"{self.out} already holds a sweep; use --resume or another --out")
        if saved is not None and saved != plan:
            raise InputError(
                f"{self.out} holds a sweep of another task, seeds or conditions; resume it with "
                "the same --task, --seeds, --grid, --agent, --episodes and --steps, or use "
                "another --out"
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
        module = task_module(plan.task)
        ray = _start_ray(address, workers)
        try:
            on_start(len(todo), len(skipped))
            yield from skipped
            limit = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
            remote = ray.remote(num_cpus=1, max_retries=0)(execute_run)
            pending: dict[Any, tuple[str, int]] = {}
            while todo or pending:
                while todo and len(pending) < limit:
                    condition, seed = todo.pop(0)
                    run_dir = str(self.run_dir(condition, seed))
                    ref = remote.remote(plan.task, module, run_dir, plan.config(condition, seed))
                    pending[ref] = (condition, seed)
                (done,), _ = ray.wait(list(pending), num_returns=1)
                condition, seed = pending.pop(done)
                try:
                    seconds, error = ray.get(done)
                except ray.exceptions.RayError as exc:  # the worker died (killed, out of memory)
                    run_dir = self.run_dir(condition, seed)
                    seconds, error = 0.0, one_line(exc) + keep_error(run_dir, str(exc))
                if error:
                    where = self.error_file(condition, seed)
                    outcome = RunOutcome(condition, seed, "failed", seconds, error, where)
                else:
                    outcome = RunOutcome(condition, seed, "finished", seconds)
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
