"""``cogarch sweep`` of the tabletop task on a local Ray: runs equal to single runs, resume after
a kill, failures. (The sweep of any task, without the tabletop: tests/test_sweep_task.py.)

One small sweep (the shared small configuration, 2 conditions × seeds 0 and 1) is started with
one worker and killed (its whole process group) while its second run is between checkpoints;
``--resume`` with two workers must skip the finished run, continue the killed one from its
checkpoint and run the rest. Both commands join one local Ray started for this module (Ray
ends a killed driver's tasks), so Ray starts once. One run is made to fail (its run directory is
a file): it is reported with its error and the others finish. The finished runs' results.json
must equal those of ``cogarch experiment``'s code run alone (timings aside). Grid files and
seed lists with errors fail before anything runs, with one line and exit status 2 (run in this
process: tests/test_cli.py's ``invoke``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from cogarch.sweep.aggregate import run_metrics, summarize
from cogarch.sweep.plan import SweepPlan, parse_seeds
from cogarch.sweep.runner import _start_ray
from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig
from cogarch.tabletop.sweep_task import METRICS
from test_cli import COGARCH, assert_one_line_error, cogarch, invoke

pytest_plugins = ["experiment_fixtures"]

GRID = """
[conditions.model1]
instruction_layouts = 0

[conditions.model2]
instruction_layouts = 0

