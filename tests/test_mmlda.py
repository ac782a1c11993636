"""Tests of the multilayer MLDA on the message-passing graph (paper Eqs. 8–10)."""

from __future__ import annotations

import copy
import functools

import numpy as np
import pytest

from cogarch.agent_config import SamplerConfig, TopConfig
from cogarch.concepts import ConceptSpec, MultilayerMLDA
from cogarch.concepts.modules import LowerConceptModule, TopConceptModule, n_docs
from cogarch.concepts.tokens import scale_counts
from cogarch.errors import ConfigError, InternalError
from cogarch.graph import Graph, Module, Phase, Port
from cogarch.matching import hungarian_accuracy, hungarian_matching
from planted import (
    JOINT,
    VOCABULARY,
    PlantedEpisode,
    check_counts,
    multilayer_corpus,
)

LOWER = ("object", "motion", "reward")
N_TOP = len(JOINT)


def concepts() -> dict[str, ConceptSpec]:
    return {
        "object": ConceptSpec(4, ("vision", "words"), (40.0, 12.0)),
        "motion": ConceptSpec(4, ("motion", "words"), (10.0, 12.0)),
        "reward": ConceptSpec(3, ("reward", "words"), (10.0, 12.0)),
    }


def model(
    seed: int = 0, n_top: int = N_TOP, n_jobs: int | None = None, **sampler
) -> MultilayerMLDA:
    """A small mMLDA: ω = 20 for the top's inputs, 3 rounds of 20 sweeps, one chain (a fit's
    ``restarts`` below do what more chains would)."""
    top = TopConfig(n_categories=n_top, weight=20.0)
    settings = SamplerConfig(**{"n_rounds": 3, "n_iter": 20, "n_init": 1, **sampler})
    return MultilayerMLDA(concepts(), top=top, sampler=settings, random_state=seed, n_jobs=n_jobs)


def fitted(seed: int = 0, restarts: int = 4, **kwargs) -> tuple[MultilayerMLDA, PlantedEpisode]:
    """The best of ``restarts`` fits to ``multilayer_corpus(seed)`` by the summed final log joint
    of its four MLDAs (a copy).

    Each MLDA's collapsed Gibbs sampler lands, for some random starts, in a local mode that merges
    two planted categories and splits a third, and a multilayer fit needs all four to escape it;
    restarts keep the tests independent of the luck of one random stream.
    """
    mmlda, episode = _best_fit(seed, restarts, tuple(sorted(kwargs.items())))
    return copy.deepcopy(mmlda), copy.deepcopy(episode)


@functools.cache
def _best_fit(seed: int, restarts: int, kwargs: tuple) -> tuple[MultilayerMLDA, PlantedEpisode]:
    episode = multilayer_corpus(seed)
    fits = [model(seed + 1000 * r, **dict(kwargs)).fit(episode.data) for r in range(restarts)]
    return max(fits, key=total_log_joint), episode


def total_log_joint(mmlda: MultilayerMLDA) -> float:
    return sum(ll[-1] for ll in mmlda.log_likelihood_.values())


def mappings(mmlda: MultilayerMLDA, episode: PlantedEpisode) -> dict[str, dict[int, int]]:
    """Learnt category -> planted label, per concept, matched on the training documents."""
    out = {
        c: hungarian_matching(getattr(episode, c), mmlda.lower_[c].theta_.argmax(axis=1))
        for c in LOWER
    }
    out["top"] = hungarian_matching(episode.joint, mmlda.top_.theta_.argmax(axis=1))
    return out


def accuracy(posterior: np.ndarray, mapping: dict[int, int], truth: np.ndarray) -> float:
    predicted = np.array([mapping.get(int(k), -1) for k in posterior.argmax(axis=1)])
    return float(np.mean(predicted == truth))


def check_distribution(p: np.ndarray) -> None:
    assert np.all(p >= 0)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)


# ---------------------------------------------------------------------- learning
@pytest.mark.parametrize("seed", [0, 1])
def test_every_layer_recovers_its_planted_categories(seed: int) -> None:
    mmlda, episode = fitted(seed)
    for concept in LOWER:
        theta = mmlda.lower_[concept].theta_
        assert theta.shape == (48, concepts()[concept].n_categories)
        assert hungarian_accuracy(getattr(episode, concept), theta.argmax(axis=1)) >= 0.95
    top = mmlda.top_.theta_
    assert top.shape == (48, N_TOP)
    check_distribution(top)
    assert hungarian_accuracy(episode.joint, top.argmax(axis=1)) >= 0.95


