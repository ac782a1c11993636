"""The declared schema of results.json: a real run validates, bad files are named by key path,
and the shipped JSON Schema and docs/results.md are the ones generated from the declaration."""

from __future__ import annotations

import copy
import dataclasses
import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from cogarch.errors import DataError, ModelFileError
from cogarch.results_schema import (
    RESULTS_VERSION,
    load_results,
    results_json_schema,
    results_markdown,
    schema_text,
    shipped_schema,
    validate_results,
)
from cogarch.schema.generate import json_schema

pytest_plugins = ["experiment_fixtures"]  # the shared small run (fixture small_run)

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def results(small_run) -> dict[str, Any]:
    """A copy of the small run's results.json."""
    return copy.deepcopy(small_run.results)


def learn_results(with_labels: bool) -> dict[str, Any]:
    """A results.json of ``cogarch learn`` as its command is to write it."""
    out: dict[str, Any] = {
        "version": RESULTS_VERSION,
        "kind": "learn",
        "config": {"n_object": 4, "language": True},
        "data": {
            "n_rows": 20,
            "n_episodes": 2,
            "modalities": {"vision": 30, "motion": 4},
            "has_utterances": True,
            "has_labels": with_labels,
        },
        "n_categories": {"object": 4, "motion": 4, "top": 24},
        "log_likelihood": {"object": [-10.0, -8.5], "top": [-3.0, -2.0], "bhmm": [-7.0]},
        "timing": {"total_s": 1.5, "learn_s_per_episode": [0.5, 0.75]},
    }
    if with_labels:
        out["concept_accuracy"] = {"object": 0.75, "motion": 1.0}
    return out


def json_schema_errors(value: Any) -> list[str]:
    """What a standard JSON Schema validator finds wrong with ``value`` (shipped schema)."""
    validator = jsonschema.Draft202012Validator(shipped_schema())
    return [e.message for e in validator.iter_errors(value)]


def test_a_real_run_validates_and_names_its_version_and_kind(small_run, results):
    assert small_run.results["version"] == RESULTS_VERSION
    assert small_run.results["kind"] == "experiment"
    validate_results(small_run.results)
    assert json_schema_errors(small_run.results) == []
    without_kind = {k: v for k, v in small_run.results.items() if k != "kind"}
    with pytest.raises(DataError, match=r"^results\.json: kind: missing$"):
        validate_results(without_kind)


def test_the_keys_that_only_model1_has_are_optional(results):
    """The BHMM's curve is there for model 1 only; a state may link to no concept (null)."""
    assert "bhmm" in results["log_likelihood"]["model1"]
    assert "bhmm" not in results["log_likelihood"]["model2"]
    results["log_likelihood"]["model1"].pop("bhmm")
    results["bhmm_graph"]["states"][0]["concept"] = None
    validate_results(results)
    assert json_schema_errors(results) == []


def _set(*path: str | int, value: Any) -> Callable[[dict], None]:
    def change(results: dict) -> None:
        node = results
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return change


def _drop(*path: str | int) -> Callable[[dict], None]:
    def change(results: dict) -> None:
        node = results
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]

    return change


BAD = {
    "wrong type": (
        _set("concept_accuracy", "train", "object", value="x"),
        "results.json: concept_accuracy.train.object: expected a number, got 'x'",
    ),
    "bool for an integer": (
        _set("seed", value=True),
        "results.json: seed: expected an integer, got True",
    ),
    "missing key": (
        _drop("generation", "examples", 3, "sentence"),
        "results.json: generation.examples[3].sentence: missing",
    ),
    "missing nested object": (
        _drop("understanding", "online"),
        "results.json: understanding.online: missing",
    ),
    "unknown key": (
        _set("understanding", "model3", value={}),
        "results.json: understanding.model3: unknown key (known: model1, model2, online)",
    ),
    "unknown key in a list item": (
        _set("understanding", "model1", "sentences", 0, "truth", "colour", value="red"),
        "results.json: understanding.model1.sentences[0].truth.colour: unknown key "
        "(known: object, motion, reward)",
    ),
    "not one of the judgements": (
        _set("generation", "examples", 0, "object", value="maybe"),
        "results.json: generation.examples[0].object: expected one of 'correct', 'wrong', "
        "'missing', got 'maybe'",
    ),
    "short tuple": (
        _set("bhmm_graph", "transitions", 2, value=[1, 2]),
        "results.json: bhmm_graph.transitions[2]: expected exactly 3 items, got 2",
    ),
    "number in a mapping": (
        _set("understanding", "model2", "sentences", 5, "probabilities", "motion", "x", value="1"),
        "results.json: understanding.model2.sentences[5].probabilities.motion.x: "
        "expected a number, got '1'",
    ),
    "other kind": (
        _set("kind", value="report"),
        "results.json: kind: expected one of 'experiment', 'learn', 'teach', got 'report'",
    ),
    "other version": (
        _set("version", value=2),
        "results.json: version: expected 1, got 2",
    ),
}


