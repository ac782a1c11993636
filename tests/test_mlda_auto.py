"""Tests of ``n_categories = "auto"``: the weak-limit HDP prior over an MLDA's categories
(cogarch.concepts.weights; paper §6's non-parametric extension), its sparse sampler, its
persistence, and the configuration that asks for it."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from scipy.special import gammaln

from cogarch.agent import IntegratedModel, concept_specs
from cogarch.agent_config import AgentConfig, SamplerConfig, TopConfig
from cogarch.concepts import MLDA, MultilayerMLDA
from cogarch.concepts._kernels import gibbs_sweeps, table_counts
from cogarch.concepts.moves import best_merge, propose_split
from cogarch.errors import ConfigError, InputError, ModelFileError
from cogarch.experience import Episode
from cogarch.matching import hungarian_accuracy
from cogarch.names import TOP
from cogarch.tabletop.agent import AGENT
from planted import (
    VOCABULARY,
    check_counts,
    draw,
    multilayer_corpus,
    planted_corpus,
    prototypes,
)

WEIGHTS = [40.0, 15.0]
#: Room for 8 categories of disjoint owned features in both modalities.
DIMS, PER = (40, 30), (4, 3)


def kernel_state(seed: int) -> np.ndarray:
    """A well-mixed xoshiro256** state for calling a kernel directly (as MLDA seeds them)."""
    return np.random.default_rng(seed).integers(1, 2**63, size=4, dtype=np.uint64)


def planted(seed: int, n_categories: int, n_docs: int = 96):
    return planted_corpus(seed, n_docs, n_categories, DIMS, PER)


def auto_fit(X, seed: int, **params) -> MLDA:
    settings = {"weights": WEIGHTS, "n_iter": 30, "n_init": 2, "random_state": seed} | params
    return MLDA("auto", **settings).fit(X)


# ---------------------------------------------------------------------- the count is found
@pytest.mark.parametrize("n_categories", [3, 5, 8])
@pytest.mark.parametrize("seed", [0, 1])
def test_auto_finds_the_planted_number_of_categories(n_categories: int, seed: int) -> None:
    corpus = planted(seed, n_categories)
    model = auto_fit(corpus.X, seed)
    assert abs(model.n_categories_in_use_ - n_categories) <= 1
    assert hungarian_accuracy(corpus.labels, model.theta_.argmax(axis=1)) >= 0.9
    assert model.theta_.shape == (96, 20)  # K_max columns, most of them unused
    check_counts(model, np.full(96, 55))


def test_documents_that_share_a_common_part_are_told_apart() -> None:
    """Categories whose histograms share half their mass (as the sensed motions share the
    joints each leaves still, docs/world.md) are found: seated greedily one document after
    another, every document joined the first category."""
    rng = np.random.default_rng(4)
    common = np.tile(rng.dirichlet(np.ones(12)), (4, 1))
    owned, _ = prototypes(rng, 4, 24, 4)
    labels = np.arange(80) % 4
    X = [draw(rng, np.hstack([0.5 * common, 0.5 * owned]), labels, 100)]
    model = MLDA("auto", weights=[100.0], n_iter=30, n_init=2, random_state=4).fit(X)
    assert abs(model.n_categories_in_use_ - 4) <= 1
    assert hungarian_accuracy(labels, model.theta_.argmax(axis=1)) >= 0.9


def test_seating_documents_already_seated_takes_them_out_of_the_counts_first() -> None:
    """A seating sweep over documents already seated takes each out of the counts first."""
    corpus = planted(5, 3)
    model = auto_fit(corpus.X, 5, seat_sweeps=1)
    check_counts(model, np.full(96, 55))
    model.seat_sweeps = 3
    model._seat()
    check_counts(model, np.full(96, 55))
    assert np.all(model._n_dk.max(axis=1) == 55)  # each document one block again


def test_unused_categories_keep_a_negligible_share() -> None:
    model = auto_fit(planted(2, 3).X, 2)
    used = np.unique(model.theta_.argmax(axis=1))
    unused = np.setdiff1d(np.arange(model.n_slots), used)
    assert model.global_weights_[unused].sum() < 0.05
    assert model.theta_[:, unused].sum(axis=1).max() < 0.05
    np.testing.assert_allclose(model.global_weights_.sum(), 1.0)


def test_online_learning_opens_a_category_for_documents_of_a_new_kind() -> None:
    """partial_fit seats each new document: one that no category in use explains opens one."""
    corpus = planted(3, 4, n_docs=80)
    seen = corpus.labels < 3
    model = auto_fit([block[seen] for block in corpus.X], 3)
    assert model.n_categories_in_use_ == 3
    model.partial_fit([block[~seen] for block in corpus.X])
    assert model.n_categories_in_use_ == 4
    new = model.theta_[model.n_docs_ - int((~seen).sum()) :].argmax(axis=1)
    assert np.unique(new).size == 1 and new[0] not in model.theta_[:60].argmax(axis=1)


def test_partial_fit_without_sweeps_leaves_the_new_documents_seated() -> None:
    corpus = planted(10, 3)
    model = auto_fit(corpus.X, 10)
    more = planted(11, 3)
    model.partial_fit(more.X, n_iter=0)
    check_counts(model, np.full(192, 55))
    new = model.theta_[96:].argmax(axis=1)
    assert hungarian_accuracy(more.labels, new) == 1.0
    assert np.all(model._n_dk[96:].max(axis=1) == 55)  # each document in one block


def test_summary_says_how_many_categories_are_in_use() -> None:
    model = auto_fit(planted(0, 3).X, 0)
    assert model.summary().startswith("MLDA: 3 categories in use of at most 20 (auto)")
    fixed = MLDA(3, weights=WEIGHTS, n_iter=5, random_state=0).fit(planted(0, 3).X)
    assert fixed.summary().startswith("MLDA: 3 categories in use of 3 ")


# ---------------------------------------------------------------------- merging and splitting
def split_by_vision(seed: int) -> tuple[list[np.ndarray], np.ndarray]:
    """3 categories, each of two visual kinds: vision (modality 0) tells the 6 kinds apart
    (half of a kind's features are its category's), the words (modality 1, the heavier) only
    the 3 categories."""
    rng = np.random.default_rng(seed)
    kinds = np.arange(96) % 6
    category, _ = prototypes(rng, 3, 40, 4)
    kind, _ = prototypes(rng, 6, 40, 4)
    vision = 0.5 * category[np.arange(6) % 3] + 0.5 * kind
    words, _ = prototypes(rng, 3, 30, 3)
    return [draw(rng, vision, kinds, 20), draw(rng, words, kinds % 3, 100)], kinds % 3


def test_merging_unites_the_kinds_that_the_words_make_one_category() -> None:
    """Seated by vision, the chain keeps the 6 visual kinds (no token move merges them); the
    merges of the next update find the 3 categories of the words."""
    X, labels = split_by_vision(7)
    model = MLDA("auto", weights=[20.0, 100.0], n_iter=20, n_init=2, seat_on=[0], random_state=7)
    model.fit(X)
    assert model.n_categories_in_use_ >= 5
    seated = np.unique(model.theta_.argmax(axis=1))
    message = np.full((96, model.n_slots), 0.5 / model.n_slots)
    message[np.arange(96), model.theta_.argmax(axis=1)] += 0.5  # as sharp as the top's
    model.resample(message)
    assert model.n_categories_in_use_ == 3
    assert hungarian_accuracy(labels, model.theta_.argmax(axis=1)) == 1.0
    check_counts(model, np.full(96, 120))
    # the message merged with the categories: nothing left on the ones merged away
    closed = np.setdiff1d(seated, np.unique(model.theta_.argmax(axis=1)))
    assert closed.size == seated.size - 3 and np.all(model._prior[:, closed] == 0.0)
    np.testing.assert_allclose(model._prior.sum(axis=1), 1.0)


def test_without_merge_or_online_the_categories_stay() -> None:
    X, _ = split_by_vision(8)
    params = {"weights": [20.0, 100.0], "n_iter": 20, "seat_on": [0], "random_state": 8}
    kept = MLDA("auto", split_merge=False, **params).fit(X)
    seated = kept.n_categories_in_use_
    assert seated >= 5 and kept.resample().n_categories_in_use_ == seated
    online = MLDA("auto", **params).fit([x[:48] for x in X])
    online.partial_fit([x[48:] for x in X])
    seated = online.n_categories_in_use_
    online.resample()  # an online step: the earlier documents keep their categories
    assert seated >= 5 and online.n_categories_in_use_ == seated


def test_a_merge_gains_what_it_changes_in_the_log_joint() -> None:
    """best_merge's gain is the exact change of log p(W, Z | α) when every token of one
    category moves to the other and α_k goes with it."""
    corpus = planted(6, 3)
    model = auto_fit(corpus.X, 6)
    alpha = model._doc_prior.alpha
    into, merged, gain = best_merge(
        model._n_dk, model._n_wk, model._n_mk, model.offsets_, model.beta_, alpha
    )
    t, z = model.assignments_()
    tokens, args = (t.doc, t.feat, t.mod), (96, model.n_slots)
    before = exact_log_joint(tokens, z, *args, alpha, DIMS, model.beta_)
    merged_alpha = alpha.copy()
    merged_alpha[into] += merged_alpha[merged] - np.finfo(np.float64).tiny
    merged_alpha[merged] = np.finfo(np.float64).tiny
    moved = np.where(z == merged, into, z)
    after = exact_log_joint(tokens, moved, *args, merged_alpha, DIMS, model.beta_)
    assert gain == pytest.approx(after - before, rel=1e-9)
    assert gain < 0  # the 3 planted categories are each more probable apart


def merged_pair(seed: int) -> tuple[MLDA, np.ndarray]:
    """An auto model of 3 planted categories with two of them put in one (as a seating that
    merged them would leave them), and the labels."""
    corpus = planted(seed, 3)
    model = auto_fit(corpus.X, seed)
    kept = np.unique(model.theta_.argmax(axis=1))
    model._z[model._z == kept[1]] = kept[0]
    model._recount(96)
    model._doc_prior.merge(int(kept[0]), int(kept[1]))
    return model, corpus.labels


def test_a_split_gains_what_it_changes_in_the_log_joint() -> None:
    model, _ = merged_pair(9)
    alpha = model._doc_prior.alpha
    t, z = model.assignments_()
    category = int(np.bincount(z).argmax())
    empty = int(np.flatnonzero(model._n_mk.sum(axis=0) == 0)[0])
    rng = np.random.default_rng(9)
    split = propose_split(
        t, z, category, empty, model.offsets_, model.beta_, alpha, np.ones(2, dtype=np.bool_),
        rng, kernel_state(9),
    )  # fmt: skip
    assert split is not None and 0.0 < split.share < 1.0
    moved = np.where((z == category) & np.isin(t.doc, split.moved), empty, z)
    split_alpha = alpha.copy()
    split_alpha[empty] += alpha[category] * (1.0 - split.share)
    split_alpha[category] *= split.share
    tokens, args = (t.doc, t.feat, t.mod), (96, model.n_slots)
    before = exact_log_joint(tokens, z, *args, alpha, DIMS, model.beta_)
    after = exact_log_joint(tokens, moved, *args, split_alpha, DIMS, model.beta_)
    assert split.gain == pytest.approx(after - before, rel=1e-9)


def test_splitting_separates_two_categories_held_as_one() -> None:
    model, labels = merged_pair(11)
    assert model.n_categories_in_use_ == 2
    model.resample()
    assert model.n_categories_in_use_ == 3
    assert hungarian_accuracy(labels, model.theta_.argmax(axis=1)) == 1.0
    check_counts(model, np.full(96, 55))


# ---------------------------------------------------------------------- the sampler
def exact_log_joint(tokens, z, n_docs, k, alpha, dims, beta, prior=None, frozen=None):
    """``log p(W, Z | α_1..α_K, β)`` (+ ``Σ_i log prior``) by the Dirichlet–multinomial formula;
    with ``frozen`` (the counts ``N_mkw`` of other documents, ``(V, K)``), the topic–feature
    factor is the fixed ``Π_i φ_{z_i w_i}`` of recognition instead."""
    offsets = np.concatenate([[0], np.cumsum(dims)])
    total = 0.0
    for m, (dim, b) in enumerate(zip(dims, beta, strict=True)):
        for c in range(k):
            sel = (tokens[2] == m) & (z == c)
            n = np.bincount(tokens[1][sel] - offsets[m], minlength=dim)
            if frozen is None:
                total += gammaln(dim * b) - gammaln(n.sum() + dim * b)
                total += np.sum(gammaln(n + b) - gammaln(b))
            else:
                block = frozen[offsets[m] : offsets[m + 1], c]
                total += np.sum(n * np.log((block + b) / (block.sum() + dim * b)))
    for d in range(n_docs):
        n = np.bincount(z[tokens[0] == d], minlength=k)
        total += gammaln(alpha.sum()) - gammaln(n.sum() + alpha.sum())
        total += np.sum(gammaln(n + alpha) - gammaln(alpha))
    if prior is not None:
        total += np.sum(np.log(prior[tokens[0], z]))
    return float(total)


@pytest.mark.parametrize("learning", [True, False])
def test_sparse_sweeps_draw_from_the_exact_conditional(learning: bool) -> None:
    """The sparse kernel, which lumps the empty categories, visits each assignment of a
    corpus small enough to enumerate (5 tokens, K = 3: 243 states) as often as the exact
    posterior under unequal α_k and an Eq. 10 message. Learning, categories empty and open all
    the time; in recognition (frozen N_mkw with an empty category) only the document counts
    move."""
    doc = np.array([0, 0, 0, 1, 1], dtype=np.int32)
    feat = np.array([0, 0, 2, 1, 3], dtype=np.int32)
    mod = np.array([0, 0, 1, 0, 1], dtype=np.int32)
    dims, beta = np.array([2, 2]), np.array([0.3, 2.0])
    alpha = np.array([0.7, 0.2, 0.05])
    prior = np.array([[0.5, 0.3, 0.2], [0.2, 0.2, 0.6]])
    k = 3
    frozen = np.array([[4, 0, 0], [1, 3, 0], [2, 0, 0], [0, 5, 0]], dtype=np.int32)
    n_wk = np.zeros((4, k), np.int32) if learning else frozen.copy()
    n_mk = np.zeros((2, k), np.int32) if learning else np.stack([n_wk[:2].sum(0), n_wk[2:].sum(0)])
    n_dk = np.zeros((2, k), np.int32)
    z = np.full(5, -1, dtype=np.int32)
    states = np.array(list(itertools.product(range(k), repeat=5)))
    tokens = (doc, feat, mod)
    target = np.array(
        [
            exact_log_joint(tokens, s, 2, k, alpha, dims, beta, prior, None if learning else frozen)
            for s in states
        ]
    )
    exact = np.exp(target - target.max())
    exact /= exact.sum()
    rng_state = kernel_state(0)
    no_acc = np.zeros((0, 0))
    visits = np.zeros(len(states))
    n_sweeps = 30000
    for _ in range(n_sweeps):
        gibbs_sweeps(
            doc, feat, mod, z, 0, 5, n_dk, n_wk, n_mk, dims, beta, alpha, prior, 0, 1,
            learning, True, rng_state, 1, no_acc,
        )  # fmt: skip
        visits[int(np.dot(z, k ** np.arange(4, -1, -1)))] += 1
    assert 0.5 * np.abs(visits / n_sweeps - exact).sum() < 0.04


def test_sparse_and_dense_sweeps_are_the_same_chain_when_no_category_is_empty() -> None:
    """With every category holding tokens throughout, the lump is empty and the sparse kernel
    makes the dense kernel's draws (the loop order over categories can differ only once a
    category has emptied)."""
    corpus = planted(0, 3)
    model = MLDA(3, weights=WEIGHTS, n_iter=10, random_state=0).fit(corpus.X)
    t, _ = model.assignments_()
    runs = []
    for sparse in (False, True):
        z, n_dk, n_wk, n_mk = (a.copy() for a in (model._z, model._n_dk, model._n_wk, model._n_mk))
        gibbs_sweeps(
            t.doc, t.feat, t.mod, z, 0, t.size, n_dk, n_wk, n_mk, model.dims_, model.beta_,
            np.full(3, 1.0), model._prior, 0, 5, True, sparse, kernel_state(1),
            5, np.zeros((0, 0)),
        )  # fmt: skip
        assert np.all(n_mk.sum(axis=0) > 0)
        runs.append(z)
    np.testing.assert_array_equal(runs[0], runs[1])


def test_table_counts_follow_antoniak() -> None:
    """m_jk of N_jk tokens under α_k: at least 1, at most N_jk, mean Σ_{i<N} α/(α+i)."""
    n_dk = np.array([[30, 0, 1], [5, 2, 0]], dtype=np.int32)
    alpha = np.array([0.5, 3.0, 0.1])
    draws = np.array([table_counts(n_dk, alpha, 0, 2, kernel_state(s)) for s in range(1, 4001)])
    assert np.all(draws >= (n_dk > 0).sum(axis=0)) and np.all(draws <= n_dk.sum(axis=0))
    expected = [sum(a / (a + i) for n in n_dk[:, k] for i in range(n)) for k, a in enumerate(alpha)]
    np.testing.assert_allclose(draws.mean(axis=0), expected, rtol=0.05)


def test_log_likelihood_is_the_log_joint_at_the_global_weights() -> None:
    """Online too, where the frozen documents' terms are evaluated from their histogram."""
    model = auto_fit(planted(4, 3).X, 4, n_iter=3, alpha=0.5, beta=[0.3, 2.0])
    for _ in range(2):
        tokens, z = model.assignments_()
        expected = exact_log_joint(
            (tokens.doc, tokens.feat, tokens.mod), z, model.n_docs_, model.n_slots,
            model._doc_prior.alpha, model.dims_, model.beta_,
        )  # fmt: skip
        np.testing.assert_allclose(model.log_likelihood_[-1], expected, rtol=1e-10)
        model.partial_fit(planted(5, 3).X)


