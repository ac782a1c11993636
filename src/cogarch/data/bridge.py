"""The one module of :mod:`cogarch.data` that talks to the agent (:mod:`cogarch.agent`).

``learn`` and ``predict`` see a configuration and a model only through these functions: which
modalities and concepts the configuration declares, a model built from a vocabulary, an
episode made of a dataset's rows, and the model's posteriors, predictions and log-likelihoods.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cogarch.agent import AgentConfig, IntegratedModel
from cogarch.experience import Episode
from cogarch.names import TOP

__all__ = [
    "categorize",
    "category_names",
    "concept_sizes",
    "config_mapping",
    "learn_rows",
    "learnt_posteriors",
    "load_config",
    "load_model",
    "log_likelihood",
    "modality_dims",
    "model_config",
    "model_words",
    "name_categories",
    "new_model",
    "predict_modalities",
    "save_model",
    "sensor_modalities",
    "value_names",
    "word_modality",
]

Rows = Mapping[str, np.ndarray]
Utterances = Sequence[tuple[str, ...]] | None


def load_config(config: AgentConfig | Mapping[str, Any] | str | os.PathLike[str]) -> AgentConfig:
    """An agent configuration from itself, a mapping, or a TOML / JSON file."""
    if isinstance(config, AgentConfig):
        return config
    if isinstance(config, Mapping):
        return AgentConfig.from_dict(dict(config))
    return AgentConfig.load(config)


def config_mapping(config: AgentConfig) -> dict[str, Any]:
    """The configuration as plain values (for results.json)."""
    return config.to_dict()


def sensor_modalities(config: AgentConfig) -> list[str]:
    """The modalities the concepts read from files (every one but the words)."""
    return config.sensor_modalities()


def word_modality(config: AgentConfig) -> str | None:
    """The modality filled from the utterances, or ``None``."""
    return config.word_modality


def concept_sizes(config: AgentConfig) -> dict[str, int]:
    """Categories of every lower concept and of the top."""
    sizes = {name: c.n_categories for name, c in config.concepts.items()}
    return {**sizes, TOP: config.top.n_categories}


def value_names(config: AgentConfig) -> dict[str, tuple[str, ...]]:
    """The names of the values of the modalities whose columns mean something (a one-hot)."""
    return dict(config.labels)


def new_model(words: Sequence[str], config: AgentConfig, seed: int) -> IntegratedModel:
    """A model that has learnt nothing, for the vocabulary ``words``."""
    return IntegratedModel(words, config, random_state=seed)


def load_model(path: str | os.PathLike[str]) -> IntegratedModel:
    """The model saved in ``path`` (a run's ``model/``)."""
    return IntegratedModel.load(path)


def save_model(model: IntegratedModel, path: str | os.PathLike[str]) -> None:
    """Save ``model`` as a model directory."""
    model.save(path)


def model_config(model: IntegratedModel) -> AgentConfig:
    """The configuration ``model`` was built with."""
    return model.config


def model_words(model: IntegratedModel) -> tuple[str, ...]:
    """The vocabulary ``model`` knows."""
    return model.vocabulary.words


def modality_dims(model: IntegratedModel) -> dict[str, int]:
    """The number of columns of each sensor modality ``model`` learnt."""
    return {m: int(v.shape[1]) for m, v in model.episodes_[0].observations.items()}


def _episode(observations: Rows, utterances: Utterances) -> Episode:
    return Episode(dict(observations), [] if utterances is None else list(utterances))


def learn_rows(model: IntegratedModel, observations: Rows, utterances: Utterances) -> None:
    """Learn one episode (Algorithm 1, online rule; no scalar reward, so no policy step)."""
    model.learn_episode(_episode(observations, utterances))


def learnt_posteriors(model: IntegratedModel) -> dict[str, np.ndarray]:
    """``{concept: (n_learnt, K), "top": ...}`` of every row learnt so far."""
    return model.learnt_posteriors()


def name_categories(model: IntegratedModel, names: Mapping[str, Sequence[str]]) -> None:
    """Name the categories of concepts (what ``understand`` reports)."""
    for concept, labels in names.items():
        model.name_categories(concept, labels)


def category_names(model: IntegratedModel) -> dict[str, tuple[str, ...]]:
    """The names given to the categories of concepts, by concept."""
    return dict(model.category_names_)


def categorize(model: IntegratedModel, observations: Rows, utterances: Utterances) -> dict:
    """Posteriors of every concept and the top for new rows (Fig. 5A)."""
    return model.categorize(_episode(observations, utterances))


def predict_modalities(
    model: IntegratedModel, observations: Rows, utterances: Utterances
) -> dict[str, np.ndarray]:
    """``P(modality | observed)`` for every modality of the concepts (Appendix B step 5)."""
    return model.predict_modalities(_episode(observations, utterances))


def log_likelihood(model: IntegratedModel) -> dict[str, list[float]]:
    """The log-likelihood after each sweep: every concept, the top and the BHMM (Fig. 11)."""
    return {k: [float(v) for v in vs] for k, vs in model.log_likelihood_.items()}
