"""Tests of the simulated partner: reward table, utterances and judge (paper §4.1, Figs. 6D, 7B)."""

from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cogarch.errors import ConfigError
from cogarch.sweep.plan import SweepPlan, load_grid
from cogarch.tabletop.experiment.protocol import ExperimentConfig
from cogarch.tabletop.names import CATEGORIES, CONCEPTS, MOTIONS, REWARD_SIGNS, reward_sign
from cogarch.tabletop.world.lexicon import (
    LANGUAGES,
    LEXICON,
    SLOTS,
    language,
    lexicon,
    template_sentences,
    toy_attributes,
)
from cogarch.tabletop.world.objects import CATALOGUE, PALETTE
from cogarch.tabletop.world.partner import Feedback, Partner, parse, reward_for, table2_sentences
from cogarch.tabletop.world.partner_config import DEFAULT_SPEECH, PartnerConfig

# Fresh held object (nothing done yet): the table of cogarch/tabletop/world/partner.py, written
# out anew.
FRESH = {
    ("stuffed_toy", "grasp"): 1,
    ("stuffed_toy", "shake"): -1,
    ("ball", "grasp"): 1,
    ("ball", "shake"): -1,
    ("maraca", "grasp"): -1,
    ("maraca", "shake"): 1,
    ("spray_can", "grasp"): -1,
    ("spray_can", "shake"): 1,
}
HISTORIES = [
    h for n in range(4) for h in itertools.product(("pick_up", "grasp", "shake"), repeat=n)
]


def expected_reward(category: str, motion: str, history: tuple[str, ...]) -> int:
    """Reward of a held object's step, from FRESH and rules (a) + (b) of world/partner.py."""
    if motion == "pick_up":
        return 0
    if motion == "clean_up":
        return int(any(FRESH[category, m] == 1 for m in history if m != "pick_up"))
    return 0 if motion in history else FRESH[category, motion]


Step = tuple[str, str, bool, tuple[str, ...]]


def random_robot(seed: int, n_steps: int) -> Iterator[Step]:
    """A robot acting at random under the desk protocol of paper §4.1 (Fig. 7A)."""
    rng = np.random.default_rng(seed)
    held: str | None = None
    done: list[str] = []
    for _ in range(n_steps):
        if held is None:
            category = str(rng.choice(CATEGORIES))
            yield category, "pick_up", False, ()
            held, done = category, []
            continue
        motion = str(rng.choice(MOTIONS))
        yield held, motion, True, tuple(done)
        if motion == "clean_up":
            held = None
        else:
            done.append(motion)


def spoken(
    seed: int, n_steps: int, config: PartnerConfig | None = None
) -> Iterator[tuple[Step, Feedback]]:
    """The partner's feedback to a random robot, for a toy of the step's category (its
    attributes in the partner's language)."""
    partner = Partner(random_state=seed, config=config)
    toys = {c: [t for t in CATALOGUE if t.category == c] for c in CATEGORIES}
    rng = np.random.default_rng(seed + 1)
    held = toys["ball"][0]
    for step in random_robot(seed, n_steps):
        category, _, holding, _ = step
        if not holding:
            held = toys[category][int(rng.integers(len(toys[category])))]
        yield step, partner.react(*step, toy_attributes(held, partner.lexicon))


CLEAN = PartnerConfig(word_error_rate=0.0)
"""The partner heard without recognition errors: what the robot hears is what was said."""


# --- reward table -----------------------------------------------------------------------


@pytest.mark.parametrize("category", CATEGORIES)
@pytest.mark.parametrize("motion", MOTIONS)
def test_reward_table_every_state(category: str, motion: str) -> None:
    for history in HISTORIES:
        got = reward_for(category, motion, True, history)
        assert got == expected_reward(category, motion, history), history
        assert Partner(0).react(category, motion, True, history).reward == got
    if motion == "pick_up":
        assert reward_for(category, motion, False, ()) == 0
    else:
        with pytest.raises(ValueError, match=motion):
            reward_for(category, motion, False, ())


def test_best_cycle_is_pick_up_right_motion_clean_up() -> None:
    for category in CATEGORIES:
        right = next(m for (c, m), r in FRESH.items() if c == category and r == 1)
        cycle = [("pick_up", False, ()), (right, True, ()), ("clean_up", True, (right,))]
        assert [reward_for(category, m, h, d) for m, h, d in cycle] == [0, 1, 1]
        assert reward_for(category, right, True, (right,)) == 0


