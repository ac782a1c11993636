"""Tests of the ``cogarch`` command line.

Most commands run in this process (:func:`invoke`: :func:`cogarch.cli.run` with stdout and
stderr captured by typer's test runner), which spares the start of a Python process per case;
a few run through the installed console script (:func:`cogarch`), for the entry point itself:
one JSON line on stdout, warnings and errors as one line on the real stderr, ``--version``,
``python -m cogarch`` and a bare ``cogarch``.

``understand`` and ``describe`` work from the shared small run's directory; errors (bad
arguments, missing or corrupt run directories, empty sentences, an ``--out`` that is a file)
must exit with status 2 and print exactly one line on stderr, never a traceback. ``experiment``
itself is run once with the default model on a tiny protocol (1 episode × 2 steps), started
with ``--resume`` in an empty directory (a note, then a fresh run) and resumed when finished.
The error and warning machinery itself is tested in ``tests/test_errors.py``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cogarch import cli
from cogarch.agent import IntegratedModel
from cogarch.tabletop.names import CATEGORIES, MOTIONS, REWARD_SIGNS
from cogarch.tabletop.world.recognizer import VOCABULARY

pytest_plugins = ["experiment_fixtures"]  # the shared small run (fixture small_run)

COGARCH = Path(sys.executable).parent / "cogarch"
VALUES = {"object": CATEGORIES, "motion": MOTIONS, "reward": REWARD_SIGNS}


def cogarch(*args: str | Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``cogarch ARGS`` through the installed console script, in a new process."""
    return subprocess.run(
        [str(COGARCH), *map(str, args)], capture_output=True, text=True, timeout=timeout
    )


@dataclass(frozen=True)
class Ran:
    """What :func:`invoke` saw: the exit status and the two streams (as a finished process)."""

    returncode: int
    stdout: str
    stderr: str


def invoke(*args: str | Path) -> Ran:
    """``cogarch ARGS`` in this process: :func:`cogarch.cli.run`, the console script's body,
    with stdout and stderr captured (and the environment it sets restored afterwards)."""
    blas = "OPENBLAS_NUM_THREADS"
    runner = CliRunner()
    with runner.isolation(env={blas: os.environ.get(blas)}) as (stdout, stderr, _):
        code = cli.run([str(a) for a in args])
        sys.stdout.flush()
        sys.stderr.flush()
        out, err = stdout.getvalue(), stderr.getvalue()
    return Ran(code, out.decode(runner.charset), err.decode(runner.charset))


def assert_one_line_error(result: subprocess.CompletedProcess[str] | Ran, match: str = "") -> str:
    """Exit status 2, nothing on stdout, exactly one line on stderr, no traceback."""
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ") and "Traceback" not in result.stderr
    assert match.lower() in lines[0].lower(), lines[0]
    return lines[0]


Command = Callable[..., Ran | subprocess.CompletedProcess[str]]


def understanding(run_dir: Path, sentence: str, run: Command = invoke) -> dict:
    result = run("understand", run_dir, sentence)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 1, result.stdout
    return json.loads(lines[0])


# ---------------------------------------------------------------------------- understand


def test_understand_prints_one_json_object(small_run):
    out = understanding(small_run.out, "boru wo nigiru no ha ii ne", run=cogarch)
    assert set(out) >= {"object", "motion", "reward", "probabilities"}
    for concept, values in VALUES.items():
        assert out[concept] in values
        probabilities = out["probabilities"][concept]
        assert set(probabilities) <= set(values) and out[concept] in probabilities
        assert sum(probabilities.values()) == pytest.approx(1.0)
        assert all(0.0 <= p <= 1.0 for p in probabilities.values())
    assert list(out["probabilities"]["motion"]) == list(MOTIONS)
    assert list(out["probabilities"]["reward"]) == list(REWARD_SIGNS)
    assert out["unknown_words"] == []
    # the same answer as the saved model gives in-process
    (u,) = IntegratedModel.load(small_run.out / "model").understand("boru wo nigiru no ha ii ne")
    assert (out["object"], out["motion"], out["reward"]) == (
        u["object"].label,
        u["motion"].label,
        u["reward"].label,
    )
    assert out["probabilities"]["motion"] == pytest.approx(u["motion"].by_label())
    assert out["probabilities"]["object"] == pytest.approx(u["object"].by_label())


