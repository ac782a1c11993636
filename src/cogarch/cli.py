"""The ``cogarch`` command line.

- ``cogarch experiment --out DIR [--seed N] [--episodes 10] [--steps 50] [--resume]
  [--agent FILE] [--partner FILE] [--instructions 3] [--record-bag PATH]``
- ``cogarch understand DIR "sentence"`` → one JSON object on stdout
- ``cogarch describe DIR --object ID --motion NAME`` → the robot's sentence
- ``cogarch words DIR [WORD...] [--json]`` → how each word is tied to the concepts
- ``cogarch sweep --out DIR --seeds 100-109 [--task tabletop] [--grid FILE] [--agent FILE]
  [--address ADDR] [--workers N] [--resume]`` → ``DIR/runs/<condition>/<seed>/``,
  ``sweep.json``, ``sweep.html``
- ``cogarch sweep-report DIR [--task NAME]`` rebuilds ``sweep.json`` and ``sweep.html`` from the
  runs
- ``cogarch teach --out RUN [--web | --terminal] [--resume] [--voice] [--record-bag PATH]``;
  ``cogarch teach --export RUN DIR``
- ``cogarch import-bag BAG... --map FILE --out DIR``: a robot's ROS bags as a dataset directory
- ``cogarch instruct DIR "sentence" [--seed N] [--holding TOY] [--json]`` → plan and follow
  an instruction
- ``cogarch --version``; ``python -m cogarch`` is the same command.

Errors a user can cause (a :class:`~cogarch.errors.CogarchError`, or a usage error of the
command line) print one line ``error: ...`` on stderr and exit with status 2; any other
exception is a bug and keeps its traceback (status 1). Warnings derived from
:class:`~cogarch.errors.CogarchWarning` print one line ``warning: ...`` on stderr.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Final, TextIO

import typer
from typer.exceptions import TyperException

from cogarch.errors import CogarchError, CogarchWarning, ConfigError, InputError, ModelFileError
from cogarch.stderr import quiet_stderr
from cogarch.tabletop.names import MOTIONS

if TYPE_CHECKING:
    from cogarch.agent import AgentConfig, IntegratedModel
    from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    # Plain help (click's): typer's Rich help imports Rich's Markdown, tracebacks and syntax
    # highlighting, which made ``cogarch --help`` take twice as long (benchmarks/cli.py).
    rich_markup_mode=None,
    help="Integrated cognitive architecture for robot learning of action and language.",
)


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _note(message: str) -> None:
    typer.echo(f"note: {_one_line(message)}", err=True)


_python_showwarning = warnings.showwarning


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """``warnings.showwarning`` of the command: cogarch's warnings as one plain line."""
    if issubclass(category, CogarchWarning):
        typer.echo(f"warning: {_one_line(str(message))}", err=True)
    else:
        _python_showwarning(message, category, filename, lineno, file, line)


def _import_world() -> None:
    """Import pybullet without its build-time banner, which it prints on stderr at import:
    stderr is for the one-line errors (the simulated world is only imported on demand)."""
    with quiet_stderr():
        import pybullet  # noqa: F401


def _print_version(value: bool) -> None:
    if value:
        from cogarch import __version__

        typer.echo(f"cogarch {__version__}")
        raise typer.Exit()


@app.callback(invoke_without_command=True)
def _root(
    ctx: typer.Context,
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_print_version, is_eager=True, help="print the version and exit"
        ),
    ] = False,
) -> None:
    """Integrated cognitive architecture for robot learning of action and language."""
    if ctx.invoked_subcommand is None:  # a bare ``cogarch``: the help, as a usage error
        typer.echo(ctx.get_help())
        raise typer.Exit(2)


def _load_model(run_dir: Path) -> IntegratedModel:
    from cogarch.agent import IntegratedModel
    from cogarch.tabletop import language  # noqa: F401  (registers the task's tokenizers)

    model_dir = run_dir / "model"
    if not run_dir.is_dir():
        raise InputError(f"{run_dir} is not a directory")
    if not model_dir.is_dir():
        raise ModelFileError(
            f"{run_dir} holds no learnt model (missing {model_dir.name}/); run an experiment"
        )
    return IntegratedModel.load(model_dir)


