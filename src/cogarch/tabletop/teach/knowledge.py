"""What the robot makes of a step, and what it says it knows after an episode.

- :func:`read_step`: before the person answers, the robot's sentence about what it did (Fig. 5D,
  from the sensed object and motion; the reward it expects is part of it), the confidence
  ``Π_C max_k P(z^C = k | obs)`` of the categories it speaks of (Fig. 5A; one recognition
  serves both), and the entropy of its object concept, which decides whether it asks what the
  toy is.
- :func:`desk_categories`: the object category of every toy on the desk (Fig. 5A on each
  candidate's features), with the word the robot links most to that category
  (:func:`category_words`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.errors import InputError
from cogarch.experience import Episode
from cogarch.names import TOP

__all__ = ["DeskToy", "StepReading", "category_words", "desk_categories", "read_step"]


@dataclass(frozen=True)
class StepReading:
    """The robot's reading of one step: ``sentence`` None before it has learnt a grammar,
    ``confidence`` None and ``object_entropy`` ``ln K`` (nats) before it has learnt anything."""

    sentence: str | None
    confidence: float | None
    object_entropy: float


@dataclass(frozen=True)
class DeskToy:
    """A toy on the desk as the robot categorises it after an episode (Fig. 5A)."""

    position: int
    """The toy's place on the desk, counted from the left from 1."""
    category: int
    """The most probable object category (0-based; the robot's own, unnamed)."""
    probability: float
    """That category's posterior probability."""
    word: str | None
    """The word the robot links most to that category (None without words)."""


def _entropy(p: np.ndarray) -> float:
    p = p[p > 0]
    return float(-(p * np.log(p)).sum())


def read_step(model: IntegratedModel, observations: Mapping[str, np.ndarray]) -> StepReading:
    """Read a step from its sensor rows (the reward's left out: the person has not answered)."""
    concept = model.config.action.object_concept
    if not model.is_fitted:
        return StepReading(None, None, math.log(model.config.concepts[concept].n_categories))
    rows = {m: np.asarray(v, dtype=np.float64)[None, :] for m, v in observations.items()}
    posterior = model.categorize(Episode(rows))
    confidence = float(np.prod([p[0].max() for c, p in posterior.items() if c != TOP]))
    try:
        sentence: str | None = model.describe(observations, posterior).sentence
    except InputError:  # no sentence heard yet: no grammar to speak with
        sentence = None
    return StepReading(sentence, confidence, _entropy(posterior[concept][0]))


def category_words(model: IntegratedModel) -> list[str | None]:
    """The word the robot links most to each object category (None without words).

    Word ``v`` for category ``k`` scores ``P(v | k) · P(v is in a state of the object concept)``
    (the word modality's prediction, Appendix B step 5, times the P4C weight of §3.4.3, as
    Fig. 5D's step 2 scores a word); before the BHMM has learnt a grammar, the weight is
    ``1 / mean_k' P(v | k')``, which favours the words particular to one category.
    """
    concept = model.config.action.object_concept
    words = model.config.concepts[concept].word_modality
    k = model.config.concepts[concept].n_categories
    if words is None:
        return [None] * k
    p = model.concepts_.predict_modality(concept, words, np.eye(k))
    bhmm = model.language_.bhmm
    if bhmm is not None and hasattr(bhmm, "state_concepts_"):
        weight = model.language_.word_weights(concept)
    else:
        weight = 1.0 / p.mean(axis=0)
    return [model.vocabulary.word(int(i)) for i in (p * weight).argmax(axis=1)]


def desk_categories(model: IntegratedModel, candidates: np.ndarray) -> list[DeskToy]:
    """The object category of each candidate row (left to right) and its word."""
    action = model.config.action
    if not model.is_fitted or len(candidates) == 0:
        return []
    rows = {action.object_modality: np.asarray(candidates, dtype=np.float64)}
    posterior = model.categorize(Episode(rows))[action.object_concept]
    words = category_words(model)
    return [
        DeskToy(i + 1, int(p.argmax()), float(p.max()), words[int(p.argmax())])
        for i, p in enumerate(posterior)
    ]
