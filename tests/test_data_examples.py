"""The two planted example datasets (examples/sensors_dataset, examples/english_dataset): the
script writes them again byte for byte, and their READMEs show what the commands print."""

from __future__ import annotations

import csv
import io
import runpy
from pathlib import Path

import pytest

from cogarch.data.learn import learn
from cogarch.data.planted import AGENT_FILE
from cogarch.data.predict import predict, to_csv

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCRIPT = EXAMPLES / "make_planted_datasets.py"
NAMES = ("sensors_dataset", "english_dataset")


def _files(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and p.name != "README.md"
    }


def test_the_script_writes_the_examples_again(tmp_path: Path) -> None:
    make = runpy.run_path(str(SCRIPT))["make"]
    for name in NAMES:
        made = make(name, tmp_path)
        assert _files(made) == _files(EXAMPLES / name), name
        assert "new_rows/camera.txt" in _files(made) or name == "sensors_dataset"


@pytest.mark.parametrize("name", NAMES)
def test_the_readme_shows_the_commands_output(name: str, tmp_path: Path) -> None:
    example = EXAMPLES / name
    readme = (example / "README.md").read_text(encoding="utf-8")
    results = learn(example, example / AGENT_FILE, tmp_path / "run")
    shown = ", ".join(f"{c} {a:.3f}" for c, a in results["concept_accuracy"].items())
    assert f"\naccuracy {shown}\n" in readme  # what `cogarch learn` prints
    rows = predict(tmp_path / "run", example / "new_rows")
    buffer = io.StringIO()
    to_csv(rows, buffer)
    columns = 10 if name == "english_dataset" else 8  # the README's `cut -d, -f1-N`
    for line in buffer.getvalue().splitlines():
        assert "\n" + ",".join(line.split(",")[:columns]) + "\n" in readme
    with (example / "new_rows" / "labels.csv").open(encoding="utf-8") as labels:
        truth = list(csv.DictReader(labels))
    assert [r["label"] for r in rows] == truth  # every new row named as its labels have it