def _agent_config(path: Path | None) -> AgentConfig:
    """The ``--agent`` file (TOML or JSON): changes to the tabletop robot
    (:data:`cogarch.tabletop.agent.AGENT`), merged as every configuration file is
    (:func:`~cogarch.agent_config.merge_agent`)."""
    from cogarch.agent import AgentConfig
    from cogarch.tabletop.agent import AGENT

    return AGENT if path is None else AgentConfig.load(path, base=AGENT)


def _check_out(out: Path, resume: bool, run: Experiment) -> None:
    """Refuse an ``--out`` that cannot become a directory, before the world is built; note a
    ``--resume`` that finds no checkpoint (the run then starts from scratch)."""
    existing = next(p for p in (out, *out.parents) if p.exists())
    if not existing.is_dir():
        where = "is a file" if existing == out else f"is below the file {existing}"
        raise InputError(f"--out {out} {where}; give a directory")
    if resume and not run.checkpoints():
        _note(f"no checkpoint in {out} to resume from; starting from scratch")


_RECORD_BAG = "record the robot as a ROS bag: PATH.bag (ROS 1) or a ROS 2 bag directory PATH"


def _bags_extra(path: Path | None) -> Path | None:
    """``path`` (a bag to record), checking first that the ``bags`` extra is installed."""
    if path is not None:
        _need_bags()
    return path


def _need_bags() -> None:
    try:
        import rosbags  # noqa: F401
    except ImportError:
        raise InputError("ROS bags need the 'bags' extra: pip install 'cogarch[bags]'") from None


@app.command()
def experiment(
    out: Annotated[Path, typer.Option(help="run directory (results, report, model)")],
    seed: Annotated[int, typer.Option(help="seed of the whole run")] = 0,
    episodes: Annotated[int, typer.Option(min=1, help="training episodes")] = 10,
    steps: Annotated[int, typer.Option(min=2, help="steps per episode")] = 50,
    resume: Annotated[
        bool,
        typer.Option(
            help="continue a killed run from its last checkpoint; if --out holds none, "
            "say so on stderr and start from scratch"
        ),
    ] = False,
    agent: Annotated[
        Path | None,
        typer.Option(
            exists=True,
            dir_okay=False,
            help="TOML or JSON file of AgentConfig overrides, e.g. [sampler] n_init = 1",
        ),
    ] = None,
    partner: Annotated[
        Path | None,
        typer.Option(
            exists=True,
            dir_okay=False,
            help="TOML or JSON file of PartnerConfig overrides, e.g. word_error_rate = 0",
        ),
    ] = None,
    instructions: Annotated[
        int, typer.Option(min=0, help="desk layouts of the instruction-following evaluation")
    ] = 3,
    record_bag: Annotated[Path | None, typer.Option(help=_RECORD_BAG)] = None,
) -> None:
    """Run the paper's experiment in the simulated world.

    Writes results.json, the report (report.html) and the learnt model into --out."""
    _import_world()
    agent_config = _agent_config(agent)
    from cogarch.tabletop.experiment.progress import RichProgress
    from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig
    from cogarch.tabletop.world.partner_config import PartnerConfig

    partner_config = (
        PartnerConfig() if partner is None else PartnerConfig.load(partner, PartnerConfig())
    )
    config = ExperimentConfig(
        seed=seed,
        episodes=episodes,
        steps=steps,
        agent=agent_config,
        partner=partner_config,
        instruction_layouts=instructions,
    )
    run = Experiment(out, config, record_bag=_bags_extra(record_bag))
    _check_out(out, resume, run)
    with RichProgress(episodes, steps) as progress:
        results = run.run(resume=resume, progress=progress)
    acc = results["concept_accuracy"]
    typer.echo(
        f"object {acc['train']['object']:.3f} / {acc['test']['object']:.3f} (train / test), "
        f"rewards {results['episode_rewards']}, test {results['test_episode_reward']}"
    )
    typer.echo(f"report: {out / 'report.html'}")


