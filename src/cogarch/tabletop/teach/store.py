"""Every step taught, kept in an embedded SQLite database in the run directory.

A step is written in one transaction the moment the person has answered it (WAL journal,
``synchronous=FULL``): a kill at any moment leaves every answered step in the file exactly once
and nothing half-written. The database holds the session's configuration (so ``--resume``
rebuilds the same robot and world), each step (the action, what the robot sensed, the reward,
the utterances as typed and as words, whether the robot asked, when it was shown and answered)
and, after each episode, what the robot said it knows.
"""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.errors import InputError, ModelFileError
from cogarch.tabletop.teach.config import TeachConfig
from cogarch.tabletop.teach.feedback import Utterance

__all__ = ["DATABASE", "StepRecord", "Store"]

DATABASE = "teach.sqlite"
_FORMAT = 1
_SCHEMA = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE steps (
    episode INTEGER NOT NULL,
    step INTEGER NOT NULL,
    candidate INTEGER NOT NULL,
    motion_index INTEGER NOT NULL,
    object_id TEXT NOT NULL,
    category TEXT NOT NULL,
    motion TEXT NOT NULL,
    was_holding INTEGER NOT NULL,
    observations TEXT NOT NULL,
    reward INTEGER NOT NULL CHECK (reward IN (-1, 0, 1)),
    utterances TEXT NOT NULL,
    asked INTEGER NOT NULL,
    shown_at REAL NOT NULL,
    answered_at REAL NOT NULL,
    PRIMARY KEY (episode, step)
);
CREATE TABLE episodes (episode INTEGER PRIMARY KEY, learn_s REAL NOT NULL, report TEXT NOT NULL);
"""


@dataclass(frozen=True)
class StepRecord:
    """One answered step. ``action`` is the world's (candidate index, motion index);
    ``object_id`` / ``category`` are the simulator's truth about the toy (for labels only, the
    robot never learns them); ``observations`` the row of every sensor modality, the reward's
    being the person's."""

    episode: int
    step: int
    action: tuple[int, int]
    object_id: str
    category: str
    motion: str
    was_holding: bool
    observations: dict[str, np.ndarray]
    reward: int
    utterances: tuple[Utterance, ...]
    asked: bool
    shown_at: float
    answered_at: float

    def _row(self) -> tuple[Any, ...]:
        observations = {m: row.tolist() for m, row in self.observations.items()}
        utterances = [
            {"text": u.text, "words": list(u.words), "unknown": list(u.unknown)}
            for u in self.utterances
        ]
        return (
            self.episode,
            self.step,
            self.action[0],
            self.action[1],
            self.object_id,
            self.category,
            self.motion,
            int(self.was_holding),
            json.dumps(observations),
            self.reward,
            json.dumps(utterances, ensure_ascii=False),
            int(self.asked),
            self.shown_at,
            self.answered_at,
        )

    @classmethod
    def _from_row(cls, row: sqlite3.Row) -> StepRecord:
        observations = {
            m: np.asarray(v, dtype=np.float64) for m, v in json.loads(row["observations"]).items()
        }
        utterances = tuple(
            Utterance(u["text"], tuple(u["words"]), tuple(u["unknown"]))
            for u in json.loads(row["utterances"])
        )
        return cls(
            row["episode"],
            row["step"],
            (row["candidate"], row["motion_index"]),
            row["object_id"],
            row["category"],
            row["motion"],
            bool(row["was_holding"]),
            observations,
            row["reward"],
            utterances,
            bool(row["asked"]),
            row["shown_at"],
            row["answered_at"],
        )


class Store:
    """The session database ``teach.sqlite`` of a run directory."""

    def __init__(self, connection: sqlite3.Connection, config: TeachConfig) -> None:
        self._db = connection
        self.config = config

    @staticmethod
    def _connect(path: Path) -> sqlite3.Connection:
        db = sqlite3.connect(path, check_same_thread=False)
        db.row_factory = sqlite3.Row
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=FULL")
        return db

    @classmethod
    def create(cls, run_dir: str | Path, config: TeachConfig) -> Store:
        """A new session database in ``run_dir`` (InputError if it holds one already)."""
        path = Path(run_dir) / DATABASE
        if path.exists():
            raise InputError(f"{run_dir} already holds a teaching session; use --resume")
        path.parent.mkdir(parents=True, exist_ok=True)
        db = cls._connect(path)
        with db:
            db.executescript(_SCHEMA)
            db.executemany(
                "INSERT INTO meta VALUES (?, ?)",
                [("format", str(_FORMAT)), ("config", json.dumps(config.to_dict()))],
            )
        return cls(db, config)

    @classmethod
    def open(cls, run_dir: str | Path) -> Store:
        """The session database of ``run_dir`` (ModelFileError if missing or foreign)."""
        path = Path(run_dir) / DATABASE
        if not path.is_file():
            raise ModelFileError(f"{run_dir} holds no teaching session (no {DATABASE})")
        db = cls._connect(path)
        try:
            meta = dict(db.execute("SELECT key, value FROM meta").fetchall())
            if meta.get("format") != str(_FORMAT):
                raise ModelFileError(
                    f"{path}: session format {meta.get('format')!r}, this cogarch reads {_FORMAT}"
                )
            config = TeachConfig.from_dict(json.loads(meta["config"]))
        except (sqlite3.DatabaseError, KeyError, ValueError) as exc:
            db.close()
            if isinstance(exc, ModelFileError):
                raise
            raise ModelFileError(f"{path}: not a teaching session ({exc})") from exc
        return cls(db, config)

    def record_step(self, record: StepRecord) -> None:
        """Write one answered step (one transaction)."""
        with self._db:
            self._db.execute(f"INSERT INTO steps VALUES ({', '.join('?' * 14)})", record._row())

    def steps(self) -> list[StepRecord]:
        """Every step recorded, in order."""
        rows = self._db.execute("SELECT * FROM steps ORDER BY episode, step").fetchall()
        return [StepRecord._from_row(row) for row in rows]

    def record_episode(self, episode: int, learn_s: float, report: dict[str, Any]) -> None:
        """What the robot said it knows after learning ``episode`` (replaced if re-learnt)."""
        with self._db:
            self._db.execute(
                "INSERT OR REPLACE INTO episodes VALUES (?, ?, ?)",
                (episode, learn_s, json.dumps(report, ensure_ascii=False)),
            )

    def episodes(self) -> list[tuple[float, dict[str, Any]]]:
        """``(learn_s, report)`` of every episode learnt, in order."""
        rows = self._db.execute("SELECT learn_s, report FROM episodes ORDER BY episode")
        return [(row["learn_s"], json.loads(row["report"])) for row in rows]

    def close(self) -> None:
        self._db.close()
