"""The sweep of any task (cogarch.sweep.task): a toy task (tests/sweep_toy.py) through plan → run
→ summary on a local Ray, without the tabletop; its failed runs keep their tracebacks; tasks
found by name, in code or by an entry point.

One sweep per module (one Ray start): 3 conditions × seeds 0-2 of the toy task, one condition
failing on purpose, on one worker. The Ray workers find the toy task by its module, which they
import from this directory (put on their PYTHONPATH).
"""

from __future__ import annotations

import json
import os
import tomllib
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from cogarch import plugins
from cogarch.errors import ConfigError, InputError
from cogarch.plugins import Registry
from cogarch.sweep.aggregate import write_summary
from cogarch.sweep.plan import SweepPlan
from cogarch.sweep.report import render_markdown, write_html
from cogarch.sweep.runner import ERROR_FILE, PLAN_FILE, RunOutcome, Sweep, execute_run
from cogarch.sweep.task import ENTRY_POINT_GROUP, get_task, registered_tasks, task_module
from sweep_toy import FAILURE, NAME, ToyTask
from test_cli import assert_one_line_error, invoke

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
SEEDS = (0, 1, 2)
GRID = {"half": {}, "double": {"scale": 2.0}, "broken": {"fail": True}}
BASE = {"scale": 0.5}


@pytest.fixture(scope="module")
def toy_sweep(tmp_path_factory):
    """The toy sweep, run once: (its directory, plan, outcomes, summary)."""
    sweep = Sweep(tmp_path_factory.mktemp("toy") / "sweep")
    plan = SweepPlan.make(NAME, SEEDS, GRID, base=BASE)
    sweep.start(plan, resume=False)
    with pytest.MonkeyPatch.context() as patch:  # the workers import sweep_toy from here
        path = os.environ.get("PYTHONPATH", "")
        patch.setenv("PYTHONPATH", os.pathsep.join(p for p in (str(TESTS), path) if p))
        outcomes = list(sweep.execute(plan, workers=1))
    summary = write_summary(sweep)
    write_html(sweep, summary)
    return sweep, plan, outcomes, summary


def test_every_run_of_a_toy_task_is_run_and_summarised_without_the_tabletop(toy_sweep):
    sweep, plan, outcomes, summary = toy_sweep
    status = {(o.condition, o.seed): o.status for o in outcomes}
    assert status == {
        (c, s): "failed" if c == "broken" else "finished" for c in GRID for s in SEEDS
    }
    for condition, scale in (("half", 0.5), ("double", 2.0)):
        for seed in SEEDS:
            results = json.loads((sweep.run_dir(condition, seed) / "results.json").read_text())
            assert results["score"] == scale * (seed + 1)
            assert results["tabletop_imported"] is False  # the worker never needed the task
    double = summary["conditions"]["double"]
    assert double["finished"] == [0, 1, 2] and double["unfinished"] == []
    assert double["metrics"]["score"] == {
        "mean": 4.0, "sd": 2.0, "min": 2.0, "max": 6.0, "n": 3,
        "values": {"0": 2.0, "1": 4.0, "2": 6.0},
    }  # fmt: skip
    assert double["metrics"]["even.score"]["values"] == {"0": -2.0, "2": -6.0}
    assert summary["conditions"]["half"]["metrics"]["score"]["mean"] == 1.0
    assert "never" not in double["metrics"]
    assert summary["metrics"]["score"] == {"label": "score", "paper": 2.0}
    assert summary["metrics"]["never"]["paper"] is None
    broken = summary["conditions"]["broken"]
    assert broken == {"finished": [], "unfinished": [0, 1, 2], "metrics": {}}
    rows = render_markdown(summary).splitlines()
    assert rows[0] == "| metric | paper | half | double | broken |"
    (score,) = [r for r in rows if r.startswith("| score |")]
    assert score == "| score | 2 | 1.000 ± 0.500 (n=3) | 4.000 ± 2.000 (n=3) | – |"
    assert not any(r.startswith("| a number no run writes") for r in rows)


def test_a_failed_run_keeps_its_traceback_and_a_one_line_error(toy_sweep):
    sweep, _, outcomes, summary = toy_sweep
    errors = sweep.errors()
    assert set(errors) == {f"broken/{s}" for s in SEEDS}
    for seed in SEEDS:
        assert errors[f"broken/{seed}"] == f"RuntimeError: {FAILURE}"
        traceback = (sweep.run_dir("broken", seed) / ERROR_FILE).read_text()
        assert traceback.startswith("Traceback (most recent call last):")
        assert "in fail_on_purpose" in traceback and f"RuntimeError: {FAILURE}" in traceback
    failed = {o.seed: o for o in outcomes if o.status == "failed"}
    assert failed[1].error_file == sweep.run_dir("broken", 1) / ERROR_FILE
    assert {f["seed"]: f["traceback"] for f in summary["failed"]} == {
        s: f"runs/broken/{s}/{ERROR_FILE}" for s in SEEDS
    }
    page = (sweep.out / "sweep.html").read_text()
    assert f'href="runs/broken/0/{ERROR_FILE}"' in page and FAILURE in page
    assert not (sweep.run_dir("double", 0) / ERROR_FILE).exists()


