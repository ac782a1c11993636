"""Labelled crops rendered from the scene: training data for the feature codebook and for tests.

Each group is laid out ``n_layouts`` times at random; every layout is rendered by the head camera
(its pose and the light jittered from the same generator) and segmented from depth, and each
candidate is labelled with the toy nearest to its centroid (ground truth kept for fitting and
evaluation only).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.errors import InputError
from cogarch.tabletop.world.objects import toy
from cogarch.tabletop.world.perception import Crop, TabletopSegmenter
from cogarch.tabletop.world.scene import Scene

__all__ = ["LabelledCrops", "render_crops"]


@dataclass(frozen=True)
class LabelledCrops:
    """Crops with their ground-truth toy ids and categories (same order)."""

    crops: tuple[Crop, ...]
    object_ids: tuple[str, ...]

    @property
    def categories(self) -> tuple[str, ...]:
        """Ground-truth category of every crop."""
        return tuple(toy(i).category for i in self.object_ids)


def render_crops(
    scene: Scene,
    segmenter: TabletopSegmenter,
    groups: Sequence[str],
    n_layouts: int,
    rng: np.random.Generator,
) -> LabelledCrops:
    """Lay out each of ``groups`` ``n_layouts`` times and collect every candidate's crop.

    The desk is left with the last layout; the hand must be empty.
    """
    if n_layouts < 1:
        raise InputError(f"n_layouts must be at least 1, got {n_layouts}")
    crops: list[Crop] = []
    ids: list[str] = []
    for group in groups:
        for _ in range(n_layouts):
            scene.lay_out(group, rng)
            for cand in segmenter.segment(scene.render(rng=rng)):
                crops.append(cand.crop)
                ids.append(scene.nearest_on_desk(cand.centroid))
    return LabelledCrops(tuple(crops), tuple(ids))
