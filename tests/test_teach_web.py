"""The teaching page over real HTTP: kill and resume, bad requests, a whole episode in Chromium.

One server (``cogarch teach --port 0``, 4-step episodes) is taught two steps over HTTP and
killed with SIGKILL; a second one resumes the session and finishes the episode. The tests then
use that server: bad requests are refused with a clear message and change nothing, and a whole
episode is taught through the page in headless Chromium (tests/browser.py). With
``COGARCH_TEACH_SCREENSHOT=docs/teach_page.png`` the browser test also saves its screenshot
there (the one in the README).
"""

from __future__ import annotations

import json
import os
import shutil
import sqlite3
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from browser import chromium_page
from cogarch.tabletop.teach.client import Reply, TeachClient, TeachServer
from cogarch.tabletop.teach.store import DATABASE
from cogarch.tabletop.teach.web import MAX_BODY, TOKEN_HEADER
from cogarch.tabletop.world.lexicon import LEXICON, lexicon
from cogarch.tabletop.world.objects import toy

STEPS = 4


def rows(out: Path) -> list[tuple[int, int, str]]:
    with sqlite3.connect(out / DATABASE) as db:
        return db.execute("SELECT episode, step, utterances FROM steps ORDER BY rowid").fetchall()


@dataclass(frozen=True)
class Served:
    out: Path
    server: TeachServer
    client: TeachClient
    before_kill: dict[str, Any]
    rows_at_kill: list[tuple[int, int, str]]
    resumed: dict[str, Any]
    finished: list[Reply]


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    out = tmp_path_factory.mktemp("web") / "run"
    first = TeachServer.start(out, "--steps-per-episode", str(STEPS), "--seed", "1")
    try:
        client = first.client()
        for _ in range(2):
            assert client.answer(1, ["ii ne"]).status == 200
        before_kill = client.state()
    finally:
        first.kill()  # mid-episode, as a crash
    at_kill = rows(out)
    second = TeachServer.start(out, "--resume")
    try:
        client = second.client()
        resumed = client.state()
        finished = [client.answer(0, ["booru o nigitta"]) for _ in range(STEPS - 2)]
        yield Served(out, second, client, before_kill, at_kill, resumed, finished)
    finally:
        assert second.stop() == 130, second.errors()  # as after Ctrl-C
        assert "go on with --resume" in second.errors()


def test_a_killed_server_resumes_from_the_last_answered_step(served: Served) -> None:
    assert [(e, s) for e, s, _ in served.rows_at_kill] == [(0, 0), (0, 1)]
    assert served.before_kill["step"] == 3
    for key in ("episode", "step", "object_id", "motion", "image", "question", "episode_reward"):
        assert served.resumed[key] == served.before_kill[key], key
    assert [r.status for r in served.finished] == [200, 200]
    report = served.finished[-1].body["report"]
    assert report["episode"] == 1 and report["reward"] == 2.0
    recorded = rows(served.out)
    assert [(e, s) for e, s, _ in recorded[:STEPS]] == [(0, s) for s in range(STEPS)]
    assert len({(e, s) for e, s, _ in recorded}) == len(recorded)  # every step once
    assert [json.loads(u)[0]["words"] for _, _, u in recorded[2:STEPS]] == [
        ["boru", "wo", "nigitta"]
    ] * 2


