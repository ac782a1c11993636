"""The one module of :mod:`cogarch.data` that talks to the agent (:mod:`cogarch.agent`).

``learn`` and ``predict`` see a configuration and a model only through these functions: which
modalities and concepts the configuration declares, a model built from a vocabulary, an
episode made of a dataset's rows, and the model's posteriors, predictions and log-likelihoods.
"""

from __future__ import annotations

import json
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.agent import AgentConfig, IntegratedModel
from cogarch.errors import ConfigError, InputError
from cogarch.experience import Episode
from cogarch.names import MOTIONS, REWARD_SIGNS, TOP

__all__ = [
    "categorize",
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
    "new_model",
    "predict_modalities",
    "save_model",
    "sensor_modalities",
    "value_names",
    "word_modality",
]

_REWARDS = np.array([-1.0, 0.0, 1.0])  # the reward-sign one-hot's index → a reward of that sign
_SENSORS = ("vision", "motion", "reward")


def load_config(config: AgentConfig | Mapping[str, Any] | str | os.PathLike[str]) -> AgentConfig:
    """An agent configuration from itself, a mapping, or a TOML / JSON file."""
    if isinstance(config, AgentConfig):
        return config
    if isinstance(config, Mapping):
        return AgentConfig.from_dict(dict(config))
    path = Path(config)
    try:
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text) if path.suffix == ".toml" else json.loads(text)
        return AgentConfig.from_dict(data)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{path}: {exc}") from None


def config_mapping(config: AgentConfig) -> dict[str, Any]:
    """The configuration as plain values (for results.json)."""
    return asdict(config)


def sensor_modalities(config: AgentConfig) -> list[str]:
    """The modalities the concepts read from files (every one but the words)."""
    del config
    return list(_SENSORS)


def word_modality(config: AgentConfig) -> str | None:
    """The modality filled from the utterances, or ``None``."""
    del config
    return "words"


def concept_sizes(config: AgentConfig) -> dict[str, int]:
    """Categories of every lower concept and of the top."""
    sizes = {name: spec.n_categories for name, spec in config.concepts().items()}
    return {**sizes, TOP: config.n_top}


def new_model(words: Sequence[str], config: AgentConfig, seed: int) -> IntegratedModel:
    """A model that has learnt nothing, for the vocabulary ``words``."""
    return IntegratedModel(words, config, random_state=seed)


def load_model(path: str | os.PathLike[str]) -> IntegratedModel:
    """The model saved in ``path`` (a run's ``model/``)."""
    return IntegratedModel.load(path)


def _episode(
    observations: Mapping[str, np.ndarray], utterances: Sequence[tuple[str, ...]] | None
) -> Episode:
    missing = [m for m in _SENSORS if m not in observations]
    if missing:
        raise InputError(f"this model needs every one of {_SENSORS}; missing: {missing}")
    n = observations["vision"].shape[0]
    return Episode(
        observations["vision"],
        observations["motion"].argmax(axis=1),
        _REWARDS[observations["reward"].argmax(axis=1)],
        [()] * n if utterances is None else list(utterances),
    )


def learn_rows(
    model: IntegratedModel,
    observations: Mapping[str, np.ndarray],
    utterances: Sequence[tuple[str, ...]] | None,
) -> None:
    """Learn one episode (Algorithm 1, online rule)."""
    model.learn_episode(_episode(observations, utterances))


def learnt_posteriors(model: IntegratedModel) -> dict[str, np.ndarray]:
    """``{concept: (n_learnt, K), "top": ...}`` of every row learnt so far."""
    out = {name: m.theta_ for name, m in model.concepts_.lower_.items()}
    return {**out, TOP: model.concepts_.top_.theta_}


def categorize(
    model: IntegratedModel,
    observations: Mapping[str, np.ndarray],
    utterances: Sequence[tuple[str, ...]] | None,
) -> dict[str, np.ndarray]:
    """Posteriors of every concept and the top for new rows (Fig. 5A)."""
    return model.categorize(_episode(observations, utterances))


def predict_modalities(
    model: IntegratedModel,
    observations: Mapping[str, np.ndarray],
    utterances: Sequence[tuple[str, ...]] | None,
) -> dict[str, np.ndarray]:
    """``P(modality | observed)`` for every sensor modality of the concepts."""
    episode = _episode(observations, utterances)
    words, _ = model.language_.encode(episode.utterances)
    data = {"vision": episode.vision, "motion": episode.motion_onehot}
    data |= {"reward": episode.reward_onehot, "words": words}
    concept_of = {"vision": "object", "motion": "motion", "reward": "reward"}
    return {m: model.concepts_.predict_modality(data, c, m) for m, c in concept_of.items()}


def log_likelihood(model: IntegratedModel) -> dict[str, list[float]]:
    """The log-likelihood after each sweep: every concept, the top and the BHMM (Fig. 11)."""
    out = {k: [float(v) for v in vs] for k, vs in model.concepts_.log_likelihood_.items()}
    bhmm = model.language_.bhmm
    return out if bhmm is None else {**out, "bhmm": [float(v) for v in bhmm.log_likelihood_]}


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
    out = {}
    for name, spec in model.concepts_.concept_specs_.items():
        dims = model.concepts_.lower_[name].dims_
        out.update({m: int(d) for m, d in zip(spec.modalities, dims, strict=True)})
    return {m: d for m, d in out.items() if m != word_modality(model.config)}


def value_names(config: AgentConfig) -> dict[str, tuple[str, ...]]:
    """The names of the values of the modalities whose columns mean something (a one-hot)."""
    del config
    return {"motion": MOTIONS, "reward": REWARD_SIGNS}
