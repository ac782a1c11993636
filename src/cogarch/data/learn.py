"""``cogarch learn``: an agent configuration learns a dataset directory into a run directory.

The rows are learnt online, one episode after the other (Algorithm 1 with the paper's online
rule, §3.5) when the dataset has ``episodes.txt``, else all at once as one episode. The run
directory holds ``model/`` (:meth:`cogarch.agent.IntegratedModel.load` reads it, so ``cogarch
understand RUN "sentence"`` works), ``results.json`` and ``report.html``. It is built in a
temporary sibling directory and renamed at the end: a failed learn leaves nothing behind.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.agent_config import AgentConfig
from cogarch.data.atomic import fresh_directory
from cogarch.data.dataset import UTTERANCES, Dataset, modality_files, read_dataset
from cogarch.data.report import render_report
from cogarch.data.words import tokenized, vocabulary
from cogarch.errors import DataError, InputError
from cogarch.experience import Episode
from cogarch.language import Vocabulary
from cogarch.matching import matched_accuracy, matching
from cogarch.names import TOP
from cogarch.results_schema import LearnData, LearnResults, Timing, write_results

__all__ = ["Progress", "concept_accuracy", "learn"]

#: ``progress(event, **details)``: ``episode`` (index, total) before each episode is learnt,
#: ``phase`` (name) for reading, evaluating and writing.
Progress = Callable[..., None]


def _silent(event: str, **details: Any) -> None:
    del event, details


def concept_accuracy(
    labels: Mapping[str, Sequence[str]],
    posteriors: Mapping[str, np.ndarray],
) -> tuple[dict[str, float], dict[str, list[str]]]:
    """Hungarian-matched accuracy of each labelled concept (paper Table 1's measure).

    Returns the accuracies and, per concept, the label naming each category. Rows whose label
    is empty are left out; a concept with no labelled row is not scored.
    """
    accuracy, names = {}, {}
    for concept, values in labels.items():
        keep = np.flatnonzero([bool(v) for v in values])
        if keep.size == 0:
            continue
        truth = [values[i] for i in keep]
        predicted = posteriors[concept].argmax(axis=1)[keep]
        k = posteriors[concept].shape[1]
        names[concept] = matching(truth, predicted, sorted(set(truth)), k)
        accuracy[concept] = matched_accuracy(truth, predicted, names[concept])
    return accuracy, names


def _agent_config(config: AgentConfig | Mapping[str, Any] | str | os.PathLike[str]) -> AgentConfig:
    """An agent configuration from itself, a mapping, or a TOML / JSON file."""
    if isinstance(config, AgentConfig):
        return config
    if isinstance(config, Mapping):
        return AgentConfig.from_dict(dict(config))
    return AgentConfig.load(config)


def _utterances(dataset: Dataset, root: Path, agent: AgentConfig) -> list[tuple[str, ...]] | None:
    """The tokenized utterances, when the concepts read words (else none, even if heard)."""
    if agent.word_modality is None:
        return None
    if dataset.utterances is None:
        raise DataError(
            f"{root}: the concepts read the word modality {agent.word_modality!r}, but there "
            f"is no {UTTERANCES}"
        )
    return tokenized(dataset.utterances, str(root / UTTERANCES), agent.language.tokenizer)


def _check_labels(dataset: Dataset, root: Path, agent: AgentConfig) -> None:
    """A modality named in ``[labels]`` is a one-hot of its values (as many columns as
    labels) or has ``label_rows`` as wide as its rows: understanding and predicting read its
    values so (:func:`cogarch.inference.label_distribution`)."""
    files = modality_files(root)
    for modality, names in agent.labels.items():
        if modality not in dataset.dims:
            continue
        dim, rows = dataset.dims[modality], agent.label_rows.get(modality)
        if rows is None and dim != len(names):
            raise DataError(
                f"{files[modality]}: {dim} columns, but labels.{modality} names {len(names)} "
                f"values, so the file should be a one-hot of them; give label_rows.{modality} "
                f"(the row each value produces) or leave {modality} out of [labels]"
            )
        if rows is not None and dim != len(rows[0]):
            raise DataError(
                f"{files[modality]}: {dim} columns, but the rows of label_rows.{modality} "
                f"have {len(rows[0])}"
            )


def learn(
    data_dir: str | os.PathLike[str],
    config: Any,
    out_dir: str | os.PathLike[str],
    seed: int = 0,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Learn the dataset ``data_dir`` with ``config`` (a file, mapping or configuration).

    Writes the run directory ``out_dir`` (which must not exist, or be empty: else an
    :class:`~cogarch.errors.InputError`) and returns its ``results.json`` as written: a
    :class:`~cogarch.results_schema.LearnResults` (``concept_accuracy`` and ``category_names``
    when the dataset has labels).
    """
    start = time.perf_counter()
    report = progress or _silent
    agent = _agent_config(config)
    sizes = {name: c.n_slots for name, c in agent.concepts.items()}
    if agent.top.enabled:
        sizes[TOP] = agent.top.n_slots
    root = Path(data_dir)
    with fresh_directory(out_dir, InputError) as tmp:
        report("phase", name="reading the dataset")
        dataset = read_dataset(root, agent.sensor_modalities(), list(sizes))
        _check_labels(dataset, root, agent)
        utterances = _utterances(dataset, root, agent)
        words = vocabulary(utterances or [])
        if agent.word_modality is not None and not words:
            raise DataError(f"{root / UTTERANCES}: no utterance at all; the concepts read words")
        model = IntegratedModel(
            Vocabulary(words, agent.language.tokenizer), agent, random_state=seed
        )
        slices = dataset.episode_slices()
        learn_s = []
        for index, rows in enumerate(slices):
            report("episode", index=index, total=len(slices))
            began = time.perf_counter()
            observations = {m: v[rows] for m, v in dataset.observations.items()}
            heard = [] if utterances is None else utterances[rows]
            model.learn_episode(Episode(observations, heard))  # no rewards: no policy step
            learn_s.append(time.perf_counter() - began)
        report("phase", name="evaluating")
        accuracy, names = None, None
        if dataset.labels is not None:
            accuracy, names = concept_accuracy(dataset.labels, model.learnt_posteriors())
            for concept, labels in names.items():
                model.name_categories(concept, labels)
        report("phase", name="writing the run")
        model.save(tmp / "model")
        results = LearnResults(
            config=agent.to_dict(),
            data=LearnData(
                n_rows=dataset.n_rows,
                n_episodes=len(slices),
                modalities=dataset.dims,
                has_utterances=dataset.utterances is not None,
                has_labels=dataset.labels is not None,
            ),
            n_categories=sizes,
            n_categories_in_use=model.concepts_.n_categories_in_use_,
            concept_accuracy=accuracy,
            category_names=names,
            log_likelihood=model.log_likelihood_,
            timing=Timing(total_s=time.perf_counter() - start, learn_s_per_episode=learn_s),
        )
        written = write_results(results, tmp)
        (tmp / "report.html").write_text(render_report(written), encoding="utf-8")
    return written