@app.command()
def understand(
    run_dir: Annotated[Path, typer.Argument(help="a run directory")],
    sentence: Annotated[str, typer.Argument(help="a sentence, read by the model's tokenizer")],
) -> None:
    """Print what a sentence means to the robot, as JSON.

    Fig. 5C: each concept's most probable value and its distribution, and the words the robot
    does not know."""
    model = _load_model(run_dir)
    if model.config.word_modality is None:
        raise InputError(f"{run_dir}: this model learnt no words, so it cannot read a sentence")
    words = model.vocabulary.tokenize(sentence)
    if not words:
        raise InputError("the sentence is empty")
    (result,) = model.understand(" ".join(words))
    out: dict = {concept: p.label for concept, p in result.concepts.items()}
    out["probabilities"] = {concept: p.by_label() for concept, p in result.concepts.items()}
    out["unknown_words"] = list(result.unknown_words)
    typer.echo(json.dumps(out))


@app.command()
def words(
    run_dir: Annotated[Path, typer.Argument(help="a run directory")],
    word: Annotated[
        list[str] | None, typer.Argument(help="words to show (default: every word heard)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON list")] = False,
) -> None:
    """Show what each word tells about the concepts.

    Per word: times heard; its information about each concept's category over the learnt steps
    (it names a concept at the link threshold, as the instruction reader requires); where its
    hearings fall among the categories of the concept it tells most about; the BHMM state that
    emits it and the concept that state is linked to."""
    model = _load_model(run_dir)
    links = model.word_links(None if not word else word)
    if as_json:
        typer.echo(json.dumps([dataclasses.asdict(link) for link in links]))
        return
    threshold = model.config.language.link_threshold
    typer.echo(f"a word names a concept when it tells at least {threshold:.2f} of its category")
    for link in links:
        info = ", ".join(f"{c} {v:.2f}" for c, v in link.information.items())
        best = max(link.information, key=link.information.__getitem__)
        shares = sorted(link.categories[best].items(), key=lambda kv: -kv[1])
        spread = ", ".join(f"{name} {v:.2f}" for name, v in shares if v >= 0.05)
        state = "no state" if link.state is None else f"state {link.state}"
        if link.state is not None:
            tied = link.state_concept or "function words"
            state += f" ({tied}; {link.state_share:.2f} of the word)"
        names = ", ".join(link.names) or "nothing"
        typer.echo(
            f"{link.word}: heard {link.heard:g}; names {names}; tells {info}; "
            f"{best} categories {spread}; {state}"
        )


@app.command()
def describe(
    run_dir: Annotated[Path, typer.Argument(help="a run directory")],
    object_id: Annotated[str, typer.Option("--object", help="toy id, e.g. ball_1")],
    motion: Annotated[str, typer.Option(help=f"one of {', '.join(MOTIONS)}")],
) -> None:
    """Let the robot do a motion on a toy and say what happened.

    Fig. 5D: the robot looks at the toy, does the motion, and describes it in a sentence."""
    from cogarch.tabletop.world.objects import toy
    from cogarch.tabletop.world.partner import RIGHT_MOTION, reward_for

    category = toy(object_id).category
    if motion not in MOTIONS:
        raise InputError(f"unknown motion {motion!r}; known: {', '.join(MOTIONS)}")
    model = _load_model(run_dir)
    _import_world()
    from cogarch.tabletop.experiment.protocol import make_world
    from cogarch.tabletop.world.sensors import StepFacts

    config = _run_config(run_dir)
    env = make_world(config.seed, model.config, config.partner)
    # The partner's reward for this motion: pick-up from the desk, the other motions on the held
    # toy; clean-up as the end of the rewarded cycle (after the right motion).
    done = (RIGHT_MOTION[category],) if motion == "clean_up" else ()
    was_holding = motion != "pick_up"
    reward = float(reward_for(category, motion, was_holding, done))
    try:
        features = env.observe_object(object_id)
        trajectory = env.repertoire[motion]  # the motion as designed, without noise
        observation = env.sense(
            StepFacts(object_id, motion, reward, features, was_holding, trajectory)
        )
    finally:
        env.close()
    description = model.describe(observation)
    typer.echo(description.sentence)