def test_top_clusters_are_pure_with_spare_categories() -> None:
    """With more top categories than planted joint ones, no top category mixes two of them."""
    mmlda, episode = fitted(2, n_top=8)
    labels = mmlda.top_.theta_.argmax(axis=1)
    purity = sum(np.bincount(episode.joint[labels == c]).max() for c in np.unique(labels))
    assert purity / labels.size >= 0.95


def test_top_modalities_are_the_lower_posteriors() -> None:
    """Eq. 8: the top MLDA's modality C is ẑ^C, scaled to top_weight tokens per document."""
    mmlda, _ = fitted(0)
    top = mmlda.top_
    np.testing.assert_array_equal(top.dims_, [4, 4, 3])
    np.testing.assert_array_equal(top._n_dk.sum(axis=1), np.full(48, 3 * 20))
    tokens, _ = top.assignments_()
    for m, concept in enumerate(LOWER):
        counts = np.zeros((48, top.dims_[m]), dtype=int)
        on = tokens.mod == m
        np.add.at(counts, (tokens.doc[on], tokens.feat[on] - top.offsets_[m]), 1)
        # The top's data is the lower posterior of the last round, scaled to 20 tokens (the
        # warm-started replacement keeps the top's tokens in step with it).
        theta = mmlda.lower_[concept].theta_
        np.testing.assert_array_equal(counts, scale_counts(theta, 20.0))
        np.testing.assert_array_equal(counts.argmax(axis=1), theta.argmax(axis=1))


def test_recognising_few_rows_runs_the_lower_mldas_without_threads(monkeypatch) -> None:
    """Below ``_THREADED_ROWS`` rows the lower MLDAs recognise one after the other (threads cost
    more than they save there); learning and large recognitions still use the thread pool, and
    the posteriors are the same either way."""
    mmlda, _ = fitted(0)
    few = {m: block[:3] for m, block in multilayer_corpus(54, repeats=1).data.items()}
    threaded = copy.deepcopy(mmlda).transform(few)

    def no_threads(workers: int):
        raise AssertionError("the thread pool was used")

    monkeypatch.setattr("cogarch.graph._executor", no_threads)
    alone = copy.deepcopy(mmlda).transform(few)
    for name, posterior in threaded.items():
        np.testing.assert_array_equal(alone[name], posterior)
    many = multilayer_corpus(54, repeats=12).data
    assert n_docs(many) >= 64
    with pytest.raises(AssertionError, match="thread pool"):
        mmlda.transform(many)


def test_messages_on_the_graph_are_eqs_8_and_9() -> None:
    """P1C carries the lower posterior ẑ^C (Eq. 8); P2C carries Σ_z φ^{top,C}_{zk} θ^{top}_{jz}
    (Eq. 9), which the lower module uses as its prior in the next round (Eq. 10)."""
    mmlda, _ = fitted(0)
    test = multilayer_corpus(54, repeats=1)
    graph, schedule, lower, top = mmlda._graph(Phase.RECOGNIZE, ())
    assert schedule == [LOWER, "top"]  # the lower MLDAs update together, then the top
    for module in lower.values():
        module.recognize(test.data)
    top.recognize()
    graph.run(schedule, 1)
    theta = top.last_theta_
    check_distribution(theta)
    for m, concept in enumerate(LOWER):
        up, down = graph.message(f"P1{concept}"), graph.message(f"P2{concept}")
        assert (up.source, up.target) == (f"{concept}.posterior", f"top.{concept}")
        assert (down.source, down.target) == (f"top.{concept}", f"{concept}.prior")
        check_distribution(up.data)
        np.testing.assert_allclose(down.data, theta @ mmlda.top_.phi_[m])
        check_distribution(down.data)


def test_sampler_state_is_kept_across_rounds() -> None:
    """Warm start: a round continues from the previous round's assignments, not a new draw."""
    mmlda, _ = fitted(0)
    for concept in LOWER:
        ll = mmlda.lower_[concept].log_likelihood_
        assert len(ll) == 3 * 20
        random_start, end_of_round_1, start_of_round_2 = ll[0], ll[19], ll[20]
        assert start_of_round_2 > (random_start + end_of_round_1) / 2
    ll = mmlda.top_.log_likelihood_
    assert len(ll) == 3 * 20
    assert ll[20] > (ll[0] + ll[19]) / 2


