"""Tests of the integrated model: online learning, acting, language, persistence.

Episodes are built directly, without the 3-D world: every object category has a planted visual
prototype (its own block of features), the motions follow the desk protocol (pick up from the
desk, then motions on the held object until it is cleaned up) and the simulated partner
(:class:`cogarch.tabletop.world.partner.Partner`) gives the rewards and the utterances, from the
same grammar as the experiment's, heard without recognition errors (on these two short episodes
the default 15 % word errors merge two of the planted categories, which the Eq. 2 test needs
apart; the experiment measures the architecture with the errors). The model is small (few
sweeps, 8 top concepts) so that the whole module runs in seconds; the tests check the
architecture's contracts, not its accuracy.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.agent_config import (
    AgentConfig,
    Credit,
    PolicyConfig,
    SamplerConfig,
    TopConfig,
)
from cogarch.config import load_mapping
from cogarch.data import Dataset, write_dataset
from cogarch.errors import ConfigError, InputError
from cogarch.experience import Episode
from cogarch.inference import choose_object, motion_distribution
from cogarch.language import UnknownWordsWarning
from cogarch.matching import hungarian_accuracy
from cogarch.names import TOP
from cogarch.sweep.plan import SweepPlan, load_grid
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.protocol import ExperimentConfig
from cogarch.tabletop.names import CATEGORIES, MOTIONS, REWARD_SIGNS, reward_sign
from cogarch.tabletop.world.lexicon import LEXICON
from cogarch.tabletop.world.partner import Partner, PartnerConfig
from cogarch.tabletop.world.recognizer import VOCABULARY
from spying import record_keywords

DIM = 40
BLOCK = DIM // len(CATEGORIES)
N_TOP = 8
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CONFIG = dataclasses.replace(
    AGENT,
    top=TopConfig(N_TOP),
    language=dataclasses.replace(AGENT.language, n_states=12, n_iter=10),
    sampler=SamplerConfig(
        n_iter=20, n_rounds=2, n_init=1, n_recognition_iter=5, n_recognition_rounds=1
    ),
)
SENTENCES = (
    "boru wo nigiru no ha ii ne",
    "marakasu wo huru no ha dame desu",
    "nuigurumi wo tsukame",
)


def prototypes() -> np.ndarray:
    """One visual prototype per category, each on its own block of features (plus noise)."""
    protos = np.full((len(CATEGORIES), DIM), 0.01)
    for c in range(len(CATEGORIES)):
        protos[c, c * BLOCK : (c + 1) * BLOCK] = 1.0
    return protos / protos.sum(axis=1, keepdims=True)


def view(category: int, rng: np.random.Generator, n_features: int = 60) -> np.ndarray:
    """A visual feature histogram of an object of ``category``."""
    return rng.multinomial(n_features, prototypes()[category])


CLEAN = PartnerConfig(word_error_rate=0.0)
"""The partner heard without recognition errors (the module docstring says why)."""


def make_episode(
    n_steps: int, seed: int, partner_config: PartnerConfig = CLEAN
) -> tuple[Episode, list[str]]:
    """An episode of the desk protocol with random actions; the partner rewards and speaks.

    Returns the episode and the true category of every step.
    """
    rng = np.random.default_rng(seed)
    partner = Partner(random_state=seed, config=partner_config)
    vision, motion, reward, utterances, truth = [], [], [], [], []
    held: int | None = None
    done: list[str] = []
    features = np.zeros(DIM, dtype=np.int64)
    for _ in range(n_steps):
        was_holding = held is not None
        if held is None:
            held, name, done = int(rng.integers(len(CATEGORIES))), "pick_up", []
            features = view(held, rng)
        else:
            name = MOTIONS[int(rng.integers(len(MOTIONS)))]
        feedback = partner.react(CATEGORIES[held], name, was_holding, done)
        vision.append(features)
        motion.append(MOTIONS.index(name))
        reward.append(feedback.reward)
        utterances.append(feedback.utterances)
        truth.append(CATEGORIES[held])
        if name == "clean_up":
            held = None
        elif was_holding and name != "pick_up":
            done.append(name)
    observations = {
        "vision": np.stack(vision),
        "motion": np.eye(len(MOTIONS))[motion],
        "motion_onehot": np.eye(len(MOTIONS))[motion],  # the program run, as the arm's record
        "reward": np.eye(len(REWARD_SIGNS))[[REWARD_SIGNS.index(reward_sign(r)) for r in reward]],
    }
    return Episode(observations, utterances, reward), truth


def cogarch_cli(*args: str | Path) -> subprocess.CompletedProcess[str]:
    """``cogarch *args`` in a fresh interpreter (its exit status and output as a user sees them)."""
    return subprocess.run(
        [sys.executable, "-m", "cogarch", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
    )


def step(episode: Episode, t: int) -> dict[str, np.ndarray]:
    """The sensor rows of step ``t`` of ``episode`` (one row per modality)."""
    return {m: rows[t] for m, rows in episode.observations.items()}


def new_model(seed: int = 0, changes: dict | None = None) -> IntegratedModel:
    config = CONFIG.with_changes(changes or {})
    return IntegratedModel(VOCABULARY, config, random_state=seed)


@pytest.fixture(scope="module")
def episodes() -> list[tuple[Episode, list[str]]]:
    return [make_episode(30, seed) for seed in (1, 2)]


@pytest.fixture(scope="module")
def learnt(episodes) -> IntegratedModel:
    """A model that learnt both episodes online (read-only for the tests that use it)."""
    model = new_model()
    for episode, _ in episodes:
        model.learn_episode(episode)
    return model


def candidates(seed: int = 7) -> np.ndarray:
    """One object of every category on the desk, in category order."""
    rng = np.random.default_rng(seed)
    return np.stack([view(c, rng) for c in range(len(CATEGORIES))])


# ---------------------------------------------------------------------------- learning


def test_learn_episode_keeps_earlier_documents_fixed(episodes):
    (first, _), (second, _) = episodes
    model = new_model(changes={"sampler": {"refit_episodes": 0}})  # the online rule throughout
    assert not model.is_fitted
    model.learn_episode(first)
    n = len(first)
    concepts = model.concepts_
    modules = {**concepts.lower_, "top": concepts.top_}
    theta = {name: m.theta_.copy() for name, m in modules.items()}
    assignments = {name: m.assignments_() for name, m in modules.items()}
    weights = model.policy_.weights_.copy()

    model.learn_episode(second)

    assert len(model.episodes_) == 2
    for name, m in modules.items():
        assert m.theta_.shape[0] == n + len(second), name
        np.testing.assert_array_equal(m.theta_[:n], theta[name][:n], err_msg=name)
        tokens, z = assignments[name]
        now_tokens, now_z = m.assignments_()
        old = tokens.doc.size
        np.testing.assert_array_equal(now_tokens.doc[:old], tokens.doc, err_msg=name)
        np.testing.assert_array_equal(now_tokens.feat[:old], tokens.feat, err_msg=name)
        np.testing.assert_array_equal(now_z[:old], z, err_msg=name)
        assert np.all(now_tokens.doc[old:] >= n), f"{name}: new tokens belong to the new episode"
    assert not np.allclose(model.policy_.weights_, weights), "REINFORCE took no step"


def test_motion_credit_gives_reinforce_eq1_likelihood_of_the_motion_done(episodes, monkeypatch):
    """``policy.credit = "action"`` (the default): each transition's action likelihood is
    ``P(w^M | k)`` of Eq. 1 from every top concept, at the motion the step did."""
    model = new_model()
    assert model.config.policy.credit == "action"
    (first, _), (second, _) = episodes
    model.learn_episode(first)
    seen = record_keywords(monkeypatch, model.policy_, "update")
    model.learn_episode(second)
    table = motion_distribution(model.concepts_, np.eye(N_TOP), model.config.action)
    done = np.concatenate([e.observations["motion"][1:].argmax(axis=1) for e in (first, second)])
    np.testing.assert_allclose(seen["action_likelihood"], table[:, done].T)


@pytest.mark.parametrize("grid", ["policy_credit_grid.toml", "policy_candidates_grid.toml"])
def test_the_policy_grids_of_the_tuning_notes_load(grid):
    """The grid files docs/tuning.md measures REINFORCE's credit with make valid sweeps; in
    the credit grid, ``motion`` is the default policy and ``paper`` is Eq. 7 with η = 1."""
    plan = SweepPlan.make("tabletop", (0,), load_grid(EXAMPLES / grid))
    configs = {name: ExperimentConfig.from_dict(plan.config(name, 0)) for name in plan.conditions}
    policies = {name: config.agent.policy for name, config in configs.items()}
    assert all(config.instruction_layouts == 0 for config in configs.values())
    if grid == "policy_credit_grid.toml":
        assert policies["motion"] == AGENT.policy
        assert policies["paper"] == PolicyConfig(credit=Credit.CONCEPT, learning_rate=1.0)
    else:
        assert all(p.credit is Credit.CONCEPT for p in policies.values())


def test_same_seed_same_top_concepts(episodes, learnt):
    again = new_model()
    for episode, _ in episodes:
        again.learn_episode(episode)
    np.testing.assert_array_equal(again.concepts_.top_.theta_, learnt.concepts_.top_.theta_)
    np.testing.assert_array_equal(again.policy_.weights_, learnt.policy_.weights_)


def test_fit_learns_the_planted_objects(episodes):
    """Offline learning on both episodes recovers the planted categories (a sanity check).

    0.85, not the 0.9 of a partner with one word per category: with two nouns per category
    each is heard half as often in these 60 steps (0.867 here; 1.0, 1.0, 0.767, 0.95 on the
    episode seeds 3–10)."""
    model = new_model().fit([e for e, _ in episodes])
    truth = [t for _, ts in episodes for t in ts]
    predicted = model.concepts_.lower_["object"].theta_.argmax(axis=1)
    assert hungarian_accuracy(truth, predicted) >= 0.85


def test_the_bhmm_links_every_synonym_to_its_concept():
    """With the partner's synonyms, attributes and silent steps (heard without errors), the
    Eq. 11 weights still send each noun to the object concept, each verb to the motion concept
    and each evaluation word to the reward concept (the imperatives "tsukame" / "tore" also
    denote reward zero, so either link is right for them)."""
    runs = [make_episode(50, seed, CLEAN) for seed in (21, 22, 23, 24)]
    # The paper's word masses (50 for every concept): the motion's words weigh 10 by default
    # for a motion sensed as a histogram, where they pulled the motion concept to the nouns;
    # here the motion is the paper's one-hot, and with 10 one of two model seeds links "kan"
    # to the reward concept (docs/tuning.md, "Batch start of the concepts").
    paper = {
        "concepts": {
            **CONFIG.to_dict()["concepts"],
            "motion": {"n_categories": 4, "modalities": {"motion": 100.0, "words": 50.0}},
        }
    }
    model = new_model(changes=paper).fit([e for e, _ in runs])
    weights = {c: model.language_.word_weights(c) for c in ("object", "motion", "reward")}
    imperatives = set(LEXICON.implied_rewards)
    expected = {
        **{w: "object" for nouns in LEXICON.objects.values() for n in nouns for w in n.split()},
        **{
            w: "motion"
            for verbs in LEXICON.verbs.values()
            for forms in verbs
            for w in forms.values()
            if w not in imperatives
        },
        **{w: "reward" for heads in LEXICON.evaluations.values() for w in heads},
    }
    for word, concept in expected.items():
        v = model.vocabulary.word_id(word)
        assert max(weights, key=lambda c: weights[c][v]) == concept, word


def test_every_word_the_robot_hears_is_in_its_vocabulary():
    """The default partner's 15 % recognition errors hear words the partner never says; they
    are all in the recogniser's vocabulary, so learning meets no unknown word."""
    episode, _ = make_episode(60, 31, PartnerConfig())
    heard = {w for step in episode.utterances for u in step for w in u.split()}
    assert heard - set(LEXICON.words)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnknownWordsWarning)
        new_model().learn_episode(episode)


