"""The paper's evaluations (paper §4), each a function of models and records.

- :func:`matched_accuracy` — Table 1: Hungarian-matched accuracy of a concept's categories;
- :func:`object_accuracy` — Table 1's object column counted once per pick-up, and from vision
  alone (beyond the paper);
- :func:`understanding` — Table 2 / Fig. 12: the 24 sentences → object, motion, reward;
- :func:`generation` — Fig. 10: sentences from observations, judged by the partner's grammar;
- :func:`concept_space` — Fig. 13: PCA to 3-D of the sentences' top-concept posteriors;
- :func:`bhmm_graph` — Fig. 9: the learnt BHMM's states, top words and transitions.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from typing import Any

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.experience import Episode
from cogarch.inference.understand import labelled_modality
from cogarch.language import BHMM
from cogarch.matching import hungarian_accuracy, matched_accuracy, matching
from cogarch.tabletop.experiment.results import (
    BhmmGraph,
    BhmmState,
    ConceptAccuracy,
    ConceptProjections,
    ConceptSpace,
    GeneratedSentence,
    Generation,
    JudgementCounts,
    LabelProbabilities,
    Labels,
    MotionAccuracy,
    ObjectAccuracy,
    PickupScores,
    SplitScores,
    Understanding,
    UnderstandingCounts,
    UnderstoodSentence,
)
from cogarch.tabletop.names import CONCEPTS

Parse = Callable[[str], Any]


def concept_labels(model: IntegratedModel, concept: str, truth: Sequence[str]) -> list[str]:
    """The names a concept's categories can take: its labelled modality's values (motions,
    reward signs), in their index order, or else the true labels seen."""
    modality = labelled_modality(model.concepts_, concept, model.config.labels)
    return list(model.config.labels[modality]) if modality else sorted(set(truth))


def scored_concepts(model: IntegratedModel, truth: dict[str, list[str]]) -> list[str]:
    """The model's lower concepts that have a ground truth to score against."""
    return [c for c in model.config.concepts if c in truth]


def concept_names(
    model: IntegratedModel, posteriors: dict[str, np.ndarray], truth: dict[str, list[str]]
) -> dict[str, list[str]]:
    """Hungarian naming of each lower concept's categories from training steps."""
    out = {}
    for concept in scored_concepts(model, truth):
        post = posteriors[concept]
        labels = concept_labels(model, concept, truth[concept])
        out[concept] = matching(truth[concept], post.argmax(axis=1), labels, post.shape[1])
    return out


def table1(
    model: IntegratedModel,
    train: dict[str, np.ndarray],
    train_truth: dict[str, list[str]],
    test: dict[str, np.ndarray],
    test_truth: dict[str, list[str]],
) -> tuple[ConceptAccuracy, dict[str, list[str]]]:
    """Table 1: accuracy on the training steps and on the test episode.

    The categories are named once, on the training steps, and the test episode is scored with
    those names (a stricter test than matching the test episode on its own). A category left
    over by the one-to-one naming (more categories than labels, as ``n_categories = "auto"``
    can find) is named by the label it overlaps most; ``one_to_one`` scores the training steps
    with the one-to-one naming alone, where such a category's steps count as wrong.
    """
    names = concept_names(model, train, train_truth)
    scores: dict[str, dict[str, float]] = {"train": {}, "test": {}, "one_to_one": {}}
    for concept in names:
        predicted = train[concept].argmax(axis=1)
        scores["one_to_one"][concept] = hungarian_accuracy(train_truth[concept], predicted)
        scores["train"][concept] = matched_accuracy(train_truth[concept], predicted, names[concept])
        scores["test"][concept] = matched_accuracy(
            test_truth[concept], test[concept].argmax(axis=1), names[concept]
        )
    return ConceptAccuracy(**scores), names


def holdings(was_holding: Sequence[bool]) -> np.ndarray:
    """The holding each step belongs to: a new one starts with every pick-up from an empty hand
    (Fig. 7B) and lasts while the toy is held, up to its clean-up. Steps before the first
    pick-up (a toy held from before) form holding 0 too."""
    return np.cumsum(~np.asarray(was_holding, dtype=bool))


def per_pickup_accuracy(
    truth: Sequence[str], posterior: np.ndarray, was_holding: Sequence[bool], names: Sequence[str]
) -> tuple[float, int]:
    """Table 1 with each toy held counted once, not once per step (a toy the robot shakes for
    forty steps would count forty times): a holding's category is the argmax of the mean
    posterior of its steps. Returns the accuracy and the number of holdings."""
    group = holdings(was_holding)
    ids = np.unique(group)
    mean = np.stack([posterior[group == g].mean(axis=0) for g in ids])
    labels = [truth[int(np.flatnonzero(group == g)[0])] for g in ids]
    return matched_accuracy(labels, mean.argmax(axis=1), names), len(ids)


