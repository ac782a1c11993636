"""Tests of the multimodal LDA (paper Appendix A, Eq. A-1, and Appendix B)."""

from __future__ import annotations

import copy
import functools
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.special import gammaln

from cogarch.concepts import MLDA
from cogarch.concepts.tokens import scale_counts, tokenize
from cogarch.matching import hungarian_accuracy, hungarian_matching
from planted import Planted, check_counts, planted_corpus, redraw

WEIGHTS = (40.0, 15.0)


def fitted(seed: int = 0, n_iter: int = 30, restarts: int = 3) -> tuple[MLDA, Planted]:
    """The best of ``restarts`` fits to ``planted_corpus(seed)`` by final log joint (a copy).

    Collapsed Gibbs from a random start lands, for a few per cent of seeds, in a local mode that
    merges two planted categories and splits a third; restarts keep the tests that need a good
    fit independent of the luck of one random stream.
    """
    model, planted = _best_fit(seed, n_iter, restarts)
    return copy.deepcopy(model), copy.deepcopy(planted)


@functools.cache
def _best_fit(seed: int, n_iter: int, restarts: int) -> tuple[MLDA, Planted]:
    planted = planted_corpus(seed)
    return best_of(planted.X, seed, restarts, weights=list(WEIGHTS), n_iter=n_iter), planted


def best_of(X: list[np.ndarray], seed: int, restarts: int = 3, **params) -> MLDA:
    """Fit ``restarts`` MLDAs (K = 3) from seeds ``seed + 1000 r``; keep the best log joint."""
    models = [MLDA(3, random_state=seed + 1000 * r, **params).fit(X) for r in range(restarts)]
    return max(models, key=lambda m: m.log_likelihood_[-1])


def relabel(model_labels: np.ndarray, mapping: dict[int, int]) -> np.ndarray:
    return np.array([mapping.get(int(k), -1) for k in model_labels])


def check_distribution(p: np.ndarray) -> None:
    assert np.all(p >= 0)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)


# ---------------------------------------------------------------------- recovery
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_planted_categories_are_recovered(seed: int) -> None:
    model, planted = fitted(seed)
    assert hungarian_accuracy(planted.labels, model.theta_.argmax(axis=1)) >= 0.95
    check_distribution(model.theta_)
    for phi, dim in zip(model.phi_, (12, 9), strict=True):
        assert phi.shape == (3, dim)
        check_distribution(phi)


def test_each_category_owns_its_planted_features() -> None:
    model, planted = fitted(0)
    mapping = hungarian_matching(planted.labels, model.theta_.argmax(axis=1))
    for m, phi in enumerate(model.phi_):
        for k, true in mapping.items():
            top = np.argsort(-phi[k])[: len(planted.owned[m][true])]
            assert set(top) == set(planted.owned[m][true])


def test_log_likelihood_one_value_per_sweep_and_rises_from_random_start() -> None:
    model, _ = fitted(0, n_iter=25)
    ll = np.asarray(model.log_likelihood_)
    assert ll.shape == (25,) and np.all(np.isfinite(ll))
    assert ll[-5:].mean() > ll[0] + 100


def test_integer_counts_without_weights() -> None:
    planted = planted_corpus(3)
    model = best_of(planted.X, 3, n_iter=30)
    assert hungarian_accuracy(planted.labels, model.theta_.argmax(axis=1)) >= 0.95
    check_counts(model, sum(block.sum(axis=1) for block in planted.X).astype(int))


def test_per_modality_weight_none_uses_raw_counts() -> None:
    planted = planted_corpus(4)
    model = MLDA(3, weights=[40.0, None], n_iter=5, random_state=4).fit(planted.X)
    check_counts(model, 40 + planted.X[1].sum(axis=1).astype(int))


def test_per_modality_beta() -> None:
    planted = planted_corpus(5)
    model = best_of(planted.X, 5, weights=list(WEIGHTS), beta=[0.5, 2.0], n_iter=30)
    assert hungarian_accuracy(planted.labels, model.theta_.argmax(axis=1)) >= 0.95
    counts = model.feature_counts_[1]
    np.testing.assert_allclose(model.phi_[1], (counts + 2.0) / (counts.sum(1)[:, None] + 9 * 2.0))


