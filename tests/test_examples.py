"""The example of using the architecture on recorded data runs and understands a novel sentence."""

from __future__ import annotations

import runpy
from pathlib import Path

from cogarch.agent_config import AgentConfig
from cogarch.sweep.plan import SweepPlan, load_grid
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.protocol import ExperimentConfig
from cogarch.tabletop.sweep_task import TabletopTask  # noqa: F401 - registers "tabletop"
from cogarch.tabletop.world.partner import parse

EXAMPLE = Path(__file__).parents[1] / "examples" / "recorded_data.py"


def test_recorded_data_example() -> None:
    main = runpy.run_path(str(EXAMPLE))["main"]
    out = main()  # the example's own configuration: it takes about two seconds
    # "shaking the ball is not good" never occurs in the records, but its words do
    assert (out["understood motion"], out["understood reward"]) == ("shake", "negative")
    said = parse(out["robot says"])  # the 6th record: shaking a maraca is good
    assert (said.object, said.motion) == ("maraca", "shake")


GRIDS = sorted((EXAMPLE.parent).glob("*_grid.toml"))


def test_every_example_grid_makes_a_sweep_plan() -> None:
    """The grid files the docs run are valid sweeps; the long-run grid is the default
    experiment but for its 30 episodes and no instruction evaluation."""
    assert {g.name for g in GRIDS} >= {"long_run_grid.toml", "robustness_grid.toml"}
    default = ExperimentConfig()
    for grid in GRIDS:
        plan = SweepPlan.make("tabletop", (0,), load_grid(grid))
        assert plan.conditions and "default" not in plan.conditions, grid.name
    long = SweepPlan.make("tabletop", (100,), load_grid(EXAMPLE.parent / "long_run_grid.toml"))
    config = ExperimentConfig.from_dict(long.config("default30", 100))
    assert (config.episodes, config.instruction_layouts) == (30, 0)
    assert config.agent == default.agent and config.partner == default.partner


def test_the_auto_grid_is_the_auto_categories_agent() -> None:
    """The nonparametric sweep runs the agent of examples/auto_categories.toml beside the
    default."""
    plan = SweepPlan.make("tabletop", (100,), load_grid(EXAMPLE.parent / "auto_grid.toml"))
    config = ExperimentConfig.from_dict(plan.config("auto", 100))
    auto = AgentConfig.load(EXAMPLE.parent / "auto_categories.toml", base=AGENT)
    assert config.agent == auto and config.instruction_layouts == 0
    fixed = ExperimentConfig.from_dict(plan.config("fixed", 100))  # the default beside it
    assert fixed.agent == AGENT and fixed.instruction_layouts == 0