def sensed_posterior(model: IntegratedModel, episode: Episode, concept: str) -> np.ndarray:
    """``P(z | step)`` of ``concept`` from its own sensors alone (Fig. 5A without the words and
    the other concepts' modalities): what the robot knows of a toy by looking at it."""
    spec = model.config.concepts[concept]
    rows = {
        m: block
        for m, block in episode.observations.items()
        if m in spec.modalities and m != spec.word_modality
    }
    return model.categorize(Episode(rows))[concept]


def object_accuracy(
    model: IntegratedModel,
    splits: Mapping[str, tuple[Sequence[Episode], np.ndarray, Sequence[str], Sequence[bool]]],
    names: Sequence[str],
) -> ObjectAccuracy:
    """The object concept of Table 1 counted once per pick-up, and from vision alone.

    ``splits`` maps ``train`` / ``test`` to the split's episodes in order, their object
    posteriors (learnt, or recognised for the test), the true categories and whether the robot
    held a toy before each step. Categories keep the names of the training steps (Table 1's)."""
    per_pickup: dict[str, Any] = {}
    vision_only: dict[str, float] = {}
    for split, (episodes, posterior, truth, was_holding) in splits.items():
        accuracy, n = per_pickup_accuracy(truth, posterior, was_holding, names)
        per_pickup |= {split: accuracy, f"n_{split}": n}
        sensed = np.concatenate([sensed_posterior(model, e, "object") for e in episodes])
        vision_only[split] = matched_accuracy(truth, sensed.argmax(axis=1), names)
    return ObjectAccuracy(
        per_pickup=PickupScores(**per_pickup), vision_only=SplitScores(**vision_only)
    )


def motion_accuracy(
    splits: Mapping[str, tuple[np.ndarray, Sequence[str], Sequence[bool]]],
    names: Sequence[str],
    take_motion: str,
) -> MotionAccuracy:
    """Table 1's motion concept on the steps where the arm moved.

    ``splits`` maps ``train`` / ``test`` to the split's motion posteriors (learnt, or recognised
    for the test), the true motions (the motions chosen) and whether the robot held a toy before
    each step; a step of ``take_motion`` chosen while holding moved nothing."""
    moved: dict[str, float] = {}
    still: dict[str, float] = {}
    for split, (posterior, truth, was_holding) in splits.items():
        mask = ~(np.asarray(was_holding, dtype=bool) & (np.asarray(truth) == take_motion))
        predicted = posterior.argmax(axis=1)[mask]
        moved[split] = matched_accuracy(
            [t for t, m in zip(truth, mask, strict=True) if m], predicted, names
        )
        still[split] = float(1.0 - mask.mean())
    return MotionAccuracy(moved=SplitScores(**moved), still=SplitScores(**still))


def name_unlabelled(model: IntegratedModel, names: dict[str, list[str]]) -> None:
    """Give the model the names of the categories of its concepts without a labelled modality
    (the object categories), for understanding (Fig. 5C) and the report."""
    for concept, concept_names in names.items():
        if labelled_modality(model.concepts_, concept, model.config.labels) is None:
            model.name_categories(concept, concept_names)


def understanding(
    model: IntegratedModel,
    sentences: Sequence[tuple[str, str, str, str]],
    heard: Collection[str] = (),
) -> Understanding:
    """Table 2 / Fig. 12: each sentence → predicted object, motion and reward, and accuracy.

    ``heard`` holds the utterances the robot heard in training: each sentence is marked as
    heard verbatim or not, and the correct predictions are also counted for the heard and the
    never-heard sentences apart (``heard`` / ``unheard``: ``n`` sentences and, per concept, how
    many were predicted right), since a sentence the robot never heard tests generalisation
    (the paper: some Table 2 sentences "never occurred" in training, §6).
    """
    results = model.understand([s for s, *_ in sentences])
    concepts = [c for c in CONCEPTS if c in model.config.concepts]
    rows = []
    for (sentence, *labels), u in zip(sentences, results, strict=True):
        truth = {c: label for c, label in zip(CONCEPTS, labels, strict=True) if c in concepts}
        rows.append(
            UnderstoodSentence(
                sentence=sentence,
                heard=sentence in heard,
                truth=Labels(**truth),
                predicted=Labels(**{c: u[c].label for c in concepts}),
                probabilities=LabelProbabilities(**{c: u[c].by_label() for c in concepts}),
            )
        )

    def hits(subset: list[UnderstoodSentence]) -> dict[str, int]:
        return {
            c: sum(getattr(r.predicted, c) == getattr(r.truth, c) for r in subset) for c in concepts
        }

    def correct(subset: list[UnderstoodSentence]) -> UnderstandingCounts:
        return UnderstandingCounts(**hits(subset), n=len(subset))

    n = len(sentences)
    return Understanding(
        **{c: k / n for c, k in hits(rows).items()},
        n=n,
        heard=correct([r for r in rows if r.heard]),
        unheard=correct([r for r in rows if not r.heard]),
        sentences=rows,
    )


