"""Tests of the paper's experiment: protocol, outputs, resume, evaluations.

One small end-to-end run (``experiment_fixtures.SMALL``, 2 episodes × 12 steps) is shared by
the tests of its outputs; the resume test runs the same configuration again in its own directory,
killed after the first episode's checkpoint, and resumes it. The evaluation functions are also
tested on hand-made labels and the partner's grammar.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import shutil
from html.parser import HTMLParser
from typing import Any

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.errors import ConfigError
from cogarch.inference import Prediction
from cogarch.persistence import load_directory
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment import evaluate
from cogarch.tabletop.experiment.protocol import EpisodeLog, Experiment, ExperimentConfig
from cogarch.tabletop.names import CATEGORIES, CONCEPTS, MOTIONS, REWARD_SIGNS, reward_sign
from cogarch.tabletop.world.partner import parse, table2_sentences

pytest_plugins = ["experiment_fixtures"]  # the shared small run (fixture small_run)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
VALUES = {"object": CATEGORIES, "motion": MOTIONS, "reward": REWARD_SIGNS}
#: An unfitted model of the paper's concepts: what the evaluations read of its configuration.
MODEL = IntegratedModel(["boru"], AGENT)


class Killed(Exception):
    """Raised from the progress callback to simulate a kill."""


def _results(run) -> dict[str, Any]:
    return run.results


def _logs(run) -> list[EpisodeLog]:
    """The training episodes' logs of a run, as its last checkpoint recorded them."""
    last = sorted((run.out / "checkpoints").iterdir())[-1]
    meta, arrays = load_directory(last, "Checkpoint")
    return [EpisodeLog.from_state(m, arrays, f"e{i}_") for i, m in enumerate(meta["logs"])]


def _training_episodes(run) -> list:
    """The training episodes of a run, as its last checkpoint recorded them."""
    return [log.episode for log in _logs(run)]


def _fraction(value: Any) -> bool:
    return isinstance(value, float | int) and 0.0 <= value <= 1.0


# ---------------------------------------------------------------------------- results contract


