"""A spy for tests: record the keyword arguments of a method's last call, and still call it."""

from __future__ import annotations

from typing import Any

import pytest


def record_keywords(monkeypatch: pytest.MonkeyPatch, owner: Any, name: str) -> dict[str, Any]:
    """Wrap ``owner.name`` so that each call stores its keyword arguments in the returned dict
    (the last call's win) before calling the original."""
    seen: dict[str, Any] = {}
    original = getattr(owner, name)

    def spy(*args: Any, **kwargs: Any) -> Any:
        seen.update(kwargs)
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, spy)
    return seen