def test_single_category() -> None:
    planted = planted_corpus(0)
    model = MLDA(1, weights=list(WEIGHTS), n_iter=2, random_state=0).fit(planted.X)
    np.testing.assert_allclose(model.theta_, 1.0)
    check_counts(model, np.full(60, 55))


# ---------------------------------------------------------------------- sampler invariants
def test_count_invariants_after_every_sweep() -> None:
    planted = planted_corpus(1)
    model = MLDA(3, weights=list(WEIGHTS), n_iter=1, random_state=1).fit(planted.X)
    mass = np.full(60, 55)
    check_counts(model, mass)
    for _ in range(8):
        model.resample(n_iter=1)
        check_counts(model, mass)
    # A zero row in one modality contributes no tokens; the row still holds the other's mass.
    X = [planted.X[0].copy(), planted.X[1].copy()]
    X[1][:5] = 0
    model = MLDA(3, weights=list(WEIGHTS), n_iter=1, random_state=1).fit(X)
    mass = np.where(np.arange(60) < 5, 40, 55)
    for _ in range(4):
        check_counts(model, mass)
        model.resample(n_iter=1)


@settings(max_examples=25, deadline=None)
@given(
    data=st.data(),
    n_docs=st.integers(1, 6),
    dims=st.lists(st.integers(1, 4), min_size=1, max_size=3),
    k=st.integers(1, 4),
    seed=st.integers(0, 2**32 - 1),
)
def test_count_invariants_on_random_integer_corpora(data, n_docs, dims, k, seed) -> None:
    X = [
        data.draw(hnp.arrays(np.int64, (n_docs, d), elements=st.integers(0, 5))).astype(float)
        for d in dims
    ]
    model = MLDA(k, n_iter=1, random_state=seed).fit(X)
    mass = sum(block.sum(axis=1) for block in X).astype(int)
    check_counts(model, mass)
    model.resample(n_iter=2)
    check_counts(model, mass)
    check_distribution(model.theta_)


def log_joint_by_hand(model: MLDA, z: np.ndarray, prior: np.ndarray | None = None) -> float:
    """``log p(W, Z | α, β)`` (+ ``Σ_i log prior[d_i, z_i]``) straight from the Dirichlet–
    multinomial formula, with scipy's gammaln."""
    tokens, _ = model.assignments_()
    k, a = model.n_categories, model.alpha
    total = 0.0
    for m, (dim, b) in enumerate(zip(model.dims_, model.beta_, strict=True)):
        for c in range(k):
            sel = (tokens.mod == m) & (z == c)
            n = np.bincount(tokens.feat[sel] - model.offsets_[m], minlength=dim)
            total += (
                gammaln(dim * b) - gammaln(n.sum() + dim * b) + np.sum(gammaln(n + b) - gammaln(b))
            )
    for d in range(model.n_docs_):
        n = np.bincount(z[tokens.doc == d], minlength=k)
        total += gammaln(k * a) - gammaln(n.sum() + k * a) + np.sum(gammaln(n + a) - gammaln(a))
    if prior is not None:
        total += np.sum(np.log(prior[tokens.doc, z]))
    return float(total)


def test_log_likelihood_is_the_collapsed_log_joint() -> None:
    model = MLDA(3, weights=list(WEIGHTS), alpha=0.5, beta=[0.3, 2.0], n_iter=3, random_state=0)
    model.fit(planted_corpus(0).X)
    np.testing.assert_allclose(
        model.log_likelihood_[-1], log_joint_by_hand(model, model.assignments_()[1]), rtol=1e-10
    )
    # Online, the frozen documents' terms are computed once per call: still the whole joint.
    model.partial_fit(planted_corpus(1).X)
    np.testing.assert_allclose(
        model.log_likelihood_[-1], log_joint_by_hand(model, model.assignments_()[1]), rtol=1e-10
    )