def test_categorize_and_state_are_distributions(episodes, learnt):
    episode, _ = episodes[0]
    posteriors = learnt.categorize(episode)
    expected = {"object": 4, "motion": 4, "reward": 3, "top": N_TOP}
    for name, k in expected.items():
        assert posteriors[name].shape == (len(episode), k), name
        np.testing.assert_allclose(posteriors[name].sum(axis=1), 1.0, err_msg=name)
    z = learnt.state(step(episode, 0), episode.utterances[0])
    assert z.shape == (N_TOP,)
    np.testing.assert_allclose(z.sum(), 1.0)
    z_bar = learnt.next_concept(z)
    assert z_bar.shape == (N_TOP,) and np.isclose(z_bar.sum(), 1.0)
    np.testing.assert_allclose(learnt.next_concept(None), 1.0 / N_TOP)


def test_unfitted_model_refuses_what_needs_learning():
    model = new_model()
    with pytest.raises(ValueError, match="learnt nothing"):
        model.understand("boru wo tsukame")
    with pytest.raises(ValueError, match="learnt nothing"):
        model.describe({"vision": np.ones(DIM), "motion": np.eye(4)[1], "reward": np.eye(3)[2]})
    with pytest.raises(ValueError, match="learnt nothing"):
        model.save("unused")