[conditions.model2.agent.language]
enabled = false
"""


def without_timing(path: Path) -> dict:
    results = json.loads(path.read_text())
    del results["timing"]
    return results


def wait_for(path: Path, process: subprocess.Popen, timeout: float = 240) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert process.poll() is None, "the sweep ended before it could be killed"
        assert time.monotonic() < deadline, f"no {path} after {timeout} s"
        time.sleep(0.2)


@pytest.fixture(scope="module")
def local_ray() -> Iterator[Any]:
    """A local Ray with 2 CPUs (the ``ray`` module), started once for this module as ``cogarch
    sweep`` starts one (:func:`cogarch.sweep.runner._start_ray`) and stopped at its end."""
    ray = _start_ray(None, 2)
    try:
        yield ray
    finally:
        ray.shutdown()


def wait_idle(ray: Any, timeout: float = 60) -> None:
    """Until every CPU of ``ray`` is free again (Ray has ended a killed driver's tasks)."""
    deadline = time.monotonic() + timeout
    while ray.available_resources().get("CPU", 0) < ray.cluster_resources()["CPU"]:
        assert time.monotonic() < deadline, f"Ray's CPUs still busy after {timeout} s"
        time.sleep(0.2)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory, small_run, local_ray):
    """The sweep, killed mid-run and resumed: (directory, what was seen, resume's process)."""
    root = tmp_path_factory.mktemp("sweep")
    agent = root / "agent.json"
    agent.write_text(json.dumps(small_run.config.agent.to_dict()))
    grid = root / "grid.toml"
    grid.write_text(GRID)
    out = root / "sweep"
    args = [
        "sweep", "--out", out, "--seeds", "0-1", "--grid", grid, "--agent", agent,
        "--episodes", str(small_run.config.episodes), "--steps", str(small_run.config.steps),
        "--address", local_ray.get_runtime_context().gcs_address,
    ]  # fmt: skip
    (out / "runs" / "model2").mkdir(parents=True)
    (out / "runs" / "model2" / "1").write_text("a file where the run's directory should be")
    first = subprocess.Popen(
        [str(COGARCH), *map(str, args), "--workers", "1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        wait_for(out / "runs" / "model1" / "1" / "checkpoints" / "episode_001", first)
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.communicate()
    wait_idle(local_ray)
    seen = {
        "finished_before": (out / "runs" / "model1" / "0" / "results.json").read_bytes(),
        "killed_had_results": (out / "runs" / "model1" / "1" / "results.json").exists(),
    }
    resumed = cogarch(*args, "--resume", "--workers", "2", timeout=600)
    return out, seen, resumed


def test_resume_skips_finished_runs_and_continues_the_killed_one(sweep, small_run):
    out, seen, resumed = sweep
    assert not seen["killed_had_results"]
    assert (out / "runs" / "model1" / "0" / "results.json").read_bytes() == seen["finished_before"]
    assert "1 finished before, skipped" in resumed.stderr
    assert "finished model1/1" in resumed.stderr and "finished model2/0" in resumed.stderr
    assert "finished model1/0" not in resumed.stderr
    # The killed run went on from its checkpoint and ends as if never killed, as a single run:
    alone = Experiment(out.parent / "alone", replace(small_run.config, seed=1))
    alone.run()
    assert without_timing(out / "runs" / "model1" / "1" / "results.json") == without_timing(
        alone.out / "results.json"
    )


def test_a_run_in_a_sweep_equals_the_same_run_alone(sweep, small_run):
    out, _, _ = sweep
    ran = without_timing(out / "runs" / "model1" / "0" / "results.json")
    assert ran == without_timing(small_run.out / "results.json")
    other = without_timing(out / "runs" / "model2" / "0" / "results.json")
    assert other["config"]["agent"]["language"]["enabled"] is False
    assert other["config"]["seed"] == 0 and other != ran


def test_a_failing_run_is_reported_and_the_others_finish(sweep):
    out, _, resumed = sweep
    assert resumed.returncode == 1, resumed.stderr
    assert "3 of 4 runs finished, 1 failed" in resumed.stdout
    (line,) = [x for x in resumed.stderr.splitlines() if x.startswith("failed")]
    assert line.startswith("failed model2/1: ") and "Error" in line
    assert "no error.txt kept" in line  # its run directory is a file: nowhere to keep it
    summary = json.loads((out / "sweep.json").read_text())
    (failure,) = summary["failed"]
    assert (failure["condition"], failure["seed"]) == ("model2", 1)
    assert failure["traceback"] is None
    assert summary["conditions"]["model2"]["finished"] == [0]
    assert summary["conditions"]["model2"]["unfinished"] == [1]
    assert "model2 / seed 1 failed" in (out / "sweep.html").read_text()


def test_the_summary_holds_each_seeds_value_and_their_spread(sweep):
    out, _, _ = sweep
    summary = json.loads((out / "sweep.json").read_text())
    per_seed = [
        run_metrics(
            json.loads((out / "runs" / "model1" / str(s) / "results.json").read_text()), METRICS
        )
        for s in (0, 1)
    ]
    stats = summary["conditions"]["model1"]["metrics"]["accuracy.train.object"]
    values = [m["accuracy.train.object"] for m in per_seed]
    assert stats["values"] == {"0": values[0], "1": values[1]}
    assert stats["mean"] == pytest.approx(sum(values) / 2)
    assert stats["min"] == min(values) and stats["max"] == max(values)
    assert summary["metrics"]["accuracy.train.object"]["paper"] == 0.818
    results = json.loads((out / "runs" / "model1" / "0" / "results.json").read_text())
    unheard = results["understanding"]["model1"]["unheard"]
    share = per_seed[0]["understanding.model1.unheard.motion"]
    assert share == unheard["motion"] / unheard["n"] and 0 <= share <= 1
    page = (out / "sweep.html").read_text()
    assert "data:image/png;base64," in page and "model1" in page and "0.818" in page


def test_sweep_report_rebuilds_the_summary_from_the_run_directories(sweep):
    out, _, _ = sweep
    before = (out / "sweep.json").read_text()
    (out / "sweep.json").unlink()
    (out / "sweep.html").unlink()
    result = invoke("sweep-report", out, "--markdown")
    assert result.returncode == 0, result.stderr
    assert (out / "sweep.json").read_text() == before and (out / "sweep.html").is_file()
    summary = json.loads(before)
    table = [line for line in result.stdout.splitlines() if line.startswith("|")]
    assert table[0] == "| metric | paper | " + " | ".join(summary["conditions"]) + " |"
    rows = {line.split(" | ")[0].lstrip("| "): line for line in table[2:]}
    stats = next(iter(summary["conditions"].values()))["metrics"]["reward.test"]
    assert f"{stats['mean']:.1f}" in rows["reward, test episode"]


# ---------------------------------------------------------------------------- errors, no Ray


@pytest.mark.parametrize(
    ("grid", "match"),
    [
        ("[conditions.a.agent.sampler]\nn_itr = 3\n", "conditions.a.agent.sampler.n_itr"),
        ("[conditions.a.agent.sampler]\nn_iter = -1\n", "conditions.a.agent.sampler.n_iter"),
        ("[conditions.a]\nsteps = 'many'\n", "conditions.a.steps"),
        ("[conditions.a]\nseed = 3\n", "seeds come from --seeds"),
        ("[conditions.'a b']\n", "condition's name"),
        ("[conditions]\n", "at least one condition"),
        ("[settings]\nx = 1\n", "settings: unknown key"),
        ("[conditions.a\n", "not valid TOML"),
    ],
)
def test_a_bad_grid_file_gives_one_line_and_runs_nothing(tmp_path, grid, match):
    path = tmp_path / "grid.toml"
    path.write_text(grid)
    result = invoke("sweep", "--out", tmp_path / "out", "--seeds", "0", "--grid", path)
    line = assert_one_line_error(result, match)
    assert str(path) in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("seeds", "match"), [("3-1", "runs backwards"), ("1,x", "'x'"), ("1,1-2", "twice")]
)
def test_bad_seeds_give_one_line(tmp_path, seeds, match):
    result = invoke("sweep", "--out", tmp_path / "out", "--seeds", seeds)
    assert_one_line_error(result, match)


def test_a_bad_agent_file_gives_one_line_naming_the_file(tmp_path):
    path = tmp_path / "agent.toml"
    path.write_text("[sampler]\nn_itr = 3\n")
    result = invoke("sweep", "--out", tmp_path / "out", "--seeds", "0", "--agent", path)
    line = assert_one_line_error(result, "sampler.n_itr: unknown key")
    assert f"{path}: sampler.n_itr" in line
    assert not (tmp_path / "out").exists()


def test_sweep_report_of_a_directory_without_a_sweep_gives_one_line(tmp_path):
    assert_one_line_error(invoke("sweep-report", tmp_path), "holds no sweep")


def test_seeds_and_conditions_make_every_run(small_run):
    assert parse_seeds("100-102, 7") == (100, 101, 102, 7)
    grid = {"a": {}, "b": {"agent": {"language": {"enabled": False}}}}
    plan = SweepPlan.make("tabletop", (1, 2), grid, base=small_run.config.to_dict())
    assert plan.runs() == [("a", 1), ("a", 2), ("b", 1), ("b", 2)]
    assert ExperimentConfig.from_dict(plan.config("a", 2)) == replace(small_run.config, seed=2)
    b = ExperimentConfig.from_dict(plan.config("b", 1))
    assert b.agent.language.enabled is False
    assert b.agent.sampler == small_run.config.agent.sampler
    assert SweepPlan.from_dict(json.loads(json.dumps(plan.to_dict()))) == plan


def test_one_runs_spread_is_undefined():
    assert summarize({5: 0.5})["sd"] is None
    assert summarize({1: 1.0, 2: 3.0})["sd"] == pytest.approx(2**0.5)