@pytest.mark.parametrize("with_prior", [False, True])
def test_sampler_draws_from_the_exact_posterior(with_prior: bool) -> None:
    """On a corpus small enough to enumerate (5 tokens, K = 2: 32 states), the sweeps visit each
    assignment Z as often as ``P(Z | W) ∝ p(W, Z) Π_i prior[d_i, z_i]`` (Eq. A-1 with Eq. 10)."""
    X = [np.array([[2.0, 0.0], [0.0, 1.0]]), np.array([[0.0, 1.0], [1.0, 0.0]])]
    message = np.array([[0.7, 0.3], [0.2, 0.8]])
    prior = message if with_prior else None
    model = MLDA(2, alpha=0.5, beta=[0.3, 2.0], n_iter=1, random_state=0).fit(X, prior=prior)
    states = np.array(list(itertools.product(range(2), repeat=5)))
    log_p = np.array([log_joint_by_hand(model, z, prior) for z in states])
    exact = np.exp(log_p - log_p.max())
    exact /= exact.sum()
    other = np.array([log_joint_by_hand(model, z, None if with_prior else message) for z in states])
    other = np.exp(other - other.max()) / np.exp(other - other.max()).sum()
    visits = np.zeros(len(states))
    n_sweeps = 20000
    for _ in range(n_sweeps):
        model.resample(prior=prior, n_iter=1)
        visits[int(np.dot(model._z, 2 ** np.arange(4, -1, -1)))] += 1
    empirical = visits / n_sweeps
    assert 0.5 * np.abs(empirical - exact).sum() < 0.04
    assert 0.5 * np.abs(exact - other).sum() > 0.3  # the test tells the two targets apart


def test_zero_prior_categories_are_never_assigned() -> None:
    """Eq. 10: the message multiplies every conditional, so a zero entry forbids the category."""
    planted = planted_corpus(2)
    prior = np.ones((60, 3))
    prior[:, 2] = 0.0
    prior[:10, 1] = 0.0
    model = MLDA(3, weights=list(WEIGHTS), n_iter=5, random_state=2).fit(planted.X, prior=prior)
    check_counts(model, np.full(60, 55))
    assert np.all(model._n_dk[:, 2] == 0)
    assert np.all(model._n_dk[:10, 1] == 0)


def test_prior_message_sets_the_labels() -> None:
    planted = planted_corpus(3)
    wanted = (planted.labels + 1) % 3
    prior = np.full((60, 3), 0.01)
    prior[np.arange(60), wanted] = 1.0
    model = MLDA(3, weights=list(WEIGHTS), n_iter=20, random_state=3).fit(planted.X, prior=prior)
    np.testing.assert_array_equal(model.theta_.argmax(axis=1), wanted)


@pytest.mark.parametrize("n_categories", [3, "auto"])
def test_a_warm_start_is_one_chain_from_its_rows(n_categories) -> None:
    """``fit(start=...)``: one chain (not ``n_init``) whose tokens (under "auto", whose
    documents) start in categories drawn from their document's row: started at a relabelling of
    the planted categories, a few sweeps keep it."""
    planted = planted_corpus(3)
    wanted = (planted.labels + 1) % 3
    model = MLDA(n_categories, weights=list(WEIGHTS), n_iter=3, n_init=4, random_state=3)
    width = model.n_slots
    start = np.zeros((60, width))
    start[np.arange(60), wanted] = 1.0
    model.fit(planted.X, start=start)
    assert len(model.log_likelihood_) == 3
    np.testing.assert_array_equal(model.theta_.argmax(axis=1), wanted)
    _, z = model.assignments_()
    assert z.size and set(np.unique(z)) <= {0, 1, 2}


def test_a_warm_start_is_checked() -> None:
    planted = planted_corpus(3)
    model = MLDA(3, weights=list(WEIGHTS), n_iter=3, random_state=3)
    with pytest.raises(ValueError, match=r"start must have shape \(60, 3\)"):
        model.fit(planted.X, start=np.ones((60, 4)))
    with pytest.raises(ValueError, match="not all zero"):
        model.fit(planted.X, start=np.zeros((60, 3)))
    model.fit(planted.X)
    with pytest.raises(ValueError, match="this MLDA is fitted"):
        model.partial_fit([x[:5] for x in planted.X], start=np.ones((5, 3)))


