"""Language understanding (paper Fig. 5C, Appendix B).

A sentence is turned into its bag of words w^w, weighted per concept by Eq. 11 (the BHMM's P4C
message, sent by the :class:`~cogarch.language.coupling.Language` module before the lower concept
models update), and the mMLDA recognises the concepts from the words alone by message passing
with frozen parameters. The sentence's meaning is read off per lower concept: for a concept with
a labelled sensor modality (the motion, the reward sign), the prediction of that unobserved
modality's value, ``P(l | words) = Σ_k P(l | z^M = k) P(z^M = k | words)``
(:func:`~cogarch.inference.act.label_distribution`; for a one-hot modality ``P(w^M | words) =
Σ_k φ^M_k P(z^M = k | words)``); for any other (the object), the category posterior, under the
categories' names.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cogarch.concepts import MultilayerMLDA
from cogarch.errors import InputError
from cogarch.inference.act import label_distribution
from cogarch.language.coupling import Language
from cogarch.language.vocabulary import Sentence

__all__ = ["Prediction", "Understanding", "category_names", "sentence_posteriors", "understand"]


@dataclass(frozen=True)
class Prediction:
    """The most probable value, its probability and the whole distribution over ``labels``."""

    label: str
    probability: float
    distribution: np.ndarray
    labels: tuple[str, ...]

    def by_label(self) -> dict[str, float]:
        """The distribution by label, summed over labels that name several categories.

        Two categories of a concept may carry the same name (a category left unmatched by
        Hungarian naming is named by the label it overlaps most).
        """
        out: dict[str, float] = {}
        for label, p in zip(self.labels, self.distribution, strict=True):
            out[label] = out.get(label, 0.0) + float(p)
        return out


@dataclass(frozen=True)
class Understanding:
    """What a sentence means to the robot (Fig. 5C): a prediction per lower concept."""

    concepts: Mapping[str, Prediction]
    unknown_words: tuple[str, ...]

    def __getitem__(self, concept: str) -> Prediction:
        return self.concepts[concept]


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
        raise InputError(
            f"need one label per posterior row, got {len(labels)} labels "
            f"for posteriors of shape {posteriors.shape}"
        )
    names = sorted(set(labels))
    mass = np.stack([posteriors[np.asarray(labels) == name].sum(axis=0) for name in names])
    return tuple(names[i] for i in mass.argmax(axis=0))


def labelled_modality(
    model: MultilayerMLDA, concept: str, labels: Mapping[str, Sequence[str]]
) -> str | None:
    """The concept's sensor modality whose values have names in ``labels``, if any."""
    spec = model.concept_specs_[concept]
    return next((m for m in spec.modalities if m != spec.word_modality and m in labels), None)


def sentence_posteriors(
    model: MultilayerMLDA, language: Language, sentences: Sequence[Sentence]
) -> tuple[dict[str, np.ndarray], list]:
    """Every concept's posterior from the words of each sentence alone (Appendix B), and the
    encoded sentences (their unknown words)."""
    if isinstance(sentences, str) or not isinstance(sentences, Sequence) or not sentences:
        raise InputError("sentences must be a non-empty list of utterances")
    encoded = [language.vocabulary.encode(sentence) for sentence in sentences]
    words = np.stack([language.vocabulary.counts(e.ids) for e in encoded])
    return model.transform({language.modality: words}, couplings=[language]), encoded


def understand(
    model: MultilayerMLDA,
    language: Language,
    sentences: Sequence[Sentence],
    category_names: Mapping[str, Sequence[str]] | None = None,
    labels: Mapping[str, Sequence[str]] | None = None,
    label_rows: Mapping[str, ArrayLike] | None = None,
) -> list[Understanding]:
    """Understand each sentence: a prediction for every lower concept (Fig. 5C).

    ``language`` is the module the model learnt with (model 1 weights the words by Eq. 11, model
    2 does not). ``labels`` names the values of labelled modalities (``AgentConfig.labels``, in
    the index order of each modality's values); ``label_rows`` gives the
    noise-free row of each label of a modality that is not a one-hot of them (the robot's motor
    repertoire); ``category_names`` names the categories of the other concepts (e.g. from
    :func:`category_names`), which are otherwise called ``"category k"``. Unknown words are
    left out with a warning and reported; a sentence without any known word is an InputError.
    """
    labels = {} if labels is None else labels
    rows = {} if label_rows is None else label_rows
    names = {} if category_names is None else category_names
    posterior, encoded = sentence_posteriors(model, language, sentences)
    predictions: dict[str, list[Prediction]] = {}
    for concept, spec in model.concept_specs_.items():
        modality = labelled_modality(model, concept, labels)
        if modality is not None:
            values = label_distribution(
                model, concept, modality, posterior[concept], rows.get(modality)
            )
            if values.shape[1] != len(labels[modality]):
                raise InputError(
                    f"the {modality} modality has {values.shape[1]} values, "
                    f"not the {len(labels[modality])} labels given"
                )
            predictions[concept] = [_prediction(v, labels[modality]) for v in values]
            continue
        k = spec.n_slots
        category = list(names.get(concept, [f"category {i}" for i in range(k)]))
        if len(category) != k:
            raise InputError(f"{len(category)} names for the {k} categories of {concept!r}")
        predictions[concept] = [_prediction(p, category) for p in posterior[concept]]
    return [
        Understanding({c: rows[j] for c, rows in predictions.items()}, e.unknown)
        for j, e in enumerate(encoded)
    ]
