"""The toy catalogue is data: 24 toys, canonical names, three base shapes per category, colours
shared, and a test group of new toys."""

import dataclasses
import itertools
import math

import numpy as np
import pytest

from cogarch.tabletop import world
from cogarch.tabletop.names import CATEGORIES, GROUPS
from cogarch.tabletop.world.objects import (
    ATTRIBUTES,
    BUNNY_MESH,
    CATALOGUE,
    DUCK_MESH,
    PALETTE,
    TEDDY_MESH,
    group_toys,
    outline,
    support,
    toy,
)


def test_catalogue_is_exported_with_canonical_names() -> None:
    assert world.CATALOGUE is CATALOGUE
    assert len(CATALOGUE) == 24
    assert len({t.id for t in CATALOGUE}) == 24
    for t in CATALOGUE:
        assert t.category in CATEGORIES
        assert t.group in GROUPS
        assert t.id.startswith(t.category + "_")
        assert t.colour in PALETTE and t.accent in PALETTE


@pytest.mark.parametrize("group", GROUPS)
def test_each_group_has_two_toys_per_category(group: str) -> None:
    toys = group_toys(group)
    assert len(toys) == 8
    assert sorted(t.category for t in toys) == sorted(CATEGORIES * 2)


def test_colours_overlap_across_categories() -> None:
    """No category owns a colour: every category shares a main colour with another one."""
    colours = {c: {t.colour for t in CATALOGUE if t.category == c} for c in CATEGORIES}
    for c in CATEGORIES:
        others = set().union(*(colours[o] for o in CATEGORIES if o != c))
        assert colours[c] & others, c


def test_every_category_has_three_base_shapes_seen_in_training() -> None:
    for c in CATEGORIES:
        toys = [t for t in CATALOGUE if t.category == c]
        shapes = {t.shape for t in toys}
        assert len(shapes) >= 3, c
        assert len({(t.shape, t.size, t.colour, t.detail) for t in toys}) == 6, c
        assert len({t.size for t in toys}) > 3 and len({t.colour for t in toys}) > 3, c
        trained = {t.shape for t in toys if t.group != "test"}
        assert shapes == trained, c  # the test toys are new instances of known kinds
    meshes = {
        c: {p.mesh for t in CATALOGUE if t.category == c for p in t.parts} for c in CATEGORIES
    }
    plush = {TEDDY_MESH, DUCK_MESH, BUNNY_MESH}
    assert plush <= meshes["stuffed_toy"]
    assert not plush & (meshes["ball"] | meshes["maraca"] | meshes["spray_can"])


def test_every_test_toy_differs_from_every_training_toy_in_two_attributes() -> None:
    """Declared attributes: the test group is new toys, not renamed training toys."""
    test = [t for t in CATALOGUE if t.group == "test"]
    train = [t for t in CATALOGUE if t.group != "test"]
    for a, b in itertools.product(test, train):
        assert len(a.differences(b)) >= 2, (a.id, b.id, a.differences(b))
        if a.shape == b.shape:  # a new toy of a known shape differs in everything else
            assert a.differences(b) == {"size", "colour", "detail"}, (a.id, b.id)


def test_differences_compare_the_declared_attributes() -> None:
    a = toy("ball_1")
    assert a.differences(a) == set()
    same_but_size = dataclasses.replace(a, size=a.size * 1.05)
    assert same_but_size.differences(a) == set()  # within 10 %: the same size
    other = dataclasses.replace(a, size=a.size * 1.2, colour="red", shape="smooth")
    assert other.differences(a) == {"shape", "size", "colour"}
    assert set(ATTRIBUTES) == {"shape", "size", "colour", "detail"}


def test_entries_are_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        CATALOGUE[0].colour = "red"  # type: ignore[misc]


def test_toys_rest_on_the_table_centred_on_their_footprint() -> None:
    """Footprint and height are the parts' extents, exactly; the outline covers them."""
    for t in CATALOGUE:
        lowest = -support(t.id, np.array([0.0, 0.0, -1.0]))
        assert abs(lowest) < 1e-9, t.id
        assert support(t.id, np.array([0.0, 0.0, 1.0])) == pytest.approx(t.height)
        for axis, half in zip(np.eye(3)[:2], t.footprint, strict=True):
            assert support(t.id, axis) == pytest.approx(half)
            assert support(t.id, -axis) == pytest.approx(half)
        pts = outline(t.id)
        reach = np.abs(pts[:, :2]).max(axis=0) / np.asarray(t.footprint)
        assert np.all(reach >= 1.0 - 1e-9) and np.all(reach <= 1.15), t.id  # covers, not much more
        assert pts[:, 2].max() >= t.height - 1e-9, t.id


def test_support_is_exact_for_a_ball() -> None:
    ball = toy("ball_2")  # a smooth ball, squashed to 0.9 of its height
    diameter = ball.size
    assert ball.footprint == pytest.approx((diameter / 2, diameter / 2))
    assert ball.height == pytest.approx(0.9 * diameter)
    u = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    assert support("ball_2", u) == pytest.approx(diameter / 2)


def test_unknown_names_are_clear_errors() -> None:
    with pytest.raises(ValueError, match="unknown object id 'ball_9'"):
        toy("ball_9")
    with pytest.raises(ValueError, match="unknown group 'data3'"):
        group_toys("data3")