def test_lower_update_uses_the_top_down_prior() -> None:
    """Eq. 10: after the first round every lower MLDA samples under the top's prediction."""
    mmlda, _ = fitted(0)
    for concept in LOWER:
        prior = mmlda.lower_[concept]._prior
        assert prior.shape == (48, concepts()[concept].n_categories)
        assert not np.allclose(prior, prior[0, 0])  # not the uniform first-round prior
        check_distribution(prior)
        np.testing.assert_array_equal(
            prior.argmax(axis=1), mmlda.lower_[concept].theta_.argmax(axis=1)
        )


def test_fit_twice_with_an_int_seed_is_the_same_model() -> None:
    episode = multilayer_corpus(3)
    mmlda = model(3, n_rounds=2, n_iter=5)
    first = copy.deepcopy(mmlda.fit(episode.data))
    mmlda.partial_fit(multilayer_corpus(4).data)  # online learning moves the streams on
    mmlda.fit(episode.data)
    for name, posterior in first.posteriors().items():
        np.testing.assert_array_equal(mmlda.posteriors()[name], posterior, err_msg=name)
    assert mmlda.log_likelihood_ == first.log_likelihood_


def test_same_seed_same_result_and_different_seed_valid() -> None:
    a = model(3).fit(multilayer_corpus(3).data)
    b = model(3).fit(multilayer_corpus(3).data)
    for concept in LOWER:
        np.testing.assert_array_equal(a.lower_[concept].theta_, b.lower_[concept].theta_)
    np.testing.assert_array_equal(a.top_.theta_, b.top_.theta_)
    c = model(4).fit(multilayer_corpus(3).data)
    for concept in LOWER:
        check_distribution(c.lower_[concept].theta_)
    check_distribution(c.top_.theta_)
    assert not np.array_equal(a.top_.theta_, c.top_.theta_)


# ---------------------------------------------------------------------- recognition
def test_words_alone_recover_object_motion_reward_and_top() -> None:
    mmlda, episode = fitted(1)
    maps = mappings(mmlda, episode)
    test = multilayer_corpus(51, repeats=3)
    out = mmlda.transform({"words": test.data["words"]})
    assert set(out) == {*LOWER, "top"}
    for concept in LOWER:
        assert out[concept].shape == (18, concepts()[concept].n_categories)
        check_distribution(out[concept])
        assert accuracy(out[concept], maps[concept], getattr(test, concept)) >= 0.95
    assert out["top"].shape == (18, N_TOP)
    assert accuracy(out["top"], maps["top"], test.joint) >= 0.95


def test_vision_alone_predicts_the_object_its_words_and_the_top_down_motion() -> None:
    mmlda, episode = fitted(0)
    maps = mappings(mmlda, episode)
    test = multilayer_corpus(52, repeats=3)
    vision = {"vision": test.data["vision"]}
    out = mmlda.transform(vision)
    assert accuracy(out["object"], maps["object"], test.object) >= 0.95
    # Motion and reward have no observation: their posterior is the top's Eq. 9 prediction. The
    # objects 2 and 3 occur with one motion only, so their motion is predicted from vision.
    unique = np.isin(test.object, [2, 3])
    assert accuracy(out["motion"][unique], maps["motion"], test.motion[unique]) >= 0.95
    words = mmlda.predict_modality("object", "words", out["object"])
    assert words.shape == (18, VOCABULARY)
    check_distribution(words)
    # The argmax word is one the object's documents use (its name, or a motion or reward word
    # that always comes with it); among the object words (ids 0..3) it is the object's name.
    for word, obj in zip(words.argmax(axis=1), test.object, strict=True):
        combos = JOINT[JOINT[:, 0] == obj]
        assert word in {obj, *(4 + combos[:, 1]), *(8 + combos[:, 2])}
    np.testing.assert_array_equal(words[:, :4].argmax(axis=1), test.object)


class Prior(Module):
    """Stands in for the top: sends a fixed Eq. 9 message to one lower concept."""

    def __init__(self, message: np.ndarray):
        self.name = "top"
        self.inputs = {"object": Port("object", "categorical", (None, 4), required=False)}
        self.outputs = {"object": Port("object", "categorical", (None, 4))}
        self.message = message
        self.received: list[np.ndarray] = []

    def update(self, inbox):
        if "object" in inbox:
            self.received.append(inbox["object"].data)
        return {"object": self.message}


