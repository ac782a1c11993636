"""The teaching page: a Starlette app on localhost that a person answers the robot through.

One page (``GET /``) shows what the robot saw and did and what it says; it updates itself with
``fetch`` and JSON, without reloading:

- ``GET /api/state``: the pending step (camera image with the chosen toy outlined, motion,
  sentence, confidence, question), the episode's progress and the rewards per episode so far.
- ``POST /api/answer`` with ``{"reward": -1 | 0 | 1, "utterances": ["...", ...], "episode": e,
  "step": s}``: the person's answer to the step shown (episode and step, counted from 1, are
  optional; an answer meant for another step than the pending one is refused with 409, so a
  second click or a stale page never answers a step the person has not seen); the reply holds
  the next state, the words the robot did not know and, at an episode's end, what it says it
  knows.

Every state-changing request carries the token issued with the page (header
``X-Teach-Token``); the server checks everything it is sent
(:mod:`cogarch.tabletop.teach.feedback`) and answers a bad request with a 4xx status and
``{"error": "..."}``, changing nothing. Utterances come back as JSON strings, which the page shows
as text (``textContent``), never as HTML. The page's Content-Security-Policy allows only its own
script and style, and only the hosts the server listens on are accepted (no DNS rebinding).
"""

from __future__ import annotations

import json
import secrets
import socket
import threading
from collections.abc import Callable
from typing import Any

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import HTMLResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from cogarch.errors import InputError
from cogarch.tabletop.teach.feedback import MAX_CHARACTERS, MAX_UTTERANCES, FeedbackError
from cogarch.tabletop.teach.picture import jpeg_data_url, outlined
from cogarch.tabletop.teach.session import Answered, Session
from cogarch.templates import template

__all__ = ["MAX_BODY", "TOKEN_HEADER", "create_app", "listen", "serve"]

TOKEN_HEADER = "X-Teach-Token"
_ANY = ("0.0.0.0", "::")
_ANSWER_KEYS = {"reward", "utterances", "episode", "step"}
MAX_BODY = 16_384  # bytes: ten utterances of 200 characters fit many times over
_SECURITY_HEADERS = {
    "Content-Security-Policy": (
        "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
        "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
    ),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status, headers=_SECURITY_HEADERS)


class _Page:
    """The app's state: the session, its lock, the token and the pending step's image."""

    def __init__(self, session: Session, token: str) -> None:
        self.session = session
        self.token = token
        self.lock = threading.Lock()
        self._image: tuple[tuple[int, int], str] | None = None

    def image(self) -> str | None:
        """The pending step's picture as a data URL (encoded once per step)."""
        p = self.session.pending
        if p.frame is None:
            return None
        key = (p.episode, p.step)
        if self._image is None or self._image[0] != key:
            self._image = (key, jpeg_data_url(outlined(p.frame, p.box)))
        return self._image[1]

    def state(self) -> dict[str, Any]:
        """What the page shows (JSON)."""
        s, p = self.session, self.session.pending
        last = s.reports[-1] if s.reports else None
        return {
            "episode": p.episode + 1,
            "step": p.step + 1,
            "steps_per_episode": s.config.steps_per_episode,
            "image": self.image(),
            "object_id": p.object_id,
            "motion": p.motion,
            "holding": p.was_holding,
            "sentence": p.reading.sentence,
            "confidence": p.reading.confidence,
            "question": s.question if p.asked else None,
            "episode_reward": s.episode_reward,
            "episode_rewards": [r.reward for r in s.reports],
            "questions": [r.questions for r in s.reports],
            "report": None if last is None else last.to_dict(),
        }

    def answered(self, outcome: Answered) -> dict[str, Any]:
        record = outcome.record
        return {
            "recorded": {"episode": record.episode + 1, "step": record.step + 1},
            "heard": [u.heard for u in record.utterances],
            "unknown": list(outcome.unknown),
            "report": None if outcome.report is None else outcome.report.to_dict(),
            "state": self.state(),
        }