@app.command()
def instruct(
    run_dir: Annotated[Path, typer.Argument(help="a run directory made by experiment")],
    sentence: Annotated[
        str, typer.Argument(help='an instruction, e.g. "boru wo hure" or "shake the ball"')
    ],
    seed: Annotated[int, typer.Option(help="desk layout of the test toys")] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    max_steps: Annotated[int, typer.Option(min=1, help="steps before giving up")] = 6,
    holding: Annotated[
        str | None, typer.Option(help="start with this test toy in the hand, e.g. maraca_5")
    ] = None,
) -> None:
    """Follow an instruction in the simulated world (paper §6).

    The robot understands the instruction, plans toward it and carries it out; whether it was
    done is judged by the world."""
    from cogarch.tabletop.planning.instruct import read_instruction

    model = _load_model(run_dir)
    instruction = read_instruction(model, sentence)
    _import_world()
    config = _run_config(run_dir)
    from cogarch.tabletop.experiment.instructions import follow, hand_over
    from cogarch.tabletop.experiment.protocol import make_world
    from cogarch.tabletop.planning.plan import concept_meanings

    env = make_world(config.seed, model.config, config.partner)
    goal = instruction.goal
    try:
        obs, info = env.reset(seed=seed, options={"group": "test"})
        seen = None
        if holding is not None:
            obs, seen = hand_over(env, model, holding, info["candidate_ids"])
        target = (goal.object, goal.motion)
        outcome, _ = follow(env, model, instruction, obs, target, max_steps=max_steps, seen=seen)
    finally:
        env.close()
    if as_json:
        understood = {
            "object": goal.object,
            "motion": goal.motion,
            "words": list(instruction.words),
            "read_as": instruction.read_as,
            "unknown_words": list(instruction.unknown),
        }
        out = {"sentence": sentence, "understood": understood}
        out |= {"steps": [dataclasses.asdict(step) for step in outcome.steps]}
        out |= {k: getattr(outcome, k) for k in ("reached", "believed", "no_plan")}
        typer.echo(json.dumps(out))
        return

    def said(motion: str, category: str) -> str:
        return f"{motion} the {category}".replace("_", " ")

    read = "".join(f", {w!r} read as {f!r}" for w, f in instruction.read_as.items())
    words = " ".join(instruction.words)
    typer.echo(f"understood: {said(goal.motion, goal.object)} (words: {words}{read})")
    if seen is not None:
        held = concept_meanings(model).object_names[seen.object].replace("_", " ")
        typer.echo(f"0. handed {holding}; recognised: holding the {held}")
    for i, step in enumerate(outcome.steps, 1):
        heard = "; ".join(step.utterances) or "nothing"
        did = f"{step.motion.replace('_', ' ')} {step.object_id}"
        typer.echo(
            f"{i}. plan: {' -> '.join(step.plan)}\n"
            f"   did: {did} (reward {step.reward:+g}, partner: {heard}); "
            f"recognised: {said(step.recognised[1], step.recognised[0])}"
        )
    if outcome.no_plan:
        typer.echo(f"stopped: {outcome.no_plan}")
    verdict = "yes" if outcome.reached else "no"
    typer.echo(f"goal reached: {verdict} (by the world's ground truth)")


@app.command()
def learn(
    data: Annotated[Path, typer.Option(help="dataset directory (one file per modality)")],
    config: Annotated[Path, typer.Option(help="TOML or JSON AgentConfig: concepts, modules")],
    out: Annotated[Path, typer.Option(help="run directory to create")],
    seed: Annotated[int, typer.Option(help="seed of the learning")] = 0,
) -> None:
    """Learn the architecture from a dataset directory.

    The dataset holds a robot's own recordings, one file per modality."""
    from cogarch.data.learn import learn as learn_dataset

    results = learn_dataset(data, config, out, seed=seed)
    accuracy = results.get("concept_accuracy")
    if accuracy:
        typer.echo("accuracy " + ", ".join(f"{c} {a:.3f}" for c, a in accuracy.items()))
    typer.echo(f"report: {out / 'report.html'}")