# ---------------------------------------------------------------------- seeds
def test_same_seed_same_result() -> None:
    planted = planted_corpus(7)
    first = MLDA(3, weights=list(WEIGHTS), n_iter=10, random_state=7).fit(planted.X)
    second = MLDA(3, weights=list(WEIGHTS), n_iter=10, random_state=7).fit(planted.X)
    np.testing.assert_array_equal(first.theta_, second.theta_)
    np.testing.assert_array_equal(first.assignments_()[1], second.assignments_()[1])
    assert first.log_likelihood_ == second.log_likelihood_


def test_fit_twice_with_an_int_seed_is_the_same_model() -> None:
    """Each ``fit`` starts from the seed (earlier learning does not move it); a generator is a
    stream, so a second fit draws on."""
    planted = planted_corpus(7)
    model = MLDA(3, weights=list(WEIGHTS), n_iter=10, random_state=7)
    model.partial_fit(planted.X).partial_fit(planted_corpus(8).X)
    first = copy.deepcopy(model.fit(planted.X))
    model.fit(planted.X)
    np.testing.assert_array_equal(model.theta_, first.theta_)
    np.testing.assert_array_equal(model.assignments_()[1], first.assignments_()[1])
    assert model.log_likelihood_ == first.log_likelihood_
    drawn = MLDA(3, weights=list(WEIGHTS), n_iter=10, random_state=np.random.default_rng(7))
    theta = drawn.fit(planted.X).theta_
    assert not np.array_equal(drawn.fit(planted.X).theta_, theta)


def test_generator_as_random_state_is_reproducible() -> None:
    planted = planted_corpus(0)
    a = MLDA(3, weights=list(WEIGHTS), n_iter=5, random_state=np.random.default_rng(11))
    b = MLDA(3, weights=list(WEIGHTS), n_iter=5, random_state=np.random.default_rng(11))
    np.testing.assert_array_equal(a.fit(planted.X).theta_, b.fit(planted.X).theta_)


def test_different_seeds_give_valid_results() -> None:
    planted = planted_corpus(0)
    thetas = []
    for seed in (1, 2):
        model = MLDA(3, weights=list(WEIGHTS), n_iter=10, random_state=seed).fit(planted.X)
        check_distribution(model.theta_)
        check_counts(model, np.full(60, 55))
        thetas.append(model.theta_)
    assert not np.array_equal(thetas[0], thetas[1])


# ---------------------------------------------------------------------- online learning
def test_partial_fit_keeps_earlier_documents() -> None:
    model, planted = fitted(0, n_iter=20)
    tokens_before, z_before = model.assignments_()
    theta_before = model.theta_.copy()
    n_wk_before = model._n_wk.copy()
    new = redraw(planted, 99, np.arange(30) % 3, (40, 15))
    model.partial_fit(new.X)
    tokens_after, z_after = model.assignments_()
    n_old = z_before.size
    np.testing.assert_array_equal(z_after[:n_old], z_before)
    np.testing.assert_array_equal(tokens_after.doc[:n_old], tokens_before.doc)
    np.testing.assert_array_equal(tokens_after.feat[:n_old], tokens_before.feat)
    assert model.theta_.shape == (90, 3)
    np.testing.assert_array_equal(model.theta_[:60], theta_before)
    assert model.n_docs_ == 90 and model.n_active_docs_ == 30
    # The earlier documents' counts stay in the model.
    assert np.all(model._n_wk >= n_wk_before)
    check_counts(model, np.full(90, 55))
    # Resampling (the Eq. 10 update of a later round) touches only the new documents too.
    model.resample(n_iter=3)
    np.testing.assert_array_equal(model.assignments_()[1][:n_old], z_before)
    np.testing.assert_array_equal(model.theta_[:60], theta_before)
    # New documents get the categories learnt from the earlier ones.
    mapping = hungarian_matching(planted.labels, theta_before.argmax(axis=1))
    assert np.mean(relabel(model.theta_[60:].argmax(axis=1), mapping) == new.labels) >= 0.95


