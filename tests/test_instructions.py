"""Tests of instruction following (paper §6): ``cogarch instruct`` on the shared small run,
its one-line errors, and the evaluation that results.json and the report carry.

The small run's robot learnt little (two episodes of 12 steps), so the tests check what must
hold of any run: the verdict is the world's ground truth, the robot stops when it believes the
goal reached, the numbers are rates over the trials, the results validate and render.
"""

from __future__ import annotations

import copy
import json
import warnings

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.errors import InputError
from cogarch.results_schema import validate_results
from cogarch.schema.codec import to_json
from cogarch.tabletop.experiment.instructions import (
    evaluate_instructions,
    follow,
    hand_over,
    instruction_sentences,
)
from cogarch.tabletop.experiment.protocol import make_world
from cogarch.tabletop.experiment.report import write_report
from cogarch.tabletop.language.forms import heard_forms
from cogarch.tabletop.names import CATEGORIES, MOTIONS
from cogarch.tabletop.planning.instruct import naming_words, read_instruction, word_information
from cogarch.tabletop.planning.plan import plan_from
from cogarch.tabletop.world.objects import group_toys
from test_cli import assert_one_line_error, invoke

pytest_plugins = ["experiment_fixtures"]  # the shared small run (fixture small_run)


@pytest.fixture(scope="module")
def model(small_run) -> IntegratedModel:
    return IntegratedModel.load(small_run.out / "model")


@pytest.fixture(scope="module")
def readable(model) -> list[tuple[str, str, str]]:
    """The instructions the small run's robot can read (names an object and a motion) and
    plan for from an empty hand."""
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for sentence, category, motion in instruction_sentences():
            try:
                plan_from(model, None, read_instruction(model, sentence).goal)
            except InputError:
                continue
            out.append((sentence, category, motion))
    assert out, "the small run reads and plans none of the 16 instructions"
    return out


@pytest.fixture(scope="module")
def world(small_run, model):
    env = make_world(small_run.config.seed, model.config)
    yield env
    env.close()


def test_the_instructions_are_every_object_and_motion():
    sentences = instruction_sentences()
    assert len(sentences) == len(CATEGORIES) * len(MOTIONS) == 16
    assert {(c, m) for _, c, m in sentences} == {(c, m) for c in CATEGORIES for m in MOTIONS}
    assert "boru wo hure" in [s for s, *_ in sentences]


def done(step: dict, target: tuple[str, str]) -> bool:
    """The world's verdict on one step: the asked motion on the asked category (a pick-up
    from the desk, not the idle one while holding)."""
    truth = (step["truth"]["object"], step["truth"]["motion"])
    return truth == target and (target[1] != "pick_up" or not step["was_holding"])


def test_instruct_plans_acts_and_is_judged_by_the_world(small_run, readable):
    sentence = readable[0][0]
    result = invoke("instruct", small_run.out, sentence, "--json", "--max-steps", "4")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 1, result.stdout
    out = json.loads(lines[0])
    understood = out["understood"]
    assert out["sentence"] == sentence
    assert understood["object"] in CATEGORIES and understood["motion"] in MOTIONS
    assert understood["unknown_words"] == []
    assert 1 <= len(out["steps"]) <= 4
    for step in out["steps"]:
        assert step["plan"] and step["motion"] in MOTIONS and step["truth"]["motion"] in MOTIONS
    target = (understood["object"], understood["motion"])
    assert out["reached"] == any(done(step, target) for step in out["steps"])
    if out["believed"]:  # it stopped because it recognised its step as the goal's
        assert out["steps"][-1]["recognised"] == [understood["object"], understood["motion"]]
    else:
        assert len(out["steps"]) == 4 or out["no_plan"]  # out of steps, or of plans
    # in words, a toy of another category in the hand: the plan and the deed of every step,
    # then the verdict
    other = next(t.id for t in group_toys("test") if t.category != understood["object"])
    text = invoke("instruct", small_run.out, sentence, "--max-steps", "1", "--holding", other)
    assert text.returncode == 0, text.stderr
    lines = text.stdout.splitlines()
    asked = f"{understood['motion']} the {understood['object']}".replace("_", " ")
    assert lines[0].startswith(f"understood: {asked} (words: ")
    assert lines[1].startswith(f"0. handed {other}; recognised: holding the ")
    assert lines[-1].startswith("goal reached: ")
    if len(lines) == 5:  # it had a plan from there
        assert lines[2].startswith("1. plan: ") and lines[3].startswith("   did: ")
    else:
        assert len(lines) == 4 and lines[2].startswith("stopped: no plan")


