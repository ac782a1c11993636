"""The teaching loop in process (cogarch.tabletop.teach.session): learn, ask, record, resume,
export.

One session of 4-step episodes is taught 6 steps (one episode learnt, two steps into the next)
and closed; the tests read its run directory, resume it (as saved, and with its model deleted,
as after a kill during learning) and export it for ``cogarch learn``.
"""

from __future__ import annotations

import json
import math
import shutil
import sqlite3
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from cogarch.data import read_dataset
from cogarch.errors import DataError, InputError
from cogarch.results_schema import load_results
from cogarch.tabletop.names import reward_sign
from cogarch.tabletop.teach.export import AGENT_FILE, export_session
from cogarch.tabletop.teach.session import Pending, Session
from cogarch.tabletop.teach.store import DATABASE
from test_cli import Ran, invoke

STEPS = 4


def utterances_for(step: int, asked: bool) -> list[str]:
    """What the test's person says: answers questions, mixes spellings and an unknown word."""
    if asked:
        return ["Bōru da yo"]
    return [["ii ne", "booru o nigitta"], [], ["dame desu robot"]][step % 3]


def teach(session: Session, n: int) -> list[Pending]:
    shown = []
    for i in range(n):
        p = session.pending
        shown.append(p)
        reward = 1 if p.motion in ("grasp", "shake") else (-1 if i % 5 == 4 else 0)
        session.answer(reward, utterances_for(i, p.asked))
    return shown


@dataclass(frozen=True)
class Taught:
    out: Path
    shown: list[Pending]
    after: Pending  # the step waiting when the session was closed
    reports: list


@pytest.fixture(scope="module")
def taught(tmp_path_factory: pytest.TempPathFactory) -> Taught:
    out = tmp_path_factory.mktemp("teach") / "run"
    session = Session.start(out, {"steps_per_episode": STEPS, "seed": 3})
    try:
        shown = teach(session, STEPS + 2)
        return Taught(out, shown, session.pending, list(session.reports))
    finally:
        session.close()


def same_step(a: Pending, b: Pending) -> bool:
    return (a.episode, a.step, a.action, a.object_id, a.reading.sentence) == (
        b.episode,
        b.step,
        b.action,
        b.object_id,
        b.reading.sentence,
    )


def test_the_robot_learns_each_episode_and_says_what_it_knows(taught: Taught) -> None:
    (report,) = taught.reports
    first = taught.shown[:STEPS]
    assert report.episode == 1
    assert report.reward == sum(1 if p.motion in ("grasp", "shake") else 0 for p in first)
    assert report.questions == sum(p.asked for p in first) >= 1
    assert report.unknown_words == ["robot"]
    assert report.sentence and report.confidence is not None and 0 < report.confidence <= 1
    assert [t.position for t in report.desk] == list(range(1, len(report.desk) + 1))
    assert all(0 <= t.category < 4 and t.word for t in report.desk)
    # before learning the robot knows nothing: no sentence, and it asks at every pick-up
    assert all(p.reading.sentence is None for p in first)
    assert all(p.asked == (not p.was_holding) for p in first)
    assert math.isclose(first[0].reading.object_entropy, math.log(4))
    # after learning it speaks, and asks only when its object concept is uncertain
    later = taught.shown[STEPS:]
    assert all(p.reading.sentence for p in later)
    assert all(p.asked == (not p.was_holding and p.reading.object_entropy > 1.0) for p in later)
    results = load_results(taught.out)
    assert results["kind"] == "teach" and results["config"]["steps_per_episode"] == STEPS
    assert [e["questions"] for e in results["episodes"]] == [report.questions]


def test_every_answered_step_is_recorded_once(taught: Taught) -> None:
    with sqlite3.connect(taught.out / DATABASE) as db:
        rows = db.execute(
            "SELECT episode, step, candidate, motion_index, reward, utterances, asked "
            "FROM steps ORDER BY rowid"
        ).fetchall()
    assert [(e, s) for e, s, *_ in rows] == [(0, 0), (0, 1), (0, 2), (0, 3), (1, 0), (1, 1)]
    assert [(c, m) for _, _, c, m, *_ in rows] == [p.action for p in taught.shown]
    for i, (_, _, _, _, reward, utterances, asked) in enumerate(rows):
        said = json.loads(utterances)
        assert [u["text"] for u in said] == utterances_for(i, bool(asked))
        assert bool(asked) == taught.shown[i].asked and reward in (-1, 0, 1)
    assert json.loads(rows[0][5]) == [{"text": "Bōru da yo", "words": ["boru", "da", "yo"],
                                      "unknown": []}]  # fmt: skip