@pytest.mark.parametrize("case", BAD, ids=list(BAD))
def test_a_bad_value_is_named_by_its_key_path(results, case):
    change, message = BAD[case]
    change(results)
    with pytest.raises(DataError) as caught:
        validate_results(results)
    assert str(caught.value) == message
    assert json_schema_errors(results), "the JSON Schema file must reject it too"


def test_free_form_mappings_take_any_key(results):
    """Label probabilities and the configuration are mappings, not fixed keys."""
    results["understanding"]["online"]["sentences"][0]["probabilities"]["object"]["ball"] = 0.0
    results["config"]["agent"]["future_switch"] = True
    validate_results(results)
    assert json_schema_errors(results) == []


@pytest.mark.parametrize("with_labels", [False, True])
def test_the_results_of_learn_validate(with_labels):
    learnt = learn_results(with_labels)
    validate_results(learnt)
    assert json_schema_errors(learnt) == []


def test_the_results_of_learn_are_checked_as_learn():
    learnt = learn_results(True)
    learnt["data"]["n_rows"] = "20"
    with pytest.raises(DataError, match=r"^results\.json: data\.n_rows: expected an integer"):
        validate_results(learnt)
    learnt = learn_results(False)
    learnt["seed"] = 0  # an experiment's key
    with pytest.raises(DataError, match=r"^results\.json: seed: unknown key"):
        validate_results(learnt)


def test_load_results_reads_checks_the_version_and_validates(results, tmp_path):
    path = tmp_path / "results.json"
    path.write_text(json.dumps(results))
    assert load_results(path) == results
    assert load_results(tmp_path) == results  # a run directory
    path.write_text(json.dumps({**results, "version": 7}))
    with pytest.raises(ModelFileError, match=r"results version 7; this cogarch reads version 1"):
        load_results(path)
    path.write_text(json.dumps({k: v for k, v in results.items() if k != "version"}))
    with pytest.raises(ModelFileError, match=r"no 'version'"):
        load_results(path)
    bad = copy.deepcopy(results)
    bad["timing"]["total_s"] = None
    path.write_text(json.dumps(bad))
    with pytest.raises(DataError, match=rf"^{path}: timing\.total_s: expected a number, got None"):
        load_results(path)
    path.write_text("{")
    with pytest.raises(DataError, match="not JSON"):
        load_results(path)
    with pytest.raises(ModelFileError, match="cannot read"):
        load_results(tmp_path / "nowhere.json")


def test_the_shipped_schema_is_the_generated_one():
    shipped = (ROOT / "src" / "cogarch" / "schema" / "results.schema.json").read_text()
    assert shipped == schema_text(results_json_schema()), "run scripts/results_docs.py"
    assert shipped_schema() == results_json_schema()
    jsonschema.Draft202012Validator.check_schema(shipped_schema())


def test_the_docs_are_the_generated_ones():
    docs = (ROOT / "docs" / "results.md").read_text()
    assert docs == results_markdown(results_json_schema()), "run scripts/results_docs.py"
    assert "| `log_likelihood.{model1,model2}.bhmm` | list[number] | no |" in docs
    check = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "results_docs.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert check.returncode == 0, check.stdout


def test_every_field_must_have_a_docstring():
    @dataclasses.dataclass
    class Undocumented:
        """A declaration with a field left unexplained."""

        said: int
        """Explained."""
        unsaid: float

    with pytest.raises(TypeError, match=r"Undocumented: fields without a docstring: \['unsaid'\]"):
        json_schema([Undocumented], "t", "d")