def test_instructions_it_cannot_read_are_one_line_errors(small_run, model):
    # a word that names the object concept and not the motion, and one that names no object
    # (which words do depends on what the small run heard)
    objects, motions = naming_words(model, "object"), naming_words(model, "motion")
    (object_words,) = np.nonzero(objects & ~motions)
    (other_words,) = np.nonzero(~objects)
    assert object_words.size and other_words.size
    thing = model.vocabulary.word(int(object_words[0]))
    unknown_verb = invoke("instruct", small_run.out, f"{thing} wo nagete")
    assert_one_line_error(unknown_verb, "names no motion the robot knows (unknown words: nagete)")
    other = model.vocabulary.word(int(other_words[0]))
    assert_one_line_error(invoke("instruct", small_run.out, other), "names no object")
    assert_one_line_error(invoke("instruct", small_run.out, "   "), "empty")


def test_each_word_is_read_as_its_verbs_form_that_names_the_motion_best(model, readable):
    motion = word_information(model, "motion")
    threshold = model.config.language.link_threshold
    names = (word_information(model, "object") >= threshold) | (motion >= threshold)
    words, tokenizer = model.vocabulary.words, model.config.language.tokenizer
    replaced = 0
    for sentence, _, _ in readable:
        instruction = read_instruction(model, sentence)
        said = [w for w in model.vocabulary.tokenize(sentence) if w not in instruction.unknown]
        assert len(said) == len(instruction.words)
        for word, read in zip(said, instruction.words, strict=True):
            forms = heard_forms(word, words, tokenizer)
            assert read in forms
            told = [motion[model.vocabulary.word_id(f)] for f in forms]
            if word in words and names[model.vocabulary.word_id(word)]:
                assert read == word  # a word that names what it says stays
            elif max(told) >= threshold:  # the best-named form of the verb
                assert motion[model.vocabulary.word_id(read)] == max(told)
            else:  # no form names the motion: the word itself, or the closest heard form
                assert read == forms[0]
            replaced += read != word
            assert (word in instruction.read_as) == (read != word)
    assert replaced  # the imperatives, never heard, are read as heard forms


def test_an_unread_instruction_names_its_most_telling_word(small_run, model):
    objects = naming_words(model, "object")
    (other_words,) = np.nonzero(~objects & (model.language_.bags_.sum(axis=0) > 0))
    other = model.vocabulary.word(int(other_words[0]))
    line = assert_one_line_error(invoke("instruct", small_run.out, other), "names no object")
    (link,) = model.word_links([other])
    assert f"{other!r}, tells {link.information['object']:.2f} of the object category" in line


def entropy(p: np.ndarray) -> np.ndarray:
    logs = np.log(np.where(p > 0, p, 1.0))
    return -(p * logs).sum(axis=-1)


