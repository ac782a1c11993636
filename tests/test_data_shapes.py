"""Every dataset shape a lab has (tests/dataset_shapes.py) learns, understands and predicts:
``learn`` recovers the planted categories, the learnt run understands planted sentences, and
``predict`` gives every row its categories (numbered from 0 everywhere) and, with a language
module, the robot's sentence. A few shapes also go through the command line."""

from __future__ import annotations

import csv
import io
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig
from cogarch.data.learn import learn
from cogarch.data.planted import (
    AGENT_FILE,
    Planted,
    described,
    plant,
    toml_text,
    understood,
)
from cogarch.data.predict import predict, to_csv
from cogarch.errors import DataError
from cogarch.language import UnknownWordsWarning
from dataset_shapes import SHAPES
from test_cli import invoke

#: Each shape at a test's size (rows_large at 1,000 rows; the benchmark learns 20,000).
SIZES = {"rows_large": 1000}
TARGET = 0.95


def _learnt(name: str, root: Path, seed: int = 0) -> tuple[Planted, dict, Path]:
    planted = plant(SHAPES[name].spec(SIZES.get(name)), seed)
    data = planted.write(root / "data")
    results = learn(data, data / AGENT_FILE, root / "run", seed=seed)
    return planted, results, root / "run"


@pytest.mark.parametrize("name", list(SHAPES))
def test_a_shape_learns_understands_and_predicts(name: str, tmp_path: Path) -> None:
    planted, results, run = _learnt(name, tmp_path)
    spec = planted.spec
    assert results["data"]["n_rows"] == spec.n_rows
    assert set(results["concept_accuracy"]) == set(spec.concepts)
    for concept, accuracy in results["concept_accuracy"].items():
        assert accuracy >= TARGET, (concept, results["concept_accuracy"])
    model = IntegratedModel.load(run / "model")
    worded = planted.dataset.utterances is not None
    assert (model.config.word_modality is not None) == worded
    if worded:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnknownWordsWarning)  # none expected; kept quiet
            scores = understood(model, planted.sentences(60, 1))
        assert min(scores.values()) >= TARGET, scores
    describe = name != "rows_large"  # 1,000 sentences take 15 s; the others describe
    rows = predict(run, tmp_path / "data", sentences=describe)
    _check_predictions(rows, planted, results, describe and worded)


def _check_predictions(rows: list[dict], planted: Planted, results: dict, said: bool) -> None:
    assert [r["row"] for r in rows] == list(range(1, planted.spec.n_rows + 1))
    names = results["category_names"]
    for row in rows[:25]:
        for concept, k in row["category"].items():
            assert k == int(np.argmax(row["posterior"][concept]))  # one numbering, from 0
            if concept in names:
                assert row["label"][concept] == names[concept][k]
        assert ("sentence" in row) == said
    if said:
        marks = described(planted, [r["sentence"] for r in rows])
        assert min(m["correct"] for m in marks.values()) >= 0.85, marks
        assert max(m["wrong"] for m in marks.values()) <= 0.1, marks
    right = {
        c: np.mean([r["label"][c] == planted.names[c][k] for r, k in zip(rows, truth, strict=True)])
        for c, truth in planted.categories.items()
    }
    assert min(right.values()) >= TARGET, right  # the learnt rows, categorised again
    buffer = io.StringIO()
    to_csv(rows[:3], buffer)
    table = list(csv.DictReader(io.StringIO(buffer.getvalue())))
    for flat, row in zip(table, rows, strict=False):
        for concept, k in row["category"].items():
            posterior = [
                float(flat[f"posterior.{concept}.{i}"])
                for i in range(len(row["posterior"][concept]))
            ]
            assert int(flat[f"category.{concept}"]) == k == int(np.argmax(posterior))


def test_one_concept_alone_without_a_top(tmp_path: Path) -> None:
    """The shape ``single`` has ``[top] enabled = false``: no top posterior anywhere."""
    planted, results, run = _learnt("single", tmp_path)
    assert planted.agent.top.enabled is False and "[top]\nn_categories = 4\nenabled = false" in (
        tmp_path / "data" / AGENT_FILE
    ).read_text(encoding="utf-8")
    assert results["concept_accuracy"] == {"gesture": 1.0}
    rows = predict(run, tmp_path / "data")
    assert set(rows[0]["category"]) == set(rows[0]["posterior"]) == {"gesture"}
    assert rows[0]["sentence"]


def test_a_labelled_modality_must_be_a_onehot_of_its_labels(tmp_path: Path) -> None:
    """``[labels]`` names the values of a one-hot; a 25-column motion is refused at learn."""
    planted = plant(SHAPES["task_names"].spec(40), 0)
    data = planted.write(tmp_path / "data")
    mapping = AgentConfig.load(data / AGENT_FILE).to_dict()
    mapping["labels"]["motion"] = ["shake", "grasp", "lift", "drop"]
    (data / "bad.toml").write_text(toml_text(mapping), encoding="utf-8")
    with pytest.raises(DataError, match=r"motion.txt: 25 columns, but labels.motion names 4"):
        learn(data, data / "bad.toml", tmp_path / "run")
    assert not (tmp_path / "run").exists()


