"""A teaching session as a dataset directory (``cogarch teach --export RUN DIR``).

Every recorded step becomes a row (format: examples/tabletop_dataset/README.md): a file per
sensor modality of the session's agent (the reward's being the person's), ``utterances.txt``
(what the person said, in the lexicon's spelling, unknown words kept), ``episodes.txt`` (from
1), ``labels.csv`` (the toy's true category, the motion done and the sign of the person's reward
under the concepts' names, and the toy's id) and ``agent.json``, the session's agent
configuration with the arm's motor repertoire (the rows each motion label stands for, since the
motion is sensed as a joint histogram), so that ``cogarch learn --data DIR --config
DIR/agent.json`` learns it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from cogarch.agent import AgentConfig, IntegratedModel
from cogarch.data import Dataset, write_dataset
from cogarch.errors import DataError
from cogarch.persistence import write_atomically
from cogarch.tabletop.experiment.protocol import make_world, sensed_config
from cogarch.tabletop.names import reward_sign
from cogarch.tabletop.teach.config import TeachConfig
from cogarch.tabletop.teach.session import MODEL_DIR
from cogarch.tabletop.teach.store import Store

__all__ = ["AGENT_FILE", "export_session"]

AGENT_FILE = "agent.json"


def _sensed_agent(run_dir: Path, config: TeachConfig) -> AgentConfig:
    """The session's agent as the robot learns with it, the motor repertoire included: the
    saved robot's configuration when an episode has been learnt, else sensed from the session's
    world (:func:`~cogarch.tabletop.experiment.protocol.sensed_config`)."""
    model_dir = run_dir / MODEL_DIR
    if model_dir.is_dir():
        return IntegratedModel.load(model_dir).config
    return sensed_config(config.agent, make_world(config.seed, config.agent))


def export_session(run_dir: str | os.PathLike[str], out_dir: str | os.PathLike[str]) -> Dataset:
    """Write the session of ``run_dir`` as the dataset directory ``out_dir``; returns it."""
    store = Store.open(run_dir)
    try:
        records, config = store.steps(), store.config
    finally:
        store.close()
    if not records:
        raise DataError(f"{run_dir}: no step has been taught yet; nothing to export")
    modalities = config.agent.sensor_modalities()
    truth = {
        "object": [r.category for r in records],
        "motion": [r.motion for r in records],
        "reward": [reward_sign(r.reward) for r in records],
    }
    dataset = Dataset(
        observations={m: np.stack([r.observations[m] for r in records]) for m in modalities},
        utterances=[tuple(" ".join(u.words) for u in r.utterances) for r in records],
        episodes=np.asarray([r.episode + 1 for r in records]),
        labels={c: v for c, v in truth.items() if c in config.agent.concepts},
        extra={
            **{c: v for c, v in truth.items() if c not in config.agent.concepts},
            "object_id": [r.object_id for r in records],
        },
    )
    write_dataset(dataset, out_dir)
    agent = json.dumps(_sensed_agent(Path(run_dir), config).to_dict(), indent=1).encode()
    write_atomically(Path(out_dir) / AGENT_FILE, agent)
    return dataset