def test_fit_starts_from_the_seed_every_time(episodes):
    """Same data, same model: ``fit`` with an int seed starts from it, as scikit-learn's
    estimators do, whatever the model learnt before (online, or an earlier fit)."""
    data = [e for e, _ in episodes]
    first = new_model(seed=3).fit(data)
    model = new_model(seed=3)
    model.learn_episode(data[0])  # the online stream moves on ...
    model.fit(data)  # ... and fit starts again from the seed
    model.fit(data)
    for name, posterior in first.learnt_posteriors().items():
        np.testing.assert_array_equal(model.learnt_posteriors()[name], posterior, err_msg=name)
    assert model.log_likelihood_ == first.log_likelihood_
    np.testing.assert_array_equal(model.policy_.weights_, first.policy_.weights_)
    # a generator is a stream: each fit draws on, and learns another sample
    drawn = IntegratedModel(VOCABULARY, CONFIG, random_state=np.random.default_rng(3))
    top = drawn.fit(data).learnt_posteriors()[TOP].copy()
    assert not np.array_equal(drawn.fit(data).learnt_posteriors()[TOP], top)


# ---------------------------------------------------------------------------- acting (Fig. 5B)


def test_act_unfitted_is_random_but_valid():
    model = new_model()
    uniform = model.next_concept(None)
    desk = candidates()
    picks = [model.act(uniform, desk, holding=False) for _ in range(40)]
    assert all(0 <= i < len(desk) and m == MOTIONS.index("pick_up") for i, m in picks)
    assert len({i for i, _ in picks}) > 1, "the object must be chosen at random"
    motions = [model.act(uniform, None, holding=True) for _ in range(40)]
    assert all(i == 0 and 0 <= m < len(MOTIONS) for i, m in motions)
    assert len({m for _, m in motions}) > 1
    with pytest.raises(ValueError, match="no candidate"):
        model.act(uniform, desk[:0], holding=False)
    with pytest.raises(ValueError, match="no candidate"):
        model.act(uniform, None, holding=False)


def test_act_from_uniform_prediction_is_random_but_valid(learnt):
    uniform = learnt.next_concept(None)
    desk = candidates()
    picks = [learnt.act(uniform, desk, holding=False) for _ in range(40)]
    assert all(0 <= i < len(desk) and m == MOTIONS.index("pick_up") for i, m in picks)
    assert len({i for i, _ in picks}) > 1


def test_act_holding_returns_a_motion(learnt, episodes):
    episode, _ = episodes[0]
    z = learnt.state(step(episode, 3), episode.utterances[3])
    z_bar = learnt.next_concept(z)
    for _ in range(20):
        index, motion = learnt.act(z_bar, None, holding=True)
        assert index == 0 and 0 <= motion < len(MOTIONS)


def test_eq1_motion_distribution(learnt):
    rng = np.random.default_rng(3)
    z_bars = np.concatenate([np.eye(N_TOP), rng.dirichlet(np.ones(N_TOP), size=5)])
    batch = motion_distribution(learnt.concepts_, z_bars, learnt.config.action)
    for z_bar, row in zip(z_bars, batch, strict=True):
        p = motion_distribution(learnt.concepts_, z_bar, learnt.config.action)
        assert p.shape == (len(MOTIONS),)
        assert np.all(p >= 0) and np.isclose(p.sum(), 1.0)
        np.testing.assert_allclose(row, p)
    # ε-greedy exploration mixes Eq. 1 with the uniform distribution over the motions
    explore = dataclasses.replace(learnt.config.action, motion_exploration=0.4)
    mixed = motion_distribution(learnt.concepts_, z_bars, explore)
    np.testing.assert_allclose(mixed, 0.6 * batch + 0.4 / len(MOTIONS))
    # act() samples from Eq. 1: a strongly predicted motion is the most frequent one.
    top = learnt.concepts_.top_
    k = int(
        np.argmax(
            [
                motion_distribution(learnt.concepts_, e, learnt.config.action).max()
                for e in np.eye(top.n_categories)
            ]
        )
    )
    z_bar = np.eye(N_TOP)[k]
    p = motion_distribution(learnt.concepts_, z_bar, learnt.config.action)
    drawn = np.bincount([learnt.act(z_bar, None, True)[1] for _ in range(300)], minlength=4)
    assert p.max() > 0.5
    assert np.argmax(drawn) == np.argmax(p)
    assert abs(drawn.max() / 300 - p.max()) < 0.12


