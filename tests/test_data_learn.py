"""``learn`` and ``predict`` on the example dataset: run directories, accuracy, failures."""

from __future__ import annotations

import io
import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from cogarch.agent import AgentConfig, IntegratedModel
from cogarch.data import read_dataset, write_dataset
from cogarch.data.learn import learn
from cogarch.data.predict import predict, to_csv, to_json
from cogarch.data.report import render_report
from cogarch.data.words import tokenized
from cogarch.errors import DataError, InputError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "tabletop_dataset"
CONCEPTS = ("object", "motion", "reward")
#: The example's own configuration with sampler settings small enough for a test, large enough
#: to learn the example well.
AGENT = AgentConfig.load(EXAMPLE / "agent.toml")
SMALL = AGENT.with_changes(
    {"top": {"n_categories": 12}, "language": {"n_states": 12, "n_iter": 50}}
)
TINY = SMALL.with_changes(
    {"sampler": {"n_iter": 10, "n_init": 1, "n_rounds": 1}, "language": {"n_iter": 5}}
)
KEYS = {"version", "kind", "config", "data", "n_categories", "n_categories_in_use",
        "concept_accuracy", "category_names", "log_likelihood", "timing"}  # fmt: skip


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("learn") / "run"
    return out, learn(EXAMPLE, SMALL, out, seed=0)


def _majority(values: list[str]) -> float:
    return Counter(values).most_common(1)[0][1] / len(values)


def _check_run(out: Path, results: dict) -> None:
    assert set(results) == KEYS
    assert sorted(p.name for p in out.iterdir()) == ["model", "report.html", "results.json"]
    assert json.loads((out / "results.json").read_text()) == json.loads(json.dumps(results))
    assert results["version"] == 1 and results["kind"] == "learn"
    assert results["data"] == {
        "n_rows": 120,
        "n_episodes": 4,
        "modalities": {"vision": results["data"]["modalities"]["vision"], "motion": 4, "reward": 3},
        "has_utterances": True,
        "has_labels": True,
    }
    assert results["n_categories"] == {"object": 4, "motion": 4, "reward": 3, "top": 12}
    used = results["n_categories_in_use"]
    assert used.keys() == results["n_categories"].keys()
    assert all(1 <= used[c] <= k for c, k in results["n_categories"].items())
    assert set(results["log_likelihood"]) == {*CONCEPTS, "top", "bhmm"}
    assert all(np.isfinite(v).all() and v for v in results["log_likelihood"].values())
    assert len(results["timing"]["learn_s_per_episode"]) == 4
    assert results["timing"]["total_s"] >= sum(results["timing"]["learn_s_per_episode"])
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and 'src="http' not in html
    for concept, accuracy in results["concept_accuracy"].items():
        assert f"<td>{concept}</td>" in html and f"{accuracy:.3f}" in html


def _check_accuracy(results: dict) -> None:
    labels = read_dataset(EXAMPLE, concepts=CONCEPTS).labels
    accuracy = results["concept_accuracy"]
    assert set(accuracy) == set(CONCEPTS)
    for concept, bar in (("object", 0.75), ("motion", 0.9), ("reward", 0.9)):
        assert accuracy[concept] >= bar > _majority(labels[concept]), (concept, accuracy)


def test_learn_the_example(run: tuple[Path, dict]) -> None:
    out, results = run
    _check_run(out, results)
    _check_accuracy(results)
    model = IntegratedModel.load(out / "model")  # what `cogarch understand RUN` loads
    (meaning,) = model.understand("boru wo huru no ha ii ne")
    assert meaning["motion"].label == "shake" and meaning["object"].label == "ball"


def test_learn_another_seed(tmp_path: Path) -> None:
    results = learn(EXAMPLE, SMALL, tmp_path / "run", seed=1)
    _check_accuracy(results)


def test_learn_reads_the_agent_file(tmp_path: Path) -> None:
    config = AgentConfig.load(EXAMPLE / "agent.toml")
    assert config.sensor_modalities() == ["vision", "motion", "reward"]
    sizes = {name: c.n_categories for name, c in config.concepts.items()}
    assert {**sizes, "top": config.top.n_categories} == {
        "object": 4,
        "motion": 4,
        "reward": 3,
        "top": 24,
    }


def test_learn_without_episodes_or_labels_is_one_batch(tmp_path: Path) -> None:
    data = read_dataset(EXAMPLE, concepts=CONCEPTS)
    data.episodes, data.labels, data.extra = None, None, {}
    write_dataset(data, tmp_path / "data")
    results = learn(tmp_path / "data", TINY, tmp_path / "run")
    assert results["data"]["n_episodes"] == 1 and not results["data"]["has_labels"]
    assert len(results["timing"]["learn_s_per_episode"]) == 1
    assert "concept_accuracy" not in results and "category_names" not in results


