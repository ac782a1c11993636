"""``cogarch import-bag BAG... --map FILE --out DIR``: bags to a dataset directory.

The rows (:func:`~cogarch.tabletop.bags.read.read_bags`) go through the platform's dataset
writer (:func:`cogarch.data.write_dataset`, the format ``cogarch learn`` reads and ``cogarch
teach --export`` writes), with ``agent.json`` when the mapping names the topic of the robot's
agent configuration. The directory is filled under a temporary name and renamed at the end: a
bad recording leaves nothing behind.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

from cogarch.data import write_dataset
from cogarch.data.atomic import fresh_directory
from cogarch.errors import DataError
from cogarch.tabletop.bags.mapping import read_mapping
from cogarch.tabletop.bags.read import Imported, read_bags
from cogarch.tabletop.world.features import FeatureExtractor

__all__ = ["AGENT_FILE", "import_bags", "summary"]

#: The agent configuration beside the data, as ``cogarch teach --export`` writes it.
AGENT_FILE = "agent.json"


def import_bags(
    bags: Sequence[str | os.PathLike[str]],
    mapping: str | os.PathLike[str],
    out: str | os.PathLike[str],
    extractor: FeatureExtractor | None = None,
) -> Imported:
    """Read ``bags`` by the mapping file ``mapping`` and write the dataset directory ``out``
    (which must not exist, or be empty); ``extractor``: a fitted feature extractor instead of
    the codebook learnt on the bags' images."""
    imported = read_bags(bags, read_mapping(mapping), extractor)
    with fresh_directory(out, DataError) as tmp:
        write_dataset(imported.dataset, tmp)
        if imported.agent is not None:
            text = json.dumps(imported.agent, indent=1)
            (tmp / AGENT_FILE).write_text(text, encoding="utf-8")
    return imported


def summary(imported: Imported, out: Path) -> str:
    """The line the command prints: what was imported and how to learn it."""
    data = imported.dataset
    n_episodes = len(data.episode_slices())
    config = out / AGENT_FILE if imported.agent is not None else "AGENT.toml"
    modalities = ", ".join(f"{name} ({dim})" for name, dim in data.dims.items())
    return (
        f"dataset {out}: {data.n_rows} rows in {n_episodes} episodes, modalities {modalities}; "
        f"learn it with: cogarch learn --data {out} --config {config} --out RUN"
    )