def test_a_resumed_session_continues_exactly_where_it_stopped(taught: Taught, tmp_path) -> None:
    with pytest.raises(InputError, match="steps_per_episode = 4, not 5"):
        Session.start(taught.out, {"steps_per_episode": 5}, resume=True)
    # as after a kill while learning: the model is lost, every step is replayed and relearnt
    copy = tmp_path / "run"
    shutil.copytree(taught.out, copy)
    shutil.rmtree(copy / "model")
    session = Session.start(copy, {"seed": 3}, resume=True)
    try:
        assert same_step(session.pending, taught.after)
        assert [r.to_dict() | {"learn_s": 0} for r in session.reports] == [
            r.to_dict() | {"learn_s": 0} for r in taught.reports
        ]
        teach(session, 2)  # the second episode ends: it is learnt and reported
        assert [r.episode for r in session.reports] == [1, 2]
        assert len(session.store.steps()) == STEPS * 2
    finally:
        session.close()
    assert [e["episode"] for e in load_results(copy)["episodes"]] == [1, 2]


def test_export_writes_a_dataset_that_learn_reads(taught: Taught, tmp_path: Path) -> None:
    data = tmp_path / "data"
    export_session(taught.out, data)
    dataset = read_dataset(data, concepts=["object", "motion", "reward"])
    assert dataset.n_rows == STEPS + 2
    assert dataset.episodes.tolist() == [1] * STEPS + [2, 2]
    spelt = {  # each utterance of the test in the lexicon's spelling, unknown words kept
        "Bōru da yo": "boru da yo",
        "ii ne": "ii ne",
        "booru o nigitta": "boru wo nigitta",
        "dame desu robot": "dame desu robot",
    }
    assert dataset.utterances == [
        tuple(spelt[u] for u in utterances_for(i, p.asked)) for i, p in enumerate(taught.shown)
    ]
    assert dataset.labels["object"] == [p.category for p in taught.shown]
    with sqlite3.connect(taught.out / DATABASE) as db:
        rewards = [r for (r,) in db.execute("SELECT reward FROM steps ORDER BY rowid")]
    assert dataset.labels["reward"] == [reward_sign(r) for r in rewards]
    signs = np.asarray(dataset.observations["reward"]).argmax(axis=1)  # negative, zero, positive
    assert (signs - 1).tolist() == rewards
    with pytest.raises(DataError, match="already exists"):
        export_session(taught.out, data)
    run = tmp_path / "learnt"
    result = invoke("learn", "--data", data, "--config", data / AGENT_FILE, "--out", run)
    assert result.returncode == 0, result.stderr
    results = load_results(run)
    assert results["kind"] == "learn" and results["data"]["n_episodes"] == 2
    assert set(results["concept_accuracy"]) == {"object", "motion", "reward"}


def teach_cli(*args: str | Path) -> Ran:
    """``cogarch teach ARGS`` in this process (tests/test_cli.py's :func:`invoke`)."""
    return invoke("teach", *args)


def test_the_command_line(taught: Taught, tmp_path: Path) -> None:
    result = teach_cli("--terminal")
    assert result.returncode == 2 and result.stderr.splitlines() == [
        "error: give --out RUN (the session's run directory) or --export RUN DIR"
    ]
    result = teach_cli("--out", taught.out, "--terminal", "--resume", "--steps-per-episode", "5")
    assert result.returncode == 2, result.stderr
    (line,) = result.stderr.splitlines()  # the one-line error, nothing else
    assert line.startswith(f"error: {taught.out} was taught with steps_per_episode = 4, not 5")
    result = teach_cli("--out", taught.out, "--terminal")  # no --resume: not a new session
    assert result.returncode == 2 and "use --resume" in result.stderr
    data = tmp_path / "data"
    result = teach_cli("--export", taught.out, data)
    assert result.returncode == 0, result.stderr
    assert result.stdout == (
        f"dataset {data}: {STEPS + 2} steps; learn it with: cogarch learn --data {data} "
        f"--config {data / AGENT_FILE} --out RUN\n"
    )