def test_eq2_chooses_the_wanted_object(learnt):
    """z̄ on a top concept that predicts object category c → the candidate seen as c."""
    concepts = learnt.concepts_
    desk = candidates()
    spec = concepts.concept_specs_["object"]
    seen = concepts.lower_["object"].transform(
        [desk if m == "vision" else None for m in spec.modalities]
    )
    seen_category = seen.argmax(axis=1)
    assert len(set(seen_category)) == len(CATEGORIES), "the planted objects must be told apart"
    covered = set()
    for k in range(N_TOP):
        z_bar = np.full(N_TOP, 0.02 / (N_TOP - 1))
        z_bar[k] = 0.98
        wanted = concepts.predict_concept("object", z_bar)
        assert np.isclose(wanted.sum(), 1.0)
        if wanted.max() < 0.6:
            continue  # this top concept does not say which object it wants
        category = int(np.argmax(wanted))
        index, motion = learnt.act(z_bar, desk, holding=False)
        assert motion == MOTIONS.index("pick_up")
        assert seen_category[index] == category, (k, wanted, seen[index])
        chosen, cosine = choose_object(concepts, z_bar, desk, learnt.config.action)
        assert chosen == index and cosine.shape == (len(desk),) and np.argmax(cosine) == index
        covered.add(category)
    assert len(covered) >= 2, "too few top concepts predict an object to test Eq. 2"


# ---------------------------------------------------------------------------- language


def test_understand_returns_canonical_labels(learnt):
    results = learnt.understand(list(SENTENCES))
    assert len(results) == len(SENTENCES)
    for u in results:
        assert set(u.concepts) == {"object", "motion", "reward"}
        assert u["motion"].label in MOTIONS and u["motion"].labels == MOTIONS
        assert u["reward"].label in REWARD_SIGNS and u["reward"].labels == REWARD_SIGNS
        for prediction in u.concepts.values():
            np.testing.assert_allclose(prediction.distribution.sum(), 1.0)
            assert prediction.probability == pytest.approx(prediction.distribution.max())
        assert u.unknown_words == ()
    # One sentence alone is understood as within the batch (its own recognition chain). Two
    # 30-step episodes teach the nouns, not yet the verbs (the motion's distribution is still
    # broad, so its argmax varies with the chain): the object is compared.
    (single,) = learnt.understand(SENTENCES[0])
    assert single["object"].label == results[0]["object"].label
    assert single["object"].probability > 0.5


def test_understand_with_object_names(episodes):
    model = new_model()
    model.learn_episode(episodes[0][0])
    assert model.understand(SENTENCES[0])[0]["object"].label.startswith("category ")
    model.name_categories("object", CATEGORIES)
    (u,) = model.understand(SENTENCES[0])
    assert u["object"].label in CATEGORIES and u["object"].labels == CATEGORIES
    with pytest.raises(InputError, match="3 names"):
        model.name_categories("object", CATEGORIES[:3])
    with pytest.raises(InputError, match="unknown concept 'colour'"):
        model.name_categories("colour", CATEGORIES)


def test_describe_returns_a_sentence(learnt, episodes):
    episode, _ = episodes[0]
    vocabulary = set(VOCABULARY)
    for t in (0, 1, 2):
        d = learnt.describe(step(episode, t))
        assert d.sentence.strip() and d.words
        assert d.sentence.split() == list(d.words)
        assert set(d.words) <= vocabulary


def test_model2_has_no_bhmm_but_understands(episodes):
    model = new_model(changes={"language": {"enabled": False}})
    model.learn_episode(episodes[0][0])
    assert model.language_.bhmm is None
    (u,) = model.understand(SENTENCES[0])
    assert u["motion"].label in MOTIONS and u["reward"].label in REWARD_SIGNS


# ---------------------------------------------------------------------------- no top concept

NO_TOP = {"top": {"enabled": False}}


@pytest.fixture(scope="module")
def alone(episodes) -> IntegratedModel:
    """The three concepts without the top (``top.enabled = false``), learnt online (two chains:
    one chain of this test sampler's 20 sweeps merges two one-hot motions on some model seeds,
    whichever way learning starts its words)."""
    model = new_model(changes={**NO_TOP, "sampler": {"n_init": 2}})
    for episode, _ in episodes:
        model.learn_episode(episode)
    return model


def test_without_the_top_each_concept_learns_alone_and_the_words_still_couple(alone, episodes):
    assert alone.concepts_.top_ is None
    assert alone.policy_ is None  # the rewards recorded teach no policy: its state is the top
    posteriors = alone.learnt_posteriors()
    assert set(posteriors) == {"object", "motion", "reward"}
    truth = [t for _, ts in episodes for t in ts]
    assert hungarian_accuracy(truth, posteriors["object"].argmax(axis=1)) >= 0.8
    motions = np.concatenate([e.observations["motion"].argmax(axis=1) for e, _ in episodes])
    assert hungarian_accuracy(motions, posteriors["motion"].argmax(axis=1)) >= 0.9
    assert set(alone.log_likelihood_) == {"object", "motion", "reward", "bhmm"}
    assert "top" not in alone.concepts_.summary()
    episode, _ = episodes[0]
    recognised = alone.categorize(episode)
    assert set(recognised) == {"object", "motion", "reward"}
    np.testing.assert_allclose(recognised["object"].sum(axis=1), 1.0)
    # the BHMM couples to the lower concepts as before: understanding and describing work
    (understood,) = alone.understand(SENTENCES[0])
    assert understood["motion"].label in MOTIONS and understood["reward"].label in REWARD_SIGNS
    description = alone.describe(step(episode, 1))
    assert description.words and set(description.words) <= set(VOCABULARY)