def test_recognition_predicts_from_words_alone() -> None:
    corpus = planted(6, 5)
    model = auto_fit(corpus.X, 6)
    post = model.transform([None, corpus.X[1]])
    assert post.shape == (96, 20)
    np.testing.assert_allclose(post.sum(axis=1), 1.0)
    assert hungarian_accuracy(corpus.labels, post.argmax(axis=1)) >= 0.9


# ---------------------------------------------------------------------- persistence
def test_save_and_load_continue_the_same_chain(tmp_path) -> None:
    corpus = planted(7, 4)
    model = auto_fit(corpus.X, 7, n_iter=10)
    model.save(tmp_path / "m")
    loaded = MLDA.load(tmp_path / "m")
    assert loaded.n_categories == "auto" and loaded.max_categories == 20
    np.testing.assert_array_equal(loaded.global_weights_, model.global_weights_)
    np.testing.assert_array_equal(loaded.theta_, model.theta_)
    more = planted(8, 4)
    model.partial_fit(more.X)
    loaded.partial_fit(more.X)
    np.testing.assert_array_equal(loaded.assignments_()[1], model.assignments_()[1])
    np.testing.assert_array_equal(loaded.global_weights_, model.global_weights_)
    assert loaded.log_likelihood_ == model.log_likelihood_