def test_partial_fit_improves_on_new_data() -> None:
    """More episodes sharpen φ: held-out words predicted from vision get likelier, and the new
    documents take the categories learnt from the first few."""
    planted = planted_corpus(0, n_docs=6)
    model = best_of(planted.X, 0, weights=list(WEIGHTS), n_iter=30)
    held_out = redraw(planted, 1, np.arange(30) % 3, (40, 15))

    def words_log_prob() -> float:
        p = model.predict_modality(1, model.transform([held_out.X[0], None]))
        return float(np.mean((held_out.X[1] * np.log(p)).sum(axis=1) / held_out.X[1].sum(axis=1)))

    before = words_log_prob()
    new = redraw(planted, 2, np.arange(60) % 3, (40, 15))
    model.partial_fit(new.X)
    assert words_log_prob() > before + 0.05
    mapping = hungarian_matching(planted.labels, model.theta_[:6].argmax(axis=1))
    assert np.mean(relabel(model.theta_[6:].argmax(axis=1), mapping) == new.labels) >= 0.95


def test_partial_fit_before_fit_is_fit() -> None:
    planted = planted_corpus(0)
    a = MLDA(3, weights=list(WEIGHTS), n_iter=5, random_state=0).partial_fit(planted.X)
    b = MLDA(3, weights=list(WEIGHTS), n_iter=5, random_state=0).fit(planted.X)
    np.testing.assert_array_equal(a.theta_, b.theta_)


# ---------------------------------------------------------------------- replace_modality
def cells(model: MLDA, m: int) -> dict[tuple[int, int], list[int]]:
    """Assignments of the active tokens of modality m, keyed by (document, feature)."""
    tokens, z = model.assignments_()
    out: dict[tuple[int, int], list[int]] = {}
    for i in range(model._first_active_token, tokens.size):
        if tokens.mod[i] == m:
            out.setdefault((int(tokens.doc[i]), int(tokens.feat[i])), []).append(int(z[i]))
    return out


def test_replace_modality_warm_start() -> None:
    model, planted = fitted(0, n_iter=10)
    new = redraw(planted, 5, np.arange(40) % 3, (40, 15))
    model.partial_fit(new.X)
    z_frozen = model.assignments_()[1][: model._first_active_token].copy()
    offset = int(model.offsets_[1])
    before = cells(model, 1)
    words = new.X[1].copy()
    words[:, :3] *= 3.0  # re-weighted words (Eq. 11): some cells grow, others shrink
    model.replace_modality(1, words)
    check_counts(model)  # unassigned (new) tokens are not counted yet
    after = cells(model, 1)
    new_counts = scale_counts(words, WEIGHTS[1])
    for (d, f), zs in after.items():
        old = before.get((d, f), [])
        assigned = [k for k in zs if k >= 0]
        assert len(zs) == new_counts[d - 60, f - offset]
        assert len(assigned) == min(len(old), len(zs))
        assert assigned == old[: len(assigned)]
        assert all(k == -1 for k in zs[len(assigned) :])
    model.resample(n_iter=1)
    check_counts(model, np.full(100, 55))
    np.testing.assert_array_equal(model.assignments_()[1][: z_frozen.size], z_frozen)
    # The vision tokens were not touched by the replacement.
    tokens, z = model.assignments_()
    assert np.all(z >= 0)


def test_replace_modality_with_the_same_data_changes_nothing() -> None:
    model, planted = fitted(1, n_iter=5)
    tokens, z = model.assignments_()
    counts = (model._n_dk.copy(), model._n_wk.copy(), model._n_mk.copy())
    model.replace_modality(0, planted.X[0])
    tokens2, z2 = model.assignments_()
    np.testing.assert_array_equal(z, z2)
    np.testing.assert_array_equal(tokens.feat, tokens2.feat)
    for before, after in zip(counts, (model._n_dk, model._n_wk, model._n_mk), strict=True):
        np.testing.assert_array_equal(before, after)


def test_replace_modality_bad_input() -> None:
    model, planted = fitted(0, n_iter=2, restarts=1)
    with pytest.raises(ValueError, match="modality index 2 out of range"):
        model.replace_modality(2, planted.X[1])
    with pytest.raises(ValueError, match="modality 0 has dimension 12, expected 9"):
        model.replace_modality(1, planted.X[0])
    with pytest.raises(ValueError, match="modality 1 data has 10 documents, expected 60"):
        model.replace_modality(1, planted.X[1][:10])
    with pytest.raises(ValueError, match="negative"):
        model.replace_modality(1, -planted.X[1])


