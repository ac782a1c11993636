"""Tests of the simulated partner: reward table, utterances and judge (paper §4.1, Figs. 6D, 7B)."""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cogarch.names import CATEGORIES, MOTIONS, REWARD_SIGNS, reward_sign
from cogarch.world.lexicon import LEXICON, TEMPLATES, expansions, language
from cogarch.world.partner import Partner, parse, reward_for, table2_sentences

# Fresh held object (nothing done yet): the table of cogarch/world/partner.py, written out anew.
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


def spoken(seed: int, n_steps: int) -> Iterator[tuple[Step, int, tuple[str, ...]]]:
    partner = Partner(random_state=seed)
    for step in random_robot(seed, n_steps):
        feedback = partner.react(*step)
        yield step, feedback.reward, feedback.utterances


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
    with pytest.raises(ValueError, match="max_utterances"):
        Partner(max_utterances=0)


# --- utterances -------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(3))
def test_utterances_are_grammatical_and_true(seed: int) -> None:
    for (category, motion, holding, done), reward, utterances in spoken(seed, 500):
        assert reward == reward_for(category, motion, holding, done)
        if holding and motion == "pick_up":
            assert utterances == ()
            continue
        assert 1 <= len(utterances) <= 2
        truth = {"object": category, "motion": motion, "reward": reward_sign(reward)}
        for sentence in utterances:
            p = parse(sentence)
            assert p.grammatical, sentence
            for concept, value in (("object", p.object), ("motion", p.motion)):
                assert value in (None, truth[concept]), sentence
            assert p.reward in (None, truth["reward"]), sentence


def test_never_a_ruled_out_combination() -> None:
    right = {c: m for (c, m), r in FRESH.items() if r == 1}
    wrong = {c: m for (c, m), r in FRESH.items() if r == -1}
    allowed = {
        "positive": {(c, m) for c in CATEGORIES for m in (right[c], "clean_up")},
        "negative": {(c, wrong[c]) for c in CATEGORIES},
    }
    table2 = {s for s, *_ in table2_sentences()}
    said_table2 = set()
    for _, _, utterances in spoken(7, 2000):
        for sentence in utterances:
            p = parse(sentence)
            if p.reward in allowed and p.motion is not None and p.object is not None:
                assert (p.object, p.motion) in allowed[p.reward], sentence
            if sentence in table2:
                said_table2.add(sentence)
    feasible = {
        s for s, c, m, sign in table2_sentences() if sign == "zero" or (c, m) in allowed[sign]
    }
    assert len(feasible) == 16
    assert said_table2 == feasible  # the other 8 Table-2 sentences are novel at test time


def test_every_table2_word_is_heard_in_training() -> None:
    heard = {w for _, _, u in spoken(0, 500) for s in u for w in s.split()}
    table2_words = {w for s, *_ in table2_sentences() for w in s.split()}
    assert len(table2_words) == 16
    assert table2_words <= heard


def test_object_and_motion_are_mentioned_most_of_the_time() -> None:
    steps = [u for _, _, u in spoken(1, 1000) if u]
    with_object = sum(any(parse(s).object for s in u) for u in steps)
    with_motion = sum(any(parse(s).motion for s in u) for u in steps)
    with_sore = sum(any(s.startswith("sore ") for s in u) for u in steps)
    assert with_object > 0.6 * len(steps)
    assert with_motion > 0.6 * len(steps)
    assert with_sore > 0.05 * len(steps)


def test_same_seed_same_utterances() -> None:
    def run(state: int | np.random.Generator) -> list[tuple[str, ...]]:
        partner = Partner(random_state=state)
        return [partner.react(*step).utterances for step in random_robot(3, 200)]

    assert run(5) == run(5) == run(np.random.default_rng(5))
    assert run(5) != run(6)


def test_max_utterances_is_respected() -> None:
    partner = Partner(random_state=0, max_utterances=1)
    assert all(len(partner.react(*s).utterances) <= 1 for s in random_robot(0, 200))


# --- grammar and judge ------------------------------------------------------------------


def test_every_expansion_parses_to_its_step() -> None:
    for template, step in itertools.product(
        TEMPLATES, itertools.product(CATEGORIES, MOTIONS, REWARD_SIGNS)
    ):
        for sentence in expansions(template, *step):
            p = parse(sentence)
            assert p.grammatical
            assert (p.object, p.motion, p.reward) in itertools.product(
                *((None, value) for value in step)
            ), sentence


def test_language_uses_exactly_the_lexicon() -> None:
    used = {w for s in language() for w in s.split()}
    assert used == set(LEXICON.words)


def test_table2_sentences_parse_to_their_truth() -> None:
    rows = table2_sentences()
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
    assert rows[0][0] == "nuigurumi wo tsukame"
    assert rows[-1][0] == "supure kan wo huru no ha dame desu"
    for sentence, category, motion, sign in rows:
        p = parse(sentence)
        assert (p.grammatical, p.object, p.motion, p.reward) == (True, category, motion, sign)


@pytest.mark.parametrize(
    ("sentence", "expected"),
    [
        ("Nuigurumi  wo TSUKAME", (True, "stuffed_toy", "pick_up", "zero")),
        ("sore ha ii ne", (True, None, None, "positive")),
        ("dame da yo", (True, None, None, "negative")),
        ("yawarakai boru da ne", (True, "ball", None, None)),
        ("katai nuigurumi da ne", (True, "stuffed_toy", None, None)),
        ("huru no ha ii ne", (True, None, "shake", "positive")),
        ("supure kan wo mata hutta yo", (True, "spray_can", "shake", None)),
        ("", (False, None, None, None)),
        ("supure wo nigiru no ha ii ne", (False, None, "grasp", "positive")),
        ("kan wo nigiru", (False, None, "grasp", None)),
        ("boru nigiru ii", (False, "ball", "grasp", "positive")),
        ("boru marakasu wo huru no ha dame desu", (False, None, "shake", "negative")),
        ("nuigurumi wo tsukamu", (False, "stuffed_toy", None, None)),
    ],
)
def test_parse_examples(sentence: str, expected: tuple[object, ...]) -> None:
    p = parse(sentence)
    assert (p.grammatical, p.object, p.motion, p.reward) == expected


@given(st.lists(st.sampled_from([*LEXICON.words, "xyz", "katazakeru"]), max_size=8))
def test_parse_is_total_and_canonical(words: list[str]) -> None:
    p = parse(" ".join(words))
    assert p.object in (None, *CATEGORIES)
    assert p.motion in (None, *MOTIONS)
    assert p.reward in (None, *REWARD_SIGNS)
    assert p.grammatical == (" ".join(words) in language())


def test_lexicon_uses_canonical_names() -> None:
    assert tuple(LEXICON.objects) == CATEGORIES
    assert tuple(LEXICON.verbs) == MOTIONS
    assert set(LEXICON.evaluations) | set(LEXICON.implied_rewards.values()) == set(REWARD_SIGNS)
    assert set(LEXICON.attributes) == set(CATEGORIES)


def test_judge_accepts_an_attribute_before_an_object_but_not_after() -> None:
    """The judge's noun phrase may carry an attribute (JUDGE_SLOTS); word order still counts."""
    good = parse("karui marakasu wo huru no ha ii desu ne")
    assert good.grammatical and (good.object, good.motion, good.reward) == (
        "maraca",
        "shake",
        "positive",
    )
    assert not parse("marakasu karui wo huru no ha ii desu ne").grammatical
    assert not parse("karui wo huru no ha ii desu ne").grammatical
