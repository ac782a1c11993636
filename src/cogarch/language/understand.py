"""Language understanding (paper Fig. 5C; paper-notes §3.3, §5.7 "Language understanding").

A sentence is turned into its bag of words w^w, weighted per concept by Eq. 11 (the BHMM's
P4C message, sent by the :class:`~cogarch.language.coupling.Language` module before the lower
MLDAs update), and the mMLDA recognises the concepts from the words alone by message passing
with frozen parameters (Appendix B). The sentence's meaning is then read off as predictions of
the unobserved real-world information: the object category (the object concept's category
posterior), the motion ``P(w^M | words) = Σ_k φ^M_k P(z^M = k | words)`` and the reward sign
``P(w^R | words)`` likewise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.concepts import MultilayerMLDA
from cogarch.language.coupling import Language
from cogarch.language.vocabulary import Sentence
from cogarch.names import MOTIONS, REWARD_SIGNS

__all__ = ["Prediction", "Understanding", "category_names", "understand"]


@dataclass(frozen=True)
class Prediction:
    """The most probable value, its probability and the whole distribution over ``labels``."""

    label: str
    probability: float
    distribution: np.ndarray
    labels: tuple[str, ...]


@dataclass(frozen=True)
class Understanding:
    """What a sentence means to the robot (Fig. 5C)."""

    object: Prediction
    motion: Prediction
    reward: Prediction
    unknown_words: tuple[str, ...]


def _prediction(distribution: np.ndarray, labels: Sequence[str]) -> Prediction:
    best = int(np.argmax(distribution))
    return Prediction(labels[best], float(distribution[best]), distribution, tuple(labels))


def category_names(posteriors: np.ndarray, labels: Sequence[str]) -> tuple[str, ...]:
    """Name every category of a concept by the true label it holds most of.

    ``posteriors`` are the ``(n, K)`` category posteriors of n training documents whose true
    labels are ``labels``; category k is named by ``argmax_label Σ_{j: label_j = label} P(k | j)``
    (two categories may get the same name, an honest reading of an imperfect clustering).
    """
    posteriors = np.asarray(posteriors, dtype=np.float64)
    if posteriors.ndim != 2 or posteriors.shape[0] != len(labels) or not len(labels):
        raise ValueError(
            f"need one label per posterior row, got {len(labels)} labels "
            f"for posteriors of shape {posteriors.shape}"
        )
    names = sorted(set(labels))
    mass = np.stack([posteriors[np.asarray(labels) == name].sum(axis=0) for name in names])
    return tuple(names[i] for i in mass.argmax(axis=0))


def understand(
    model: MultilayerMLDA,
    language: Language,
    sentences: Sequence[Sentence],
    object_names: Sequence[str] | None = None,
) -> list[Understanding]:
    """Understand each sentence: predicted object category, motion and reward sign (Fig. 5C).

    ``language`` is the module the model learnt with (model 1 weights the words by Eq. 11, model
    2 does not). ``object_names`` names the object concept's categories (e.g. from
    :func:`category_names`); without it they are called ``"category k"``. The motion and reward
    predictions are over :data:`~cogarch.names.MOTIONS` and :data:`~cogarch.names.REWARD_SIGNS`,
    the index order of w^M and w^R. Unknown words are left out with a warning and reported;
    a sentence without any known word is a ``ValueError``.
    """
    if isinstance(sentences, str) or not isinstance(sentences, Sequence) or not sentences:
        raise ValueError("sentences must be a non-empty list of utterances")
    encoded = [language.vocabulary.encode(sentence) for sentence in sentences]
    words = np.stack([language.vocabulary.counts(e.ids) for e in encoded])
    posterior = model.transform({language.modality: words}, couplings=[language])
    specs = model.concept_specs_
    k_object = specs["object"].n_categories
    names = [f"category {k}" for k in range(k_object)] if object_names is None else object_names
    if len(names) != k_object:
        raise ValueError(f"{len(names)} object names for {k_object} object categories")
    motion = _sensor_prediction(model, posterior, "motion", MOTIONS)
    reward = _sensor_prediction(model, posterior, "reward", REWARD_SIGNS)
    return [
        Understanding(
            _prediction(posterior["object"][j], names),
            _prediction(motion[j], MOTIONS),
            _prediction(reward[j], REWARD_SIGNS),
            e.unknown,
        )
        for j, e in enumerate(encoded)
    ]


def _sensor_prediction(
    model: MultilayerMLDA, posterior: dict[str, np.ndarray], concept: str, labels: Sequence[str]
) -> np.ndarray:
    """``P(w^C | words) = Σ_k P(z^C = k | words) φ^C_k`` of a concept's sensor modality."""
    spec = model.concept_specs_[concept]
    sensor = next(m for m in spec.modalities if m != spec.word_modality)
    phi = model.lower_[concept].phi_[spec.modalities.index(sensor)]
    if phi.shape[1] != len(labels):
        raise ValueError(f"the {concept} modality has {phi.shape[1]} values, not {len(labels)}")
    return posterior[concept] @ phi
