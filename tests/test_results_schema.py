"""The results' dataclasses: a real run is written from them and reads back into them, bad files
are named by key path, and the shipped JSON Schema and docs/results.md are the ones generated
from them."""

from __future__ import annotations

import copy
import dataclasses
import importlib.util
import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import jsonschema
import numpy as np
import pytest

import cogarch.results_schema as results_schema
from cogarch import plugins
from cogarch.errors import DataError, ModelFileError
from cogarch.results_schema import (
    RESULTS_VERSION,
    LearnData,
    LearnResults,
    Timing,
    load_results,
    results_class,
    results_kinds,
    shipped_schema,
    validate_results,
    write_results,
)
from cogarch.schema.codec import from_json, to_json
from cogarch.schema.generate import json_schema
from cogarch.schema.shapes import record_fields
from cogarch.tabletop.experiment.results import ExperimentResults, ExperimentTiming
from cogarch.tabletop.teach.results import TeachResults

pytest_plugins = ["experiment_fixtures"]  # the shared small run (fixture small_run)

ROOT = Path(__file__).resolve().parent.parent


def docs_script() -> ModuleType:
    """scripts/results_docs.py, imported (it composes the kinds of both layers)."""
    spec = importlib.util.spec_from_file_location("results_docs", ROOT / "scripts/results_docs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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
    read = validate_results(small_run.results)
    assert isinstance(read, ExperimentResults)
    assert isinstance(read.timing, ExperimentTiming) and read.timing.total_s > 0
    assert json_schema_errors(small_run.results) == []
    without_kind = {k: v for k, v in small_run.results.items() if k != "kind"}
    with pytest.raises(DataError, match=r"^results\.json: kind: missing$"):
        validate_results(without_kind)


def test_the_file_reads_back_into_the_dataclasses_it_was_written_from(small_run, tmp_path):
    """results.json is the serialised dataclasses: reading it and writing it again gives the
    same file, key order included."""
    read = validate_results(small_run.results)
    assert to_json(read) == small_run.results
    assert list(to_json(read)) == list(small_run.results)
    written = write_results(read, tmp_path)
    text = (small_run.out / "results.json").read_text()
    assert (tmp_path / "results.json").read_text() == text
    assert written == small_run.results
    assert read.bhmm_graph.transitions and all(
        isinstance(edge, tuple) for edge in read.bhmm_graph.transitions
    )


def test_the_keys_that_only_model1_has_are_optional(results):
    """The BHMM's curve is there for model 1 only; a state may link to no concept (null)."""
    assert "bhmm" in results["log_likelihood"]["model1"]
    assert "bhmm" not in results["log_likelihood"]["model2"]
    results["log_likelihood"]["model1"].pop("bhmm")
    results["bhmm_graph"]["states"][0]["concept"] = None
    assert validate_results(results).bhmm_graph.states[0].concept is None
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
    "not a string nor null": (
        _set("bhmm_graph", "states", 0, "concept", value=1),
        "results.json: bhmm_graph.states[0].concept: expected a string or null, got 1",
    ),
    "a list for an object": (
        _set("log_likelihood", "model1", value=[1.0]),
        "results.json: log_likelihood.model1: expected an object, got [1.0]",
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
    """Label probabilities, the configuration and every per-concept part are mappings keyed by
    name, not fixed keys: a concept of another name is as good as the paper's."""
    results["understanding"]["online"]["sentences"][0]["probabilities"]["object"]["ball"] = 0.0
    results["config"]["agent"]["future_switch"] = True
    results["concept_accuracy"]["train"]["taste"] = 0.5
    results["log_likelihood"]["model2"]["taste"] = [-3.0, -2.5]
    results["n_categories_in_use"]["taste"] = 2
    read = validate_results(results)
    assert read.concept_accuracy.train["taste"] == 0.5
    assert json_schema_errors(results) == []


@pytest.mark.parametrize("with_labels", [False, True])
def test_the_results_of_learn_validate(with_labels):
    learnt = learn_results(with_labels)
    read = validate_results(learnt)
    assert isinstance(read, LearnResults)
    assert (read.concept_accuracy is not None) == with_labels
    assert to_json(read) == learnt  # an absent key stays absent
    assert json_schema_errors(learnt) == []


def test_learn_results_are_written_from_their_dataclass_with_any_concept_names(tmp_path):
    built = LearnResults(
        config={},
        data=LearnData(
            n_rows=3, n_episodes=1, modalities={"smell": 5}, has_utterances=False, has_labels=True
        ),
        n_categories={"aroma": 3, "top": 6},
        concept_accuracy={"aroma": 2 / 3},
        log_likelihood={"aroma": [-4.0], "top": [-1.0]},
        timing=Timing(total_s=0.5, learn_s_per_episode=[0.25]),
    )
    written = write_results(built, tmp_path)
    assert written["version"] == RESULTS_VERSION and written["kind"] == "learn"
    assert "category_names" not in written and "n_categories_in_use" not in written
    assert load_results(tmp_path) == written
    assert validate_results(written) == built


def test_a_value_the_code_built_wrong_is_a_bug_named_by_its_path():
    """A NumPy integer where an int is declared (json.dumps would choke on it) is caught as the
    dataclass is written, not in the file."""
    built = LearnResults(
        config={},
        data=LearnData(
            n_rows=np.int64(3), n_episodes=1, modalities={}, has_utterances=False, has_labels=False
        ),
        n_categories={},
        log_likelihood={},
        timing=Timing(total_s=0.5, learn_s_per_episode=[]),
    )
    with pytest.raises(TypeError, match=r"^LearnResults: data\.n_rows: expected an integer"):
        to_json(built)
    with pytest.raises(TypeError, match=r"version: expected 1, got 2"):
        to_json(
            dataclasses.replace(built, data=dataclasses.replace(built.data, n_rows=3), version=2)
        )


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


def test_the_shipped_schema_and_the_docs_are_the_generated_ones():
    for rel, text in docs_script().outputs().items():
        assert (ROOT / rel).read_text() == text, f"{rel}: run scripts/results_docs.py"
    jsonschema.Draft202012Validator.check_schema(shipped_schema())
    docs = (ROOT / "docs" / "results.md").read_text()
    assert "| `concept_accuracy.train` | {key: number} | yes |" in docs
    assert "| `timing.total_s` | number | yes |" in docs
    check = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "results_docs.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert check.returncode == 0, check.stdout


def test_the_schema_holds_every_registered_kind():
    kinds = [
        definition["properties"]["kind"]["const"]
        for definition in (
            shipped_schema()["$defs"][ref["$ref"].removeprefix("#/$defs/")]
            for ref in shipped_schema()["oneOf"]
        )
    ]
    assert sorted(kinds) == list(results_kinds()) == ["experiment", "learn", "teach"]
    assert [cls.kind for cls in docs_script().KINDS] == kinds


def test_a_kind_declared_by_an_entry_point_is_found_when_first_asked(monkeypatch):
    """A package declares its kinds in the entry-point group cogarch.results; the class is
    loaded the first time a file of that kind is read."""

    @dataclasses.dataclass(frozen=True, kw_only=True)
    class TastingResults(results_schema.Results):
        """Results of a tasting robot."""

        kind: str = "tasting"
        """What wrote the file."""
        dishes: int
        """How many dishes it tasted."""

    class Point:
        name = "tasting"

        def load(self) -> type:
            return TastingResults

    points = {results_schema.ENTRY_POINT_GROUP: [Point()]}
    monkeypatch.setattr(plugins, "entry_points", lambda group: points.get(group, []))
    monkeypatch.setattr(results_schema._KINDS, "_factories", dict(results_schema._KINDS._factories))
    assert "tasting" in results_kinds()
    assert results_class("tasting") is TastingResults
    with pytest.raises(DataError, match=r"^kind: unknown kind of results 'report' \(known: "):
        results_class("report")
    read = validate_results({"version": RESULTS_VERSION, "kind": "tasting", "dishes": 3})
    assert read == TastingResults(dishes=3)
    with pytest.raises(DataError, match=r"^results\.json: dishes: expected an integer"):
        validate_results({"version": RESULTS_VERSION, "kind": "tasting", "dishes": "3"})


def test_a_field_inherits_its_description_and_a_redeclared_one_keeps_its_own():
    fields = {f.name: f for f in record_fields(ExperimentTiming)}
    assert list(fields) == [
        "total_s",
        "learn_s_per_episode",
        "decision_ms_median",
        "instructions_s",
    ]
    assert fields["total_s"].doc == {f.name: f for f in record_fields(Timing)}["total_s"].doc
    assert "training episode" in fields["learn_s_per_episode"].doc
    assert {f.name: f for f in record_fields(TeachResults)}["version"].required


def test_from_json_reads_any_declared_annotation():
    assert from_json(tuple[int, str], [1, "a"], "x") == (1, "a")
    with pytest.raises(DataError, match=r"^x: \[1\]: expected a string, got 2$"):
        from_json(tuple[int, str], [1, 2], "x")
    with pytest.raises(DataError, match=r"^x: expected a list, got 'ab'$"):
        from_json(list[str], "ab", "x")


def test_every_field_must_have_a_docstring():
    @dataclasses.dataclass
    class Undocumented:
        """A declaration with a field left unexplained."""

        said: int
        """Explained."""
        unsaid: float

    with pytest.raises(TypeError, match=r"Undocumented: fields without a docstring: \['unsaid'\]"):
        json_schema([Undocumented], "t", "d")