@pytest.mark.parametrize(
    ("args", "bad"),
    [
        (("teddy", "grasp", True, ()), "teddy"),
        (("ball", "squeeze", True, ()), "squeeze"),
        (("ball", "grasp", True, ("throw",)), "throw"),
        (("ball", "shake", False, ()), "shake"),
        (("ball", "grasp", True, ("clean_up",)), "clean_up"),
        (("ball", "pick_up", False, ("grasp",)), "grasp"),
    ],
)
def test_bad_input_names_the_problem(args: Step, bad: str) -> None:
    with pytest.raises(ValueError, match=bad):
        reward_for(*args)
    with pytest.raises(ValueError, match=bad):
        Partner(0).react(*args)


def test_max_utterances_must_be_positive() -> None:
    with pytest.raises(ConfigError, match="max_utterances: must be >= 1"):
        PartnerConfig(max_utterances=0)


def test_attributes_must_be_true_of_the_category() -> None:
    partner = Partner(0)
    with pytest.raises(ValueError, match="'akai' is not true of any stuffed_toy"):
        partner.react("stuffed_toy", "grasp", True, (), ("yawarakai", "akai"))
    with pytest.raises(ValueError, match="at least its category"):
        partner.react("ball", "grasp", True, (), ())


# --- utterances -------------------------------------------------------------------------


ALLOWED = {
    "positive": {(c, m) for (c, m), r in FRESH.items() if r == 1}
    | {(c, "clean_up") for c in CATEGORIES},
    "negative": {(c, m) for (c, m), r in FRESH.items() if r == -1},
}
"""Reward sign → the (object, motion) pairs an evaluation of that sign may be about."""


@pytest.mark.parametrize("language", LANGUAGES)
@pytest.mark.parametrize("seed", range(3))
def test_spoken_sentences_are_grammatical_and_true(seed: int, language: str) -> None:
    words = lexicon(language)
    for (category, motion, holding, done), feedback in spoken(
        seed, 500, PartnerConfig(language=language)
    ):
        assert feedback.reward == reward_for(category, motion, holding, done)
        if holding and motion == "pick_up":
            assert feedback.spoken == feedback.heard == ()
            continue
        assert len(feedback.spoken) <= 2 and len(feedback.heard) == len(feedback.spoken)
        truth = {"object": category, "motion": motion, "reward": reward_sign(feedback.reward)}
        for sentence in feedback.spoken:
            p = parse(sentence, words)
            assert p.rule in words.templates and not p.disagreeing, sentence
            for concept in CONCEPTS:
                assert p.said[concept] <= {truth[concept]}, sentence


def test_attributes_are_those_of_the_toy() -> None:
    """Every attribute the partner says is true of the toy it speaks of (its colour, size)."""
    partner = Partner(0, CLEAN)
    attributes = set(SLOTS["ATTR"])
    for toy in CATALOGUE:
        true = set(toy_attributes(toy))
        said = set()
        for _ in range(60):
            feedback = partner.react(toy.category, "pick_up", False, (), toy_attributes(toy))
            for sentence in feedback.spoken:
                said |= {a for a in attributes if f" {a} " in f" {sentence} "}
        assert said and said <= true, (toy.id, said - true)


