"""Fixtures shared by the world tests: one simulated scene and its segmenter per test module."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from cogarch.tabletop.world.perception import TabletopSegmenter
from cogarch.tabletop.world.scene import Scene


@pytest.fixture(scope="module")
def scene() -> Iterator[Scene]:
    s = Scene()
    yield s
    s.close()


@pytest.fixture(scope="module")
def segmenter(scene: Scene) -> TabletopSegmenter:
    return TabletopSegmenter(scene.camera)
