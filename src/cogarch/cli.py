"""The ``cogarch`` command line (design.md "cli"; issue 5 item 6).

- ``cogarch experiment --out DIR [--seed N] [--episodes 10] [--steps 50] [--resume]``
- ``cogarch understand DIR "sentence"`` → one JSON object on stdout
- ``cogarch describe DIR --object ID --motion NAME`` → the robot's sentence

Usage and input errors print one line on stderr and exit with status 2, never a traceback.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, NoReturn

import typer
from typer.exceptions import TyperException

from cogarch.names import MOTIONS

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Integrated cognitive architecture for robot learning of action and language.",
)


def _fail(message: str) -> NoReturn:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(2)


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Silence file descriptor 2 (C code's prints too) for the duration of the block."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _import_world() -> None:
    """Import pybullet without its build-time banner, which it prints on stderr at import:
    stderr is for the one-line errors (the simulated world is only imported on demand)."""
    with _quiet_stderr():
        import pybullet  # noqa: F401


def _load_model(run_dir: Path):
    from cogarch.agent import IntegratedModel

    model_dir = run_dir / "model"
    if not run_dir.is_dir():
        _fail(f"{run_dir} is not a directory")
    if not model_dir.is_dir():
        _fail(f"{run_dir} holds no learnt model (missing {model_dir.name}/); run an experiment")
    try:
        return IntegratedModel.load(model_dir)
    except ValueError as exc:
        _fail(str(exc).splitlines()[0])


@app.command()
def experiment(
    out: Annotated[Path, typer.Option(help="run directory (results, report, model)")],
    seed: Annotated[int, typer.Option(help="seed of the whole run")] = 0,
    episodes: Annotated[int, typer.Option(min=1, help="training episodes")] = 10,
    steps: Annotated[int, typer.Option(min=2, help="steps per episode")] = 50,
    resume: Annotated[bool, typer.Option(help="continue a killed run from its checkpoint")] = False,
    agent: Annotated[
        Path | None,
        typer.Option(help='JSON file of AgentConfig overrides, e.g. {"n_init": 1}'),
    ] = None,
) -> None:
    """Run the paper's experiment on the simulated world and write the report."""
    _import_world()
    from cogarch.agent import AgentConfig
    from cogarch.experiment.progress import RichProgress
    from cogarch.experiment.protocol import Experiment, ExperimentConfig

    try:
        overrides = {} if agent is None else json.loads(agent.read_text())
        if not isinstance(overrides, dict):
            raise ValueError("it must hold a JSON object of AgentConfig fields")
        agent_config = AgentConfig.from_dict(overrides)
    except (OSError, ValueError, TypeError) as exc:
        _fail(f"--agent {agent}: {' '.join(str(exc).split())}")
    config = ExperimentConfig(seed=seed, episodes=episodes, steps=steps, agent=agent_config)
    try:
        with RichProgress(episodes, steps) as progress:
            results = Experiment(out, config).run(resume=resume, progress=progress)
    except ValueError as exc:
        _fail(str(exc).splitlines()[0])
    acc = results["concept_accuracy"]
    typer.echo(
        f"object {acc['train']['object']:.3f} / {acc['test']['object']:.3f} (train / test), "
        f"rewards {results['episode_rewards']}, test {results['test_episode_reward']}"
    )
    typer.echo(f"report: {out / 'report.html'}")


@app.command()
def understand(
    run_dir: Annotated[Path, typer.Argument(help="a run directory")],
    sentence: Annotated[str, typer.Argument(help="romanized or kana/kanji Japanese")],
) -> None:
    """Print what a sentence means to the robot, as one JSON object (Fig. 5C)."""
    from cogarch.language import tokenize

    model = _load_model(run_dir)
    try:
        words = tokenize(sentence)
        if not words:
            _fail("the sentence is empty")
        (result,) = model.understand(" ".join(words))
    except (ValueError, ImportError) as exc:
        _fail(str(exc).splitlines()[0])
    out: dict = {concept: p.label for concept, p in result.concepts.items()}
    out["probabilities"] = {concept: p.by_label() for concept, p in result.concepts.items()}
    out["unknown_words"] = list(result.unknown_words)
    typer.echo(json.dumps(out))


@app.command()
def describe(
    run_dir: Annotated[Path, typer.Argument(help="a run directory")],
    object_id: Annotated[str, typer.Option("--object", help="toy id, e.g. ball_1")],
    motion: Annotated[str, typer.Option(help=f"one of {', '.join(MOTIONS)}")],
) -> None:
    """Let the robot look at a toy, do a motion, and say what happened (Fig. 5D)."""
    from cogarch.world.objects import CATALOGUE
    from cogarch.world.partner import RIGHT_MOTION, reward_for

    ids = {t.id: t for t in CATALOGUE}
    if object_id not in ids:
        _fail(f"unknown object {object_id!r}; known: {', '.join(sorted(ids))}")
    if motion not in MOTIONS:
        _fail(f"unknown motion {motion!r}; known: {', '.join(MOTIONS)}")
    model = _load_model(run_dir)
    _import_world()
    from cogarch.experiment.protocol import make_world
    from cogarch.world.sensors import StepFacts

    config = _run_config(run_dir)
    env = make_world(config.seed, model.config)
    # The partner's reward for this motion: pick-up from the desk, the other motions on the held
    # toy; clean-up as the end of the rewarded cycle (after the right motion).
    category = ids[object_id].category
    done = (RIGHT_MOTION[category],) if motion == "clean_up" else ()
    was_holding = motion != "pick_up"
    reward = float(reward_for(category, motion, was_holding, done))
    try:
        features = env.observe_object(object_id)
        observation = env.sense(StepFacts(object_id, motion, reward, features, was_holding))
    finally:
        env.close()
    description = model.describe(observation)
    typer.echo(description.sentence)


def _run_config(run_dir: Path):
    from cogarch.experiment.protocol import ExperimentConfig

    path = run_dir / "results.json"
    try:
        return ExperimentConfig.from_dict(json.loads(path.read_text())["config"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        _fail(f"{path}: cannot read the run's configuration ({exc})")


def main() -> None:
    """Entry point: usage errors become one line on stderr and exit status 2."""
    # One BLAS thread, set before any command imports numpy: the hot paths are small matrix
    # products and our own threads use the cores; on a loaded 2-core machine OpenBLAS threads
    # made them over ten times slower (docs/world.md).
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        code = app(standalone_mode=False)  # returns the code of a typer.Exit
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(130)
    except TyperException as exc:  # click's usage errors, missing or bad parameters
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        typer.echo(f"error: {' '.join(message.split())}", err=True)
        sys.exit(2)
    sys.exit(code if isinstance(code, int) else 0)