def test_results_json_has_every_key_of_the_contract(small_run):
    r = _results(small_run)
    cfg = small_run.config
    assert r["seed"] == cfg.seed
    assert ExperimentConfig.from_dict(r["config"]) == cfg

    # Table 1
    assert set(r["concept_accuracy"]) >= {"train", "test"}
    for split in ("train", "test"):
        for concept in CONCEPTS:
            assert _fraction(r["concept_accuracy"][split][concept]), (split, concept)

    # Table 1's object column once per pick-up and from vision alone
    extra = r["object_accuracy"]
    for split in ("train", "test"):
        assert _fraction(extra["per_pickup"][split]) and _fraction(extra["vision_only"][split])
    holdings = sum(not h for log in _logs(small_run) for h in log.was_holding)
    assert extra["per_pickup"]["n_train"] in (holdings, holdings + 1)
    assert 1 <= extra["per_pickup"]["n_test"] <= cfg.steps

    # Table 1's motion column on the steps where the arm moved
    motion = r["motion_accuracy"]
    logs = _logs(small_run)
    still = [
        h and m == "pick_up"
        for log in logs
        for h, m in zip(log.was_holding, log.truth["motion"], strict=True)
    ]
    assert motion["still"]["train"] == pytest.approx(sum(still) / len(still))
    for split in ("train", "test"):
        assert _fraction(motion["moved"][split])

    # Fig. 8
    assert len(r["episode_rewards"]) == cfg.episodes
    assert all(isinstance(v, float) and math.isfinite(v) for v in r["episode_rewards"])
    assert isinstance(r["test_episode_reward"], float)
    bound = cfg.steps  # |reward| <= 1 per step
    assert all(abs(v) <= bound for v in [*r["episode_rewards"], r["test_episode_reward"]])

    # Table 2 / Fig. 12
    for key in ("model1", "model2"):
        u = r["understanding"][key]
        assert u["n"] == len(table2_sentences()) == 24
        for concept in CONCEPTS:
            assert _fraction(u[concept]), (key, concept)
        assert len(u["sentences"]) == u["n"]
        for row in u["sentences"]:
            for concept in CONCEPTS:
                assert row["predicted"][concept] in VALUES[concept]
                probabilities = row["probabilities"][concept]
                assert set(probabilities) <= set(VALUES[concept])
                assert sum(probabilities.values()) == pytest.approx(1.0)
            hits = [row["predicted"][c] == row["truth"][c] for c in CONCEPTS]
            assert len(hits) == 3
        for concept in CONCEPTS:
            hits = sum(s["predicted"][concept] == s["truth"][concept] for s in u["sentences"])
            assert u[concept] == pytest.approx(hits / u["n"])
        # the sentences heard verbatim in training and the others, counted apart
        heard = {x for e in _training_episodes(small_run) for step in e.utterances for x in step}
        assert [s["heard"] for s in u["sentences"]] == [s in heard for s, *_ in table2_sentences()]
        assert u["heard"]["n"] + u["unheard"]["n"] == u["n"]
        for split, flag in (("heard", True), ("unheard", False)):
            rows = [s for s in u["sentences"] if s["heard"] is flag]
            assert u[split]["n"] == len(rows)
            for concept in CONCEPTS:
                hits = sum(s["predicted"][concept] == s["truth"][concept] for s in rows)
                assert u[split][concept] == hits

    # Fig. 10
    g = r["generation"]
    assert g["n"] == cfg.steps
    assert 0 <= g["grammatical"] <= g["n"]
    for concept in CONCEPTS:
        counts = g[concept]
        assert set(counts) == {"correct", "wrong", "missing"}
        assert all(isinstance(v, int) and v >= 0 for v in counts.values())
        assert sum(counts.values()) == g["n"]
    assert len(g["examples"]) == g["n"]
    assert sum(e["grammatical"] for e in g["examples"]) == g["grammatical"]

    # Fig. 11
    for key in ("model1", "model2"):
        ll = r["log_likelihood"][key]
        for module in (*CONCEPTS, "top"):
            assert len(ll[module]) > 0, (key, module)
            assert all(math.isfinite(v) and v <= 0 for v in ll[module]), (key, module)
    assert "bhmm" in r["log_likelihood"]["model1"]
    assert "bhmm" not in r["log_likelihood"]["model2"]

    # timing
    t = r["timing"]
    assert t["total_s"] > 0
    assert len(t["learn_s_per_episode"]) == cfg.episodes
    assert all(v > 0 for v in t["learn_s_per_episode"])
    assert 0 <= t["decision_ms_median"] < t["total_s"] * 1e3
    assert 0 <= t["instructions_s"] < t["total_s"]


def test_results_hold_the_data_of_figs_9_and_13(small_run):
    cfg = small_run.config
    r = _results(small_run)
    space = r["concept_space"]
    for key in ("model1", "model2"):
        points = np.asarray(space[key]["points"])
        assert points.shape == (24, 3)
        assert space[key]["sentences"] == [s for s, *_ in table2_sentences()]
    graph = r["bhmm_graph"]
    n_states = cfg.agent.language.n_states
    assert [s["id"] for s in graph["states"]] == list(range(1, n_states + 1))
    assert graph["bos"] == 0 and graph["eos"] == n_states + 1
    for state in graph["states"]:
        assert state["concept"] in (*CONCEPTS, None)
        assert 1 <= len(state["top_words"]) <= 5
    for i, j, p in graph["transitions"]:
        assert 0 <= i <= n_states + 1 and 0 <= j <= n_states + 1 and 0.01 <= p <= 1.0


def test_progress_reports_episodes_steps_and_phases(small_run):
    cfg = small_run.config
    events = small_run.events
    episodes = [d["index"] for e, d in events if e == "episode"]
    assert episodes == list(range(cfg.episodes))
    assert sum(e == "step" for e, _ in events) == (cfg.episodes + 1) * cfg.steps
    phases = [d["name"] for e, d in events if e == "phase"]
    assert phases[0] == "world"
    for name in ("test episode", "offline models", "evaluation"):
        assert name in phases


# ---------------------------------------------------------------------------- output files


