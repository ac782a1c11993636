"""Tests of planning toward a goal (paper §6): the Viterbi recursion on hand-built transition
models, the hand's rules, the plans of a learnt model, reading instructions, and verb forms.

The learnt model is a small one on the planted episodes of ``tests/test_agent.py`` (the desk
protocol with the simulated partner), learnt on a few episodes.
"""

from __future__ import annotations

import importlib
import itertools
from types import SimpleNamespace

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.errors import InputError
from cogarch.experience import Episode
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.evaluate import concept_names
from cogarch.tabletop.language.forms import heard_forms, known_form
from cogarch.tabletop.language.inflection import dictionary_forms
from cogarch.tabletop.names import CATEGORIES, MOTIONS
from cogarch.tabletop.planning.instruct import read_instruction
from cogarch.tabletop.planning.plan import (
    ConceptMeanings,
    Goal,
    concept_meanings,
    hand_moves,
    plan,
    plan_from,
    planned_action,
    recognise,
    viterbi,
)
from cogarch.tabletop.world.partner import LEXICON
from cogarch.temporal import Transitions
from test_agent import CONFIG, candidates, make_episode

# A trap: from the start S the most probable move is to T, from which the goal G is almost
# never reached; the detour D is less probable but leads to G.
S, T, D, G = range(4)
TRAP = np.array(
    [
        [0.0, 0.6, 0.4, 0.0],  # S
        [0.0, 0.99, 0.0, 0.01],  # T
        [0.0, 0.0, 0.1, 0.9],  # D
        [0.0, 0.0, 0.0, 1.0],  # G
    ]
)