def test_lower_module_recognition_follows_the_top_down_message() -> None:
    """Eq. 10 in recognition: vision half of object 0 and half of object 1 is resolved by P2."""
    mmlda, episode = fitted(0)
    learnt = {true: k for k, true in mappings(mmlda, episode)["object"].items()}
    vision = episode.data["vision"]
    mixed = vision[episode.object == 0][:4] + vision[episode.object == 1][:4]
    spec = concepts()["object"]
    for wanted in (0, 1):
        message = np.full((4, 4), 0.01)
        message[:, learnt[wanted]] = 1.0
        lower = LowerConceptModule("object", spec, mmlda.lower_["object"], VOCABULARY)
        top = Prior(message)
        graph = Graph()
        graph.add(lower)
        graph.add(top)
        graph.connect("P1object", "object.posterior", "top.object")
        graph.connect("P2object", "top.object", "object.prior")
        lower.recognize({"vision": mixed})
        graph.run(["top", "object", "top"])
        assert np.all(top.received[-1].argmax(axis=1) == learnt[wanted])


def test_recognition_freezes_every_mlda() -> None:
    mmlda, episode = fitted(0)
    models = [*mmlda.lower_.values(), mmlda.top_]
    state = [(m._n_wk.copy(), m._n_dk.copy(), m._z.copy()) for m in models]
    mmlda.transform(multilayer_corpus(53, repeats=1).data)
    mmlda.transform({"words": episode.data["words"]})
    for m, (n_wk, n_dk, z) in zip(models, state, strict=True):
        np.testing.assert_array_equal(m._n_wk, n_wk)
        np.testing.assert_array_equal(m._n_dk, n_dk)
        np.testing.assert_array_equal(m._z, z)


# ---------------------------------------------------------------------- online learning
def test_partial_fit_grows_the_top_and_keeps_earlier_rows() -> None:
    mmlda, episode = fitted(0)
    maps = mappings(mmlda, episode)
    before = {c: mmlda.lower_[c].theta_.copy() for c in LOWER}
    before["top"] = mmlda.top_.theta_.copy()
    z_before = {c: m.assignments_()[1] for c, m in [*mmlda.lower_.items(), ("top", mmlda.top_)]}
    new = multilayer_corpus(60, repeats=2)
    mmlda.partial_fit(new.data)
    models = {**mmlda.lower_, "top": mmlda.top_}
    for name, m in models.items():
        assert m.theta_.shape[0] == 48 + 12
        np.testing.assert_array_equal(m.theta_[:48], before[name])
        z = m.assignments_()[1]
        np.testing.assert_array_equal(z[: z_before[name].size], z_before[name])
    for concept in LOWER:
        new_theta = mmlda.lower_[concept].theta_[48:]
        assert accuracy(new_theta, maps[concept], getattr(new, concept)) >= 0.95
    # Every MLDA's counts agree with its tokens; each document holds its token mass.
    for name, mass in [("object", 52), ("motion", 22), ("reward", 22), ("top", 60)]:
        check_counts(models[name], np.full(60, mass))
    assert accuracy(mmlda.top_.theta_[48:], maps["top"], new.joint) >= 0.95


def test_partial_fit_before_fit_is_fit() -> None:
    episode = multilayer_corpus(0)
    a = model(0).partial_fit(episode.data)
    b = model(0).fit(episode.data)
    np.testing.assert_array_equal(a.top_.theta_, b.top_.theta_)


def test_declared_concepts() -> None:
    episode = multilayer_corpus(0, repeats=2)
    mmlda = MultilayerMLDA(
        concepts(),
        top=TopConfig(n_categories=6, weight=10.0),
        sampler=SamplerConfig(n_rounds=1, n_iter=2, n_init=1),
        random_state=0,
    )
    mmlda.fit(episode.data)
    assert set(mmlda.lower_) == set(LOWER)
    assert [mmlda.lower_[c].n_categories for c in LOWER] == [4, 4, 3]
    mass = sum(concepts()["object"].weights)  # every row is scaled to exactly Σ ω tokens
    np.testing.assert_array_equal(mmlda.lower_["object"]._n_dk.sum(axis=1), mass)