def test_without_the_top_acting_and_the_policy_are_config_errors(alone, episodes):
    episode, _ = episodes[0]
    uniform = np.full(N_TOP, 1.0 / N_TOP)
    for use in (
        lambda: alone.act(uniform, candidates(), holding=False),
        lambda: alone.next_concept(None),
        lambda: alone.state(step(episode, 0)),
        alone.transitions,
        lambda: alone.concepts_.predict_concept("motion", uniform),
    ):
        with pytest.raises(ConfigError, match=r"^top\.enabled: "):
            use()
    with pytest.raises(ConfigError, match=r"^temporal\.enabled: "):
        CONFIG.with_changes({**NO_TOP, "temporal": {"enabled": True}})


def test_without_the_top_a_model_saves_loads_and_continues(alone, episodes, tmp_path):
    original = copy.deepcopy(alone)
    original.save(tmp_path / "model")
    assert not (tmp_path / "model" / "policy").exists()
    assert not (tmp_path / "model" / "concepts" / "top").exists()
    loaded = IntegratedModel.load(tmp_path / "model")
    assert loaded.config == original.config and loaded.policy_ is None
    for name, posterior in original.learnt_posteriors().items():
        np.testing.assert_array_equal(loaded.learnt_posteriors()[name], posterior)
    third, _ = make_episode(20, 3)
    original.learn_episode(third)
    loaded.learn_episode(third)
    for name, posterior in original.learnt_posteriors().items():
        np.testing.assert_array_equal(loaded.learnt_posteriors()[name], posterior)


def test_cogarch_learn_of_one_concept_without_the_top(tmp_path):
    """``cogarch learn`` of a dataset with one concept, ``[top] enabled = false``: the concept
    learns its planted categories, and ``cogarch predict`` reads the run."""
    rng = np.random.default_rng(0)
    kinds = rng.integers(0, 3, size=60)
    protos = np.full((3, 12), 0.02)
    for k in range(3):
        protos[k, 4 * k : 4 * k + 4] = 1.0
    rows = np.stack([rng.multinomial(40, protos[k] / protos[k].sum()) for k in kinds])
    names = ["red", "green", "blue"]
    write_dataset(
        Dataset(
            {"colour": rows},
            episodes=np.repeat(np.arange(3), 20),
            labels={"hue": [names[k] for k in kinds]},
        ),
        tmp_path / "data",
    )
    (tmp_path / "agent.toml").write_text(
        "[concepts.hue]\nn_categories = 3\nmodalities = { colour = 40.0 }\n\n"
        "[top]\nenabled = false\n\n[language]\nenabled = false\n\n"
        "[sampler]\nn_iter = 20\nn_rounds = 2\nrefit_episodes = 0\n",
        encoding="utf-8",
    )
    out = tmp_path / "run"
    learnt = cogarch_cli(
        "learn", "--data", tmp_path / "data", "--config", tmp_path / "agent.toml", "--out", out
    )
    assert learnt.returncode == 0, learnt.stderr
    results = json.loads((out / "results.json").read_text())
    assert results["n_categories"] == {"hue": 3}
    assert set(results["log_likelihood"]) == {"hue"}
    assert results["concept_accuracy"]["hue"] >= 0.95
    model = IntegratedModel.load(out / "model")
    assert model.concepts_.top_ is None and model.policy_ is None
    predicted = cogarch_cli("predict", out, "--data", tmp_path / "data", "--format", "json")
    assert predicted.returncode == 0, predicted.stderr
    rows_out = json.loads(predicted.stdout)
    assert set(rows_out[0]["category"]) == {"hue"}
    accuracy = np.mean(
        [r["label"]["hue"] == names[k] for r, k in zip(rows_out, kinds, strict=True)]
    )
    assert accuracy >= 0.95


# ---------------------------------------------------------------------------- persistence


def test_save_load_roundtrip(learnt, episodes, tmp_path):
    learnt.save(tmp_path / "model")
    loaded = IntegratedModel.load(tmp_path / "model")
    assert loaded.config == learnt.config
    assert loaded.vocabulary == learnt.vocabulary
    np.testing.assert_array_equal(loaded.policy_.weights_, learnt.policy_.weights_)
    np.testing.assert_array_equal(loaded.concepts_.top_.theta_, learnt.concepts_.top_.theta_)
    assert len(loaded.episodes_) == len(learnt.episodes_)
    for a, b in zip(loaded.episodes_, learnt.episodes_, strict=True):
        assert a.modalities == b.modalities
        for m in a.modalities:
            np.testing.assert_array_equal(a.observations[m], b.observations[m], err_msg=m)
        np.testing.assert_array_equal(a.reward, b.reward)
        assert a.utterances == b.utterances
    for a, b in zip(
        loaded.understand(list(SENTENCES)), learnt.understand(list(SENTENCES)), strict=True
    ):
        for concept in ("object", "motion", "reward"):
            pa, pb = a[concept], b[concept]
            assert pa.label == pb.label and pa.labels == pb.labels
            np.testing.assert_allclose(pa.distribution, pb.distribution)
    # the random streams are saved too: the loaded model continues like the original
    learnt.save(tmp_path / "again")
    loaded = IntegratedModel.load(tmp_path / "again")
    episode, _ = episodes[0]
    assert loaded.describe(step(episode, 1)).sentence == learnt.describe(step(episode, 1)).sentence


def test_the_first_refit_episodes_relearn_the_concepts_then_the_online_rule_takes_over(episodes):
    (first, _), (second, _) = episodes
    third, _ = make_episode(30, 3)
    n = len(first) + len(second)
    model = new_model(changes={"sampler": {"refit_episodes": 2}})
    model.learn_episode(first)
    before = model.concepts_.top_.theta_.copy()
    lower = model.concepts_.lower_
    model.learn_episode(second)  # the second of two refit episodes: re-learnt from scratch
    assert all(m is not lower[name] for name, m in model.concepts_.lower_.items())
    assert not np.allclose(model.concepts_.top_.theta_[: len(first)], before)
    np.testing.assert_array_equal(model.concepts_.top_.posterior()[:n].shape, (n, N_TOP))
    refit = model.concepts_.top_.theta_.copy()
    weights = model.policy_.weights_.copy()
    model.learn_episode(third)  # online again: the earlier documents stay as the refit left them
    np.testing.assert_array_equal(model.concepts_.top_.theta_[:n], refit)
    assert not np.allclose(model.policy_.weights_, weights)
    again = new_model(changes={"sampler": {"refit_episodes": 2}})
    for episode in (first, second, third):
        again.learn_episode(episode)
    np.testing.assert_array_equal(again.concepts_.top_.theta_, model.concepts_.top_.theta_)
    np.testing.assert_array_equal(again.policy_.weights_, model.policy_.weights_)


