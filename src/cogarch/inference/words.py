"""What each word means to a learnt model: per-word diagnostics of the language's links.

A word is tied to a concept in two places, and either can fail on its own:

- in the data: the steps where it was heard fall in few categories of the concept. Its
  information ``1 − H(K | v) / H(K)`` (:func:`~cogarch.language.coupling.word_information`,
  the counts ``N_vk = Σ_t n_tv P(z_t = k)`` over every learnt step) is what the BHMM links its
  states with, and a word *names* the concept when it reaches the model's ``link_threshold``
  (the rule the instruction reader applies to each word). A noun heard on the steps of two
  categories (its toys learnt partly in another toy's category) tells about half of it;
- in the grammar: the BHMM state that emits most of the word's tokens, and the concept that
  state is linked to (:meth:`~cogarch.language.bhmm.BHMM.link_concepts`; ``None`` for a
  function-word state).

:func:`word_links` reports both for every word (``cogarch words RUN [WORD...]``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cogarch.concepts.mmlda import MultilayerMLDA
from cogarch.errors import InputError
from cogarch.inference.act import label_distribution
from cogarch.inference.understand import labelled_modality
from cogarch.language.bhmm import FUNCTION_STATE
from cogarch.language.coupling import Language, word_information

__all__ = [
    "WordLink",
    "category_labels",
    "word_category_counts",
    "word_information_by_concept",
    "word_links",
]


@dataclass(frozen=True)
class WordLink:
    """One word's ties to the concepts (module docstring)."""

    word: str
    heard: float
    """How many times the word was heard in the learnt steps."""
    information: dict[str, float]
    """Per concept, ``1 − H(K | v) / H(K)`` over the learnt steps."""
    names: tuple[str, ...]
    """The concepts whose information reaches the link threshold."""
    categories: dict[str, dict[str, float]]
    """Per concept, the share of the word's hearings in each category, by category name (the
    categories that share a name summed)."""
    state: int | None
    """The BHMM state that emits most of the word's tokens (None: never emitted)."""
    state_share: float
    """The share of the word's tokens emitted by that state."""
    state_concept: str | None
    """The concept that state is linked to (None: a function-word state)."""


def word_category_counts(
    language: Language, posteriors: Mapping[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """Per concept, the word–category counts ``N_vk = Σ_t n_tv P(z_t = k)``, ``(V, K)``: the
    words heard at the learnt steps (``language.bags_``) weighted by the steps' category
    posteriors ``posteriors[concept]``."""
    out = {}
    for concept, posterior in posteriors.items():
        posterior = np.asarray(posterior, dtype=np.float64)
        if language.bags_.shape[0] != posterior.shape[0]:
            raise InputError(
                f"the model's words ({language.bags_.shape[0]} steps) and its learnt steps of "
                f"{concept!r} ({posterior.shape[0]}) disagree in number"
            )
        out[concept] = language.bags_.T @ posterior
    return out


def word_information_by_concept(
    language: Language, posteriors: Mapping[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """Per concept, every vocabulary word's information about its category, ``(V,)``, from
    :func:`word_category_counts` (module docstring)."""
    return _information(word_category_counts(language, posteriors))


def _information(counts: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Every word's information about each concept's category, from its word–category counts
    (:func:`word_category_counts`)."""
    return {concept: word_information([n])[:, 0] for concept, n in counts.items()}


def category_labels(
    concepts: MultilayerMLDA,
    concept: str,
    names: Mapping[str, Sequence[str]],
    labels: Mapping[str, Sequence[str]],
    label_rows: Mapping[str, ArrayLike],
) -> tuple[str, ...]:
    """A name for each category of ``concept``: its given name (``names``, e.g. the object
    categories named from the training steps), else the most probable value of its labelled
    modality (the motion a motion category holds most of), else ``"category k"``."""
    k = concepts.concept_specs_[concept].n_slots
    if concept in names:
        return tuple(names[concept])
    modality = labelled_modality(concepts, concept, labels)
    if modality is None:
        return tuple(f"category {i}" for i in range(k))
    values = label_distribution(concepts, concept, modality, np.eye(k), label_rows.get(modality))
    return tuple(labels[modality][int(i)] for i in values.argmax(axis=1))


def word_links(
    language: Language,
    posteriors: Mapping[str, np.ndarray],
    category_names: Mapping[str, Sequence[str]],
    threshold: float,
    words: Sequence[str] | None = None,
) -> list[WordLink]:
    """Every word's :class:`WordLink` (``words``: those only, in that order; default every word
    heard, the most heard first). ``category_names`` names each concept's categories
    (:func:`category_labels`); ``threshold`` is the model's ``link_threshold``.

    An InputError names a word the vocabulary does not know."""
    vocabulary = language.vocabulary
    heard = language.bags_.sum(axis=0)
    if words is None:
        ids = [int(i) for i in np.argsort(-heard, kind="stable") if heard[i] > 0]
    else:
        unknown = [w for w in words if w not in vocabulary.words]
        if unknown:
            raise InputError(f"the robot does not know the word(s) {', '.join(unknown)}")
        ids = [vocabulary.word_id(w) for w in words]
    counts = word_category_counts(language, posteriors)
    information = _information(counts)
    bhmm = language.bhmm
    emission = None
    if bhmm is not None and bhmm.is_fitted:
        emission = bhmm.emission_counts_[:, : len(vocabulary)]
    out = []
    for i in ids:
        categories = {}
        for concept, n in counts.items():
            total = n[i].sum()
            share = n[i] / total if total > 0 else np.zeros_like(n[i])
            by_name: dict[str, float] = {}
            for name, value in zip(category_names[concept], share, strict=True):
                by_name[name] = by_name.get(name, 0.0) + float(value)  # names may repeat
            categories[concept] = by_name
        state, state_share, state_concept = None, 0.0, None
        if emission is not None and emission[:, i].sum() > 0:
            state = int(emission[:, i].argmax())
            state_share = float(emission[state, i] / emission[:, i].sum())
            linked = int(bhmm.state_concepts_[state])
            state_concept = None if linked == FUNCTION_STATE else bhmm.concepts[linked]
        info = {c: float(v[i]) for c, v in information.items()}
        out.append(
            WordLink(
                word=vocabulary.words[i],
                heard=float(heard[i]),
                information=info,
                names=tuple(c for c, v in information.items() if v[i] >= threshold),
                categories=categories,
                state=state,
                state_share=state_share,
                state_concept=state_concept,
            )
        )
    return out