def test_finished_runs_are_skipped_and_a_run_that_finishes_forgets_its_error(toy_sweep, tmp_path):
    sweep, plan, _, _ = toy_sweep
    done = SweepPlan(NAME, SEEDS, {c: plan.conditions[c] for c in ("half", "double")})
    assert {o.status for o in sweep.execute(done)} == {"skipped"}  # and no Ray started
    # A failed run's next attempt that finishes removes its traceback (here in this process):
    retry = Sweep(tmp_path)
    run_dir = retry.run_dir("broken", 0)
    config = {**plan.config("broken", 0), "fail": False}
    seconds, error = execute_run(NAME, task_module(NAME), str(run_dir), {**config, "fail": True})
    assert error == f"RuntimeError: {FAILURE}" and retry.error_file("broken", 0) is not None
    retry.record(RunOutcome("broken", 0, "failed", seconds, error))
    seconds, error = execute_run(NAME, task_module(NAME), str(run_dir), config)
    assert error == "" and retry.error_file("broken", 0) is None
    retry.record(RunOutcome("broken", 0, "finished", seconds))
    assert retry.errors() == {} and retry.is_finished("broken", 0)


def test_a_plan_names_its_task_and_checks_every_condition(tmp_path):
    plan = SweepPlan.make(NAME, (4,), GRID, base=BASE)
    assert plan.config("half", 4) == {"seed": 4, "scale": 0.5, "fail": False}
    assert plan.config("double", 4)["scale"] == 2.0
    assert SweepPlan.from_dict(json.loads(json.dumps(plan.to_dict()))) == plan
    with pytest.raises(ConfigError, match=r"^g.toml: conditions\.bad\.scale: "):
        SweepPlan.make(NAME, (0,), {"ok": {}, "bad": {"scale": -1}}, source="g.toml")
    with pytest.raises(ConfigError, match=r"^colour: unknown key"):  # the base's own mistake
        SweepPlan.make(NAME, (0,), GRID, base={"colour": "red"})
    with pytest.raises(InputError, match=r"task: unknown sweep task 'nope' \(known: .*toy"):
        SweepPlan.make("nope", (0,), GRID)
    sweep = Sweep(tmp_path)
    sweep.start(plan, resume=False)
    other = SweepPlan("other", plan.seeds, plan.conditions)
    with pytest.raises(InputError, match="holds a sweep of the task 'toy', not 'other'"):
        sweep.start(other, resume=True)
    # A plan written before plans named their task: read as one of the task given.
    legacy = {k: v for k, v in plan.to_dict().items() if k != "task"}
    (tmp_path / PLAN_FILE).write_text(json.dumps(legacy))
    with pytest.raises(InputError, match="names no task"):
        sweep.saved_plan()
    assert sweep.saved_plan(NAME) == plan


def test_a_registry_finds_a_plugin_declared_by_an_entry_point(monkeypatch):
    group = "cogarch.test_plugins"
    point = EntryPoint("declared", "sweep_toy:ToyTask", group)
    monkeypatch.setattr(
        plugins, "entry_points", lambda group: [point] if group == point.group else []
    )
    registry = Registry[ToyTask](group, "thing", "things.name", InputError)
    assert registry.names() == ("declared",)
    thing = registry.get("declared")
    assert isinstance(thing, ToyTask) and registry.get("declared") is thing
    with pytest.raises(InputError, match=r"^things\.name: unknown thing 'x' \(known: declared\)"):
        registry.get("x")
    registry.register("declared")(dict)
    assert registry.get("declared") == {}  # a registration in code replaces the declared one


def test_the_tabletop_task_is_declared_by_its_entry_point():
    from cogarch.tabletop.sweep_task import TabletopTask

    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["entry-points"]
    point = EntryPoint("tabletop", declared[ENTRY_POINT_GROUP]["tabletop"], ENTRY_POINT_GROUP)
    assert point.load() is TabletopTask
    assert isinstance(get_task("tabletop"), TabletopTask)
    assert {"tabletop", NAME} <= set(registered_tasks())


def test_an_unknown_task_gives_one_line(tmp_path):
    result = invoke("sweep", "--out", tmp_path / "out", "--seeds", "0", "--task", "nope")
    assert_one_line_error(result, "unknown sweep task 'nope' (known: tabletop")
    assert not (tmp_path / "out").exists()