def test_refit_doubling_relearns_the_concepts_at_each_doubling_of_the_batch_start(episodes):
    """``sampler.refit_doubling`` with ``refit_episodes = 1``: episodes 1, 2 and 4 re-learn the
    concepts (the earlier steps' top posteriors change), episode 3 is online (they stay)."""
    (first, _), (second, _) = episodes
    more = [make_episode(20, seed)[0] for seed in (3, 4)]
    model = new_model(changes={"sampler": {"refit_episodes": 1, "refit_doubling": True}})
    learnt = []
    for episode in (first, second, *more):
        n = sum(len(e) for e in model.episodes_)
        before = model.concepts_.top_.theta_[:n].copy() if n else None
        model.learn_episode(episode)
        if before is not None:
            learnt.append(not np.array_equal(model.concepts_.top_.theta_[:n], before))
    assert learnt == [True, False, True]  # episodes 2 and 4 re-learnt, 3 online
    assert not new_model()._refits(10)  # off by default: the batch start alone
    doubling = new_model(changes={"sampler": {"refit_doubling": True}})
    assert [n for n in range(1, 81) if doubling._refits(n)] == [1, 2, 3, 4, 5, 10, 20, 40, 80]


@pytest.mark.parametrize(("refit_sweeps", "sweeps"), [("full", 20), ("scaled", 10), ("warm", 10)])
def test_a_scaled_refit_sweeps_in_proportion_to_the_new_steps(episodes, refit_sweeps, sweeps):
    """``sampler.refit_sweeps``: re-learning two episodes of equal length, "scaled" and "warm"
    give every chain and round of every concept model ``ceil(n_iter × 30 / 60)`` sweeps, "full"
    ``n_iter`` (the kept chain's log joint has one entry per sweep of its rounds); the first
    episode, learnt from scratch on its own, has ``n_iter`` either way."""
    (first, _), (second, _) = episodes
    model = new_model(changes={"sampler": {"refit_episodes": 2, "refit_sweeps": refit_sweeps}})
    model.learn_episode(first)
    rounds, n_iter = CONFIG.sampler.n_rounds, CONFIG.sampler.n_iter
    assert {len(v) for v in model.concepts_.log_likelihood_.values()} == {n_iter * rounds}
    model.learn_episode(second)
    assert {len(v) for v in model.concepts_.log_likelihood_.values()} == {sweeps * rounds}


def test_a_warm_refit_starts_at_the_posteriors_learnt_before(episodes):
    """``refit_sweeps = "warm"``: every concept re-learns from its posteriors of the earlier
    steps, so those steps keep their categories (a relearning from random starts may name them
    in any order); the episode's steps are learnt with them."""
    (first, _), (second, _) = episodes
    model = new_model(changes={"sampler": {"refit_episodes": 2, "refit_sweeps": "warm"}})
    model.learn_episode(first)
    before = {c: p.argmax(axis=1) for c, p in model.learnt_posteriors().items()}
    model.learn_episode(second)
    after = model.learnt_posteriors()
    for concept, kept in before.items():
        assert after[concept].shape[0] == len(first) + len(second)
        assert np.mean(after[concept][: len(first)].argmax(axis=1) == kept) >= 0.9, concept


def test_a_refit_relearns_the_policy_on_the_new_concepts(episodes):
    """After a refit, λ is what the online rule gives from a fresh random start on the new
    posteriors: one REINFORCE step after each episode, on the episodes up to it (Eqs. 6–7,
    with Eq. 7's credit, which needs nothing but the posteriors to replay)."""
    (first, _), (second, _) = episodes
    changes = {"sampler": {"refit_episodes": 2}, "policy": {"credit": "concept"}}
    model = new_model(changes=changes)
    model.learn_episode(first)
    replay = copy.deepcopy(model.policy_).reinitialise()  # the λ_0 the refit draws
    model.learn_episode(second)
    theta, n = model.concepts_.top_.posterior(), len(first)
    steps = [(theta[: n - 1], theta[1:n], first.reward[1:])]
    steps.append((theta[n:-1], theta[n + 1 :], second.reward[1:]))
    for upto in (1, 2):
        replay.update(*(np.concatenate(part) for part in zip(*steps[:upto], strict=True)))
    np.testing.assert_array_equal(model.policy_.weights_, replay.weights_)


@pytest.mark.parametrize("refit_episodes", [0, 2])
def test_loaded_model_continues_learning_like_the_original(episodes, tmp_path, refit_episodes):
    (first, _), (second, _) = episodes
    original = new_model(seed=5, changes={"sampler": {"refit_episodes": refit_episodes}})
    original.learn_episode(first)
    original.save(tmp_path / "model")
    loaded = IntegratedModel.load(tmp_path / "model")
    original.learn_episode(second)
    loaded.learn_episode(second)
    np.testing.assert_array_equal(loaded.concepts_.top_.theta_, original.concepts_.top_.theta_)
    np.testing.assert_array_equal(loaded.policy_.weights_, original.policy_.weights_)


def _edit_json(path: Path, change) -> None:
    meta = json.loads(path.read_text())
    change(meta)
    path.write_text(json.dumps(meta))


