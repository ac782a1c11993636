"""The toy catalogue is data: 24 toys, canonical names, shapes apart, colours shared."""

import dataclasses

import numpy as np
import pytest

from cogarch import world
from cogarch.names import CATEGORIES, GROUPS
from cogarch.world.objects import CATALOGUE, PALETTE, group_toys, outline, toy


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


def test_categories_differ_in_shape_instances_in_size_and_detail() -> None:
    for c in CATEGORIES:
        toys = [t for t in CATALOGUE if t.category == c]
        assert len({t.size for t in toys}) > 1
        assert len({(t.colour, t.accent, t.detail) for t in toys}) == 6
    meshes = {
        c: {p.mesh for t in CATALOGUE if t.category == c for p in t.parts} for c in CATEGORIES
    }
    assert "teddy2_VHACD_CHs.obj" in meshes["stuffed_toy"]
    assert "teddy2_VHACD_CHs.obj" not in meshes["ball"] | meshes["maraca"] | meshes["spray_can"]


def test_entries_are_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        CATALOGUE[0].colour = "red"  # type: ignore[misc]


def test_footprint_and_height_match_the_geometry() -> None:
    """The layout's bookkeeping (footprint, height) agrees with the parts' outline."""
    for t in CATALOGUE:
        pts = outline(t.id)
        reach = np.abs(pts[:, :2]).max(axis=0) / np.asarray(t.footprint)
        assert np.all(reach <= 1.15), t.id  # the outline over-covers round parts by 9 %
        assert -0.006 <= pts[:, 2].min() <= 0.001, t.id  # resting on the table
        assert 0.95 * t.height <= pts[:, 2].max() <= 1.1 * t.height, t.id


def test_unknown_names_are_clear_errors() -> None:
    with pytest.raises(ValueError, match="unknown object id 'ball_9'"):
        toy("ball_9")
    with pytest.raises(ValueError, match="unknown group 'data3'"):
        group_toys("data3")