def test_a_corrupt_global_weight_file_is_refused(tmp_path) -> None:
    model = auto_fit(planted(9, 3).X, 9, n_iter=5)
    model.save(tmp_path / "m")
    arrays = dict(np.load(tmp_path / "m" / "arrays.npz"))
    arrays["global_weights"] = arrays["global_weights"][:5]
    np.savez(tmp_path / "m" / "arrays.npz", **arrays)
    with pytest.raises(ModelFileError, match="corrupt MLDA model.*length 20"):
        MLDA.load(tmp_path / "m")


def test_parameters_are_checked() -> None:
    X = planted(0, 3).X
    with pytest.raises(InputError, match="n_categories must be an integer >= 1 or 'auto'"):
        MLDA("many").fit(X)
    with pytest.raises(InputError, match="max_categories must be an integer >= 1"):
        MLDA("auto", max_categories=0).fit(X)
    with pytest.raises(InputError, match="gamma must be > 0"):
        MLDA("auto", gamma=0.0).fit(X)
    with pytest.raises(InputError, match="seat_on must name modalities 0..1"):
        MLDA("auto", seat_on=[2]).fit(X)


# ---------------------------------------------------------------------- the whole model
AUTO = {"n_categories": "auto", "max_categories": 8}


CORPUS_MODALITIES = ("vision", "motion", "reward", "words")
"""What :func:`planted.multilayer_corpus` records."""