class _Page(HTMLParser):
    """Collects every tag's attributes, to check that the page references nothing outside."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))


def test_report_is_self_contained_with_every_figure(small_run):
    out = small_run.out
    page = (out / "report.html").read_text(encoding="utf-8")
    parser = _Page()
    parser.feed(page)
    parser.close()
    assert page.lstrip().startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    tags = [t for t, _ in parser.tags]
    assert "link" not in tags
    for tag, attrs in parser.tags:
        for name in ("src", "href"):
            value = attrs.get(name)
            if value is not None and not value.startswith("#"):
                assert value.startswith("data:image/png;base64,"), (tag, name, value[:40])
        assert not (tag == "script" and "src" in attrs)
    pngs = sorted((out / "figures").glob("*.png"))
    names = {p.name for p in pngs}
    expected = {
        "fig08_rewards.png",
        "fig09_bhmm_graph.png",
        "fig10_generation.png",
        "fig11_log_likelihood.png",
        "fig12_understanding.png",
        "fig13_concept_space.png",
    }
    assert names == expected
    for png in pngs:
        assert png.read_bytes().startswith(PNG_SIGNATURE) and png.stat().st_size > 1000
    images = [a["src"] for t, a in parser.tags if t == "img"]
    assert len(images) == len(pngs)
    # the page shows the run's numbers and the paper's beside them
    accuracy = _results(small_run)["concept_accuracy"]["train"]["object"]
    assert f"{accuracy:.3f}" in page
    assert re.search(r"[Pp]aper", page)


def test_model_directory_loads_with_canonical_object_names(small_run):
    cfg = small_run.config
    model = IntegratedModel.load(small_run.out / "model")
    # the run's configuration, plus the arm's motor repertoire the world gave it
    assert {**model.config.to_dict(), "label_rows": {}} == cfg.agent.to_dict()
    assert len(model.config.label_rows["motion"]) == len(MOTIONS)
    assert len(model.episodes_) == cfg.episodes
    assert sum(len(e) for e in model.episodes_) == cfg.episodes * cfg.steps
    assert set(model.category_names_) == {"object"}  # motion and reward are read off w^M, w^R
    names = model.category_names_["object"]
    assert len(names) == cfg.agent.concepts["object"].n_categories
    assert set(names) <= set(CATEGORIES)
    (u,) = model.understand("boru wo nigiru no ha ii ne")
    assert u["object"].label in CATEGORIES
    assert u["motion"].label in MOTIONS and u["reward"].label in REWARD_SIGNS


def test_a_checkpoint_per_episode(small_run):
    cfg = small_run.config
    checkpoints = sorted((small_run.out / "checkpoints").iterdir())
    assert [p.name for p in checkpoints] == [f"episode_{i:03d}" for i in range(1, cfg.episodes + 1)]
    for i, path in enumerate(checkpoints, start=1):
        meta, arrays = load_directory(path, "Checkpoint")
        assert ExperimentConfig.from_dict(meta["config"]) == cfg
        assert len(meta["logs"]) == i and len(meta["learn_s"]) == i
        logs = [EpisodeLog.from_state(m, arrays, f"e{j}_") for j, m in enumerate(meta["logs"])]
        for log in logs:
            assert set(log.truth) == set(CONCEPTS)
            for concept in CONCEPTS:
                assert len(log.episode) == len(log.actions) == len(log.truth[concept]) == cfg.steps
                assert set(log.truth[concept]) <= set(VALUES[concept])
        model = IntegratedModel.load(path / "model")
        assert len(model.episodes_) == i
    # the last checkpoint's model is the final online model
    final = IntegratedModel.load(small_run.out / "model")
    last = IntegratedModel.load(checkpoints[-1] / "model")
    np.testing.assert_array_equal(final.policy_.weights_, last.policy_.weights_)
    np.testing.assert_array_equal(final.concepts_.top_.theta_, last.concepts_.top_.theta_)


# ---------------------------------------------------------------------------- resume


def test_resume_after_a_kill_gives_identical_results(small_run, tmp_path):
    cfg = small_run.config
    out = tmp_path / "killed"

    def kill_after_first_checkpoint(event: str, **details: Any) -> None:
        if event == "episode" and details["index"] == 1:
            raise Killed

    with pytest.raises(Killed):
        Experiment(out, cfg).run(progress=kill_after_first_checkpoint)
    assert [p.name for p in (out / "checkpoints").iterdir()] == ["episode_001"]
    assert not (out / "results.json").exists()

    # without --resume the directory is refused, with another configuration too
    with pytest.raises(ValueError, match="already holds a run"):
        Experiment(out, cfg).run()
    other = dataclasses.replace(cfg, steps=cfg.steps + 1)
    with pytest.raises(ValueError, match="another configuration"):
        Experiment(out, other).run(resume=True)

    resumed = Experiment(out, cfg).run(resume=True)
    uninterrupted = _results(small_run)
    written = json.loads((out / "results.json").read_text())
    assert json.loads(json.dumps(resumed)) == written
    drop = {"timing"}
    assert {k: v for k, v in written.items() if k not in drop} == {
        k: v for k, v in uninterrupted.items() if k not in drop
    }
    assert len(written["timing"]["learn_s_per_episode"]) == cfg.episodes
    assert (out / "report.html").is_file()
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == [
        "episode_001",
        "episode_002",
    ]


def test_a_finished_run_is_not_overwritten(small_run):
    cfg = small_run.config
    results = small_run.out / "results.json"
    before = results.stat().st_mtime_ns
    with pytest.raises(ValueError, match="already holds a run"):
        Experiment(small_run.out, cfg).run()
    other = dataclasses.replace(cfg, seed=cfg.seed + 1)
    with pytest.raises(ValueError, match="another configuration"):
        Experiment(small_run.out, other).run(resume=True)
    assert results.stat().st_mtime_ns == before


def test_resume_from_a_corrupt_checkpoint_is_a_value_error(small_run, tmp_path):
    cfg = small_run.config
    out = tmp_path / "run"
    shutil.copytree(small_run.out / "checkpoints", out / "checkpoints")
    last = sorted((out / "checkpoints").iterdir())[-1]
    meta = json.loads((last / "model.json").read_text())
    del meta["logs"]
    (last / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="corrupt checkpoint"):
        Experiment(out, cfg).run(resume=True)
    (last / "model.json").write_text("{not json")
    with pytest.raises(ValueError, match="corrupt"):
        Experiment(out, cfg).run(resume=True)


def test_experiment_config_checks():
    with pytest.raises(ConfigError, match=r"^episodes: must be >= 1, got 0"):
        ExperimentConfig(episodes=0)
    with pytest.raises(ConfigError, match=r"^steps: must be >= 2, got 1"):
        ExperimentConfig(steps=1)
    with pytest.raises(ConfigError, match=r"^bogus: unknown key"):
        ExperimentConfig.from_dict({"seed": 1, "bogus": 2})
    with pytest.raises(ConfigError, match=r"^agent\.sampler\.n_iters: unknown key"):
        ExperimentConfig.from_dict({"agent": {"sampler": {"n_iters": 2}}})
    with pytest.raises(ConfigError, match=r"^agent\.top\.n_categories: must be >= 1"):
        ExperimentConfig.from_dict({"agent": {"top": {"n_categories": 0}}})
    config = ExperimentConfig(seed=4, episodes=3, steps=5)
    assert ExperimentConfig.from_dict(config.to_dict()) == config
    assert ExperimentConfig.from_dict({}) == ExperimentConfig()


# ---------------------------------------------------------------------------- evaluations


def test_matching_is_the_best_one_to_one_naming():
    labels = ("a", "b", "c")
    truth = ["a", "a", "a", "b", "b", "c", "c", "c"]
    # category 2 holds most of "a", category 0 most of "c", category 1 "b"
    predicted = np.array([2, 2, 0, 1, 1, 0, 0, 2])
    names = evaluate.matching(truth, predicted, labels)
    assert names == ["c", "b", "a"]
    assert evaluate.matched_accuracy(truth, predicted, names) == pytest.approx(6 / 8)
    # greedy naming by majority would give "a" twice; Hungarian keeps it one-to-one
    truth = ["a"] * 4 + ["b"] * 2
    predicted = np.array([0, 0, 1, 1, 1, 1])
    names = evaluate.matching(truth, predicted, ("a", "b"))
    assert names == ["a", "b"]
    assert evaluate.matched_accuracy(truth, predicted, names) == pytest.approx(4 / 6)


def test_a_permuted_clustering_scores_one():
    rng = np.random.default_rng(0)
    truth = [CATEGORIES[i] for i in rng.integers(4, size=50)]
    permutation = rng.permutation(4)
    predicted = np.array([permutation[CATEGORIES.index(t)] for t in truth])
    names = evaluate.matching(truth, predicted, CATEGORIES)
    assert evaluate.matched_accuracy(truth, predicted, names) == 1.0
    assert sorted(names) == sorted(CATEGORIES)


def test_matching_with_more_categories_than_labels():
    truth = ["x", "x", "y", "y", "x"]
    predicted = np.array([0, 0, 1, 1, 2])
    names = evaluate.matching(truth, predicted, ("x", "y"))
    assert names == ["x", "y", "x"]  # the unmatched category is named by its overlap
    assert evaluate.matched_accuracy(truth, predicted, names) == 1.0
    with pytest.raises(ValueError, match="no steps"):
        evaluate.matched_accuracy([], np.array([], dtype=int), names)


def test_a_category_no_training_step_fell_in_still_has_a_name():
    """Regression: the test episode may fall in a category that no training step fell in."""
    names = evaluate.matching(["a", "b", "a"], np.array([0, 1, 0]), ("a", "b", "c"), 4)
    assert len(names) == 4 and names[:2] == ["a", "b"]
    with pytest.raises(ValueError, match="out of range"):
        evaluate.matching(["a", "b"], np.array([0, 3]), ("a", "b"), 2)
    onehot = np.eye(4)
    truth = {"object": ["ball", "maraca"], "motion": ["grasp", "shake"], "reward": ["zero"] * 2}
    train = {"object": onehot[[0, 1]], "motion": onehot[[1, 2]], "reward": np.eye(3)[[1, 1]]}
    test = {"object": onehot[[3, 1]], "motion": onehot[[3, 2]], "reward": np.eye(3)[[0, 1]]}
    table, names = evaluate.table1(MODEL, train, truth, test, truth)
    assert all(len(names[c]) == k for c, k in (("object", 4), ("motion", 4), ("reward", 3)))
    assert table.train == {"object": 1.0, "motion": 1.0, "reward": 1.0}
    assert table.test["object"] in (0.5, 1.0) and table.test["reward"] == 0.5


def test_table1_names_on_training_and_scores_the_test_with_those_names():
    train_truth = {
        "object": ["ball", "ball", "maraca", "maraca"],
        "motion": ["pick_up", "grasp", "shake", "clean_up"],
        "reward": ["zero", "positive", "negative", "zero"],
    }
    onehot = np.eye(4)
    train = {
        "object": onehot[[1, 1, 0, 0]],
        "motion": onehot[[3, 2, 1, 0]],
        "reward": np.eye(3)[[0, 1, 2, 0]],
    }
    test_truth = {
        "object": ["ball", "maraca"],
        "motion": ["grasp", "grasp"],
        "reward": ["zero"] * 2,
    }
    test = {"object": onehot[[1, 1]], "motion": onehot[[2, 2]], "reward": np.eye(3)[[0, 0]]}
    table, names = evaluate.table1(MODEL, train, train_truth, test, test_truth)
    assert table.train == {"object": 1.0, "motion": 1.0, "reward": 1.0}
    assert table.test == {"object": 0.5, "motion": 1.0, "reward": 1.0}
    assert names["object"][:2] == ["maraca", "ball"]
    assert names["motion"] == ["clean_up", "shake", "grasp", "pick_up"]
    assert table.one_to_one == table.train  # no more categories than labels


def test_one_to_one_accuracy_counts_a_category_beyond_the_labels_as_wrong():
    """Over-split categories score well when each is named by its overlap, not one to one."""
    truth = {"object": ["ball", "ball", "maraca", "maraca"], "motion": ["grasp"] * 4}
    onehot = np.eye(4)
    train = {"object": onehot[[0, 1, 2, 3]], "motion": onehot[[0, 0, 0, 0]]}
    table, _ = evaluate.table1(MODEL, train, truth, train, truth)
    assert table.train["object"] == 1.0 and table.one_to_one["object"] == 0.5
    assert table.one_to_one["motion"] == table.train["motion"] == 1.0


def test_judge_on_the_partners_sentences():
    for sentence, obj, motion, reward in table2_sentences():
        truth = {"object": obj, "motion": motion, "reward": reward}
        judged = evaluate.judge(sentence, truth, parse)
        assert judged["grammatical"] is True
        assert all(judged[c] == "correct" for c in CONCEPTS), judged
    truth = {"object": "ball", "motion": "grasp", "reward": "positive"}
    judged = evaluate.judge("marakasu wo nigiru no ha ii ne", truth, parse)
    assert (judged["object"], judged["motion"], judged["reward"]) == ("wrong", "correct", "correct")
    judged = evaluate.judge("sore ha ii ne", truth, parse)
    assert judged["grammatical"] is True
    assert (judged["object"], judged["motion"], judged["reward"]) == ("missing",) * 2 + ("correct",)
    judged = evaluate.judge("wo boru tsukame", truth, parse)
    assert judged["grammatical"] is False and judged["object"] == "correct"
    assert judged["motion"] == "wrong"


@pytest.mark.parametrize(
    ("sentence", "marks"),
    [
        # any noun of the category names it, any verb of the motion, any evaluation head
        ("tama wo momu no ha yoi ne", ("correct", "correct", "correct")),
        ("aoi boru wo nigiru no ha ii ne", ("correct", "correct", "correct")),
        # two objects, two motions or two signs at once: wrong, not missing
        ("boru marakasu wo nigiru no ha ii ne", ("wrong", "correct", "correct")),
        ("boru wo nigiru no ha ii ne huru", ("correct", "wrong", "correct")),
        ("boru wo nigiru no ha ii ne dame", ("correct", "correct", "wrong")),
        # an attribute not true of its noun makes the object wrong
        ("katai boru wo nigiru no ha ii ne", ("wrong", "correct", "correct")),
        ("kawaii tama da ne", ("wrong", "missing", "missing")),
        ("kore ha midori no tama desu", ("correct", "missing", "missing")),
    ],
)
def test_the_judge_is_strict(sentence, marks):
    truth = {"object": "ball", "motion": "grasp", "reward": "positive"}
    judged = evaluate.judge(sentence, truth, parse)
    assert tuple(judged[c] for c in CONCEPTS) == marks


def test_pca3_shapes():
    rng = np.random.default_rng(1)
    points = rng.dirichlet(np.ones(24), size=24)
    projected = evaluate.pca3(points)
    assert projected.shape == (24, 3)
    np.testing.assert_allclose(projected.mean(axis=0), 0.0, atol=1e-12)
    variances = projected.var(axis=0)
    assert np.all(np.diff(variances) <= 1e-12), "components in decreasing variance"
    # fewer dimensions than 3: padded with zeros
    assert evaluate.pca3(points[:, :2]).shape == (24, 3)
    assert evaluate.pca3(points[:2]).shape == (2, 3)


def test_prediction_by_label_sums_categories_of_the_same_name():
    prediction = Prediction("ball", 0.5, np.array([0.5, 0.3, 0.2]), ("ball", "maraca", "ball"))
    assert prediction.by_label() == pytest.approx({"ball": 0.7, "maraca": 0.3})


def test_per_pickup_accuracy_counts_each_toy_held_once():
    # holding 1: a ball picked up and shaken for four steps, its steps split 3 : 2 between
    # categories 1 and 0; holding 2: a maraca held two steps, category 0. Per step the ball's
    # wrong steps weigh twice as much as the whole maraca.
    truth = ["ball"] * 5 + ["maraca"] * 2
    was_holding = [False, True, True, True, True, False, True]
    onehot = np.eye(2)
    posterior = onehot[[1, 0, 1, 0, 1, 0, 0]] * 0.8 + 0.1
    names = ["maraca", "ball"]
    np.testing.assert_array_equal(evaluate.holdings(was_holding), [1, 1, 1, 1, 1, 2, 2])
    assert evaluate.per_pickup_accuracy(truth, posterior, was_holding, names) == (1.0, 2)
    # a toy held from before the first step is a holding of its own
    assert evaluate.holdings([True, False, True]).tolist() == [0, 1, 1]
    accuracy, n = evaluate.per_pickup_accuracy(
        ["ball", "maraca", "maraca"], onehot[[0, 0, 0]], [True, False, True], names
    )
    assert (accuracy, n) == (0.5, 2)


def test_motion_accuracy_leaves_out_the_pick_ups_that_moved_nothing():
    # steps 2 and 4 are pick-ups chosen while holding (the arm stayed still): the model calls
    # step 2 a shake; on the moved steps it is right but for step 5
    truth = ["pick_up", "pick_up", "shake", "pick_up", "shake", "grasp"]
    was_holding = [False, True, True, True, True, True]
    onehot = np.eye(3)
    posterior = onehot[[0, 1, 1, 0, 0, 2]]
    names = ["pick_up", "shake", "grasp"]
    scores = evaluate.motion_accuracy(
        {"train": (posterior, truth, was_holding), "test": (posterior[:3], truth[:3], [False] * 3)},
        names,
        "pick_up",
    )
    assert scores.moved.train == pytest.approx(3 / 4) and scores.still.train == pytest.approx(2 / 6)
    assert scores.moved.test == pytest.approx(2 / 3) and scores.still.test == 0.0


def test_evaluations_on_the_learnt_model(small_run):
    model = IntegratedModel.load(small_run.out / "model")
    sentences = table2_sentences()[:6]
    u = evaluate.understanding(model, sentences, heard={sentences[2][0], "boru wo tsukame"})
    assert u.n == 6 and len(u.sentences) == 6
    assert all(_fraction(getattr(u, c)) for c in CONCEPTS)
    assert [s.heard for s in u.sentences] == [False, False, True, False, False, False]
    assert u.heard.n == 1 and u.unheard.n == 5

    meta, arrays = load_directory(small_run.out / "checkpoints" / "episode_001", "Checkpoint")
    log = EpisodeLog.from_state(meta["logs"][0], arrays, "e0_")
    g = evaluate.generation(model, log.episode, log.truth, parse)
    assert g.n == len(log.episode)
    for concept in CONCEPTS:
        counts = getattr(g, concept)
        assert counts.correct + counts.wrong + counts.missing == g.n
        assert sum(getattr(e, concept) == "correct" for e in g.examples) == counts.correct
    for example in g.examples:
        assert example.sentence.strip()
        assert example.observation.object in CATEGORIES

    # the world's truth of motion and reward is what the robot's motion and reward rows record:
    # the motion as the joint histogram of what the arm did (none when it did nothing), nearest
    # to the executed motion's nominal histogram in the robot's repertoire
    observations = log.episode.observations
    nominal = np.asarray(model.config.label_rows["motion"]) + 0.5
    for row, truth in zip(observations["motion"], log.truth["motion"], strict=True):
        if row.any():
            assert (
                MOTIONS[int(np.argmax(np.log(nominal / nominal.sum(1, keepdims=True)) @ row))]
                == truth
            )
        else:
            assert truth == "pick_up"  # pick-up while holding: the arm did not move
    assert log.truth["reward"] == [REWARD_SIGNS[r] for r in observations["reward"].argmax(axis=1)]
    assert log.truth["reward"] == [reward_sign(r) for r in log.episode.reward]
    np.testing.assert_array_equal(observations["reward"].sum(axis=1), 1.0)

    space = evaluate.concept_space(model, sentences)
    assert np.asarray(space.points).shape == (6, 3)
    assert space.object == [o for _, o, _, _ in sentences]

    graph = evaluate.bhmm_graph(model.language_.bhmm, model.vocabulary.words, n_top_words=3)
    assert len(graph.states) == model.language_.bhmm.n_states
    assert all(len(s.top_words) == 3 for s in graph.states)
    words = set(model.vocabulary.words)
    assert all(w in words for s in graph.states for w, _ in s.top_words)


def test_models_1_and_2_learnt_together_are_those_learnt_alone(small_run):
    """The protocol learns models 1 and 2 in two threads at once (Experiment._fit_offline);
    each is the model its seed gives learnt alone, in this thread: the same log-likelihood at
    every sweep of every module (the saved models' categories are renamed after learning, so
    their posteriors' columns are permuted; the likelihoods are not)."""
    vocabulary = IntegratedModel.load(small_run.out / "model").vocabulary
    episodes = _training_episodes(small_run)
    for key in ("model1", "model2"):
        saved = IntegratedModel.load(small_run.out / key)
        alone = IntegratedModel(vocabulary, saved.config, random_state=small_run.config.seed + 1)
        alone.fit(episodes)
        assert alone.log_likelihood_ == saved.log_likelihood_, key
        assert small_run.results["log_likelihood"][key] == saved.log_likelihood_, key
