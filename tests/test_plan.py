"""Tests of planning toward a goal concept (paper §6): the Viterbi recursion on hand-built
transition models, the plan of a learnt model, reading instructions, and verb forms.

The learnt model is the small one of ``tests/test_agent.py`` (planted episodes of the desk
protocol with the simulated partner), learnt on a few episodes.
"""

from __future__ import annotations

import importlib
import itertools
from types import SimpleNamespace

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig
from cogarch.errors import InputError
from cogarch.experiment.evaluate import concept_names
from cogarch.inference.instruct import goal_concepts, read_instruction
from cogarch.inference.plan import (
    ConceptMeanings,
    concept_meanings,
    hand_moves,
    plan,
    plan_from,
    planned_action,
    viterbi,
)
from cogarch.language.inflection import dictionary_forms, known_form
from cogarch.names import CATEGORIES, MOTIONS
from cogarch.temporal import Transitions
from cogarch.world.partner import LEXICON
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


# ---------------------------------------------------------------------------- learnt model


@pytest.fixture(scope="module")
def learnt() -> IntegratedModel:
    model = IntegratedModel(LEXICON.words, CONFIG, random_state=0)
    for seed in (1, 2, 3):
        model.learn_episode(make_episode(40, seed)[0])
    return model


def meanings_of(concepts: list[tuple[int, str]]) -> ConceptMeanings:
    """Hand-made meanings: each concept's object category (of 2) and motion, for certain."""
    objects = np.eye(2)[[o for o, _ in concepts]]
    motions = np.eye(len(MOTIONS))[[MOTIONS.index(m) for _, m in concepts]]
    return ConceptMeanings(objects, motions, ("a", "b"), MOTIONS)


def test_the_hand_allows_only_the_moves_of_the_desk_protocol():
    # 0 pick up a, 1 grasp a, 2 clean up a, 3 pick up b, 4 shake b
    concepts = [(0, "pick_up"), (0, "grasp"), (0, "clean_up"), (1, "pick_up"), (1, "shake")]
    moves, after = hand_moves(meanings_of(concepts))
    empty = 2
    np.testing.assert_array_equal(after, [0, 0, empty, 1, 1])

    def allowed(i: int, hand: int) -> set[int]:
        return {j for j in range(5) if moves[i, hand, j, after[j]]}

    assert allowed(2, empty) == {0, 3}  # empty hand: only pick-ups
    assert allowed(0, 0) == {0, 1, 2}  # holding a: the idle pick-up, its motions, clean-up
    assert allowed(4, 1) == {3, 4}  # holding b: b's pick-up (idle) and shake; no clean-up of b
    assert not moves[0, 0, 1, empty]  # grasping does not empty the hand
    assert hand_moves(ConceptMeanings(np.eye(2), np.eye(2), ("a", "b"), ("x", "y"))) is None


def test_a_learnt_move_the_hand_cannot_make_is_never_planned(monkeypatch):
    """Training's recognition errors leave moves no hand can make (grasping a, then grasping
    b): the most probable route by the transitions alone, but not a plan."""
    concepts = [(0, "pick_up"), (0, "grasp"), (0, "clean_up"), (1, "pick_up"), (1, "grasp")]
    counts = np.zeros((5, 5))
    counts[1, 4] = 5  # grasp a -> "grasp b"
    counts[1, 2] = counts[2, 3] = counts[3, 4] = 1  # grasp a -> clean up a -> pick b -> grasp b
    transitions = Transitions(5, gamma=0.01)
    transitions.counts_ = counts
    model = SimpleNamespace(config=AgentConfig(), transitions=lambda: transitions)
    planner = importlib.import_module("cogarch.inference.plan")  # the module, not the function
    monkeypatch.setattr(planner, "concept_meanings", lambda _: meanings_of(concepts))
    grasping_a = np.eye(5)[1]
    alone = viterbi(np.log(grasping_a + 1e-300), np.log(transitions.transition_), [4], 6)
    assert alone[0] == [1, 4]
    route = plan_from(model, grasping_a, 4)
    assert [s.concept for s in route.steps] == [2, 3, 4]
    assert [s.describe() for s in route.steps] == ["clean up the a", "pick up the b", "grasp the b"]
    # told the hand is empty, the robot starts by picking b up, whatever the state says
    assert [s.concept for s in plan_from(model, grasping_a, 4, holding=False).steps] == [3, 4]