def _judgement(said: frozenset[str], truth: str, disagreeing: bool = False) -> str:
    """Fig. 10A's mark for one concept of a sentence: ``missing`` (Δ) when no word names it,
    ``correct`` (○) when its words name exactly the true value (and, for the object, no
    attribute contradicts the noun), else ``wrong`` (×): naming another value, or two values at
    once, is a wrong description, not a missing one."""
    if not said:
        return "missing"
    return "correct" if said == {truth} and not disagreeing else "wrong"


def judge(sentence: str, truth: dict[str, str], parse: Parse) -> dict[str, Any]:
    """Fig. 10's judgement of one sentence: grammatical, and each concept correct/wrong/missing.

    ``parse`` reads what the sentence says (:func:`cogarch.tabletop.world.lexicon.parse`): ``said``,
    the values its words name per concept (any synonym of a category names it), and
    ``disagreeing``, the attributes not true of the noun they qualify ("katai nuigurumi"),
    which make the object wrong (:func:`_judgement`).
    """
    parsed = parse(sentence)
    out: dict[str, Any] = {"sentence": sentence, "grammatical": bool(parsed.grammatical)}
    for concept in CONCEPTS:
        disagreeing = concept == "object" and bool(parsed.disagreeing)
        out[concept] = _judgement(parsed.said[concept], truth[concept], disagreeing)
    return out


def generation(
    model: IntegratedModel, episode: Episode, truth: dict[str, list[str]], parse: Parse
) -> Generation:
    """Fig. 10: one sentence per step of ``episode`` from its sensor rows (w^O, w^M, w^R in the
    paper's set-up), judged by ``parse``."""
    examples = []
    sensors = [m for m in model.config.sensor_modalities() if m in episode.observations]
    for t in range(len(episode)):
        description = model.describe({m: episode.observations[m][t] for m in sensors})
        step_truth = {c: truth[c][t] for c in CONCEPTS}
        examples.append(
            GeneratedSentence(
                observation=Labels(**step_truth), **judge(description.sentence, step_truth, parse)
            )
        )
    counts = {
        concept: JudgementCounts(
            **{
                k: sum(getattr(e, concept) == k for e in examples)
                for k in ("correct", "wrong", "missing")
            }
        )
        for concept in CONCEPTS
    }
    return Generation(
        n=len(examples),
        grammatical=sum(e.grammatical for e in examples),
        **counts,
        examples=examples,
    )


def pca3(points: np.ndarray) -> np.ndarray:
    """Project ``points`` on their first three principal components (SVD of the centred data)."""
    centred = points - points.mean(axis=0, keepdims=True)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    basis = vt[:3]
    if basis.shape[0] < 3:
        basis = np.vstack([basis, np.zeros((3 - basis.shape[0], points.shape[1]))])
    return centred @ basis.T


def concept_space(
    model: IntegratedModel, sentences: Sequence[tuple[str, str, str, str]]
) -> ConceptSpace:
    """Fig. 13: the concept posteriors ``z*`` of the sentences (words only), PCA to 3-D.

    ``z*`` of a sentence is its object, motion and reward posteriors side by side (4 + 4 + 3
    values): the figure asks whether sentences that name the same object, motion or reward land
    together, and the lower concepts are the ones that name them (the top concept mixes all
    three, so it cannot show which one a sentence is about). ``points`` projects ``z*``;
    ``by_concept`` projects each concept's own posterior, so that the panel coloured by that
    concept shows its clusters (with near one-hot posteriors the first three components of
    ``z*`` hold motion and reward and leave the object to later components).
    """
    posterior = model.sentence_posteriors([s for s, *_ in sentences])
    z_star = np.hstack([posterior[c] for c in CONCEPTS])
    return ConceptSpace(
        points=pca3(z_star).tolist(),
        by_concept=ConceptProjections(**{c: pca3(posterior[c]).tolist() for c in CONCEPTS}),
        sentences=[s for s, *_ in sentences],
        object=[o for _, o, _, _ in sentences],
        motion=[m for _, _, m, _ in sentences],
        reward=[r for *_, r in sentences],
    )


def bhmm_graph(bhmm: BHMM, words: Sequence[str], n_top_words: int = 5) -> BhmmGraph:
    """Fig. 9: every hidden state with its most probable words, and the transition matrix."""
    emission = bhmm.emission_
    states = []
    for s in range(1, bhmm.n_states + 1):
        order = np.argsort(-emission[s])[:n_top_words]
        linked = int(bhmm.state_concepts_[s])
        states.append(
            BhmmState(
                id=s,
                concept=bhmm.concepts[linked] if linked >= 0 else None,
                top_words=[(words[v], float(emission[s, v])) for v in order],
            )
        )
    transition = bhmm.transition_
    edges = [
        (int(i), int(j), float(transition[i, j]))
        for i in range(transition.shape[0])
        for j in range(transition.shape[1])
        if transition[i, j] >= 0.01
    ]
    return BhmmGraph(states=states, transitions=edges, bos=0, eos=bhmm.eos)
