"""Drive a teaching server over HTTP, as the page does: for scripts, tests and benchmarks.

:meth:`TeachServer.start` runs ``cogarch teach --port 0`` in a subprocess and waits for the
address it prints; :class:`TeachClient` reads the page's token and sends answers with it
(:mod:`cogarch.tabletop.teach.web` describes the requests).
"""

from __future__ import annotations

import json
import os
import re
import selectors
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from typing import IO, Any

from cogarch.tabletop.teach.web import TOKEN_HEADER

__all__ = ["Reply", "TeachClient", "TeachServer"]

_READY = re.compile(r"teach the robot at (http://\S+)")
_TOKEN = re.compile(r'<meta name="teach-token" content="([^"]+)">')


@dataclass(frozen=True)
class Reply:
    """An HTTP reply: its status and its JSON body."""

    status: int
    body: dict[str, Any]


class TeachClient:
    """Requests to the teaching server at ``url`` (the token is read from its page)."""

    def __init__(self, url: str, timeout: float = 60.0) -> None:
        self.url = url.rstrip("/")
        self.timeout = timeout
        page = self._send(urllib.request.Request(self.url + "/"), raw=True)
        found = _TOKEN.search(page)
        if found is None:
            raise RuntimeError(f"{self.url}/ is not the teaching page (no token)")
        self.token = found.group(1)

    def _send(self, request: urllib.request.Request, raw: bool = False) -> Any:
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                text = response.read().decode("utf-8")
                status = response.status
        except urllib.error.HTTPError as error:
            text, status = error.read().decode("utf-8"), error.code
        if raw:
            return text
        return Reply(status, json.loads(text) if text else {})

    def state(self) -> dict[str, Any]:
        """``GET /api/state``."""
        reply = self._send(urllib.request.Request(self.url + "/api/state"))
        if reply.status != 200:
            raise RuntimeError(f"GET /api/state: {reply.status} {reply.body}")
        return reply.body

    def post(
        self, body: bytes, headers: dict[str, str] | None = None, path: str = "/api/answer"
    ) -> Reply:
        """A raw POST with the token and the JSON content type, but for ``headers``, which
        replace them (an empty value leaves a header out)."""
        sent = {TOKEN_HEADER: self.token, "Content-Type": "application/json", **(headers or {})}
        sent = {k: v for k, v in sent.items() if v}
        return self._send(urllib.request.Request(self.url + path, body, sent, method="POST"))

    def answer(
        self,
        reward: int,
        utterances: list[str] | tuple[str, ...] = (),
        step: tuple[int, int] | None = None,
    ) -> Reply:
        """``POST /api/answer`` with the token; ``step`` (episode, step from 1): the step meant."""
        body: dict[str, Any] = {"reward": reward, "utterances": list(utterances)}
        if step is not None:
            body["episode"], body["step"] = step
        return self.post(json.dumps(body).encode())


class TeachServer:
    """``cogarch teach`` serving the page in a subprocess (stop it with :meth:`stop`)."""

    def __init__(self, process: subprocess.Popen[str], url: str, errors: IO[bytes]) -> None:
        self.process = process
        self.url = url
        self._errors = errors  # the server's stderr, read when it fails

    def errors(self) -> str:
        """What the server wrote on stderr so far."""
        self._errors.seek(0)
        return self._errors.read().decode("utf-8", "replace")

    @classmethod
    def start(
        cls,
        out: str | os.PathLike[str],
        *options: str,
        timeout: float = 300.0,
        env: dict[str, str] | None = None,
    ) -> TeachServer:
        """Start ``cogarch teach --out OUT --port 0 OPTIONS`` and wait until it serves."""
        command = [sys.executable, "-m", "cogarch", "teach", "--out", str(out), "--port", "0"]
        errors = tempfile.TemporaryFile()  # the server's stderr, closed with it
        process = subprocess.Popen(
            [*command, *options], stdout=subprocess.PIPE, stderr=errors, text=True, env=env
        )
        server = cls(process, "", errors)
        assert process.stdout is not None
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as selector:
            selector.register(process.stdout, selectors.EVENT_READ)
            while time.monotonic() < deadline:
                if not selector.select(timeout=max(deadline - time.monotonic(), 0)):
                    break
                line = process.stdout.readline()
                if not line:  # the command ended
                    process.wait(timeout=30)
                    raise RuntimeError(
                        f"cogarch teach exited {process.returncode}: {server.errors()}"
                    )
                found = _READY.search(line)
                if found:
                    server.url = found.group(1)
                    return server
        server.kill()
        raise RuntimeError(f"cogarch teach did not serve within {timeout} s: {server.errors()}")

    def client(self) -> TeachClient:
        return TeachClient(self.url)

    def kill(self) -> None:
        """End the server at once (SIGKILL), as a crash would."""
        self.process.kill()
        self.process.communicate(timeout=30)

    def stop(self) -> int:
        """End the server as Ctrl-C does (SIGINT); its exit status."""
        self.process.send_signal(signal.SIGINT)
        self.process.communicate(timeout=60)
        return self.process.returncode