def test_understand_accepts_kana_and_kanji(small_run):
    kana = understanding(small_run.out, "ボールを掴め")
    romanized = understanding(small_run.out, "boru wo tsukame")
    assert kana == romanized


def test_understand_reports_unknown_words(small_run):
    out = understanding(small_run.out, "boru wo xyzzy tsukame")
    assert out["unknown_words"] == ["xyzzy"]
    assert out["motion"] in MOTIONS


def test_unknown_words_warn_in_one_plain_line(small_run):
    result = cogarch("understand", small_run.out, "boru wo xyzzy tsukame")
    assert result.returncode == 0, result.stderr
    (line,) = result.stderr.splitlines()  # no source path, no "UnknownWordsWarning:" prefix
    assert line.startswith("warning: unknown words") and "xyzzy" in line, line
    assert ".py" not in line


# ---------------------------------------------------------------------------- describe


def test_describe_prints_a_sentence(small_run):
    result = invoke("describe", small_run.out, "--object", "ball_1", "--motion", "grasp")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 1 and lines[0].strip()
    assert set(lines[0].split()) <= set(VOCABULARY)
    assert result.stderr == ""


# ---------------------------------------------------------------------------- errors


@pytest.fixture(scope="module")
def broken_dirs(small_run, tmp_path_factory) -> dict[str, Path]:
    """Run directories that are wrong in one way each."""
    root = tmp_path_factory.mktemp("cli_broken")
    (root / "empty").mkdir()
    corrupt = root / "corrupt"
    shutil.copytree(small_run.out / "model", corrupt / "model")
    shutil.copy(small_run.out / "results.json", corrupt / "results.json")
    (corrupt / "model" / "model.json").write_text("garbage, not JSON {")
    no_results = root / "no_results"
    shutil.copytree(small_run.out / "model", no_results / "model")
    a_file = root / "a_file"
    a_file.write_text("not a directory\n")
    return {"missing": root / "missing", "empty": root / "empty", "corrupt": corrupt,
            "no_results": no_results, "a_file": a_file}  # fmt: skip


BALL_GRASP = ("--object", "ball_1", "--motion", "grasp")
ERRORS = {
    "understand, missing run dir": (("understand", "{missing}", "boru"), "not a directory"),
    "understand, dir without model": (("understand", "{empty}", "boru"), "no learnt model"),
    "understand, corrupt model": (("understand", "{corrupt}", "boru"), "corrupt"),
    "understand, empty sentence": (("understand", "{run}", ""), "empty"),
    "understand, blank sentence": (("understand", "{run}", "   "), "empty"),
    "understand, no known word": (("understand", "{run}", "xyzzy plugh"), "no known word"),
    "understand, no sentence": (("understand", "{run}"), "missing argument"),
    "describe, missing run dir": (("describe", "{missing}", *BALL_GRASP), "not a directory"),
    "describe, corrupt model": (("describe", "{corrupt}", *BALL_GRASP), "corrupt"),
    "describe, no results.json": (("describe", "{no_results}", *BALL_GRASP), "configuration"),
    "describe, unknown object": (
        ("describe", "{run}", "--object", "ball_99", "--motion", "grasp"),
        "unknown object",
    ),
    "describe, unknown motion": (
        ("describe", "{run}", "--object", "ball_1", "--motion", "throw"),
        "unknown motion",
    ),
    "describe, no object": (("describe", "{run}", "--motion", "grasp"), "--object"),
    "experiment, no --out": (("experiment",), "--out"),
    "experiment, --steps 1": (("experiment", "--out", "{empty}", "--steps", "1"), "--steps"),
    "experiment, --episodes 0": (
        ("experiment", "--out", "{empty}", "--episodes", "0"),
        "--episodes",
    ),
    "experiment, bad --seed": (("experiment", "--out", "{empty}", "--seed", "x"), "--seed"),
    "experiment, dir holds a run": (("experiment", "--out", "{run}"), "already holds a run"),
    "experiment, --out is a file": (("experiment", "--out", "{a_file}"), "is a file"),
    "experiment, --resume --out a file": (
        ("experiment", "--out", "{a_file}", "--resume"),
        "is a file",
    ),
    "experiment, --out below a file": (
        ("experiment", "--out", "{a_file}/run"),
        "below the file",
    ),
    "experiment, --agent missing": (
        ("experiment", "--out", "{empty}", "--agent", "{missing}"),
        "does not exist",
    ),
    "experiment, resume another config": (
        ("experiment", "--out", "{run}", "--resume"),
        "another configuration",
    ),
    "unknown command": (("fly", "{run}"), "no such command"),
}