@app.command("import-bag")
def import_bag(
    bags: Annotated[
        list[Path],
        typer.Argument(metavar="BAG", help="ROS 1 .bag files or ROS 2 bag directories"),
    ],
    mapping: Annotated[Path, typer.Option("--map", help="TOML mapping of topics to modalities")],
    out: Annotated[Path, typer.Option(help="dataset directory to create")],
) -> None:
    """Turn a robot's ROS bags into a dataset directory.

    The dataset is what cogarch learn reads."""
    _need_bags()
    _import_world()
    from cogarch.tabletop.bags.importer import import_bags, summary

    typer.echo(summary(import_bags(bags, mapping, out), out))


@app.command()
def predict(
    run_dir: Annotated[Path, typer.Argument(help="a run directory made by learn or experiment")],
    data: Annotated[Path, typer.Option(help="dataset directory of new rows")],
    output_format: Annotated[str, typer.Option("--format", help="csv or json, on stdout")] = "csv",
    sentences: Annotated[
        bool, typer.Option(help="the robot's sentence about each row (runs with a BHMM)")
    ] = True,
) -> None:
    """Predict categories, modalities and sentences for new rows.

    The categories, the predicted modalities and the robot's sentence for each row, as CSV or
    JSON on stdout; categories and list positions count from 0, rows from 1."""
    from cogarch.data.predict import predict as predict_rows
    from cogarch.data.predict import to_csv, to_json

    if output_format not in ("csv", "json"):
        raise InputError(f"--format must be csv or json, got {output_format!r}")
    rows = predict_rows(run_dir, data, sentences=sentences)
    (to_csv if output_format == "csv" else to_json)(rows, sys.stdout)


#: The sweep task of ``cogarch sweep`` without ``--task`` (:mod:`cogarch.tabletop.sweep_task`).
TABLETOP_TASK: Final = "tabletop"


def _sweep_tasks() -> None:
    """Register the tabletop's sweep task (an installed package declares it too; a source tree
    on PYTHONPATH only has the registration on import)."""
    _import_world()
    import cogarch.tabletop.sweep_task  # noqa: F401


@app.command()
def sweep(
    out: Annotated[Path, typer.Option(help="sweep directory (runs, sweep.json, sweep.html)")],
    seeds: Annotated[str, typer.Option(help="seeds, e.g. 100-109 or 0,2,5-7")],
    task: Annotated[str, typer.Option(help="the sweep task to run")] = TABLETOP_TASK,
    grid: Annotated[
        Path | None,
        typer.Option(
            exists=True, dir_okay=False, help="TOML or JSON [conditions.NAME] tables of overrides"
        ),
    ] = None,
    agent: Annotated[
        Path | None,
        typer.Option(exists=True, dir_okay=False, help="AgentConfig overrides for every run"),
    ] = None,
    episodes: Annotated[
        int | None, typer.Option(min=1, help="training episodes of every run (default: the task's)")
    ] = None,
    steps: Annotated[
        int | None, typer.Option(min=2, help="steps per episode of every run (default: the task's)")
    ] = None,
    address: Annotated[
        str | None, typer.Option(help="join this Ray cluster instead of starting a local Ray")
    ] = None,
    workers: Annotated[
        int | None, typer.Option(min=1, help="runs at once (default: the CPUs Ray has)")
    ] = None,
    resume: Annotated[
        bool, typer.Option(help="skip finished runs and continue killed ones")
    ] = False,
) -> None:
    """Run every condition × seed of a task on Ray, and summarise.

    The task is the experiment unless --task names another. --episodes, --steps and --agent
    are overrides of the task's configuration, as a grid's."""
    _sweep_tasks()
    from cogarch.config import load_mapping
    from cogarch.sweep.plan import SweepPlan, load_grid, parse_seeds

    given = {"episodes": episodes, "steps": steps}
    base: dict[str, Any] = {key: value for key, value in given.items() if value is not None}
    if agent is not None:
        base["agent"] = load_mapping(agent)
    conditions = None if grid is None else load_grid(grid)
    try:
        plan = SweepPlan.make(task, parse_seeds(seeds), conditions, base=base, source=str(grid))
    except ConfigError as exc:  # a bad --agent key: name the file it came from
        if agent is None or not str(exc).startswith("agent."):
            raise
        raise ConfigError(f"{agent}: {str(exc).removeprefix('agent.')}") from None
    from cogarch.sweep.aggregate import write_summary
    from cogarch.sweep.progress import SweepProgress
    from cogarch.sweep.report import write_html
    from cogarch.sweep.runner import ERROR_FILE, Sweep

    directory = Sweep(out)
    directory.start(plan, resume)
    outcomes = []
    with SweepProgress(len(plan.runs())) as progress:
        for outcome in directory.execute(
            plan, address=address, workers=workers, on_start=progress.started
        ):
            progress.outcome(outcome)
            outcomes.append(outcome)
    summary = write_summary(directory)
    write_html(directory, summary)
    failed = [o for o in outcomes if o.status == "failed"]
    tracebacks = f" (tracebacks: {out}/runs/<condition>/<seed>/{ERROR_FILE})"
    typer.echo(
        f"{len(outcomes) - len(failed)} of {len(outcomes)} runs finished"
        + (f", {len(failed)} failed{tracebacks}" if failed else "")
        + f"; summary: {out / 'sweep.json'}, {out / 'sweep.html'}"
    )
    if failed:
        raise typer.Exit(1)