def _siblings(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_bad_data_leaves_no_run(tmp_path: Path) -> None:
    data = read_dataset(EXAMPLE, concepts=CONCEPTS)
    write_dataset(data, tmp_path / "data")
    lines = (tmp_path / "data" / "motion.txt").read_text().splitlines()
    lines[6] = "1 0 -1 0"
    (tmp_path / "data" / "motion.txt").write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=r"motion.txt row 7, column 3: -1 is negative"):
        learn(tmp_path / "data", TINY, tmp_path / "run")
    assert _siblings(tmp_path) == ["data"]


def test_a_failure_mid_learn_leaves_no_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    calls = []
    learn_episode = IntegratedModel.learn_episode

    def failing(*args: object) -> IntegratedModel:
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("killed mid-learn")
        return learn_episode(*args)

    monkeypatch.setattr(IntegratedModel, "learn_episode", failing)
    with pytest.raises(RuntimeError, match="killed mid-learn"):
        learn(EXAMPLE, TINY, tmp_path / "run")
    assert len(calls) == 2 and _siblings(tmp_path) == []


def test_an_existing_run_is_refused(tmp_path: Path) -> None:
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "results.json").write_text("{}")
    with pytest.raises(InputError, match="already exists and is not an empty directory"):
        learn(EXAMPLE, TINY, tmp_path / "run")
    assert _siblings(tmp_path / "run") == ["results.json"]


def test_words_need_utterances(tmp_path: Path) -> None:
    data = read_dataset(EXAMPLE, concepts=CONCEPTS)
    data.utterances = None
    write_dataset(data, tmp_path / "data")
    with pytest.raises(DataError, match="no utterances.txt"):
        learn(tmp_path / "data", TINY, tmp_path / "run")
    assert _siblings(tmp_path) == ["data"]


def test_tokenizer_failures_name_row_and_utterance() -> None:
    assert tokenized([(), ("boru  wo tsukame", "ii ne")], "u.txt", "japanese") == [
        (),
        ("boru wo tsukame", "ii ne"),
    ]
    with pytest.raises(DataError, match=r"u.txt row 2, column 2: '。' holds no word"):
        tokenized([("a",), ("boru", "。")], "u.txt", "japanese")


def test_kana_utterances_become_the_romanized_words() -> None:
    pytest.importorskip("fugashi")
    words = tokenized([("ボールを振るのはいいね",)], "u.txt", "japanese")
    assert words == [("boru wo huru no ha ii ne",)]


def test_predict_one_row_per_input_row(run: tuple[Path, dict], tmp_path: Path) -> None:
    out, results = run
    data = read_dataset(EXAMPLE, concepts=CONCEPTS)
    rows = predict(out, EXAMPLE)
    model = IntegratedModel.load(out / "model")
    assert len(rows) == data.n_rows and [r["row"] for r in rows] == list(range(1, 121))
    for row in rows[:5]:
        assert set(row["posterior"]) == {*CONCEPTS, "top"}
        assert set(row["predicted"]) == {"vision", "motion", "reward", "words"}
        assert len(row["predicted"]["words"]) == len(model.vocabulary.words)
        for values in [*row["posterior"].values(), *row["predicted"].values()]:
            assert abs(sum(values) - 1) < 1e-6
    named = [r["label"]["object"] for r in rows]
    agree = np.mean([a == b for a, b in zip(named, data.labels["object"], strict=True)])
    assert agree >= 0.7
    hits = np.mean(
        [
            r["predicted_value"]["motion"] == m
            for r, m in zip(rows, data.labels["motion"], strict=True)
        ]
    )
    assert hits >= 0.9
    buffer = io.StringIO()
    to_csv(rows, buffer)
    lines = buffer.getvalue().splitlines()
    assert len(lines) == 121 and lines[0].startswith("row,category.object,")
    buffer = io.StringIO()
    to_json(rows, buffer)
    assert json.loads(buffer.getvalue()) == rows


def test_report_escapes_text() -> None:
    results = {
        "config": {"note": "<script>alert(1)</script>"},
        "data": {"n_rows": 1, "n_episodes": 1, "modalities": {"<b>": 2},
                 "has_utterances": False, "has_labels": False},
        "n_categories": {"a&b": 2},
        "log_likelihood": {"<i>": [1.0, 2.0]},
        "timing": {"total_s": 1.0, "learn_s_per_episode": [0.5]},
    }  # fmt: skip
    html = render_report(results)
    assert "<script>" not in html and "&lt;script&gt;" in html
    assert "<b>" not in html and "a&amp;b" in html


def test_predict_the_modalities_a_dataset_lacks(run: tuple[Path, dict], tmp_path: Path) -> None:
    """Motion and reward sign from vision and words alone (Appendix B step 5)."""
    out, _ = run
    data = read_dataset(EXAMPLE, concepts=CONCEPTS)
    data.observations = {"vision": data.observations["vision"]}
    write_dataset(data, tmp_path / "data")
    rows = predict(out, tmp_path / "data")
    assert len(rows) == data.n_rows
    for concept in ("motion", "reward"):
        truth = data.labels[concept]
        hits = np.mean(
            [r["predicted_value"][concept] == t for r, t in zip(rows, truth, strict=True)]
        )
        assert hits > _majority(truth) + 0.1
