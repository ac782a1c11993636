"""``cogarch predict``: a learnt run applied to the rows of a dataset directory (Fig. 5A).

For every row: the category of every concept and of the top (the argmax, and the label it was
matched to when the run was learnt with labels), their posteriors, and ``P(modality |
observed)`` for every sensor modality of the configuration, including the ones the directory
lacks: with vision and utterances only, the motion is predicted (Appendix B step 5).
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
from cogarch.data.dataset import UTTERANCES, modality_files, read_dataset
from cogarch.data.words import known_words, tokenized
from cogarch.errors import DataError, ModelFileError
from cogarch.experience import Episode

__all__ = ["predict", "to_csv", "to_json"]


def predict(run_dir: str | os.PathLike[str], data_dir: str | os.PathLike[str]) -> list[dict]:
    """One dictionary per row of ``data_dir``: ``row`` (from 1), ``category`` {concept: index},
    ``label`` {concept: name} (concepts the run named), ``posterior`` {concept: [p]},
    ``predicted`` {modality: [p]} and ``predicted_value`` {modality: name of the likeliest
    value} for modalities whose values have names."""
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
    if dataset.utterances is not None:
        where = str(root / UTTERANCES)
        utterances = known_words(
            tokenized(dataset.utterances, where, model.vocabulary.tokenizer),
            model.vocabulary.words,
            where,
        )
    episode = Episode(dict(dataset.observations), [] if utterances is None else list(utterances))
    posterior = model.categorize(episode)
    predicted = model.predict_modalities(episode, posterior)
    names = model.category_names_
    values = dict(config.labels)
    if config.word_modality is not None:
        values[config.word_modality] = model.vocabulary.words
    rows = []
    for i in range(dataset.n_rows):
        category = {c: int(np.argmax(p[i])) for c, p in posterior.items()}
        row: dict[str, Any] = {"row": i + 1, "category": category}
        row["label"] = {c: names[c][k] for c, k in category.items() if c in names}
        row["posterior"] = {c: p[i].tolist() for c, p in posterior.items()}
        row["predicted"] = {m: p[i].tolist() for m, p in predicted.items()}
        row["predicted_value"] = {
            m: values[m][int(np.argmax(p[i]))] for m, p in predicted.items() if m in values
        }
        rows.append(row)
    return rows


def _flat(value: Any, prefix: str) -> dict[str, Any]:
    """Nested dictionaries and lists as ``a.b.1`` columns (list positions from 1)."""
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, list):
        items = ((str(i + 1), v) for i, v in enumerate(value))
    else:
        return {prefix: value}
    out: dict[str, Any] = {}
    for key, item in items:
        out.update(_flat(item, f"{prefix}.{key}" if prefix else str(key)))
    return out


def to_csv(rows: Sequence[dict], out: TextIO) -> None:
    """Write ``rows`` as CSV, one line per row; nested values become ``a.b.1`` columns."""
    flat = [_flat(row, "") for row in rows]
    header = list(dict.fromkeys(key for row in flat for key in row))
    writer = csv.DictWriter(out, header, lineterminator="\n")
    writer.writeheader()
    writer.writerows(flat)


def to_json(rows: Sequence[dict], out: TextIO) -> None:
    """Write ``rows`` as one JSON array."""
    json.dump(list(rows), out, indent=1)
    out.write("\n")