# ---------------------------------------------------------------------------- command line


def test_the_commands_on_a_dataset_without_words(tmp_path: Path) -> None:
    planted = plant(SHAPES["no_language"].spec(60), 0)
    data = planted.write(tmp_path / "data")
    done = invoke("learn", "--data", data, "--config", data / AGENT_FILE, "--out", tmp_path / "r")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("accuracy colour ")
    done = invoke("understand", tmp_path / "r", "a sentence")
    assert done.returncode == 2 and done.stderr.startswith("error: ")
    assert "learnt no words" in done.stderr and len(done.stderr.splitlines()) == 1
    done = invoke("predict", tmp_path / "r", "--data", data, "--format", "json")
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)
    assert len(rows) == 60 and "sentence" not in rows[0]
    assert set(rows[0]["category"]) == {"colour", "shape", "weight", "top"}


def test_the_commands_on_the_task_names_as_plain_sensors(tmp_path: Path) -> None:
    """object, motion, reward as another robot's sensors: the motion a 25-value histogram
    without labels (understood by its category names), the reward named in [labels]."""
    planted = plant(SHAPES["task_names"].spec(120), 0)
    data = planted.write(tmp_path / "data")
    done = invoke("learn", "--data", data, "--config", data / AGENT_FILE, "--out", tmp_path / "r")
    assert done.returncode == 0, done.stderr
    results = json.loads((tmp_path / "r" / "results.json").read_text())
    shake = planted.names["motion"][0]  # "shake" is the first motion's word
    done = invoke("understand", tmp_path / "r", "shake the ball, good")
    assert done.returncode == 0, done.stderr
    meaning = json.loads(done.stdout)
    assert meaning["motion"] == shake and meaning["reward"] == "positive"
    assert meaning["object"] == planted.names["object"][0]
    assert set(meaning["probabilities"]["motion"]) == set(results["category_names"]["motion"])
    done = invoke("predict", tmp_path / "r", "--data", data)
    assert done.returncode == 0, done.stderr
    table = list(csv.DictReader(io.StringIO(done.stdout)))
    assert len(table) == 120 and table[0]["sentence"]
    assert {"predicted_value.reward", "posterior.motion.0", "posterior.motion.3"} <= set(table[0])
    assert "posterior.motion.4" not in table[0] and "predicted_value.motion" not in table[0]


def test_english_rows_without_the_sensors_the_robot_lacks(tmp_path: Path) -> None:
    """predict on new rows with the camera alone still names the action heard (Appendix B)."""
    planted, _, run = _learnt("english", tmp_path)
    fresh = planted.more(60, 5)
    fresh.dataset.observations = {"camera": fresh.dataset.observations["camera"]}
    fresh.write(tmp_path / "new")
    rows = predict(run, tmp_path / "new")
    assert {"joints", "buzzer", "camera", "words"} <= set(rows[0]["predicted"])
    spoken = [j for j, r in enumerate(fresh.dataset.utterances) if r]
    truth = fresh.categories["thing"]
    hits = np.mean([rows[j]["label"]["thing"] == fresh.names["thing"][truth[j]] for j in spoken])
    assert hits >= TARGET


def test_a_labelled_histogram_with_its_label_rows(tmp_path: Path) -> None:
    """A 25-bin motion histogram named in [labels] with [label_rows] (the noise-free row of
    each motion, here the planted profiles): predict and understand answer with the motions."""
    planted = plant(SHAPES["task_names"].spec(120), 0)
    data = planted.write(tmp_path / "data")
    mapping = AgentConfig.load(data / AGENT_FILE).to_dict()
    motions = list(planted.names["motion"])
    mapping["labels"]["motion"] = motions
    mapping["label_rows"] = {"motion": planted.profiles["motion"].tolist()}
    (data / "rows.toml").write_text(toml_text(mapping), encoding="utf-8")
    learn(data, data / "rows.toml", tmp_path / "run")
    rows = predict(tmp_path / "run", data, sentences=False)
    truth = planted.categories["motion"]
    named = [r["predicted_value"]["motion"] for r in rows]
    hits = np.mean([name == motions[k] for name, k in zip(named, truth, strict=True)])
    assert hits >= TARGET
    (meaning,) = IntegratedModel.load(tmp_path / "run" / "model").understand(["grasp the cup"])
    assert meaning["motion"].label == motions[1] and meaning["motion"].labels == tuple(motions)
    mapping["label_rows"] = {"motion": [row[:24] for row in mapping["label_rows"]["motion"]]}
    (data / "short.toml").write_text(toml_text(mapping), encoding="utf-8")
    with pytest.raises(DataError, match=r"motion.txt: 25 columns, but the rows of label_rows"):
        learn(data, data / "short.toml", tmp_path / "run2")
