"""A partner who speaks English: the tokenizer, the lexicon, and a short run end to end.

The run (2 episodes × 12 steps, few sweeps, one instruction layout) is the small configuration
of tests/experiment_fixtures.py with ``partner.language = "en"``: the robot must read, be
judged and be instructed in English throughout.
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
from importlib import resources
from pathlib import Path

import pytest

from cogarch.agent import IntegratedModel
from cogarch.errors import ConfigError
from cogarch.language.tokenize import get_tokenizer
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.protocol import Experiment, ExperimentConfig
from cogarch.tabletop.language.forms import known_form
from cogarch.tabletop.teach.config import TeachConfig
from cogarch.tabletop.world.lexicon import _read as read_lexicon
from cogarch.tabletop.world.lexicon import (
    instruction_sentences,
    lexicon,
    parse,
    table2_sentences,
)
from cogarch.tabletop.world.partner_config import PartnerConfig
from cogarch.tabletop.world.recognizer import confusions, vocabulary
from experiment_fixtures import SMALL
from test_cli import assert_one_line_error, invoke

ENGLISH = lexicon("en")
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "english_partner.toml"


# --- tokenizer and verb forms ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("No, that's BAD!", "no that's bad"),
        ("It’s good to grasp the ball.", "it's good to grasp the ball"),
        ("thats a gray teddy", "that's a grey teddy"),  # known spellings, given the vocabulary
        ("Pick up the spray-can", "pick up the spray-can"),  # an unknown word stays as typed
    ],
)
def test_the_english_tokenizer_reads_typed_text(text: str, words: str) -> None:
    assert get_tokenizer("english")(text, ENGLISH.words) == words.split()


def test_without_a_vocabulary_words_are_kept_as_typed() -> None:
    assert get_tokenizer("english")("thats gray") == ["thats", "gray"]


@pytest.mark.parametrize(
    ("word", "form"),
    [
        ("shakes", "shake"),
        ("grasps", "grasp"),
        ("squeezes", "squeeze"),
        ("cleans", "clean"),
        ("waving", "waving"),
        ("puts", "put"),
        ("please", None),
        ("grabbing", None),
    ],
)
def test_an_unheard_english_verb_form_is_read_as_a_heard_one(word: str, form: str | None):
    assert known_form(word, ENGLISH.words, "english") == form


# --- lexicon, partner, configuration ---------------------------------------------------------


def test_table2_and_the_instructions_are_english() -> None:
    sentences = [s for s, *_ in table2_sentences(ENGLISH)]
    assert sentences[:6] == [
        "pick up the stuffed toy",
        "it's good to clean up the stuffed toy",
        "it's good to grasp the stuffed toy",
        "it's bad to grasp the stuffed toy",
        "it's good to shake the stuffed toy",
        "it's bad to shake the stuffed toy",
    ]
    assert all(parse(s, ENGLISH).grammatical for s in sentences)
    instructions = {s for s, *_ in instruction_sentences(ENGLISH)}
    assert {"shake the ball", "please grasp the stuffed toy"} <= instructions


def test_the_article_is_written_before_a_vowel() -> None:
    assert parse("this is an orange ball", ENGLISH).rule == "naming"
    assert not parse("this is a orange ball", ENGLISH).grammatical
    assert not parse("this is an red ball", ENGLISH).grammatical


def test_english_meanings_are_read_from_the_words() -> None:
    p = parse("no that's bad", ENGLISH)
    assert (p.object, p.motion, p.reward) == (None, None, "negative")
    p = parse("pick up the soft teddy", ENGLISH)
    assert (p.object, p.motion, p.reward) == ("stuffed_toy", "pick_up", "zero")
    p = parse("you cleaned it up", ENGLISH)
    assert p.motion == "clean_up" and p.rule == "short_report"
    assert parse("the hard ball is good", ENGLISH).disagreeing == ("hard",)


def test_the_recogniser_mishears_english_words_as_near_english_ones() -> None:
    near, p = confusions("grasp", 3, ENGLISH)
    assert "grass" in near and set(near) <= set(vocabulary(ENGLISH))
    assert abs(p.sum() - 1) < 1e-9
    japanese = {w for nouns in lexicon("ja").objects.values() for n in nouns for w in n.split()}
    assert not set(vocabulary(ENGLISH)) & japanese


def test_the_robot_reads_its_partners_language() -> None:
    english = ExperimentConfig(partner=PartnerConfig(language="en"))
    assert english.agent.language.tokenizer == "english"
    assert ExperimentConfig().agent.language.tokenizer == "japanese"
    loaded = ExperimentConfig.from_dict({"partner": PartnerConfig.load(EXAMPLE).to_dict()})
    assert loaded.agent.language.tokenizer == "english"
    assert TeachConfig(language="en").agent.language.tokenizer == "english"
    own = dataclasses.replace(AGENT, language=dataclasses.replace(AGENT.language, tokenizer="x"))
    assert ExperimentConfig(agent=own, partner=english.partner).agent == own  # yours is kept


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda d: d["templates"].pop("naming"), r"\[templates\]: expected the templates"),
        (lambda d: d["forms"].update(V_PAST="preterite"), "nothing fills the slots V_PAST"),
        (lambda d: d["templates"].update(naming="this is a {THING}"), r"unknown slot \{THING\}"),
        (lambda d: d["templates"].update(naming="this be a {OBJ}"), "words of no table: be"),
        (lambda d: d["objects"].pop("ball"), r"\[objects\]: expected the keys"),
    ],
)
def test_a_malformed_lexicon_file_is_a_config_error_naming_the_problem(change, match) -> None:
    text = resources.files("cogarch.tabletop.world").joinpath("lexicons", "en.toml").read_text()
    data = tomllib.loads(text)
    change(data)
    with pytest.raises(ConfigError, match=match):
        read_lexicon("en", data)


def test_an_unknown_language_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="unknown language 'fr'"):
        PartnerConfig(language="fr")
    with pytest.raises(ConfigError, match="unknown language 'fr'"):
        TeachConfig.from_dict({"language": "fr"})


# --- a short run, end to end -----------------------------------------------------------------


@pytest.fixture(scope="module")
def english_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("english") / "run"
    config = dataclasses.replace(SMALL, partner=PartnerConfig(language="en"), instruction_layouts=1)
    results = Experiment(out, config).run()
    return out, results


def test_an_english_run_is_english_throughout(english_run: tuple[Path, dict]) -> None:
    out, results = english_run
    assert results["config"]["agent"]["language"]["tokenizer"] == "english"
    model = IntegratedModel.load(out / "model")
    assert tuple(model.vocabulary.words) == vocabulary(ENGLISH)
    understood = results["understanding"]["model1"]
    assert [s["sentence"] for s in understood["sentences"]] == [
        s for s, *_ in table2_sentences(ENGLISH)
    ]
    assert understood["heard"]["n"] + understood["unheard"]["n"] == 24
    generation = results["generation"]
    for example in generation["examples"]:
        p = parse(example["sentence"], ENGLISH)
        assert example["grammatical"] == p.grammatical
        assert set(example["sentence"].split()) <= set(vocabulary(ENGLISH))
    instructions = results["instructions"]["sentences"]
    assert [r["sentence"] for r in instructions] == [s for s, *_ in instruction_sentences(ENGLISH)]
    report = (out / "report.html").read_text(encoding="utf-8")
    assert "judged by the English grammar of docs/grammar.md" in report


def test_english_sentences_are_understood_and_described_from_the_cli(english_run) -> None:
    out, _ = english_run
    result = invoke("understand", out, "It's GOOD to shake the maraca!")
    assert result.returncode == 0, result.stderr
    understood = json.loads(result.stdout)
    assert understood["unknown_words"] == []
    described = invoke("describe", out, "--object", "ball_1", "--motion", "grasp")
    assert described.returncode == 0, described.stderr
    assert set(described.stdout.split()) <= set(vocabulary(ENGLISH))
    instructed = invoke("instruct", out, "Please shake the ball!", "--json", "--max-steps", "1")
    if instructed.returncode == 0:  # the small run's robot may not read it; then it says why
        understood = json.loads(instructed.stdout)["understood"]
        assert understood["unknown_words"] == ["please"], understood
        assert understood["words"] == ["shake", "the", "ball"]
    else:
        assert "(unknown words: please)" in assert_one_line_error(instructed)