def test_every_toy_has_its_colour_and_its_size_within_the_category() -> None:
    for category in CATEGORIES:
        toys = [t for t in CATALOGUE if t.category == category]
        median = sorted(t.size for t in toys)[len(toys) // 2 - 1 : len(toys) // 2 + 1]
        for toy in toys:
            attributes = toy_attributes(toy)
            assert attributes[:2] == LEXICON.attributes[category]
            assert LEXICON.colours[toy.colour] in attributes, toy.id
            large, small = (LEXICON.sizes[k] in attributes for k in ("large", "small"))
            assert large == (toy.size > sum(median) / 2), toy.id
            assert small == (toy.size < sum(median) / 2), toy.id


def test_never_a_ruled_out_combination() -> None:
    """No evaluation the reward table rules out is said, nor heard through a misrecognition;
    a partner who keeps to the words and patterns of Table 2 says exactly the 16 Table 2
    sentences that the table allows."""
    table2 = {s for s, *_ in table2_sentences()}
    feasible = {
        s for s, c, m, sign in table2_sentences() if sign == "zero" or (c, m) in ALLOWED[sign]
    }
    assert len(feasible) == 16
    table2_patterns = {
        "desk_pick_up": {"imperative": 1.0},
        **{k: {"evaluation": 1.0} for k in ("right", "wrong", "earned_clean_up")},
    }
    plain = PartnerConfig(
        synonym_probability=0.0,
        attribute_probability=0.0,
        word_error_rate=0.0,
        speech={**DEFAULT_SPEECH, **table2_patterns},
    )
    for config, everything in ((PartnerConfig(), False), (plain, True)):
        said, heard = set(), set()
        for _, feedback in spoken(7, 2000, config):
            for sentence in feedback.spoken:
                p = parse(sentence)
                if p.reward in ALLOWED and p.object is not None and p.motion is not None:
                    assert (p.object, p.motion) in ALLOWED[p.reward], sentence
            said |= set(feedback.spoken) & table2
            heard |= set(feedback.utterances) & table2
        assert said <= feasible and heard <= feasible  # the other 8 are novel at test time
        assert said == feasible if everything else len(said) >= 4


@pytest.mark.parametrize("language", LANGUAGES)
def test_every_table2_word_is_heard_in_training(language: str) -> None:
    """500 steps, a training run's length: every word of Table 2 reaches the robot."""
    config = PartnerConfig(language=language)
    heard = {w for _, f in spoken(0, 500, config) for s in f.utterances for w in s.split()}
    table2_words = {w for s, *_ in table2_sentences(lexicon(language)) for w in s.split()}
    assert len(table2_words) == 16
    assert table2_words <= heard


def test_object_and_motion_are_mentioned_most_of_the_time() -> None:
    steps = [f.spoken for _, f in spoken(1, 1000) if f.spoken]
    with_object = sum(any(parse(s).object for s in u) for u in steps)
    with_motion = sum(any(parse(s).motion for s in u) for u in steps)
    with_sore = sum(any(s.startswith("sore ") for s in u) for u in steps)
    assert with_object > 0.6 * len(steps)
    assert with_motion > 0.6 * len(steps)
    assert with_sore > 0.05 * len(steps)


def test_synonyms_are_mixed() -> None:
    """Both nouns of every category and both verbs of every motion are said; the word of
    Table 2 in about 1 − synonym_probability of the slots."""
    words = Counter(w for _, f in spoken(2, 3000, CLEAN) for s in f.spoken for w in s.split())
    for nouns in LEXICON.objects.values():
        assert all(words[n.split()[-1]] > 0 for n in nouns), nouns
    for motion, verbs in LEXICON.verbs.items():
        for form in verbs[0]:
            counts = [words[v[form]] for v in verbs]
            assert all(counts), (motion, form)
    for heads in LEXICON.evaluations.values():
        first, *others = heads
        share = words[first] / (words[first] + sum(words[h] for h in others))
        assert share == pytest.approx(1 - PartnerConfig().synonym_probability, abs=0.06)


@pytest.mark.parametrize("probability", [0.0, 0.3])
def test_silence_probability(probability: float) -> None:
    config = PartnerConfig(silence_probability=probability)
    steps = [(s, f) for s, f in spoken(4, 2000, config) if not (s[2] and s[1] == "pick_up")]
    silent = np.mean([not f.spoken for _, f in steps])
    assert silent == pytest.approx(probability, abs=0.03)


def test_same_seed_same_utterances() -> None:
    def run(state: int | np.random.Generator) -> list[tuple[str, ...]]:
        partner = Partner(random_state=state)
        return [partner.react(*step).utterances for step in random_robot(3, 200)]

    assert run(5) == run(5) == run(np.random.default_rng(5))
    assert run(5) != run(6)


def test_max_utterances_is_respected() -> None:
    partner = Partner(random_state=0, config=PartnerConfig(max_utterances=1))
    assert all(len(partner.react(*s).spoken) <= 1 for s in random_robot(0, 200))


def test_speech_weights_choose_the_templates() -> None:
    """Only the templates of positive weight are said: here only "sore ha ..." after a right
    motion, so a right grasp is evaluated without naming the object or the motion."""
    only_sore = {k: dict.fromkeys(v, 0.0) for k, v in DEFAULT_SPEECH.items()}
    only_sore["right"]["sore_evaluation"] = 1.0
    config = PartnerConfig(speech=only_sore, silence_probability=0.0, word_error_rate=0.0)
    partner = Partner(0, config)
    for _ in range(50):
        (sentence,) = partner.react("ball", "grasp", True, ()).spoken
        assert sentence.startswith("sore ha ") and parse(sentence).reward == "positive"
        assert partner.react("ball", "pick_up", False, ()).spoken == ()


# --- configuration ----------------------------------------------------------------------


def test_partner_config_loads_overrides(tmp_path: Path) -> None:
    path = tmp_path / "partner.toml"
    path.write_text("word_error_rate = 0\n[speech.right]\nevaluation = 9\n")
    config = PartnerConfig.load(path, PartnerConfig())
    assert config.word_error_rate == 0.0 and config.speech["right"]["evaluation"] == 9.0
    assert config.speech["right"]["sore_evaluation"] == DEFAULT_SPEECH["right"]["sore_evaluation"]
    assert config.speech["wrong"] == DEFAULT_SPEECH["wrong"]
    assert PartnerConfig.from_dict(config.to_dict()) == config


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"word_error_rate": 1.5}, "word_error_rate: must be <= 1.0"),
        ({"silence_probability": -0.1}, "silence_probability: must be >= 0.0"),
        ({"speech": {"idle": {"report": 1.0}}}, "speech.idle: unknown kind of step"),
        ({"speech": {"repeat": {"evaluation": 1.0}}}, "speech.repeat.evaluation: not a template"),
        ({"speech": {"right": {"report": -1.0}}}, "speech.right.report: must be >= 0"),
        ({"substitution_share": 0, "deletion_share": 0, "insertion_share": 0}, "all 0"),
        ({"bogus": 1}, "bogus: unknown key"),
    ],
)
def test_partner_config_checks(data: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        PartnerConfig.from_dict(data)


def test_experiment_config_holds_the_partner() -> None:
    config = ExperimentConfig.from_dict({"partner": {"word_error_rate": 0.0}})
    assert config.partner == CLEAN
    assert ExperimentConfig.from_dict(config.to_dict()) == config
    with pytest.raises(ConfigError, match=r"^partner\.confusion_size: must be >= 1"):
        ExperimentConfig.from_dict({"partner": {"confusion_size": 0}})


# --- grammar and judge ------------------------------------------------------------------


@pytest.mark.parametrize("name", LANGUAGES)
def test_language_uses_exactly_the_lexicon(name: str) -> None:
    words = lexicon(name)
    used = {w for s in language(words) for w in s.split()}
    assert used == set(words.words)
    spoken = {w for t in words.templates for s in template_sentences(t, words) for w in s.split()}
    assert spoken == used  # the judge's patterns add no word the partner never says


@pytest.mark.parametrize("name", LANGUAGES)
def test_two_words_for_every_category_motion_and_reward(name: str) -> None:
    words = lexicon(name)
    assert all(len(nouns) >= 2 for nouns in words.objects.values())
    for verbs in words.verbs.values():
        assert len(verbs) >= 2 and len({tuple(v) for v in verbs}) == 1  # the same forms
    assert all(len(heads) >= 2 for heads in words.evaluations.values())


@pytest.mark.parametrize(
    ("name", "first", "last"),
    [
        ("ja", "nuigurumi wo tsukame", "supure kan wo huru no ha dame desu"),
        ("en", "pick up the stuffed toy", "it's bad to shake the spray can"),
    ],
)
def test_table2_sentences_parse_to_their_truth(name: str, first: str, last: str) -> None:
    words = lexicon(name)
    rows = table2_sentences(words)
    assert len(rows) == 24
    assert [c for _, c, _, _ in rows] == [c for c in CATEGORIES for _ in range(6)]
    assert [(m, r) for _, _, m, r in rows[:6]] == [
        ("pick_up", "zero"),
        ("clean_up", "positive"),
        ("grasp", "positive"),
        ("grasp", "negative"),
        ("shake", "positive"),
        ("shake", "negative"),
    ]
    assert rows[0][0] == first
    assert rows[-1][0] == last
    for sentence, category, motion, sign in rows:
        p = parse(sentence, words)
        assert (p.grammatical, p.object, p.motion, p.reward) == (True, category, motion, sign)


@pytest.mark.parametrize(
    ("sentence", "expected"),
    [
        ("Nuigurumi  wo TSUKAME", (True, "stuffed_toy", "pick_up", "zero")),
        ("kuma wo tore", (True, "stuffed_toy", "pick_up", "zero")),
        ("sore ha ii ne", (True, None, None, "positive")),
        ("sore ha yokunai desu", (True, None, None, "negative")),
        ("dame da yo", (True, None, None, "negative")),
        ("yawarakai boru da ne", (True, "ball", None, None)),
        ("midori no tama desu", (True, "ball", None, None)),
        ("kore ha ookii sheka da yo", (True, "maraca", None, None)),
        ("katai nuigurumi da ne", (True, "stuffed_toy", None, None)),
        ("huru no ha ii ne", (True, None, "shake", "positive")),
        ("supure ha yusuru no ga yoi ne", (True, "spray_can", "shake", "positive")),
        ("supure kan wo mata hutta yo", (True, "spray_can", "shake", None)),
        ("shimatta yo ne", (True, None, "clean_up", None)),
        ("", (False, None, None, None)),
        ("supure wo nigiru no ha ii ne", (True, "spray_can", "grasp", "positive")),
        ("kan wo nigiru", (False, None, "grasp", None)),
        ("boru nigiru ii", (False, "ball", "grasp", "positive")),
        ("boru marakasu wo huru no ha dame desu", (False, None, "shake", "negative")),
        ("nuigurumi wo tsukamu", (False, "stuffed_toy", None, None)),
    ],
)
def test_parse_examples(sentence: str, expected: tuple[object, ...]) -> None:
    p = parse(sentence)
    assert (p.grammatical, p.object, p.motion, p.reward) == expected


def test_parse_names_every_value_said() -> None:
    p = parse("boru marakasu wo huru no ha dame desu")
    assert p.said["object"] == {"ball", "maraca"} and p.object is None
    p = parse("nigiru no ha ii ne huru no ha dame desu")
    assert p.said["motion"] == {"grasp", "shake"} and p.said["reward"] == {"positive", "negative"}


@pytest.mark.parametrize(
    ("sentence", "disagreeing"),
    [
        ("katai nuigurumi da ne", ("katai",)),  # no stuffed toy is hard
        ("akai nuigurumi wo nigiru no ha ii ne", ("akai",)),  # nor red
        ("akai boru wo nigiru no ha ii ne", ()),  # a ball is red
        ("ookii kuma da yo", ()),  # sizes are within the category
        ("kore ha murasaki no sheka desu", ()),
        ("kore ha murasaki no tama desu", ("murasaki no",)),
        ("akai", ()),  # an attribute that qualifies no noun
    ],
)
def test_attributes_must_agree_with_their_noun(sentence: str, disagreeing: tuple) -> None:
    assert parse(sentence).disagreeing == disagreeing


@given(st.lists(st.sampled_from([*LEXICON.words, "xyz", "katazakeru"]), max_size=8))
def test_parse_is_total_and_canonical(words: list[str]) -> None:
    p = parse(" ".join(words))
    assert p.said["object"] <= set(CATEGORIES)
    assert p.said["motion"] <= set(MOTIONS)
    assert p.said["reward"] <= set(REWARD_SIGNS)
    assert p.grammatical == (" ".join(words) in language())


@pytest.mark.parametrize("name", LANGUAGES)
def test_lexicon_uses_canonical_names(name: str) -> None:
    words = lexicon(name)
    assert tuple(words.objects) == CATEGORIES
    assert tuple(words.verbs) == MOTIONS
    assert set(words.evaluations) | set(words.implied_rewards.values()) == set(REWARD_SIGNS)
    assert set(words.attributes) == set(CATEGORIES)
    assert set(words.colours) == set(PALETTE)


def test_judge_accepts_an_attribute_before_an_object_but_not_after() -> None:
    """A noun phrase may carry an attribute; word order still counts."""
    good = parse("karui marakasu wo huru no ha ii desu ne")
    assert good.grammatical and (good.object, good.motion, good.reward) == (
        "maraca",
        "shake",
        "positive",
    )
    assert not parse("marakasu karui wo huru no ha ii desu ne").grammatical
    assert not parse("karui wo huru no ha ii desu ne").grammatical


def test_the_robustness_grid_halves_the_sentences_naming_the_object():
    grid = Path(__file__).resolve().parent.parent / "examples" / "robustness_grid.toml"
    plan = SweepPlan.make("tabletop", (0,), load_grid(grid))
    nouns = {w for names in LEXICON.objects.values() for n in names for w in n.split()}

    def naming_per_step(config: PartnerConfig) -> float:
        said = [f.spoken for _, f in spoken(11, 3000, config)]
        return sum(bool(set(u.split()) & nouns) for step in said for u in step) / len(said)

    default = naming_per_step(ExperimentConfig().partner)
    fewer = naming_per_step(ExperimentConfig.from_dict(plan.config("fewer_nouns", 0)).partner)
    assert default > 0.6
    assert 0.45 <= fewer / default <= 0.57, (default, fewer)
    assert ExperimentConfig.from_dict(plan.config("wer30", 0)).partner.word_error_rate == 0.3
