"""``pip install .`` into a fresh virtual environment gives a working ``cogarch`` command.

Outside the Makefile's editable install: the source tree (what a release ships: pyproject.toml,
README.md, LICENSE and src/) is copied and installed with pip's usual isolated build into a new
virtual environment, which then runs a tiny experiment (1 episode × 4 steps, no instruction
evaluation: tests/test_instructions.py has it). pip writes no bytecode (``--no-compile``: it
would compile every module of every dependency, half of the install's time, where the run
imports a few of them). Slow (about half a minute: pip uses its cache, the package registry is
the only network needed; numba compiles the kernels of the new copy); marked ``slow``, so
``pytest -m "not slow"`` leaves it out, while ``make test`` runs it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tomllib
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str | Path, timeout: float) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # the venv's own cogarch
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    result = subprocess.run(
        [str(a) for a in args], capture_output=True, text=True, timeout=timeout, env=env
    )
    assert result.returncode == 0, (args, result.stdout, result.stderr)
    return result


@pytest.mark.slow
def test_pip_install_into_a_fresh_venv_gives_a_working_command(tmp_path: Path):
    source = tmp_path / "source"
    shutil.copytree(
        ROOT / "src",
        source / "src",
        ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "*.nbi", "*.nbc"),
    )
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, source / name)
    prefix = tmp_path / "venv"
    venv.create(prefix, with_pip=True)
    python, cogarch = prefix / "bin" / "python", prefix / "bin" / "cogarch"
    run(python, "-m", "pip", "install", "--quiet", "--no-compile", source, timeout=900)

    installed = run(python, "-c", "import cogarch; print(cogarch.__file__)", timeout=60).stdout
    assert Path(installed.strip()).is_relative_to(prefix)
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert run(cogarch, "--version", timeout=60).stdout == (
        f"cogarch {pyproject['project']['version']}\n"
    )
    out = tmp_path / "run"
    result = run(cogarch, "experiment", "--out", out, "--episodes", "1", "--steps", "4",
                 "--instructions", "0", timeout=600)  # fmt: skip
    assert result.stdout.splitlines()[-1] == f"report: {out / 'report.html'}"
    results = json.loads((out / "results.json").read_text())
    assert (results["config"]["episodes"], results["config"]["steps"]) == (1, 4)
    assert len(results["episode_rewards"]) == 1 and (out / "report.html").is_file()
