"""Segmentation from depth finds every toy on the desk, one candidate each, also where one hides
part of another (checked against the simulator's mask)."""

import numpy as np
import pytest

from cogarch.tabletop.names import GROUPS
from cogarch.tabletop.world.perception import (
    SegmenterConfig,
    TabletopSegmenter,
    euclidean_clusters,
    fit_plane,
)
from cogarch.tabletop.world.scene import Scene


@pytest.mark.parametrize("group", GROUPS)
@pytest.mark.parametrize("seed", [0, 1])
def test_segmentation_matches_the_simulator_mask(
    scene: Scene, segmenter: TabletopSegmenter, group: str, seed: int
) -> None:
    """Seed 0's data1 layout has two toys overlapping in the image; renders are jittered."""
    rng = np.random.default_rng(seed)
    scene.lay_out(group, rng)
    frame = scene.render(segmentation=True, rng=rng)
    assert frame.segmentation is not None
    candidates = segmenter.segment(frame)
    assert len(candidates) == 8
    found = [scene.nearest_on_desk(c.centroid) for c in candidates]
    assert sorted(found) == sorted(scene.on_desk())  # one candidate per toy
    for cand, object_id in zip(candidates, found, strict=True):
        truth = frame.segmentation == scene.body_id(object_id)
        iou = (cand.mask & truth).sum() / (cand.mask | truth).sum()
        assert iou >= 0.8, (object_id, iou)


def test_candidates_are_ordered_and_cropped(scene: Scene, segmenter: TabletopSegmenter) -> None:
    scene.lay_out("data1", np.random.default_rng(4))
    candidates = segmenter.segment(scene.render())
    columns = [np.nonzero(c.mask)[1].mean() for c in candidates]
    assert columns == sorted(columns)  # left to right
    size = segmenter.config.crop_size
    for c in candidates:
        r0, c0, r1, c1 = c.bbox
        assert c.mask[r0:r1, c0:c1].sum() == c.mask.sum()
        assert c.crop.rgb.shape == (size, size, 3) and c.crop.rgb.dtype == np.uint8
        assert c.crop.mask.shape == (size, size) and c.crop.mask.dtype == bool
        assert c.crop.height.dtype == np.float32 and c.crop.height.min() >= 0.0
        assert 0.02 < c.crop.height.max() < 0.3  # toys are a few centimetres to 20 cm tall
        assert (c.crop.rgb[~c.crop.mask] == 128).mean() > 0.9  # the table is masked out


def test_segmentation_is_deterministic(scene: Scene, segmenter: TabletopSegmenter) -> None:
    scene.lay_out("test", np.random.default_rng(9))
    frame = scene.render()
    a, b = segmenter.segment(frame), segmenter.segment(frame)
    assert all(np.array_equal(x.mask, y.mask) for x, y in zip(a, b, strict=True))


def test_empty_desk_has_no_candidates(scene: Scene, segmenter: TabletopSegmenter) -> None:
    scene.lay_out("data2", np.random.default_rng(0))
    with scene.alone("ball_2"):
        assert len(segmenter.segment(scene.render())) == 1
    for object_id in scene.on_desk():
        scene.pick_up(object_id)
        scene.clean_up()
    assert segmenter.segment(scene.render()) == []


def test_fit_plane_ignores_outliers() -> None:
    rng = np.random.default_rng(0)
    xy = rng.uniform(-1, 1, (500, 2))
    plane = np.column_stack([xy, 0.3 * xy[:, 0] - 0.1 * xy[:, 1] + 2.0])
    outliers = rng.uniform(-1, 1, (200, 3)) + [0.0, 0.0, 3.0]
    normal, offset = fit_plane(np.vstack([plane, outliers]), 1e-3, 30, rng)
    expected = np.array([0.3, -0.1, -1.0]) / np.linalg.norm([0.3, -0.1, -1.0])
    assert abs(abs(normal @ expected) - 1.0) < 1e-6
    assert np.allclose(plane @ normal + offset, 0.0, atol=1e-6)
    with pytest.raises(ValueError, match="at least 3 points"):
        fit_plane(plane[:2], 1e-3, 10, rng)


def test_segmenter_config_is_validated() -> None:
    with pytest.raises(ValueError, match="min_height < max_height"):
        SegmenterConfig(min_height=0.5, max_height=0.1)
    with pytest.raises(ValueError, match="crop_size"):
        SegmenterConfig(crop_size=4)


def test_clusters_split_at_depth_gaps_not_within_a_surface() -> None:
    """Two image regions that touch: one surface if their points are close, two objects if one
    stands 10 cm behind the other (an occlusion)."""
    h, w = 20, 30
    cols, rows = np.meshgrid(np.arange(w) * 0.003, np.arange(h) * 0.003)
    points = np.stack([cols, rows, np.zeros_like(cols)], axis=-1).astype(np.float32)
    mask = np.zeros((h, w), dtype=bool)
    mask[5:15, 5:25] = True
    one = euclidean_clusters(mask, points, 0.05)
    assert set(np.unique(one)) == {0, 1}
    points[:, 15:, 2] += 0.10  # the right half is 10 cm further away
    two = euclidean_clusters(mask, points, 0.05)
    assert set(np.unique(two)) == {0, 1, 2}
    assert len(set(two[5:15, 5:15].ravel())) == 1 and len(set(two[5:15, 15:25].ravel())) == 1
    assert (two == 0).sum() == (~mask).sum()