def auto_config(**top) -> AgentConfig:
    """The tabletop robot on "auto", reading the synthetic corpus's modalities only (no motor
    program: the corpus's motion rows stand for the arm's)."""
    concepts = {}
    for name, spec in AGENT.to_dict()["concepts"].items():
        kept = {m: w for m, w in spec["modalities"].items() if m in CORPUS_MODALITIES}
        concepts[name] = {**spec, **AUTO, "modalities": kept}
    return AGENT.with_changes(
        {
            "concepts": concepts,
            "top": {"n_categories": "auto", "max_categories": 10} | top,
            "language": {"enabled": False},
            "sampler": {"n_iter": 20, "n_rounds": 2, "n_init": 2},
        }
    )


def test_multilayer_model_with_every_concept_on_auto(tmp_path) -> None:
    corpus = multilayer_corpus(0)
    model = MultilayerMLDA(
        concept_specs(auto_config()),
        top=TopConfig(n_categories="auto", max_categories=10),
        sampler=SamplerConfig(n_iter=20, n_rounds=2, n_init=2),
        random_state=0,
    ).fit(corpus.data)
    used = model.n_categories_in_use_
    assert abs(used["object"] - 4) <= 1 and abs(used["motion"] - 4) <= 1
    assert abs(used["reward"] - 3) <= 1 and used[TOP] <= 10
    post = model.posteriors()
    assert post["object"].shape[1] == 8 and post[TOP].shape[1] == 10
    assert hungarian_accuracy(corpus.motion, post["motion"].argmax(axis=1)) >= 0.9
    assert "motion: " in model.summary() and "of at most 8 (auto)" in model.summary()
    model.save(tmp_path / "mm")
    loaded = MultilayerMLDA.load(tmp_path / "mm")
    assert loaded.n_categories_in_use_ == used
    np.testing.assert_array_equal(loaded.posteriors()[TOP], post[TOP])
    # Online, the first round only seats an auto concept's documents: 1 round of 2 samples.
    before = {name: len(trace) for name, trace in model.log_likelihood_.items()}
    model.partial_fit(multilayer_corpus(1).data)
    grown = {name: len(trace) - before[name] for name, trace in model.log_likelihood_.items()}
    assert grown == {"object": 20, "motion": 20, "reward": 20, TOP: 40}
    check_counts(model.lower_["motion"])