def create_app(session: Session, hosts: tuple[str, ...] = ("127.0.0.1", "localhost")) -> Starlette:
    """The teaching app for ``session``; requests naming another host than ``hosts`` fail."""
    page = _Page(session, secrets.token_urlsafe(32))

    def index(request: Request) -> Response:
        html = template("cogarch.tabletop.teach", "page.html.j2").render(
            token=page.token,
            max_characters=MAX_CHARACTERS,
            max_utterances=MAX_UTTERANCES,
            typing=session.lexicon.typing,
            example=session.lexicon.example,
            language=session.lexicon.language,
        )
        return HTMLResponse(html, headers=_SECURITY_HEADERS)

    def state(request: Request) -> Response:
        with page.lock:
            return JSONResponse(page.state(), headers=_SECURITY_HEADERS)

    async def answer(request: Request) -> Response:
        given = request.headers.get(TOKEN_HEADER, "")
        if not secrets.compare_digest(given.encode(), page.token.encode()):
            return _error(403, f"missing or wrong {TOKEN_HEADER}; reload the page")
        if request.headers.get("content-type", "").split(";")[0].strip() != "application/json":
            return _error(415, "send the answer as application/json")
        body = await request.body()
        if len(body) > MAX_BODY:
            return _error(413, f"the answer is over {MAX_BODY} bytes")
        try:
            data = json.loads(body)
        except (ValueError, UnicodeDecodeError):
            return _error(400, "the answer is not valid JSON")
        if not isinstance(data, dict) or set(data) - _ANSWER_KEYS:
            return _error(
                422,
                'send {"reward": -1 | 0 | 1, "utterances": [text, ...], "episode": n, "step": n}',
            )
        if "reward" not in data:
            return _error(422, "the reward is missing: send -1, 0 or 1")
        for key in ("episode", "step"):
            value = data.get(key, 1)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                return _error(422, f"{key} counts from 1, got {value!r}")

        def take() -> Response:
            with page.lock:
                p = session.pending
                shown = (p.episode + 1, p.step + 1)
                meant = (data.get("episode", shown[0]), data.get("step", shown[1]))
                if meant != shown:  # a second click, or a page left open elsewhere
                    return _error(
                        409,
                        f"this answer is for episode {meant[0]} step {meant[1]}, but the robot "
                        f"is at episode {shown[0]} step {shown[1]}; the page shows it now",
                    )
                try:
                    outcome = session.answer(data["reward"], data.get("utterances", []))
                except FeedbackError as exc:
                    return _error(422, str(exc))
                return JSONResponse(page.answered(outcome), headers=_SECURITY_HEADERS)

        return await run_in_threadpool(take)

    routes = [
        Route("/", index),
        Route("/api/state", state),
        Route("/api/answer", answer, methods=["POST"]),
        Mount(
            "/static", StaticFiles(packages=[("cogarch.tabletop.teach", "static")]), name="static"
        ),
    ]
    middleware = [Middleware(TrustedHostMiddleware, allowed_hosts=list(hosts))]
    return Starlette(routes=routes, middleware=middleware)


def listen(host: str, port: int) -> socket.socket:
    """A socket bound to ``host:port`` (port 0: any free one); InputError if it cannot be."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
        sock.listen(128)  # requests queue from now on, while the server starts
    except OSError as exc:
        sock.close()
        raise InputError(f"cannot listen on {host}:{port} ({exc.strerror or exc})") from None
    return sock


def serve(session: Session, sock: socket.socket, ready: Callable[[str], None]) -> None:
    """Serve the page on ``sock`` until interrupted; ``ready(url)`` once it accepts requests.

    Ends with KeyboardInterrupt: uvicorn stops only on a signal (SIGINT, SIGTERM) and raises it
    again after its shutdown, but asyncio's runner can swallow that when it lands as the
    serving task ends (the task is cancelled after it finished), so the server's end is
    reported here, whatever the race."""
    import uvicorn

    host, port = sock.getsockname()[:2]
    # Listening on every address, the page is reached by names the server cannot know.
    hosts = ("*",) if host in _ANY else tuple(dict.fromkeys((host, "127.0.0.1", "localhost")))
    config = uvicorn.Config(
        create_app(session, hosts), log_level="warning", access_log=False, lifespan="off"
    )
    server = uvicorn.Server(config)
    shown = f"[{host}]" if ":" in host else host
    ready(f"http://{shown}:{port}/")
    server.run(sockets=[sock])
    raise KeyboardInterrupt  # uvicorn's run returns only once a signal asked it to stop
