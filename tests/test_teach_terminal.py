"""``cogarch teach --terminal`` through a pseudo-terminal (pexpect): one episode, keys, stop."""

from __future__ import annotations

import os
import shutil
import sqlite3
import sys
from pathlib import Path

import pytest

from cogarch.results_schema import load_results
from cogarch.tabletop.teach.speech import has_sound_device
from cogarch.tabletop.teach.store import DATABASE

pexpect = pytest.importorskip("pexpect")

STEPS = 4


def test_an_episode_is_taught_in_the_terminal(tmp_path: Path) -> None:
    out = tmp_path / "run"
    env = {**os.environ, "TERM": "dumb", "NO_COLOR": "1", "COLUMNS": "120"}
    voice = ["--voice"] if shutil.which("espeak-ng") and not has_sound_device() else []
    child = pexpect.spawn(
        sys.executable,
        ["-m", "cogarch", "teach", "--out", str(out), "--terminal", "--steps-per-episode",
         str(STEPS), *voice],
        env=env,
        encoding="utf-8",
        timeout=240,
        dimensions=(50, 120),
    )  # fmt: skip
    try:
        for step in range(1, STEPS + 1):
            child.expect(rf"episode 1 · step {step}/{STEPS}")
            if step == 1:  # nothing learnt yet: it asks what the toy is
                child.expect("The robot asks: kore ha nani")
                child.expect("say ")
                child.sendline("<b>")  # refused at once, then asked again
                child.expect("'<' and '>' are not allowed")
                child.expect("say ")
                child.sendline("Booru da yo robot")
                child.expect(r"words it does not know \(left out\): robot")
            child.expect("say ")
            child.sendline("")  # no (more) utterances
            child.expect("reward:")
            child.send("x")  # not a reward key: ignored
            child.send("+" if step % 2 else "-")
            child.expect(r"reward [+-]1")
        child.expect("the robot is learning")
        child.expect("after episode 1: what the robot knows")
        child.expect(rf"episode 2 · step 1/{STEPS}")
        child.expect("say ")
        child.sendline("")
        child.expect("reward:")
        child.send("q")
        child.expect(f"stopped; {STEPS} steps answered now, all saved in")
        child.expect(pexpect.EOF)
    finally:
        child.close()
    assert child.exitstatus == 0, child.before
    with sqlite3.connect(out / DATABASE) as db:
        rows = db.execute("SELECT episode, step, reward, utterances FROM steps").fetchall()
    assert [(e, s, r) for e, s, r, _ in rows] == [(0, 0, 1), (0, 1, -1), (0, 2, 1), (0, 3, -1)]
    assert '"words": ["boru", "da", "yo", "robot"]' in rows[0][3]
    (episode,) = load_results(out)["episodes"]
    assert episode["questions"] >= 1 and episode["unknown_words"] == ["robot"]
    if voice:  # the question at the first pick-up and the sentence after the episode
        spoken = sorted(p.name for p in (out / "speech").iterdir())
        assert spoken[0] == "e001_learnt.wav" and "e001_s001_question.wav" in spoken