# ---------------------------------------------------------------------- bad input
def test_missing_modality_when_learning() -> None:
    data = dict(multilayer_corpus(0).data)
    del data["motion"]
    with pytest.raises(ValueError, match="concept 'motion' needs modality 'motion'"):
        model(0).fit(data)


def test_word_vocabulary_must_match() -> None:
    mmlda, episode = fitted(0, n_rounds=1, n_iter=2, restarts=1)
    with pytest.raises(ValueError, match="vocabulary size 5, the model was learnt with 12"):
        mmlda.transform({"words": episode.data["words"][:, :5]})


def test_documents_must_agree() -> None:
    data = dict(multilayer_corpus(0).data)
    data["reward"] = data["reward"][:10]
    with pytest.raises(ValueError, match="agree in their number of documents"):
        model(0).fit(data)


def test_not_fitted_and_bad_parameters() -> None:
    with pytest.raises(ValueError, match="not fitted"):
        model(0).transform({"words": np.ones((1, VOCABULARY))})
    with pytest.raises(ConfigError, match="n_rounds: must be >= 1"):
        model(0, n_rounds=0)
    with pytest.raises(ValueError, match="at least one lower concept"):
        MultilayerMLDA({}).fit(multilayer_corpus(0).data)
    with pytest.raises(ConfigError, match="n_categories: must be >= 1"):
        model(0, n_top=0)
    mmlda, episode = fitted(0, n_rounds=1, n_iter=2, restarts=1)
    with pytest.raises(ValueError, match="concept 'object' has no modality 'motion'"):
        mmlda.predict_modality("object", "motion", np.full((1, 4), 0.25))


def test_concept_spec_validation() -> None:
    with pytest.raises(ValueError, match="word modality 'words' is not among"):
        ConceptSpec(3, ("vision",))
    with pytest.raises(ValueError, match="1 weights for 2 modalities"):
        ConceptSpec(3, ("vision", "words"), (1.0,))


def test_modules_declare_their_ports() -> None:
    mmlda, _ = fitted(0, n_rounds=1, n_iter=2, restarts=1)
    lower = LowerConceptModule("object", concepts()["object"], mmlda.lower_["object"], VOCABULARY)
    assert lower.inputs["prior"].shape == (None, 4) and not lower.inputs["prior"].required
    assert lower.inputs["word_weights"].shape == (VOCABULARY,)
    assert lower.outputs["word_counts"].shape == (VOCABULARY, 4)
    top = TopConceptModule(mmlda.top_, {"object": 4, "motion": 4})
    assert set(top.inputs) == {"object", "motion", "prior"} and not top.inputs["prior"].required
    assert set(top.outputs) == {"object", "motion", "posterior"}
    shape = (None, mmlda.top.n_categories)
    assert top.inputs["prior"].shape == top.outputs["posterior"].shape == shape
    with pytest.raises(ValueError, match="may not be called 'prior'"):
        TopConceptModule(mmlda.top_, {"object": 4, "prior": 4})
    with pytest.raises(InternalError, match="no task staged"):
        top.update({})
    with pytest.raises(InternalError, match="no data staged"):
        lower.update({})


def test_results_do_not_depend_on_threads() -> None:
    episode = multilayer_corpus(5)
    one = model(5, n_jobs=1).fit(episode.data)
    two = model(5, n_jobs=2).fit(episode.data)
    for concept in LOWER:
        np.testing.assert_array_equal(one.lower_[concept].theta_, two.lower_[concept].theta_)
    np.testing.assert_array_equal(one.top_.theta_, two.top_.theta_)
    test = multilayer_corpus(55, repeats=1).data
    out_one, out_two = one.transform(test), two.transform(test)
    for key, value in out_one.items():
        np.testing.assert_array_equal(value, out_two[key])


def test_empty_episode_changes_nothing() -> None:
    mmlda, episode = fitted(0, n_rounds=2, n_iter=5, restarts=1)
    before = {c: m.theta_.copy() for c, m in [*mmlda.lower_.items(), ("top", mmlda.top_)]}
    mmlda.partial_fit({k: v[:0] for k, v in episode.data.items()})
    for c, m in [*mmlda.lower_.items(), ("top", mmlda.top_)]:
        np.testing.assert_array_equal(m.theta_, before[c])