# ---------------------------------------------------------------------- recognition
def test_transform_freezes_the_learnt_counts() -> None:
    model, planted = fitted(0, n_iter=10)
    state = [a.copy() for a in (model._n_dk, model._n_wk, model._n_mk, model._z)]
    model.transform(planted.X)
    model.transform([planted.X[0], None])
    for before, after in zip(state, (model._n_dk, model._n_wk, model._n_mk, model._z), strict=True):
        np.testing.assert_array_equal(before, after)


@pytest.mark.parametrize("observed", ["both", "vision", "words"])
def test_recognition_of_new_documents(observed: str) -> None:
    model, planted = fitted(2)
    mapping = hungarian_matching(planted.labels, model.theta_.argmax(axis=1))
    test = redraw(planted, 3, np.arange(30) % 3, (40, 15))
    X = {
        "both": test.X,
        "vision": [test.X[0], None],
        "words": [None, test.X[1]],
    }[observed]
    theta = model.transform(X)
    assert theta.shape == (30, 3)
    check_distribution(theta)
    assert np.mean(relabel(theta.argmax(axis=1), mapping) == test.labels) >= 0.95


def test_missing_modality_is_predicted() -> None:
    """Appendix B step 5: P(w^m | observed) = Σ_k φ_mk θ_k — words from vision and back."""
    model, planted = fitted(1)
    test = redraw(planted, 4, np.arange(30) % 3, (40, 15))
    words = model.predict_modality(1, model.transform([test.X[0], None]))
    assert words.shape == (30, 9)
    check_distribution(words)
    for row, k in zip(words.argmax(axis=1), test.labels, strict=True):
        assert row in set(planted.owned[1][k])
    vision = model.predict_modality(0, model.transform([None, test.X[1]]))
    assert vision.shape == (30, 12)
    for row, k in zip(vision.argmax(axis=1), test.labels, strict=True):
        assert row in set(planted.owned[0][k])


def test_all_missing_returns_the_prior() -> None:
    model, _ = fitted(0, n_iter=2, restarts=1)
    prior = np.array([[1.0, 1.0, 2.0], [0.0, 1.0, 0.0]])
    np.testing.assert_allclose(
        model.transform([None, None], prior=prior), [[0.25, 0.25, 0.5], [0, 1, 0]]
    )
    with pytest.raises(ValueError, match="every modality is missing and no prior"):
        model.transform([None, None])


def test_transform_prior_steers_ambiguous_documents() -> None:
    """Eq. 10 in recognition: a document half of category a, half of b follows the message."""
    model, planted = fitted(0)
    mapping = {
        true: k
        for k, true in hungarian_matching(planted.labels, model.theta_.argmax(axis=1)).items()
    }
    a = redraw(planted, 1, np.zeros(4, dtype=int), (20, 15))
    b = redraw(planted, 2, np.ones(4, dtype=int), (20, 15))
    vision = a.X[0] + b.X[0]
    for wanted in (0, 1):
        prior = np.full((4, 3), 1e-3)  # outweighs a token's likelihood ratio
        prior[:, mapping[wanted]] = 1.0
        theta = model.transform([vision, None], prior=prior)
        assert np.all(theta.argmax(axis=1) == mapping[wanted])
    # Without the message the two categories share the document.
    theta = model.transform([vision, None])
    assert np.all(theta[:, [mapping[0], mapping[1]]].min(axis=1) > 0.25)
    # A document without tokens gets the message itself.
    prior = np.eye(3)
    np.testing.assert_allclose(model.transform([np.zeros((3, 12)), None], prior=prior), prior)


def test_transform_with_explicit_sweeps() -> None:
    model, planted = fitted(0, n_iter=5)
    assert model.transform(planted.X, n_iter=1).shape == (60, 3)
    with pytest.raises(ValueError, match="n_iter must be >= 1"):
        model.transform(planted.X, n_iter=0)


# ---------------------------------------------------------------------- bad input
@pytest.fixture(scope="module")
def small_model() -> tuple[MLDA, Planted]:
    return fitted(0, n_iter=3, restarts=1)