def _too_long() -> bytes:
    return json.dumps({"reward": 0, "utterances": ["boru " * (MAX_BODY // 5)]}).encode()


BAD_REQUESTS = {
    "no token": (b'{"reward": 1}', {TOKEN_HEADER: ""}, 403, TOKEN_HEADER),
    "wrong token": (b'{"reward": 1}', {TOKEN_HEADER: "guess"}, 403, "reload the page"),
    "not JSON": (b"reward=1", {"Content-Type": "text/plain"}, 415, "as application/json"),
    "broken JSON": (b'{"reward": 1', None, 400, "not valid JSON"),
    "reward 2": (b'{"reward": 2}', None, 422, "the reward must be one of -1, 0, 1, got 2"),
    "reward as text": (b'{"reward": "1"}', None, 422, "got '1'"),
    "no reward": (b'{"utterances": ["ii ne"]}', None, 422, "the reward is missing"),
    "other key": (b'{"reward": 1, "admin": true}', None, 422, "send {"),
    "step as text": (b'{"reward": 1, "step": "1"}', None, 422, "step counts from 1, got '1'"),
    "long utterance": (
        json.dumps({"reward": 1, "utterances": ["ii " * 67]}).encode(),
        None,
        422,
        "at most 200 characters, this one has 201",
    ),
    "empty utterance": (b'{"reward": 1, "utterances": ["  "]}', None, 422, "an utterance is empty"),
    "script": (
        b'{"reward": 1, "utterances": ["<script>alert(1)</script> ii ne"]}',
        None,
        422,
        "'<' and '>' are not allowed",
    ),
    "unknown words only": (
        b'{"reward": 1, "utterances": ["hello world"]}',
        None,
        422,
        "knows none of the words",
    ),
    "huge body": (_too_long(), None, 413, "over"),
    "stale step": (b'{"reward": 1, "episode": 1, "step": 1}', None, 409, "the robot is at"),
}


@pytest.mark.parametrize("case", BAD_REQUESTS, ids=list(BAD_REQUESTS))
def test_a_bad_request_is_refused_and_changes_nothing(served: Served, case: str) -> None:
    body, headers, status, message = BAD_REQUESTS[case]
    before, recorded = served.client.state(), rows(served.out)
    reply = served.client.post(body, headers)
    assert reply.status == status, reply.body
    assert message in reply.body["error"]
    assert served.client.state() == before and rows(served.out) == recorded


def test_other_hosts_and_methods_are_refused(served: Served) -> None:
    import urllib.error
    import urllib.request

    url = served.server.url + "api/state"
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(urllib.request.Request(url, headers={"Host": "evil.example"}))
    assert refused.value.code == 400  # DNS rebinding: only the server's own names
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(served.server.url + "api/answer")
    assert refused.value.code == 405


def says(state: dict[str, Any]) -> list[str]:
    """The test's person: names the toy when asked, and says what the robot did (with the
    first of each synonym set, the word of Table 2)."""
    category = toy(state["object_id"]).category
    noun, verb = LEXICON.objects[category][0], LEXICON.verbs[state["motion"]][0]
    said = [f"{noun} da yo"] if state["question"] else []
    return [*said, f"{noun} wo {verb.get('past', verb.get('dictionary'))} ne"]


def test_a_whole_episode_is_taught_in_the_browser(served: Served, tmp_path: Path) -> None:
    start = served.client.state()
    episode = start["episode"]
    assert start["step"] == 1
    shot = tmp_path / "teach_page.png"
    with chromium_page(tmp_path / "profile") as page:
        problems: list[str] = []
        page.on("pageerror", lambda error: problems.append(str(error)))
        page.goto(served.server.url)
        page.wait_for_selector(f"#where:has-text('episode {episode} · step 1 / {STEPS}')")
        assert page.locator("#plot rect").count() == episode - 1  # one bar per episode learnt
        # markup typed by the person is shown as text, and the server refuses it
        page.fill("#utterance", "<b>boru</b>")
        page.press("#utterance", "Enter")
        assert page.locator("#utterances li b").count() == 0
        assert page.text_content("#utterances li span") == "<b>boru</b>"
        page.click("button[data-reward='1']")
        page.wait_for_selector("#message.error")
        assert "'<' and '>' are not allowed" in page.text_content("#message")
        page.click("#utterances li button")  # remove it
        assert served.client.state() == start
        for step in range(1, STEPS + 1):
            state = served.client.state()
            if state["question"]:
                assert page.text_content("#question") == "The robot asks: kore ha nani?"
            for utterance in says(state):
                page.fill("#utterance", utterance)
                page.press("#utterance", "Enter")
            page.fill("#utterance", "ii ne robot")  # not added yet: the reward takes it along
            if step == STEPS:
                page.screenshot(path=str(shot), full_page=True)
            if step % 2:
                page.click("button[data-reward='1']")
            else:  # the keyboard: leave the box, then the reward's key
                page.press("#utterance", "Escape")
                page.keyboard.press("-")
            page.wait_for_selector(f"#message:has-text('step {step} of episode {episode} ')")
            assert "words it does not know (left out): robot" in page.text_content("#message")
        page.wait_for_selector(f"#report-counts:has-text('episode {episode}: reward 0')")
        page.wait_for_selector(f"#where:has-text('episode {episode + 1} · step 1 / {STEPS}')")
        assert page.locator("#plot rect").count() == episode
        assert page.locator("#desk tr").count() >= 1
        assert page.text_content("#sentence") != ""
        assert not problems, problems
    target = os.environ.get("COGARCH_TEACH_SCREENSHOT")
    if target:
        shutil.copy(shot, target)
    taught = [json.loads(u) for e, _, u in rows(served.out) if e == episode - 1]
    assert len(taught) == STEPS
    assert all(u[-1]["text"] == "ii ne robot" and u[-1]["unknown"] == ["robot"] for u in taught)


def test_an_english_episode_is_taught_in_the_browser(tmp_path: Path) -> None:
    """``--language en``: the page asks and hints in English, the robot hears English words."""
    english = lexicon("en")
    server = TeachServer.start(
        tmp_path / "run", "--language", "en", "--steps-per-episode", "2", "--ask-entropy", "0"
    )
    try:
        with chromium_page(tmp_path / "profile") as page:
            page.goto(server.url)
            page.wait_for_selector("#where:has-text('episode 1 · step 1 / 2')")
            assert "(English;" in page.text_content("label[for='utterance']")
            assert page.get_attribute("#utterance", "placeholder") == english.example
            for step in (1, 2):
                state = server.client().state()
                if step == 1:  # a pick-up from the desk, with every toy uncertain
                    assert page.text_content("#question") == "The robot asks: what is this?"
                noun = english.objects[toy(state["object_id"]).category][0]
                page.fill("#utterance", f"No, that's a {noun}!")
                page.press("#utterance", "Enter")
                page.click("button[data-reward='1']")
                page.wait_for_selector(f"#message:has-text('step {step} of episode 1 ')")
            page.wait_for_selector("#where:has-text('episode 2 · step 1 / 2')")
    finally:
        assert server.stop() == 130, server.errors()
    heard = [json.loads(u)[0]["words"] for _, _, u in rows(tmp_path / "run")]
    assert all(w[:3] == ["no", "that's", "a"] and set(w) <= set(english.words) for w in heard)
