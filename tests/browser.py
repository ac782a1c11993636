"""Headless Chromium for the page tests: Debian's chromium driven by Playwright.

Playwright's own browser download is not used (``executable_path``); the flags keep Chromium
off the network. Without Playwright or the browser the test is skipped, except on CI
(``CI=true``), where it fails: there the browser is part of the set-up (``make system``).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def _unavailable(reason: str) -> None:
    if os.environ.get("CI") == "true":
        pytest.fail(f"{reason}; on CI the browser test must run (make system installs it)")
    pytest.skip(reason)


@contextmanager
def chromium_page(profile: Path, width: int = 1280, height: int = 1000) -> Iterator[Any]:
    """A page of a headless Chromium with a fresh profile directory."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("Playwright is not installed (the 'test' extra)")
    if not Path(CHROMIUM).is_file():
        _unavailable(f"no Chromium at {CHROMIUM} (Debian: apt-get install chromium)")
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(profile),
            executable_path=CHROMIUM,
            headless=True,
            args=FLAGS,
            viewport={"width": width, "height": height},
        )
        try:
            yield context.new_page()
        finally:
            context.close()
