"""``cogarch predict``: a learnt run applied to the rows of a dataset directory (Fig. 5A).

For every row: the category of every concept and of the top (the argmax, and the label it was
matched to when the run was learnt with labels), their posteriors, ``P(modality | observed)``
for every modality of the configuration, including the ones the directory lacks (with vision
and utterances only, the motion is predicted; Appendix B step 5), and, when the run has a
language module, the sentence the robot would say about the row (Fig. 5D). One numbering of
categories everywhere: from 0, as results.json's ``category_names`` lists them, in the JSON
and in the CSV columns (``posterior.<concept>.<k>``); only ``row`` counts from 1, as the lines
of the data files do.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from cogarch.agent import IntegratedModel
from cogarch.agent_config import section_keywords
from cogarch.data.dataset import UTTERANCES, modality_files, read_dataset
from cogarch.data.words import known_words, tokenized
from cogarch.errors import DataError, ModelFileError
from cogarch.experience import Episode
from cogarch.inference import describe, mixture_shares

__all__ = ["predict", "to_csv", "to_json"]


def predict(
    run_dir: str | os.PathLike[str], data_dir: str | os.PathLike[str], sentences: bool = True
) -> list[dict]:
    """One dictionary per row of ``data_dir`` (module docstring), the short entries first:
    ``row`` (the row's line in the data files, from 1), ``category`` {concept: index},
    ``label`` {concept: name} (concepts the run named), ``predicted_value`` {modality: name
    of the likeliest value} for modalities whose values have names, for a run with a language
    module (unless ``sentences`` is false: about 15 ms a row) ``sentence``, what the robot
    would say (Fig. 5D), then ``posterior`` {concept: [p]} and ``predicted`` {modality: [p]}.
    Categories and positions in lists count from 0, as results.json's ``category_names`` do:
    ``category[c] = k`` is ``posterior[c][k]``'s argmax."""
    run, root = Path(run_dir), Path(data_dir)
    if not (run / "model").is_dir():
        raise ModelFileError(f"{run}: not a run directory (no model/ in it)")
    model = IntegratedModel.load(run / "model")
    config = model.config
    dims = {m: int(v.shape[1]) for m, v in model.episodes_[0].observations.items()}
    present = modality_files(root)
    observed = [m for m in config.sensor_modalities() if m in present]
    dataset = read_dataset(root, observed)
    for name, values in dataset.observations.items():
        if values.shape[1] != dims[name]:
            raise DataError(
                f"{present[name]}: {values.shape[1]} columns, but the model learnt {name} with "
                f"{dims[name]}"
            )
    utterances = None
    if dataset.utterances is not None and config.word_modality is not None:
        where = str(root / UTTERANCES)
        utterances = known_words(
            tokenized(dataset.utterances, where, model.vocabulary.tokenizer),
            model.vocabulary.words,
            where,
        )
    episode = Episode(dict(dataset.observations), [] if utterances is None else list(utterances))
    posterior = model.categorize(episode)
    predicted = model.predict_modalities(episode, posterior)
    values = _named_values(model, predicted)
    said = _sentences(model, episode, posterior) if sentences else None
    names = model.category_names_
    rows = []
    for i in range(dataset.n_rows):
        category = {c: int(np.argmax(p[i])) for c, p in posterior.items()}
        row: dict[str, Any] = {"row": i + 1, "category": category}
        row["label"] = {c: names[c][k] for c, k in category.items() if c in names}
        row["predicted_value"] = {m: v[i] for m, v in values.items()}
        if said is not None:
            row["sentence"] = said[i]
        row["posterior"] = {c: p[i].tolist() for c, p in posterior.items()}
        row["predicted"] = {m: p[i].tolist() for m, p in predicted.items()}
        rows.append(row)
    return rows


def _named_values(model: IntegratedModel, predicted: dict[str, np.ndarray]) -> dict[str, list]:
    """Per row, the likeliest value of every predicted modality whose values have names: the
    words, and the modalities of ``[labels]`` (read through their ``label_rows`` when given,
    :func:`cogarch.inference.mixture_shares`)."""
    config = model.config
    out = {}
    for modality, names in config.labels.items():
        if modality not in predicted:
            continue
        p = predicted[modality]
        rows = config.label_rows.get(modality)
        if rows is not None:
            p = mixture_shares(p, np.asarray(rows, dtype=np.float64))
        out[modality] = [names[k] for k in np.argmax(p, axis=1)]
    if config.word_modality is not None:
        words = model.vocabulary.words
        out[config.word_modality] = [
            words[k] for k in np.argmax(predicted[config.word_modality], 1)
        ]
    return out


def _sentences(
    model: IntegratedModel, episode: Episode, posterior: dict[str, np.ndarray]
) -> list[str] | None:
    """The robot's sentence about each row (Fig. 5D, :func:`cogarch.inference.describe` with
    the run's generation settings), from what it senses: the categories are recognised
    without the row's words. The samples come from a generator seeded with 0, so the same run
    and rows give the same sentences. ``None`` for a run without a language module."""
    if model.language_.bhmm is None:
        return None
    if any(episode.utterances):
        posterior = model.categorize(Episode(episode.observations))
    descriptions = describe(
        model.concepts_,
        model.language_,
        episode.observations,
        random_state=np.random.default_rng(0),
        posterior=posterior,
        **section_keywords(describe, model.config.generation),
    )
    return [d.sentence for d in descriptions]


def _flat(value: Any, prefix: str) -> dict[str, Any]:
    """Nested dictionaries and lists as ``a.b.0`` columns (list positions from 0)."""
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, list):
        items = ((str(i), v) for i, v in enumerate(value))
    else:
        return {prefix: value}
    out: dict[str, Any] = {}
    for key, item in items:
        out.update(_flat(item, f"{prefix}.{key}" if prefix else str(key)))
    return out


def to_csv(rows: Sequence[dict], out: TextIO) -> None:
    """Write ``rows`` as CSV, one line per row; nested values become ``a.b.0`` columns
    (``posterior.object.2`` is the posterior of category 2, the row's ``category.object``
    when it is the largest)."""
    flat = [_flat(row, "") for row in rows]
    header = list(dict.fromkeys(key for row in flat for key in row))
    writer = csv.DictWriter(out, header, lineterminator="\n")
    writer.writeheader()
    writer.writerows(flat)


def to_json(rows: Sequence[dict], out: TextIO) -> None:
    """Write ``rows`` as one JSON array."""
    json.dump(list(rows), out, indent=1)
    out.write("\n")