def test_the_policy_copes_with_top_categories_left_unused(tmp_path) -> None:
    """REINFORCE (Eqs. 4–7) over K_max top categories: the state ẑ puts almost nothing on the
    unused ones, so their columns of Λ get almost no gradient, and the actions never taken
    (an unused category is never the argmax) lose probability at every update."""
    corpus = multilayer_corpus(1)
    words = [f"w{v}" for v in range(VOCABULARY)]
    utterances = [(" ".join(np.repeat(words, row.astype(int))),) for row in corpus.data["words"]]
    rewards = corpus.reward - 1.0  # negative, zero, positive
    agent = IntegratedModel(words, auto_config(), random_state=0)
    half = len(rewards) // 2
    for part in (slice(0, half), slice(half, None)):
        sensors = {m: corpus.data[m][part] for m in ("vision", "motion", "reward")}
        agent.learn_episode(Episode(sensors, utterances[part], rewards[part]))
    theta = agent.learnt_posteriors()[TOP]
    unused = np.setdiff1d(np.arange(10), theta.argmax(axis=1))
    assert unused.size and theta[:, unused].max() < 0.05
    initial = IntegratedModel(words, auto_config(), random_state=0).policy_.policy(theta)
    pi = agent.policy_.policy(theta)
    assert pi[:, unused].sum(axis=1).mean() < initial[:, unused].sum(axis=1).mean()
    z_bar = agent.next_concept(theta[0])
    assert z_bar.shape == (10,) and np.isclose(z_bar.sum(), 1.0)
    agent.save(tmp_path / "agent")
    loaded = IntegratedModel.load(tmp_path / "agent")
    np.testing.assert_array_equal(loaded.next_concept(theta[0]), z_bar)


