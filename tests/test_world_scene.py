"""The scene renders, lays toys out reproducibly and fully visible, and the arm handles them."""

import numpy as np
import pytest

from cogarch.names import CATEGORIES, GROUPS
from cogarch.world.camera import CameraConfig
from cogarch.world.objects import toy
from cogarch.world.scene import TABLE_TOP, Scene


def _layout(scene: Scene) -> dict[str, tuple[float, ...]]:
    """Pose (position + quaternion, rounded to 1e-9) of every toy on the desk."""
    return {
        i: tuple(np.round(np.concatenate([scene.pose(i)[0], scene.pose(i)[1]]), 9))
        for i in scene.on_desk()
    }


def test_camera_renders_rgb_and_metric_depth(scene: Scene) -> None:
    scene.lay_out("data1", np.random.default_rng(0))
    frame = scene.render(segmentation=True)
    c = scene.camera.config
    assert frame.rgb.shape == (c.height, c.width, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (c.height, c.width) and frame.depth.dtype == np.float32
    assert frame.segmentation is not None
    table = frame.segmentation == scene.table
    assert table.mean() > 0.6  # the camera looks at the desk
    assert not (frame.segmentation == scene.arm.body).any()  # the arm waits out of view
    # Table pixels back-project onto the table top.
    points = scene.camera.back_project(frame.depth)[table]
    assert np.abs(points[:, 2] - TABLE_TOP).max() < 2e-3
    assert scene.render().segmentation is None


def test_projection_inverts_back_projection(scene: Scene) -> None:
    frame = scene.render()
    points = scene.camera.back_project(frame.depth)
    rows, cols = np.mgrid[0:240:37, 0:320:41]
    uv = scene.camera.project(points[rows, cols].reshape(-1, 3))
    assert np.allclose(uv[:, 0], cols.ravel() + 0.5, atol=1e-2)
    assert np.allclose(uv[:, 1], rows.ravel() + 0.5, atol=1e-2)


def test_seeded_layout_is_reproducible(scene: Scene) -> None:
    scene.lay_out("data2", np.random.default_rng(5))
    first = _layout(scene)
    scene.lay_out("data1", np.random.default_rng(6))
    scene.lay_out("data2", np.random.default_rng(5))
    assert _layout(scene) == first
    scene.lay_out("data2", np.random.default_rng(8))
    assert _layout(scene) != first


@pytest.mark.parametrize("group", GROUPS)
def test_every_toy_of_the_group_is_fully_visible(scene: Scene, group: str) -> None:
    scene.lay_out(group, np.random.default_rng(3))
    assert sorted(toy(i).group for i in scene.on_desk()) == [group] * 8
    seg = scene.render(segmentation=True).segmentation
    assert seg is not None
    h, w = seg.shape
    for object_id in scene.on_desk():
        rows, cols = np.nonzero(seg == scene.body_id(object_id))
        assert len(rows) > 200, object_id
        assert rows.min() > 0 and cols.min() > 0 and rows.max() < h - 1 and cols.max() < w - 1


@pytest.mark.parametrize("category", CATEGORIES)
def test_arm_reaches_lifts_moves_and_cleans_up(scene: Scene, category: str) -> None:
    scene.lay_out("data1", np.random.default_rng(11))
    object_id = next(i for i in scene.on_desk() if toy(i).category == category)
    error = scene.pick_up(object_id)
    assert error < 0.01  # the finger tips reached the grasp point
    assert scene.held == object_id and scene.place(object_id) == "hand"
    assert scene.pose(object_id)[0][2] > TABLE_TOP + 0.2  # lifted off the desk
    seg = scene.render(segmentation=True).segmentation
    assert not (seg == scene.body_id(object_id)).any()  # held beside the robot, out of view
    for motion in (scene.grasp, scene.shake):
        tool = scene.arm.tool_pose()[0]
        offset = scene.pose(object_id)[0] - tool
        motion()
        assert np.allclose(scene.pose(object_id)[0] - scene.arm.tool_pose()[0], offset, atol=1e-6)
        assert scene.held == object_id
    assert scene.clean_up() == object_id
    assert scene.held is None and scene.place(object_id) == "box"
    assert object_id not in scene.on_desk() and len(scene.on_desk()) == 7


def test_motion_errors_are_clear(scene: Scene) -> None:
    scene.lay_out("test", np.random.default_rng(1))
    for motion in (scene.grasp, scene.shake, scene.clean_up):
        with pytest.raises(ValueError, match="hand is empty"):
            motion()
    with pytest.raises(ValueError, match="not on the desk"):
        scene.pick_up("ball_1")
    first = scene.on_desk()[0]
    scene.pick_up(first)
    with pytest.raises(ValueError, match="already holding"):
        scene.pick_up(scene.on_desk()[0])
    with pytest.raises(ValueError, match="while holding"):
        scene.lay_out("data1", np.random.default_rng(0))
    with pytest.raises(ValueError, match="in the hand"):
        with scene.alone(first):
            pass
    scene.clean_up()


def test_alone_shows_one_toy_and_restores_the_desk(scene: Scene) -> None:
    scene.lay_out("data1", np.random.default_rng(2))
    before = _layout(scene)
    with scene.alone("maraca_5", yaw=0.3):
        seg = scene.render(segmentation=True).segmentation
        assert scene.on_desk() == ("maraca_5",)
        assert (seg == scene.body_id("maraca_5")).sum() > 200
    assert _layout(scene) == before
    assert scene.place("maraca_5") == "storage"


def test_camera_config_is_validated() -> None:
    with pytest.raises(ValueError, match="at least 32x32"):
        CameraConfig(width=8)
    with pytest.raises(ValueError, match="near < far"):
        CameraConfig(near=2.0, far=1.0)