CORRUPTIONS = {
    "garbage model.json": lambda d: (d / "model.json").write_text("garbage{"),
    "truncated arrays": lambda d: (d / "arrays.npz").write_bytes(b"PK\x03\x04"),
    "missing concepts": lambda d: shutil.rmtree(d / "concepts"),
    "garbage policy": lambda d: (d / "policy" / "model.json").write_text("[]"),
    "foreign kind": lambda d: _edit_json(d / "model.json", lambda m: m.update(kind="MLDA")),
    "no config": lambda d: _edit_json(d / "model.json", lambda m: m.pop("config")),
    "bad config": lambda d: _edit_json(
        d / "model.json", lambda m: m["config"]["sampler"].update(n_iter=-3)
    ),
    "episodes not a list": lambda d: _edit_json(d / "model.json", lambda m: m.update(episodes=5)),
    "episodes dropped": lambda d: _edit_json(d / "model.json", lambda m: m.update(episodes=[])),
}


@pytest.mark.parametrize("corruption", sorted(CORRUPTIONS))
def test_loading_a_corrupt_model_is_a_value_error(learnt, tmp_path_factory, corruption):
    saved = tmp_path_factory.getbasetemp() / "agent_saved_model"
    if not saved.exists():
        learnt.save(saved)
    target = tmp_path_factory.mktemp("corrupt") / "model"
    shutil.copytree(saved, target)
    CORRUPTIONS[corruption](target)
    with pytest.raises(ValueError):
        IntegratedModel.load(target)


def test_loading_a_missing_directory_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="not a saved"):
        IntegratedModel.load(tmp_path / "nothing")


# ---------------------------------------------------------------------------- configuration


def _with(data: dict, path: str, value) -> dict:
    """A deep copy of ``data`` with the entry at the dotted ``path`` set to ``value``."""
    out = json.loads(json.dumps(data))
    *parents, leaf = path.split(".")
    table = out
    for key in parents:
        table = table[key]
    table[leaf] = value
    return out


BAD_VALUES = [
    ("sampler.n_iter", 0),
    ("top.n_categories", -1),
    ("sampler.alpha", 0.0),
    ("concepts.object.modalities", {"vision": -5.0, "words": 50.0}),
    ("policy.learning_rate", float("nan")),
    ("top.weight", float("inf")),
    ("concepts.object.n_categories", 2.5),
    ("sampler.n_rounds", True),
    ("sampler.n_iter", "10"),
    ("language.enabled", "yes"),
    ("language.weighting", "sentence"),
    ("language.link_threshold", 1.5),
]


@pytest.mark.parametrize(("path", "value"), BAD_VALUES)
def test_agent_config_bad_values_are_named_by_their_key_path(path, value):
    # from a mapping (a file, a saved model): the message starts with the whole key path
    with pytest.raises(ConfigError) as info:
        AgentConfig.from_dict(_with(CONFIG.to_dict(), path, value))
    assert str(info.value).startswith(f"{path}: "), str(info.value)
    # through with_changes, the same
    *parents, leaf = path.split(".")
    overrides = _with({parents[0]: CONFIG.to_dict()[parents[0]]}, path, value)
    with pytest.raises(ConfigError) as info:
        CONFIG.with_changes(overrides)
    assert str(info.value).startswith(f"{path}: "), str(info.value)
    # built in Python: the section's dataclass names the field
    section = CONFIG
    for key in parents:
        section = section[key] if isinstance(section, dict) else getattr(section, key)
    with pytest.raises(ConfigError) as info:
        dataclasses.replace(section, **{leaf: value})
    assert str(info.value).startswith(f"{leaf}: "), str(info.value)


def test_agent_config_bad_value_messages_say_what_is_wrong():
    def message(path: str, value) -> str:
        with pytest.raises(ConfigError) as info:
            AgentConfig.from_dict(_with(CONFIG.to_dict(), path, value))
        return str(info.value)

    assert message("sampler.n_iter", 0) == "sampler.n_iter: must be >= 1, got 0"
    assert message("sampler.alpha", 0.0) == "sampler.alpha: must be > 0.0, got 0.0"
    assert message("sampler.n_rounds", True) == "sampler.n_rounds: must be an integer, got True"
    assert "finite" in message("policy.learning_rate", float("nan"))
    assert "true or false" in message("language.enabled", "yes")
    assert "state, word" in message("language.weighting", "sentence")


@pytest.mark.parametrize(
    ("overrides", "path"),
    [
        ({"n_iters": 3}, "n_iters"),
        ({"sampler": {"n_iters": 3}}, "sampler.n_iters"),
        ({"language": {"languge": False}}, "language.languge"),
        ({"concepts": {"object": {"n_categories": 4, "modality": {}}}}, "concepts.object.modality"),
    ],
)
def test_agent_config_unknown_keys_are_named(overrides, path):
    with pytest.raises(ConfigError, match="unknown key") as info:
        AgentConfig.from_dict(overrides)
    assert str(info.value).startswith(f"{path}: "), str(info.value)


def test_agent_config_inconsistent_concepts_are_named():
    concept = {"modalities": {"vision": 1.0}, "word_modality": "speech"}
    with pytest.raises(ConfigError, match=r"^concepts\.object\.word_modality: 'speech'"):
        AgentConfig.from_dict({"concepts": {"object": concept}})
    with pytest.raises(ConfigError, match=r"^concepts\.top: "):
        AgentConfig.from_dict({"concepts": {"top": {"modalities": {"vision": 1.0, "words": 1.0}}}})
    with pytest.raises(ConfigError, match=r"^language\.word_modality: 'speech'"):
        CONFIG.with_changes({"language": {"word_modality": "speech"}})
    with pytest.raises(ConfigError, match=r"^concepts: at least one"):
        AgentConfig.from_dict({"concepts": {}})