def test_plans_of_a_learnt_model_end_in_their_goal(learnt):
    transition = learnt.transitions().transition_
    for k in range(CONFIG.top.n_categories):
        route = plan_from(learnt, None, k, holding=False)
        assert route.steps[-1].concept == k
        assert len(route.steps) <= CONFIG.temporal.horizon
        assert all(0 < s.probability <= 1 for s in route.steps)
        concepts = [route.start, *(s.concept for s in route.steps)]
        expected = sum(np.log(transition[i, j]) for i, j in itertools.pairwise(concepts))
        assert route.log_score == pytest.approx(expected - np.log(CONFIG.top.n_categories))


def test_plan_recognises_the_observation_first(learnt):
    episode, _ = make_episode(5, seed=9)
    row = {m: rows[1] for m, rows in episode.observations.items()}
    route = plan(learnt, row, [0, 1], utterances=episode.utterances[1])
    assert route.goal == (0, 1) and route.steps[-1].concept in (0, 1)


def test_planned_action_picks_the_concepts_object_or_does_its_motion(learnt):
    meanings = concept_meanings(learnt)
    desk = candidates()  # one toy of each category, in category order
    for k in range(CONFIG.top.n_categories):
        index, motion = planned_action(learnt, k, desk, holding=False)
        assert motion == MOTIONS.index("pick_up") and 0 <= index < len(desk)
        _, motion = planned_action(learnt, k, None, holding=True)
        assert MOTIONS[motion] == meanings.motion_of(k)
    with pytest.raises(InputError, match="no candidate"):
        planned_action(learnt, 0, None, holding=False)


def test_goal_concepts_mean_the_object_and_the_motion(learnt):
    meanings = concept_meanings(learnt)
    wanted = meanings.object_names[1]
    for motion in MOTIONS:
        goal = goal_concepts(learnt, wanted, motion)
        assert goal
        exact = [
            k for k in goal if meanings.object_of(k) == wanted and meanings.motion_of(k) == motion
        ]
        assert exact == list(goal) or len(goal) == 1  # all exact, or the one most consistent
    with pytest.raises(InputError, match="no category"):
        goal_concepts(learnt, "no such toy", "grasp")


@pytest.fixture(scope="module")
def named(learnt) -> IntegratedModel:
    """The learnt model with its object categories named (as the experiment names them)."""
    truth = [t for seed in (1, 2, 3) for t in make_episode(40, seed)[1]]
    names = concept_names(learnt, learnt.learnt_posteriors(), {"object": truth})
    learnt.name_categories("object", names["object"])
    return learnt


def test_read_instruction_understands_the_object_and_the_motion(named):
    instruction = read_instruction(named, "boru wo hure")
    assert instruction.read_as == {"hure": "huru"}
    assert instruction.words == ("boru", "wo", "huru")
    assert instruction.object in CATEGORIES and instruction.motion in MOTIONS
    assert instruction.goal and instruction.prior.shape == (CONFIG.top.n_categories,)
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
def test_instructions_without_an_object_or_a_motion_are_input_errors(named, sentence, match):
    with pytest.raises(InputError, match=match):
        read_instruction(named, sentence)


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


def test_dictionary_forms_only_include_verbs_the_word_can_be_a_form_of():
    assert {"huru"} <= dictionary_forms("hure")
    assert "katazukeru" in dictionary_forms("katazukete")
    assert dictionary_forms("kuruma") == {"kuruma"}