def bad(X: list[np.ndarray], row: int, value: float) -> list[np.ndarray]:
    X = [block.copy() for block in X]
    X[0][row, 0] = value
    return X


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda X: bad(X, 3, -1.0), "modality 0 contains negative values"),
        (lambda X: bad(X, 3, np.nan), "modality 0 contains NaN or infinite values"),
        (lambda X: bad(X, 3, np.inf), "modality 0 contains NaN or infinite values"),
        (lambda X: [X[0], X[1][:-1]], "modality 1 has 59 documents, expected 60"),
        (lambda X: [X[0][0], X[1]], r"modality 0 must be 2-D"),
        (lambda X: [], "non-empty list"),
        (lambda X: X[0], "non-empty list"),
        (lambda X: [X[0], None], r"modality 1 is missing"),
    ],
)
def test_fit_rejects_bad_data(make, match: str) -> None:
    planted = planted_corpus(0)
    with pytest.raises(ValueError, match=match):
        MLDA(3, weights=list(WEIGHTS), n_iter=1).fit(make(planted.X))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_categories": 0}, "n_categories must be an integer >= 1"),
        ({"n_categories": -2}, "n_categories must be an integer >= 1"),
        ({"n_categories": 2.5}, "n_categories must be an integer >= 1"),
        ({"n_categories": 3.0}, "n_categories must be an integer >= 1"),
        ({"n_categories": True}, "n_categories must be an integer >= 1"),
        ({"n_categories": None}, "n_categories must be an integer >= 1"),
        ({"alpha": 0.0}, "alpha must be > 0"),
        ({"beta": -1.0}, "beta must be > 0"),
        ({"beta": [1.0, 1.0, 1.0]}, "beta has 3 values for 2 modalities"),
        ({"weights": [40.0]}, "weights has 1 values for 2 modalities"),
        ({"weights": [40.0, -1.0]}, "weights must be > 0"),
        ({"weights": 40.0}, "weights"),
        ({"n_iter": 0}, "n_iter"),
        ({"n_recognition_iter": 0}, "n_recognition_iter"),
    ],
)
def test_fit_rejects_bad_parameters(kwargs: dict, match: str) -> None:
    params = {"n_categories": 3, "weights": list(WEIGHTS), **kwargs}
    with pytest.raises(ValueError, match=match):
        MLDA(**params).fit(planted_corpus(0).X)


@pytest.mark.parametrize("value", [2.5, 100000.4])
def test_non_integer_counts_without_weights(value: float) -> None:
    X = planted_corpus(0).X
    X = [X[0] + 0, X[1]]
    X[0][0, 0] = value
    with pytest.raises(ValueError, match="counts must be integers"):
        MLDA(3, n_iter=1).fit(X)


def test_transform_rejects_bad_data(small_model) -> None:
    model, planted = small_model
    with pytest.raises(ValueError, match="expected 2 modalities, got 1"):
        model.transform([planted.X[0]])
    with pytest.raises(ValueError, match="expected 2 modalities, got 3"):
        model.transform([*planted.X, planted.X[1]])
    with pytest.raises(ValueError, match="modality 1 has dimension 12, expected 9"):
        model.transform([planted.X[0], planted.X[0]])
    with pytest.raises(ValueError, match="modality 0 contains negative values"):
        model.transform([-planted.X[0], None])
    with pytest.raises(ValueError, match="modality 1 contains NaN"):
        model.transform([None, planted.X[1] * np.nan])
    with pytest.raises(ValueError, match="modality index 5 out of range"):
        model.predict_modality(5, model.transform(planted.X))


def test_partial_fit_rejects_bad_data(small_model) -> None:
    model, planted = small_model
    with pytest.raises(ValueError, match="expected 2 modalities, got 1"):
        model.partial_fit([planted.X[0]])
    with pytest.raises(ValueError, match="modality 0 has dimension 9, expected 12"):
        model.partial_fit([planted.X[1], planted.X[1]])
    assert model.n_docs_ == 60