@app.command("sweep-report")
def sweep_report(
    out: Annotated[Path, typer.Argument(help="a sweep directory")],
    task: Annotated[
        str | None,
        typer.Option(help="the sweep's task (default: the one its plan names)"),
    ] = None,
    markdown: Annotated[
        bool, typer.Option("--markdown", help="also print the table as Markdown")
    ] = False,
) -> None:
    """Rebuild sweep.json and sweep.html from a sweep's runs."""
    _sweep_tasks()
    from cogarch.sweep.aggregate import write_summary
    from cogarch.sweep.report import render_markdown, write_html
    from cogarch.sweep.runner import Sweep

    directory = Sweep(out)
    summary = write_summary(directory, task)
    write_html(directory, summary)
    if markdown:
        typer.echo(render_markdown(summary), nl=False)
    typer.echo(f"summary: {out / 'sweep.json'}, {out / 'sweep.html'}")


@app.command()
def teach(
    out: Annotated[
        Path | None, typer.Option(help="run directory of the session (teach.sqlite, model/)")
    ] = None,
    web: Annotated[
        bool, typer.Option("--web/--terminal", help="answer on a web page or in this terminal")
    ] = True,
    host: Annotated[str, typer.Option(help="address the web page listens on")] = "127.0.0.1",
    port: Annotated[int, typer.Option(min=0, max=65535, help="its port (0: any free)")] = 8765,
    steps_per_episode: Annotated[
        int | None, typer.Option(min=2, help="steps before the robot learns [default: 10]")
    ] = None,
    seed: Annotated[int | None, typer.Option(min=0, help="seed of world and robot [0]")] = None,
    ask_entropy: Annotated[
        float | None,
        typer.Option(
            min=0.0,
            help="the robot asks when its object concept's entropy (nats) is above this [1.0]",
        ),
    ] = None,
    resume: Annotated[
        bool, typer.Option(help="continue the session in --out from its last answered step")
    ] = False,
    language: Annotated[
        str | None, typer.Option(help="the language you speak to the robot: ja or en [ja]")
    ] = None,
    voice: Annotated[
        bool, typer.Option(help="speak the robot's sentences with espeak-ng (a WAV without sound)")
    ] = False,
    agent: Annotated[
        Path | None,
        typer.Option(
            exists=True, dir_okay=False, help="TOML or JSON file of AgentConfig overrides"
        ),
    ] = None,
    export: Annotated[
        tuple[Path, Path] | None,
        typer.Option(metavar="RUN DIR", help="write the session RUN as the dataset DIR and stop"),
    ] = None,
    record_bag: Annotated[Path | None, typer.Option(help=_RECORD_BAG)] = None,
) -> None:
    """Teach the robot yourself, on a web page or in the terminal.

    The robot acts, you reward it and talk, and it learns after each episode."""
    if export is not None:
        from cogarch.tabletop.teach.export import AGENT_FILE, export_session

        run, data = export
        dataset = export_session(run, data)
        typer.echo(
            f"dataset {data}: {dataset.n_rows} steps; learn it with: cogarch learn --data {data} "
            f"--config {data / AGENT_FILE} --out RUN"
        )
        return
    if out is None:
        raise InputError("give --out RUN (the session's run directory) or --export RUN DIR")
    from cogarch.tabletop.teach.store import DATABASE

    if resume and not (out / DATABASE).is_file():
        _note(f"no teaching session in {out} to resume; starting a new one")
        resume = False
    _import_world()  # before the session's modules, which import the world
    sock = None
    if web:
        try:
            from cogarch.tabletop.teach.web import listen
        except ImportError as exc:
            raise InputError(
                "the web page needs the 'teach' extra: pip install 'cogarch[teach]'; "
                f"or use --terminal ({exc})"
            ) from None
        sock = listen(host, port)
    from cogarch.tabletop.teach.session import Session

    settings = {
        "seed": seed,
        "steps_per_episode": steps_per_episode,
        "ask_entropy": ask_entropy,
        "language": language,
        "agent": None if agent is None else _agent_config(agent),
    }
    session = Session.start(
        out,
        {k: v for k, v in settings.items() if v is not None},
        resume=resume,
        voice=voice,
        progress=_note,
        record_bag=_bags_extra(record_bag),
    )
    try:
        if sock is not None:
            from cogarch.tabletop.teach.web import serve

            try:
                serve(session, sock, ready=lambda url: typer.echo(f"teach the robot at {url}"))
            except KeyboardInterrupt:  # Ctrl-C (uvicorn stops first, then passes it on)
                _note(f"stopped; every answered step is saved in {out}; go on with --resume")
                raise typer.Exit(130) from None
        else:
            from cogarch.tabletop.teach.terminal import run_terminal

            run_terminal(session)
    finally:
        session.close()