# ---------------------------------------------------------------------- configuration
def test_auto_is_accepted_for_every_concept_and_the_top() -> None:
    config = auto_config()
    assert config.concepts["object"].n_categories == "auto"
    assert config.concepts["object"].n_slots == 8 and config.top.n_slots == 10
    assert AGENT.concepts["object"].n_slots == 4 and AGENT.top.n_slots == 24
    assert AgentConfig.from_dict(config.to_dict()) == config


def test_the_example_puts_every_concept_on_auto() -> None:
    example = Path(__file__).parents[1] / "examples" / "auto_categories.toml"
    config = AgentConfig.load(example, base=AGENT)
    assert {c.n_categories for c in config.concepts.values()} == {"auto"}
    assert config.top.n_categories == "auto" and config.top.n_slots == 48


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        ("concepts.object.n_categories", "many", "must be an integer or 'auto', got 'many'"),
        ("top.n_categories", "Auto", "must be an integer or 'auto', got 'Auto'"),
        ("concepts.motion.n_categories", 2.5, "must be an integer or 'auto', got 2.5"),
        ("top.max_categories", 0, "must be >= 1, got 0"),
        ("sampler.gamma", 0.0, "must be > 0.0, got 0.0"),
    ],
)
def test_a_bad_category_count_is_one_line_naming_the_key(path, value, message) -> None:
    *tables, key = path.split(".")
    overrides: dict = {key: value}
    for table in reversed(tables):
        overrides = {table: overrides}
    with pytest.raises(ConfigError) as info:
        AGENT.with_changes(overrides)
    assert str(info.value) == f"{path}: {message}"