@pytest.mark.parametrize(
    ("prior", "match"),
    [
        (np.ones((59, 3)), r"prior message has shape \(59, 3\), expected \(60, 3\)"),
        (np.ones((60, 4)), r"prior message has shape \(60, 4\), expected \(60, 3\)"),
        (np.ones(3), r"prior message has shape \(3,\)"),
        (-np.ones((60, 3)), "prior message must be finite and non-negative"),
        (np.full((60, 3), np.nan), "prior message must be finite and non-negative"),
        (np.zeros((60, 3)), "prior message has a row that sums to zero"),
    ],
)
def test_bad_prior_message(small_model, prior: np.ndarray, match: str) -> None:
    model, planted = small_model
    with pytest.raises(ValueError, match=match):
        MLDA(3, weights=list(WEIGHTS), n_iter=1).fit(planted.X, prior=prior)
    with pytest.raises(ValueError, match=match):
        model.resample(prior=prior)
    with pytest.raises(ValueError, match=match):
        model.transform(planted.X, prior=prior)


def test_not_fitted() -> None:
    model = MLDA(3)
    with pytest.raises(ValueError, match="not fitted"):
        model.transform([np.ones((1, 2))])
    with pytest.raises(ValueError, match="not fitted"):
        model.resample()
    with pytest.raises(ValueError, match="not fitted"):
        _ = model.theta_


# ---------------------------------------------------------------------- tokens
@settings(max_examples=25, deadline=None)
@given(
    X=hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=8),
        elements=st.one_of(st.just(0.0), st.floats(0.0, 1e6, allow_subnormal=False)),
    ),
    weight=st.floats(0.5, 5000.0),
)
def test_largest_remainder_rounding(X: np.ndarray, weight: float) -> None:
    counts = scale_counts(X, weight)
    assert counts.dtype == np.int64 and counts.shape == X.shape
    sums = X.sum(axis=1)
    total = round(weight)
    nonempty = sums > 0
    np.testing.assert_array_equal(counts[nonempty].sum(axis=1), total)
    np.testing.assert_array_equal(counts[~nonempty], 0)
    exact = np.zeros_like(X)
    exact[nonempty] = X[nonempty] * total / sums[nonempty, None]
    assert np.all(np.abs(counts - exact) <= 1.0 + 1e-9)
    assert counts.min(initial=0) >= 0
    # Largest remainder: a rounded-up entry's fraction is no smaller than a rounded-down one's.
    frac = exact - np.floor(exact)
    for j in np.flatnonzero(nonempty):
        up = counts[j] > np.floor(exact[j])
        if up.any() and (~up).any():
            assert frac[j][up].min() >= frac[j][~up].max() - 1e-9


def test_tokenize_expands_counts_sorted_by_document_then_modality() -> None:
    counts = [np.array([[2, 0], [0, 1]]), np.array([[0, 0, 1], [3, 0, 0]])]
    tokens = tokenize(counts, np.array([0, 2, 5]), doc_offset=10)
    np.testing.assert_array_equal(tokens.doc, [10, 10, 10, 11, 11, 11, 11])
    np.testing.assert_array_equal(tokens.mod, [0, 0, 1, 0, 1, 1, 1])
    np.testing.assert_array_equal(tokens.feat, [0, 0, 4, 1, 2, 2, 2])


def test_online_calls_continue_after_a_load_as_without_it(tmp_path) -> None:
    """Many online calls, each a partial_fit and a replace_modality of its documents, then a
    save and a load: the loaded model, which sets up its frozen documents at once, and the
    original, which adds them call by call, continue with the same chain, the same log joint
    (the frozen documents' terms) and the same tokens."""
    model = MLDA(3, weights=[40.0, 15.0], n_iter=5, n_init=1, random_state=0)
    model.fit(planted_corpus(0, n_docs=20).X)
    for seed in range(1, 6):
        X = planted_corpus(seed, n_docs=20).X
        model.partial_fit(X)
        model.replace_modality(1, X[1] * np.linspace(0.5, 1.5, X[1].shape[1]))
        model.resample()
    model.save(tmp_path / "m")
    loaded = MLDA.load(tmp_path / "m")
    for m in (model, loaded):
        X = planted_corpus(9, n_docs=20).X
        m.partial_fit(X)
        m.replace_modality(0, X[0] + 1.0)
        m.resample()
    tokens, z = model.assignments_()
    again, z_again = loaded.assignments_()
    for a, b in zip((*vars(tokens).values(), z), (*vars(again).values(), z_again), strict=True):
        np.testing.assert_array_equal(a, b)
    assert loaded.log_likelihood_ == model.log_likelihood_
    np.testing.assert_array_equal(loaded.theta_, model.theta_)