def _run_config(run_dir: Path) -> ExperimentConfig:
    from cogarch.tabletop.experiment.protocol import ExperimentConfig

    path = run_dir / "results.json"
    try:
        config = json.loads(path.read_text())["config"]
    except (OSError, ValueError, KeyError, TypeError) as exc:  # missing, not JSON, no "config"
        raise ModelFileError(f"{path}: cannot read the run's configuration ({exc})") from exc
    return ExperimentConfig.from_dict(config)


def run(argv: Sequence[str] | None = None) -> int:
    """The command with the arguments ``argv`` (default: the process's); its exit status.

    User errors become one line on stderr and status 2; bugs keep their traceback; cogarch's
    warnings are one line on stderr. The process's warning display is restored on return, so
    that the command can also run inside another program (the tests run it in-process).
    """
    # One BLAS thread, set before any command imports numpy: the hot paths are small matrix
    # products and our own threads use the cores; on a loaded 2-core machine OpenBLAS threads
    # made them over ten times slower (docs/world.md).
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    shown, warnings.showwarning = warnings.showwarning, _show_warning
    try:
        code = app(args=argv, standalone_mode=False)  # a typer.Exit's code (Ctrl-C is 130)
    except TyperException as exc:  # usage errors: unknown command, missing or bad parameter
        typer.echo(f"error: {_one_line(exc.format_message())}", err=True)
        return 2
    except CogarchError as exc:
        typer.echo(f"error: {_one_line(str(exc))}", err=True)
        return 2
    finally:
        warnings.showwarning = shown
    return code if isinstance(code, int) else 0


def main() -> None:
    """Entry point of the ``cogarch`` console script and of ``python -m cogarch``."""
    sys.exit(run())


if __name__ == "__main__":  # python -m cogarch.cli
    main()
