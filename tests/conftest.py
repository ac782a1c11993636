"""Fixtures shared by the world tests (one simulated scene and its segmenter per test module),
and the order in which the test files are handed to pytest-xdist's workers."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from cogarch.tabletop.world.perception import TabletopSegmenter
from cogarch.tabletop.world.scene import Scene

SLOWEST_FIRST = (
    "test_sweep.py",
    "test_install.py",
    "test_data_shapes.py",
    "test_cli.py",
    "test_benchmarks.py",
    "test_teach_web.py",
    "test_bags.py",
    "test_report.py",
    "test_english.py",
    "test_data_learn.py",
    "test_errors.py",
    "test_experiment.py",
    "test_agent.py",
    "test_world_env.py",
    "test_sweep_task.py",
    "test_small_data.py",
    "test_partner.py",
    "test_world_registration.py",
)
"""The slowest test files, slowest first (each file's time in a run of ``make test``).

``make test`` hands whole files to its two workers (``--dist loadfile``: a module's fixtures
are built once) in collection order (``--no-loadscope-reorder``: pytest-xdist would otherwise
order them by their number of tests), a file to whichever worker is free. Collected in name
order, a long file could come last and keep one worker busy while the other idles; started
first, the long files run side by side and the short ones fill the gaps (longest first)."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The files of :data:`SLOWEST_FIRST` first, in its order; then the others, by name (the
    tests of a file keep their order)."""
    rank = {name: i for i, name in enumerate(SLOWEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(SLOWEST_FIRST)))


@pytest.fixture(scope="module")
def scene() -> Iterator[Scene]:
    s = Scene()
    yield s
    s.close()


@pytest.fixture(scope="module")
def segmenter(scene: Scene) -> TabletopSegmenter:
    return TabletopSegmenter(scene.camera)