def log(p: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return np.log(p)


def test_viterbi_takes_the_detour_where_the_greedy_move_fails():
    start = log(np.eye(4)[S])
    greedy = int(np.argmax(TRAP[S]))
    assert greedy == T
    # greedy, then greedy again: the trap keeps the robot from the goal for ever
    state = S
    for _ in range(6):
        state = int(np.argmax(TRAP[state]))
    assert state != G
    path, score = viterbi(start, log(TRAP), [G], horizon=6)
    assert path == [S, D, G]
    assert score == pytest.approx(np.log(0.4 * 0.9))


def test_viterbi_horizon_first_step_and_ties():
    start = log(np.eye(4)[S])
    assert viterbi(start, log(TRAP), [G], horizon=1) == ([], -np.inf)  # no one-move route
    # the detour forbidden: through the trap, the best the goal can get
    no_detour = TRAP.copy()
    no_detour[S, D] = 0.0
    path, score = viterbi(start, log(no_detour), [G], horizon=3)
    assert path == [S, T, G] and score == pytest.approx(np.log(0.6 * 0.01))
    # a goal reached in one move and (with the same score) in two: the shorter path wins
    loop = np.array([[0.0, 1.0], [0.0, 1.0]])
    assert viterbi(log(np.eye(2)[0]), log(loop), [1], horizon=4)[0] == [0, 1]
    # an unknown start: the best start is chosen with the path
    path, _ = viterbi(np.zeros(4), log(TRAP), [G], horizon=2)
    assert path[-1] == G and len(path) == 2


@pytest.mark.parametrize(
    "goal, horizon, shape, match",
    [
        ([4], 3, (4, 4), "goal states"),
        ([], 3, (4, 4), "goal states"),
        ([G], 0, (4, 4), "horizon"),
        ([G], 3, (3, 4), "log_step"),
    ],
)
def test_viterbi_bad_arguments_are_input_errors(goal, horizon, shape, match):
    with pytest.raises(InputError, match=match):
        viterbi(np.zeros(4), np.zeros(shape), goal, horizon)


# ---------------------------------------------------------------------------- the hand


def meanings_of(concepts: list[tuple[int, str]]) -> ConceptMeanings:
    """Hand-made meanings: each concept's object category (of 2) and motion, for certain."""
    objects = np.eye(2)[[o for o, _ in concepts]]
    motions = np.eye(len(MOTIONS))[[MOTIONS.index(m) for _, m in concepts]]
    return ConceptMeanings(objects, motions, ("a", "b"), MOTIONS)


# 0 pick up a, 1 grasp a, 2 clean up a, 3 pick up b, 4 grasp b
DESK = [(0, "pick_up"), (0, "grasp"), (0, "clean_up"), (1, "pick_up"), (1, "grasp")]
A, B, EMPTY = 0, 1, 2


def test_the_hand_allows_only_the_moves_of_the_desk_protocol():
    moves, does, objects = hand_moves(meanings_of(DESK), Goal("b", "grasp"))
    np.testing.assert_array_equal(objects, [A, A, A, B, B])

    def after(hand: int) -> dict[int, int]:
        """Each concept that may follow with this hand, and the hand after it."""
        return {j: int(np.argmax(moves[0, hand, j])) for j in range(5) if moves[0, hand, j].any()}

    assert after(EMPTY) == {0: A, 3: B}  # the empty hand only picks up, the concept's object
    # holding a: grasps (either grasping concept acts on the a in the hand) and its clean-up;
    # no pick-up while holding
    assert after(A) == {1: A, 2: EMPTY, 4: A}
    assert np.all(moves[1] == moves[3])  # the moves do not depend on the concept before
    # the goal is done by a grasp while b is held, whichever grasping concept it is
    np.testing.assert_array_equal(np.argwhere(does), [[B, 1], [B, 4]])
    _, picks, _ = hand_moves(meanings_of(DESK), Goal("b", "pick_up"))
    np.testing.assert_array_equal(np.argwhere(picks), [[EMPTY, 3]])  # from the desk only
    with pytest.raises(InputError, match="no object category is named 'c'"):
        hand_moves(meanings_of(DESK), Goal("c", "grasp"))
    other = ConceptMeanings(np.eye(2), np.eye(2), ("a", "b"), ("x", "y"))
    with pytest.raises(InputError, match="planning needs the motion 'pick_up'"):
        hand_moves(other, Goal("a", "x"))


def test_a_learnt_move_the_hand_cannot_make_is_never_planned(monkeypatch):
    """Training's recognition errors leave moves no hand makes (grasping a, then "grasping b"):
    the best route to "grasp b" by the transitions alone, which would grasp the a held."""
    counts = np.zeros((5, 5))
    counts[1, 4] = 5  # grasp a -> "grasp b"
    counts[1, 2] = counts[2, 3] = counts[3, 4] = 1  # grasp a -> clean up a -> pick b -> grasp b
    transitions = Transitions(5, gamma=0.01)
    transitions.counts_ = counts
    model = SimpleNamespace(config=AGENT, transitions=lambda: transitions)
    planner = importlib.import_module(
        "cogarch.tabletop.planning.plan"
    )  # the module, not the function
    monkeypatch.setattr(planner, "concept_meanings", lambda _: meanings_of(DESK))
    grasping_a = np.eye(5)[1]
    alone = viterbi(log(grasping_a), np.log(transitions.transition_), [4], 6)
    assert alone[0] == [1, 4]
    route = plan_from(model, grasping_a, Goal("b", "grasp"), hand=A)
    assert route.start == 1 and [s.concept for s in route.steps] == [2, 3, 4]
    assert [s.describe() for s in route.steps] == ["clean up the a", "pick up the b", "grasp the b"]
    expected = np.log(transitions.transition_[[1, 2, 3], [2, 3, 4]]).sum()
    assert route.log_score == pytest.approx(expected)
    # with the hand empty, the robot starts by picking b up, whatever the state before was
    empty = plan_from(model, grasping_a, Goal("b", "grasp"))
    assert [s.concept for s in empty.steps] == [3, 4]
    # a grasp of the a in the hand with b's grasping concept is a grasp of the a
    route = plan_from(model, np.eye(5)[0], Goal("a", "grasp"), hand=A)
    assert route.steps[-1].describe() == "grasp the a"
    with pytest.raises(InputError, match="no plan of at most 1 steps will grasp the b"):
        plan_from(model, grasping_a, Goal("b", "grasp"), hand=A, horizon=1)
    with pytest.raises(InputError, match="hand must be an object category"):
        plan_from(model, grasping_a, Goal("b", "grasp"), hand=2)


# ---------------------------------------------------------------------------- learnt model


@pytest.fixture(scope="module")
def episodes() -> list[tuple[Episode, list[str]]]:
    return [make_episode(40, seed) for seed in (1, 2, 3)]


@pytest.fixture(scope="module")
def learnt(episodes) -> IntegratedModel:
    """A small model (16 top concepts: enough for every object x motion), its object
    categories named as the experiment names them."""
    config = CONFIG.with_changes({"top": {"n_categories": 16}})
    model = IntegratedModel(LEXICON.words, config, random_state=0)
    for episode, _ in episodes:
        model.learn_episode(episode)
    truth = [t for _, labels in episodes for t in labels]
    names = concept_names(model, model.learnt_posteriors(), {"object": truth})
    model.name_categories("object", names["object"])
    return model


def test_plans_of_a_learnt_model_follow_the_hand_to_the_goal(learnt, episodes):
    """Plans of the goals the robot has done (an object and a motion it learnt from) act as
    the hand allows. A tiny model (three 40-step episodes, 16 top concepts) may have no
    pick-up concept for a toy it held rarely, so most of the goals, not all, have a plan."""
    transition = learnt.transitions().transition_
    n_top = learnt.config.top.n_categories
    done = {
        (category, MOTIONS[int(m)])
        for episode, truth in episodes
        for category, m in zip(truth, episode.observations["motion"].argmax(axis=1), strict=True)
    }
    assert len(done) >= 12
    planned = 0
    for category in CATEGORIES:
        for motion in MOTIONS:
            if (category, motion) not in done:
                continue
            try:
                route = plan_from(learnt, None, Goal(category, motion))
            except InputError as error:
                assert str(error).startswith("no plan of at most")
                continue
            planned += 1
            assert route.goal == Goal(category, motion)
            last = route.steps[-1]
            assert (last.object, last.motion) == (category, motion)
            assert len(route.steps) <= learnt.config.temporal.horizon
            held = None  # the hand was empty
            for step in route.steps:
                if step.motion == "pick_up":
                    assert held is None  # only from the desk
                    held = step.object
                else:
                    assert step.object == held  # a motion acts on the toy in the hand
                    held = None if step.motion == "clean_up" else held
            concepts = [route.start, *(s.concept for s in route.steps)]
            expected = sum(np.log(transition[i, j]) for i, j in itertools.pairwise(concepts))
            assert route.log_score == pytest.approx(expected - np.log(n_top))
    assert planned >= 0.75 * len(done)


def test_plan_recognises_the_observation_first(learnt):
    episode, _ = make_episode(5, seed=9)
    row = {m: rows[0] for m, rows in episode.observations.items()}  # a pick-up from the desk
    seen = recognise(learnt, row, episode.utterances[0])
    assert seen.state.shape == (learnt.config.top.n_categories,)
    assert seen.motion in MOTIONS and 0 <= seen.object < len(CATEGORIES)
    goal = Goal(CATEGORIES[0], "grasp")
    route = plan(learnt, row, goal, utterances=episode.utterances[0], holding=True)
    assert (route.steps[-1].object, route.steps[-1].motion) == (CATEGORIES[0], "grasp")
    assert plan(learnt, None, goal).steps[0].motion == "pick_up"


def test_planned_action_picks_the_concepts_object_or_does_its_motion(learnt):
    meanings = concept_meanings(learnt)
    desk = candidates()  # one toy of each category, in category order
    for k in range(learnt.config.top.n_categories):
        index, motion = planned_action(learnt, k, desk, holding=False)
        assert motion == MOTIONS.index("pick_up") and 0 <= index < len(desk)
        _, motion = planned_action(learnt, k, None, holding=True)
        assert MOTIONS[motion] == meanings.motion_of(k)
    with pytest.raises(InputError, match="no candidate"):
        planned_action(learnt, 0, None, holding=False)


def test_read_instruction_understands_the_object_and_the_motion(learnt):
    instruction = read_instruction(learnt, "boru wo hure")
    assert instruction.read_as == {"hure": "huru"}
    assert instruction.words == ("boru", "wo", "huru")
    assert instruction.goal.object in CATEGORIES and instruction.goal.motion in MOTIONS
    assert instruction.prior.shape == (learnt.config.top.n_categories,)
    np.testing.assert_allclose(instruction.prior.sum(), 1.0)


@pytest.mark.parametrize(
    "sentence, match",
    [
        ("", "empty"),
        ("boru wo nagete", "names no motion .*unknown words: nagete"),
        ("hure", "names no object"),
        ("wo ne yo", "names no object"),
        ("xyzzy", "knows no word"),
    ],
)
def test_instructions_without_an_object_or_a_motion_are_input_errors(learnt, sentence, match):
    with pytest.raises(InputError, match=match):
        read_instruction(learnt, sentence)


# ---------------------------------------------------------------------------- verb forms


@pytest.mark.parametrize(
    "word, form",
    [
        ("hure", "huru"),  # godan imperative
        ("hutte", "hutta"),  # te-form: the past shares more of it
        ("nigire", "nigiru"),
        ("nigirimasu", "nigiru"),
        ("katazukete", "katazuketa"),  # ichidan request form
        ("katazukero", "katazukeru"),
        ("tsukande", "tsukanda"),  # godan -mu
        ("boru", "boru"),  # known words stay
        ("boro", None),  # not a verb form of a known word
        ("nagete", None),  # a verb the robot never heard
    ],
)
def test_known_form_of_an_inflected_verb(word, form):
    assert known_form(word, LEXICON.words) == form


def test_heard_forms_give_every_heard_form_of_the_verb():
    assert heard_forms("hure", LEXICON.words) == ("huru", "hutta")  # longest shared start first
    assert heard_forms("huru", LEXICON.words) == ("huru", "hutta")  # the word itself first
    assert heard_forms("boru", LEXICON.words) == ("boru",)
    assert heard_forms("nagete", LEXICON.words) == ()
    assert heard_forms("hure", LEXICON.words, "whitespace") == ()  # no verb forms known


def test_dictionary_forms_only_include_verbs_the_word_can_be_a_form_of():
    assert {"huru"} <= dictionary_forms("hure")
    assert "katazukeru" in dictionary_forms("katazukete")
    assert dictionary_forms("kuruma") == {"kuruma"}