@pytest.mark.parametrize("case", list(ERRORS))
def test_errors_exit_2_with_one_line(small_run, broken_dirs, case):
    args, match = ERRORS[case]
    dirs = {**broken_dirs, "run": small_run.out}
    argv = [a.format(**{k: str(v) for k, v in dirs.items()}) for a in args]
    assert_one_line_error(invoke(*argv), match)
    assert not (broken_dirs["empty"] / "results.json").exists()


@pytest.mark.parametrize("case", ["understand, corrupt model", "unknown command"])
def test_the_console_script_prints_the_same_one_line_error(small_run, broken_dirs, case):
    args, match = ERRORS[case]
    dirs = {**broken_dirs, "run": small_run.out}
    argv = [a.format(**{k: str(v) for k, v in dirs.items()}) for a in args]
    assert assert_one_line_error(cogarch(*argv), match) == assert_one_line_error(invoke(*argv))


# ---------------------------------------------------------------------------- experiment


def notes(result: subprocess.CompletedProcess[str] | Ran) -> list[str]:
    return [line for line in result.stderr.splitlines() if line.startswith("note: ")]


def test_experiment_writes_a_run(tmp_path):
    out = tmp_path / "run"
    overrides = tmp_path / "agent.toml"
    overrides.write_text("[sampler]\nn_init = 1\nn_iter = 20\n")
    partner = tmp_path / "partner.toml"
    partner.write_text("word_error_rate = 0.3\n[speech.desk_pick_up]\nnaming = 0\n")
    # --resume with nothing to resume: one note, then a fresh run
    result = invoke("experiment", "--out", out, "--episodes", "1", "--steps", "2", "--seed", "3",
                     "--agent", overrides, "--partner", partner, "--resume",
                     "--instructions", "0")  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert notes(result) == [f"note: no checkpoint in {out} to resume from; starting from scratch"]
    lines = result.stdout.splitlines()
    assert len(lines) == 2, result.stdout  # the summary and the report's path; bars on stderr
    assert lines[-1] == f"report: {out / 'report.html'}"
    assert "Traceback" not in result.stderr
    results = json.loads((out / "results.json").read_text())
    assert results["seed"] == 3
    assert results["config"]["episodes"] == 1 and results["config"]["steps"] == 2
    sampler = results["config"]["agent"]["sampler"]
    assert sampler["n_init"] == 1 and sampler["n_iter"] == 20
    speech = results["config"]["partner"]["speech"]
    assert results["config"]["partner"]["word_error_rate"] == 0.3
    assert speech["desk_pick_up"]["naming"] == 0 and speech["desk_pick_up"]["imperative"] > 0
    assert len(results["episode_rewards"]) == 1 and results["generation"]["n"] == 2
    for name in ("report.html", "model", "checkpoints/episode_001"):
        assert (out / name).exists(), name
    # a finished run resumes to the same results (but for timings)
    again = invoke("experiment", "--out", out, "--episodes", "1", "--steps", "2", "--seed", "3",
                    "--agent", overrides, "--partner", partner, "--resume",
                    "--instructions", "0")  # fmt: skip
    assert again.returncode == 0, again.stderr
    assert notes(again) == [] and "Traceback" not in again.stderr
    resumed = json.loads((out / "results.json").read_text())
    assert {k: v for k, v in resumed.items() if k != "timing"} == {
        k: v for k, v in results.items() if k != "timing"
    }


@pytest.mark.parametrize(
    ("file", "content", "match"),
    [
        ("agent.json", '{"sampler": {"n_init": 0}}', "agent.json: sampler.n_init: must be >= 1"),
        ("agent.json", '{"no_such_field": 1}', "agent.json: no_such_field: unknown key"),
        ("agent.json", "[1, 2]", "must hold a table"),
        ("agent.json", "{not json", "agent.json: not valid JSON"),
        ("partner.toml", "word_error_rate = 2", "partner.toml: word_error_rate: must be <= 1.0"),
        ("partner.toml", "[speech.idle]\nreport = 1", "partner.toml: speech.idle: unknown kind"),
        ("partner.toml", "[speech.wrong]\nimperative = 1", "speech.wrong.imperative: not a"),
    ],
)
def test_experiment_overrides_are_checked(tmp_path, file, content, match):
    bad = tmp_path / file
    bad.write_text(content)
    out = tmp_path / "run"
    option = "--" + bad.stem  # --agent or --partner
    assert_one_line_error(invoke("experiment", "--out", out, option, bad), match)
    assert not out.exists()  # nothing was started


