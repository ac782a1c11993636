"""A second concept model plugged into the mMLDA from this file alone: a Gaussian mixture.

The class below is a complete :class:`cogarch.concepts.ConceptModel` over one continuous
modality (diagonal Gaussians, EM in which the rows of earlier learning calls keep their
responsibilities, the online rule of the paper; the Eq. 10 prior message multiplies into the
responsibilities). It is registered as ``"gaussian_mixture"``, and a configuration then uses it
by name next to MLDAs, in the mMLDA and in the whole architecture, with no edit in the package.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
import pytest

from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig, SamplerConfig, TopConfig
from cogarch.concepts import ConceptSpec, MultilayerMLDA, register_concept_model
from cogarch.errors import ConfigError, InputError
from cogarch.experience import Episode
from cogarch.matching import hungarian_accuracy
from cogarch.persistence import as_generator, load_directory, save_directory
from planted import multilayer_corpus

_KIND = "GaussianMixtureConcept"


@register_concept_model("gaussian_mixture")
class GaussianMixtureConcept:
    """K diagonal Gaussians over one continuous modality; responsibilities as the posterior."""

    def __init__(self, n_categories: int, *, n_iter: int = 30, random_state=None) -> None:
        self.n_categories = n_categories
        self.n_iter = n_iter
        self.random_state = random_state
        self.log_likelihood_: list[float] = []

    @classmethod
    def from_settings(
        cls,
        n_categories: int,
        weights: Sequence[float | None] | None,
        sampler: SamplerConfig,
        random_state=None,
    ) -> GaussianMixtureConcept:
        del weights  # token masses mean nothing for continuous values
        return cls(n_categories, n_iter=min(sampler.n_iter, 30), random_state=random_state)

    # -- the model
    def _log_density(self, X: np.ndarray) -> np.ndarray:
        diff = X[:, None, :] - self.means_[None]
        return -0.5 * np.sum(diff**2 / self.vars_ + np.log(2 * np.pi * self.vars_), axis=2)

    def _responsibilities(self, X: np.ndarray, prior: np.ndarray | None) -> np.ndarray:
        log_r = self._log_density(X) + np.log(self.weights_)
        if prior is not None:
            log_r = log_r + np.log(np.clip(prior, 1e-300, None))
        log_r -= log_r.max(axis=1, keepdims=True)
        r = np.exp(log_r)
        return r / r.sum(axis=1, keepdims=True)

    def _m_step(self) -> None:
        r, X = self.resp_, self.X_
        mass = r.sum(axis=0) + 1e-9
        self.weights_ = (mass + 1.0) / (mass.sum() + self.n_categories)
        self.means_ = (r.T @ X) / mass[:, None]
        spread = (r.T @ X**2) / mass[:, None] - self.means_**2
        self.vars_ = np.maximum(spread, 1e-3)

    def _em(self, prior: np.ndarray | None) -> None:
        new = slice(self.first_, None)
        for _ in range(self.n_iter):
            self.resp_[new] = self._responsibilities(self.X_[new], prior)
            self._m_step()
            density = self._log_density(self.X_) + np.log(self.weights_)
            self.log_likelihood_.append(float(np.logaddexp.reduce(density, axis=1).sum()))

    # -- ConceptModel
    def partial_fit(self, X, prior=None) -> GaussianMixtureConcept:
        (block,) = X
        block = np.asarray(block, dtype=np.float64)
        if not hasattr(self, "X_"):
            rng = as_generator(self.random_state)
            self.X_ = np.zeros((0, block.shape[1]))
            self.resp_ = np.zeros((0, self.n_categories))
            self.means_ = block[rng.choice(len(block), self.n_categories, replace=False)]
            self.vars_ = np.full_like(self.means_, block.var(axis=0).mean() + 1e-3)
            self.weights_ = np.full(self.n_categories, 1.0 / self.n_categories)
        self.first_ = len(self.X_)
        self.X_ = np.vstack([self.X_, block])
        self.resp_ = np.vstack([self.resp_, np.full((len(block), self.n_categories), 0.0)])
        self._em(prior)
        return self

    def resample(self, prior=None) -> GaussianMixtureConcept:
        self._em(prior)
        return self

    def replace_modality(self, m: int, X_m) -> GaussianMixtureConcept:
        self.X_[self.first_ :] = np.asarray(X_m, dtype=np.float64)
        return self

    def posterior(self, latest: bool = False) -> np.ndarray:
        return self.resp_[self.first_ :] if latest else self.resp_

    def transform(self, X, prior=None) -> np.ndarray:
        (block,) = X
        if block is None:
            return np.asarray(prior) / np.sum(prior, axis=1, keepdims=True)
        return self._responsibilities(np.asarray(block, dtype=np.float64), prior)

    def predict_modality(self, m: int, posterior) -> np.ndarray:
        return np.asarray(posterior) @ self.means_  # the expected value of the modality

    def modality_counts(self, m: int) -> np.ndarray:
        raise InputError("a Gaussian mixture has no counts")

    @property
    def n_docs_(self) -> int:
        return len(self.X_)

    def save(self, path: str | os.PathLike[str]) -> None:
        meta = {"n_categories": self.n_categories, "n_iter": self.n_iter, "first": self.first_}
        meta["log_likelihood"] = self.log_likelihood_
        arrays = {k: getattr(self, f"{k}_") for k in ("X", "resp", "means", "vars", "weights")}
        save_directory(path, _KIND, meta, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> GaussianMixtureConcept:
        meta, arrays = load_directory(path, _KIND)
        model = cls(meta["n_categories"], n_iter=meta["n_iter"])
        for key, value in arrays.items():
            setattr(model, f"{key}_", np.asarray(value))
        model.first_, model.log_likelihood_ = meta["first"], list(meta["log_likelihood"])
        return model


def _with_size(seed: int):
    """The planted corpus plus a continuous 2-D 'size' of each object (four clusters)."""
    episode = multilayer_corpus(seed)
    centres = np.array([[2.0, 2.0], [6.0, 2.0], [2.0, 6.0], [6.0, 6.0]])
    rng = np.random.default_rng(seed + 99)
    size = centres[episode.object] + rng.normal(0, 0.4, (len(episode.object), 2))
    return episode, {**episode.data, "size": size}


def _concepts() -> dict[str, ConceptSpec]:
    return {
        "object": ConceptSpec(4, ("vision", "words"), (40.0, 12.0)),
        "motion": ConceptSpec(4, ("motion", "words"), (10.0, 12.0)),
        "reward": ConceptSpec(3, ("reward", "words"), (10.0, 12.0)),
        "size": ConceptSpec(4, ("size",), None, None, model="gaussian_mixture"),
    }


def _fit(seed: int) -> tuple[MultilayerMLDA, object, dict]:
    episode, data = _with_size(seed)
    mmlda = MultilayerMLDA(
        _concepts(),
        top=TopConfig(n_categories=12, weight=20.0),
        sampler=SamplerConfig(n_rounds=3, n_iter=20, n_init=2),
        random_state=seed,
    )
    return mmlda.fit(data), episode, data


def test_a_gaussian_mixture_joins_the_mlda_concepts_on_the_graph() -> None:
    mmlda, episode, data = _fit(0)
    assert isinstance(mmlda.lower_["size"], GaussianMixtureConcept)
    posterior = mmlda.posteriors()
    assert hungarian_accuracy(episode.object, posterior["size"].argmax(axis=1)) >= 0.95
    assert hungarian_accuracy(episode.object, posterior["object"].argmax(axis=1)) >= 0.95
    # A model without n_categories_in_use_ counts the categories some row is most probable in.
    assert mmlda.n_categories_in_use_["size"] == np.unique(posterior["size"].argmax(1)).size == 4
    # Through the top, the size alone now predicts the object concept (Eq. 9 into Eq. 10).
    test, test_data = _with_size(7)
    out = mmlda.transform({"size": test_data["size"]})
    assert hungarian_accuracy(test.object, out["object"].argmax(axis=1)) >= 0.9
    # And vision alone predicts the size concept through the top (chance: 0.25), and with it
    # the size itself (the mixture's predicted modality is its expected value).
    out = mmlda.transform({"vision": test_data["vision"]})
    assert hungarian_accuracy(test.object, out["size"].argmax(axis=1)) >= 0.75
    size = mmlda.predict_modality("size", "size", out["size"])
    assert size.shape == (len(test.object), 2)
    assert np.all(size.min(axis=0) > 1.5) and np.all(size.max(axis=0) < 6.5)


def test_a_warm_start_of_a_model_that_takes_none_is_a_config_error() -> None:
    """``refit_sweeps = "warm"`` starts every concept at its posteriors; a plugged model whose
    ``partial_fit`` has no ``start`` cannot be, and says so instead of starting at random."""
    mmlda, _, data = _fit(0)
    start = mmlda.posteriors()
    with pytest.raises(ConfigError, match="GaussianMixtureConcept takes no warm start"):
        mmlda.fit(data, start=start)
    np.testing.assert_array_equal(mmlda.posteriors()["size"], start["size"])  # left as it was
    with pytest.raises(ValueError, match=r"start has no rows for \['top'\]"):
        mmlda.fit(data, start={k: v for k, v in start.items() if k != "top"})


def test_the_plugged_model_is_saved_and_loaded_by_its_registered_name(tmp_path) -> None:
    mmlda, _, data = _fit(1)
    mmlda.save(tmp_path / "m")
    loaded = MultilayerMLDA.load(tmp_path / "m")
    assert isinstance(loaded.lower_["size"], GaussianMixtureConcept)
    np.testing.assert_array_equal(loaded.posteriors()["size"], mmlda.posteriors()["size"])
    probe = {"size": data["size"][:5]}
    np.testing.assert_allclose(
        loaded.recognize_concept("size", probe), mmlda.recognize_concept("size", probe)
    )


def test_a_configuration_names_the_model_and_the_whole_architecture_learns() -> None:
    episode, data = _with_size(2)
    config = AgentConfig.from_dict(
        {
            "concepts": {
                "object": {"n_categories": 4, "modalities": {"vision": 40.0, "words": 12.0}},
                "size": {
                    "n_categories": 4,
                    "modalities": {"size": 1.0},
                    "word_modality": None,
                    "model": "gaussian_mixture",
                },
            },
            "top": {"n_categories": 8, "weight": 20.0},
            "sampler": {"n_iter": 15, "n_rounds": 2, "n_init": 1},
            "language": {"enabled": False},
        }
    )
    words = [f"w{i}" for i in range(data["words"].shape[1])]
    utterances = [tuple(w for w, n in zip(words, row, strict=True) for _ in range(int(n)))
                  for row in data["words"]]  # fmt: skip
    utterances = [(" ".join(u),) if u else () for u in utterances]
    rows = {"vision": data["vision"], "size": data["size"]}
    model = IntegratedModel(words, config, random_state=0)
    model.learn_episode(Episode(rows, utterances))
    posterior = model.learnt_posteriors()
    assert hungarian_accuracy(episode.object, posterior["size"].argmax(axis=1)) >= 0.95
    predicted = model.predict_modalities(Episode({"vision": data["vision"][:10]}))
    assert predicted["size"].shape == (10, 2)


def test_a_model_that_does_not_offer_auto_is_a_config_error() -> None:
    concepts = {"size": ConceptSpec("auto", ("size",), None, None, model="gaussian_mixture")}
    with pytest.raises(
        ConfigError, match="'gaussian_mixture' does not offer n_categories = 'auto'"
    ):
        MultilayerMLDA(concepts).fit({"size": np.zeros((3, 2))})


def test_an_unknown_model_name_is_a_config_error() -> None:
    config = AgentConfig.from_dict(
        {"concepts": {"size": {"modalities": {"size": 1.0}, "word_modality": None, "model": "x"}}}
    )
    with pytest.raises(ConfigError, match="unknown concept model 'x'; known: .*gaussian_mixture"):
        IntegratedModel(["a"], config)