def test_agent_config_from_dict_roundtrip():
    config = CONFIG.with_changes({"language": {"enabled": False}})
    assert config.language.enabled is False and config.top.n_categories == N_TOP
    assert config.sampler == CONFIG.sampler and config.concepts == CONFIG.concepts
    assert dataclasses.replace(config, language=CONFIG.language) == CONFIG
    assert AgentConfig.from_dict(CONFIG.to_dict()) == CONFIG
    assert AgentConfig.from_dict(AGENT.to_dict()) == AGENT
    with pytest.raises(ConfigError, match=r"^concepts: at least one lower concept"):
        AgentConfig.from_dict({})  # the platform declares no concepts: the task does
    assert {f.name for f in dataclasses.fields(AgentConfig)} == set(config.to_dict())
    assert json.loads(json.dumps(CONFIG.to_dict())) == CONFIG.to_dict()


CONFIG_TOML = """
[concepts.object]
n_categories = 4
modalities = { vision = 100, words = 50 }

[concepts.motion]
n_categories = 4
modalities = { motion = 100.0, motion_onehot = 50.0, words = 10.0 }

[concepts.reward]
n_categories = 3
modalities = { reward = 100.0, words = 50.0 }

[top]
n_categories = 8

[sampler]
n_iter = 20
n_rounds = 2
n_init = 1
n_recognition_iter = 5
n_recognition_rounds = 1

[language]
n_states = 12
n_iter = 10
tokenizer = "japanese"
restart_on_links = false

[action]
motion_concept = "motion"
motion_modality = "motion"
object_concept = "object"
object_modality = "vision"
take_motion = "pick_up"

[labels]
motion = ["pick_up", "grasp", "shake", "clean_up"]
motion_onehot = ["pick_up", "grasp", "shake", "clean_up"]
reward = ["negative", "zero", "positive"]
"""


def test_agent_config_from_toml_and_json_files_equals_the_python_one(tmp_path):
    toml_file = tmp_path / "agent.toml"
    toml_file.write_text(CONFIG_TOML, encoding="utf-8")
    assert AgentConfig.load(toml_file) == CONFIG
    json_file = tmp_path / "agent.json"
    json_file.write_text(json.dumps(CONFIG.to_dict()), encoding="utf-8")
    assert AgentConfig.load(json_file) == CONFIG
    # a file that leaves sections out keeps the defaults' (here the tabletop robot's)
    partial = tmp_path / "partial.json"
    partial.write_text(json.dumps({"top": {"n_categories": 8}}), encoding="utf-8")
    assert AgentConfig.load(partial, base=AGENT) == dataclasses.replace(AGENT, top=TopConfig(8))


BAD_FILES = {
    "unknown key": ("[sampler]\nn_iters = 3\n", {"sampler": {"n_iters": 3}}, "sampler.n_iters"),
    "wrong type": ('[sampler]\nn_iter = "10"\n', {"sampler": {"n_iter": "10"}}, "sampler.n_iter"),
    "out of range": (
        "[concepts.object]\nn_categories = 0\nmodalities = { vision = 100.0, words = 50.0 }\n",
        {"concepts": {"object": {"n_categories": 0, "modalities": {"vision": 100.0}}}},
        "concepts.object.n_categories",
    ),
}


@pytest.mark.parametrize("suffix", [".toml", ".json"])
@pytest.mark.parametrize("problem", sorted(BAD_FILES))
def test_a_bad_config_file_is_a_config_error_naming_the_file_and_the_key(tmp_path, problem, suffix):
    toml_text, mapping, key = BAD_FILES[problem]
    path = tmp_path / f"agent{suffix}"
    path.write_text(toml_text if suffix == ".toml" else json.dumps(mapping), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        AgentConfig.load(path)
    message = str(info.value)
    assert message.startswith(f"{path}: {key}: "), message


def test_sections_merge_key_by_key_and_a_concepts_table_replaces_the_concepts():
    """One meaning of a configuration file in every command: ``[sampler] n_iter`` keeps the
    other sampler settings, a ``[concepts]`` table declares every concept."""
    config = AGENT.with_changes(
        {
            "sampler": {"n_iter": 7},
            "concepts": {"object": {"n_categories": 5, "modalities": {"touch": 50.0}}},
            "action": {"motion_concept": None, "object_concept": None},
        }
    )
    assert config.sampler == dataclasses.replace(AGENT.sampler, n_iter=7)
    assert set(config.concepts) == {"object"}
    assert config.concepts["object"].modalities == {"touch": 50.0}
    assert config.concepts["object"].word_modality is None  # no words listed: none read
    assert config.labels == AGENT.labels  # a table not given keeps the default's


def test_a_zero_mass_leaves_a_modality_out(tmp_path):
    path = tmp_path / "vision_only.toml"
    text = "".join(
        f"[concepts.{name}]\nn_categories = {c.n_categories}\nmodalities = "
        + "{ "
        + ", ".join(
            f"{m} = {0.0 if (name, m) == ('object', 'words') else w}"
            for m, w in c.modalities.items()
        )
        + " }\n"
        for name, c in AGENT.concepts.items()
    )
    path.write_text(text, encoding="utf-8")
    config = AGENT.with_changes(load_mapping(path))
    assert config.concepts["object"].modalities == {"vision": 100.0}
    assert config.concepts["object"].word_modality is None
    assert config.concepts["motion"].word_modality == "words"
    # the robot learns with it: its object concept never reads the words
    model = IntegratedModel(VOCABULARY, config, random_state=0)
    rows = {
        "vision": np.eye(4)[[0, 1, 2, 3] * 2] * 5.0,
        "motion": np.eye(4)[[1, 2] * 4],
        "motion_onehot": np.eye(4)[[1, 2] * 4],
        "reward": np.eye(3)[[0, 1] * 4],
    }
    model.fit([Episode(rows, [("boru wo huru",)] * 8, np.zeros(8))])
    assert set(model.concepts_.concept_specs_["object"].modalities) == {"vision"}
    with pytest.raises(ConfigError, match="a concept needs at least one modality"):
        AGENT.with_changes({"concepts": {"object": {"modalities": {"vision": 0, "words": 0}}}})