# ---------------------------------------------------------------------------- conventions


def test_version():
    result = cogarch("--version")
    assert result.returncode == 0 and result.stderr == ""
    assert result.stdout == f"cogarch {version('cogarch')}\n"


def test_python_dash_m_is_the_same_command():
    result = subprocess.run(
        [sys.executable, "-m", "cogarch", "--help"], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert "Usage: python -m cogarch" in result.stdout
    for command in ("experiment", "understand", "describe"):
        assert command in result.stdout
    assert (
        cogarch("--version").stdout
        == subprocess.run(
            [sys.executable, "-m", "cogarch", "--version"],
            capture_output=True,
            text=True,
            timeout=60,
        ).stdout
    )


def test_the_help_gives_each_commands_first_sentence_whole():
    result = invoke("--help")
    assert result.returncode == 0 and result.stderr == ""
    listed = result.stdout.split("Commands:\n")[1].splitlines()
    assert {line.split()[0] for line in listed} >= {"experiment", "understand", "describe"}
    for line in listed:  # click cuts a sentence too long for its column with "..."
        assert line.endswith(".") and not line.endswith("..."), line


HEAVY_IMPORTS = """
import json, sys
from cogarch.cli import run
heavy = ("rich", "numpy", "numba", "scipy", "pydantic", "importlib.metadata", "pybullet", "cv2")
assert run(["--help"]) == 0
print(json.dumps([m for m in heavy if m in sys.modules]), file=sys.stderr)
assert run(["understand", sys.argv[1], "boru wo tsukame"]) == 0
print(json.dumps([m for m in heavy + ("scipy.optimize", "scipy.special") if m in sys.modules]),
      file=sys.stderr)
"""


def test_a_command_imports_only_what_it_uses(small_run):
    done = subprocess.run(
        [sys.executable, "-c", HEAVY_IMPORTS, str(small_run.out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    after_help, after_understand = map(json.loads, done.stderr.splitlines())
    assert after_help == []  # neither the model's libraries nor Rich's help
    # understand: numba (the recognition's kernel) and what numba itself loads, pydantic (typer
    # checks a command's arguments with it); no optimizer, no log-gamma (no likelihood is
    # evaluated), no world, no Rich
    expected = {"numpy", "numba", "scipy", "pydantic", "importlib.metadata"}
    assert set(after_understand) <= expected


def test_no_arguments_prints_the_help():
    result = cogarch()
    assert result.returncode == 2
    assert "Usage: cogarch" in result.stdout + result.stderr
    assert "error:" not in result.stderr and "Traceback" not in result.stderr


def test_the_progress_count_shows_a_bars_total_and_nothing_for_a_phase() -> None:
    from rich.progress import Progress

    from cogarch.tabletop.experiment.progress import CountColumn

    bars = Progress()
    steps = bars.add_task("steps", total=50, completed=3)
    phase = bars.add_task("instructions", total=None)
    column = CountColumn()
    assert column.render(bars.tasks[steps]).plain == "3/50"
    assert column.render(bars.tasks[phase]).plain == ""


def test_the_cli_benchmark_times_both_commands(small_run, tmp_path):
    (tmp_path / "current").symlink_to(small_run.out)  # the run directory of this tree
    done = subprocess.run(
        [sys.executable, str(Path(__file__).parents[1] / "benchmarks" / "cli.py"), "--json",
         "--runs", "1", "--run-dir", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    figures = json.loads(done.stdout)
    assert figures["runs"] == 1 and "ratio" not in figures  # no --baseline, no ratio
    times = figures["current"]
    assert set(times) == {"help_s", "help_cpu_s", "understand_s", "understand_cpu_s"}
    assert all(t > 0 for t in times.values())
    assert times["understand_cpu_s"] > times["help_cpu_s"]  # it loads the model and reads