def test_word_links_tell_each_words_ties(small_run, model):
    result = invoke("words", small_run.out, "--json")
    assert result.returncode == 0, result.stderr
    links = json.loads(result.stdout)
    bags = model.language_.bags_
    heard = bags.sum(axis=0)
    assert [link["word"] for link in links] == [
        model.vocabulary.word(int(i)) for i in np.argsort(-heard, kind="stable") if heard[i] > 0
    ]
    posteriors = model.learnt_posteriors()
    threshold = model.config.language.link_threshold
    bhmm = model.language_.bhmm
    for link in links:
        i = model.vocabulary.word_id(link["word"])
        assert link["heard"] == heard[i]
        for concept in model.config.concepts:
            # the information recomputed here: the word's hearings over the categories
            counts = bags[:, i] @ posteriors[concept]
            marginal = (bags.sum(axis=1) @ posteriors[concept]) / bags.sum()
            expected = max(0.0, 1.0 - entropy(counts / counts.sum()) / entropy(marginal))
            assert link["information"][concept] == pytest.approx(expected, abs=1e-9)
            assert (concept in link["names"]) == (expected >= threshold)
            shares = list(link["categories"][concept].values())
            assert sum(shares) == pytest.approx(1.0)
            # categories that share a name are summed, so no name holds less than its best
            assert max(shares) >= (counts / counts.sum()).max() - 1e-12
        assert ("object" in link["names"]) == bool(naming_words(model, "object")[i])
        emitted = bhmm.emission_counts_[:, i]
        assert link["state"] == int(emitted.argmax())
        linked = int(bhmm.state_concepts_[link["state"]])
        assert link["state_concept"] == (None if linked < 0 else bhmm.concepts[linked])
    text = invoke("words", small_run.out, links[0]["word"])
    assert text.returncode == 0, text.stderr
    lines = text.stdout.splitlines()
    assert len(lines) == 2 and lines[1].startswith(f"{links[0]['word']}: heard ")


def test_words_the_robot_does_not_know_are_a_one_line_error(small_run):
    assert_one_line_error(
        invoke("words", small_run.out, "xyzzy"), "does not know the word(s) xyzzy"
    )


def test_instruct_without_a_run_is_a_one_line_error(tmp_path):
    assert_one_line_error(invoke("instruct", tmp_path / "none", "boru wo hure"), "not a dir")


def test_a_toy_handed_over_must_be_on_the_desk(model, world):
    obs, info = world.reset(seed=0, options={"group": "test"})
    with pytest.raises(InputError, match="'ball_1' is not on the desk; the toys there: ball_"):
        hand_over(world, model, "ball_1", info["candidate_ids"])  # a toy of data1
    toy_id = info["candidate_ids"][0]
    obs, seen = hand_over(world, model, toy_id, info["candidate_ids"])
    assert obs["holding"] and 0 <= seen.object < len(CATEGORIES)


def test_follow_with_the_planner_and_the_baseline_from_an_empty_hand(model, readable, world):
    sentence, category, motion = readable[0]
    instruction = read_instruction(model, sentence)
    for planner in (True, False):
        obs, _ = world.reset(seed=0, options={"group": "test"})
        assert not obs["holding"]
        outcome, obs = follow(
            world, model, instruction, obs, (category, motion), planner=planner, max_steps=3
        )
        steps = [
            {"truth": s.truth, "was_holding": s.was_holding, "state": s.state}
            for s in outcome.steps
        ]
        assert outcome.reached == any(done(s, (category, motion)) for s in steps)
        assert all(bool(s.plan) == planner for s in outcome.steps)
        assert not outcome.steps[0].was_holding  # the hand was empty: a pick-up first
        assert outcome.steps[0].motion == "pick_up"


def test_the_evaluation_is_rates_over_its_trials_and_is_reported(
    small_run, model, readable, world, tmp_path
):
    sentences = readable[:1]
    got = to_json(evaluate_instructions(world, model, [0], max_steps=3, sentences=sentences))
    assert got["layouts"] == [0] and got["max_steps"] == 3
    n = len(sentences) * 2  # one layout, two starts
    for method in ("planner", "baseline"):
        scores = got[method]
        assert scores["n"] == n
        assert scores["success"] == pytest.approx(np.mean(list(scores["by_start"].values())))
        assert all(
            v * len(sentences) == round(v * len(sentences)) for v in scores["by_start"].values()
        )
        assert (scores["mean_steps"] is None) == (scores["success"] == 0)
    assert [r["sentence"] for r in got["sentences"]] == [s for s, *_ in sentences]
    results = copy.deepcopy(small_run.results) | {"instructions": got}
    validate_results(results)
    page = write_report(results, tmp_path).read_text()
    assert "§6 — following instructions by planning" in page
    for sentence, *_ in sentences:
        assert sentence in page
