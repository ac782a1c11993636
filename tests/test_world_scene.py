"""The scene renders (jittered on demand), lays toys out reproducibly, resting, visible and at
most partly hidden, and the arm handles them."""

import itertools

import cv2
import numpy as np
import pybullet as p
import pytest

import cogarch.tabletop.world.arm as arm_module
from cogarch.tabletop.names import CATEGORIES, GROUPS, MOTIONS
from cogarch.tabletop.world.arm import Pose
from cogarch.tabletop.world.camera import CameraConfig
from cogarch.tabletop.world.objects import outline, support, toy
from cogarch.tabletop.world.scene import TABLE_TOP, Scene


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


def _silhouettes(scene: Scene) -> dict[str, np.ndarray]:
    """Convex image hull of every toy on the desk, from its pose and outline."""
    out = {}
    for i in scene.on_desk():
        position, orientation = scene.pose(i)
        turn = np.asarray(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        uv = scene.camera.project(outline(i) @ turn.T + position).astype(np.float32)
        out[i] = cv2.convexHull(uv).reshape(-1, 2)
    return out


@pytest.mark.parametrize("group", GROUPS)
def test_toys_rest_on_the_table_tilted_a_little(scene: Scene, group: str) -> None:
    scene.lay_out(group, np.random.default_rng(21))
    tilts = []
    for object_id in scene.on_desk():
        position, orientation = scene.pose(object_id)
        roll, pitch, _ = p.getEulerFromQuaternion(orientation)
        tilts += [abs(roll), abs(pitch)]
        turn = np.asarray(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        lowest = position[2] - support(object_id, -turn[2])  # the toy's lowest point
        assert lowest == pytest.approx(TABLE_TOP, abs=1e-9), object_id
    assert max(tilts) <= np.radians(5.0) + 1e-9 and np.mean(tilts) > np.radians(0.5)


def test_neighbours_may_hide_part_of_each_other(scene: Scene, segmenter) -> None:
    """Seed 0's data1 layout has a pair whose silhouettes overlap; the occluded toy stays most of
    it visible and perception still tells the two apart."""
    scene.lay_out("data1", np.random.default_rng(0))
    hulls = _silhouettes(scene)
    pairs = [
        (a, b, cv2.intersectConvexConvex(hulls[a], hulls[b])[0])
        for a, b in itertools.combinations(hulls, 2)
    ]
    overlapping = [(a, b, area) for a, b, area in pairs if area > 0.0]
    assert overlapping
    for a, b, area in overlapping:
        assert area <= 0.25 * min(cv2.contourArea(hulls[a]), cv2.contourArea(hulls[b]))
    candidates = segmenter.segment(scene.render())
    assert sorted(scene.nearest_on_desk(c.centroid) for c in candidates) == sorted(hulls)


def test_jittered_renders_are_reproducible_and_differ(scene: Scene) -> None:
    scene.lay_out("data2", np.random.default_rng(3))
    nominal = scene.render()
    a = scene.render(rng=np.random.default_rng(1))
    b = scene.render(rng=np.random.default_rng(1))
    c = scene.render(rng=np.random.default_rng(2))
    assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth, b.depth)
    assert not np.array_equal(a.rgb, nominal.rgb) and not np.array_equal(a.rgb, c.rgb)
    assert np.array_equal(scene.render().rgb, nominal.rgb)  # no generator, no jitter


def test_motor_programs_leave_the_arm_where_it_was(scene: Scene) -> None:
    scene.lay_out("test", np.random.default_rng(4))
    before = scene.arm.configuration
    desk = {i: scene.pose(i)[0].tolist() for i in scene.on_desk()}
    paths = scene.motor_programs()
    assert list(paths) == list(MOTIONS)
    assert np.array_equal(scene.arm.configuration, before) and scene.held is None
    assert {i: scene.pose(i)[0].tolist() for i in scene.on_desk()} == desk
    for motion, path in paths.items():  # from home back home, the joints (not the fingers)
        assert np.allclose(path[0][:-1], before[:-1]), motion
        assert np.allclose(path[-1][:-1], before[:-1], atol=1e-6), motion
    grip = {m: paths[m][-1][-1] for m in MOTIONS}  # holding after pick-up, open after clean-up
    assert grip["pick_up"] == grip["grasp"] == grip["shake"] < grip["clean_up"]
    again = scene.motor_programs()
    assert all(np.array_equal(np.asarray(paths[m]), np.asarray(again[m])) for m in MOTIONS)


def test_pick_up_turns_the_wrist_the_short_way(scene: Scene) -> None:
    """Two fingers grip a toy turned by half a turn the same: the wrist never turns further."""
    scene.lay_out("data1", np.random.default_rng(5))
    for object_id in scene.on_desk():
        with scene.arm.recording() as path:
            scene.pick_up(object_id)
        wrist = np.asarray(path)[:, 6]
        assert np.abs(wrist - wrist[0]).max() < np.pi / 2 + 0.5, object_id
        scene.clean_up()


def test_the_view_key_follows_the_desk_not_the_hand(scene: Scene) -> None:
    """A pick-up changes what the camera sees; grasp, shake and clean-up do not: the hand and
    the toy in it are out of view at home, so a render after them equals the one before."""
    scene.lay_out("data1", np.random.default_rng(6))
    laid_out = scene.view_key()
    taken = scene.on_desk()[0]
    scene.pick_up(taken)
    after_pick = scene.view_key()
    assert after_pick != laid_out
    seen = scene.render(segmentation=True)
    assert scene.body_id(taken) not in np.unique(seen.segmentation)
    for motion in ("grasp", "shake", "clean_up"):
        getattr(scene, motion)()
        assert scene.view_key() == after_pick, motion
        assert np.array_equal(scene.render().rgb, seen.rgb), motion


def test_rejitter_comes_close_to_a_fresh_render(scene: Scene, segmenter) -> None:
    """The last render seen from a new view: far closer to that view's render than the old
    frame is, with depth within a millimetre (median) and the same candidates."""
    scene.lay_out("data2", np.random.default_rng(7))
    rng = np.random.default_rng(8)
    camera = scene.camera
    old, new = camera.config.draw(rng), camera.config.draw(rng)
    before, fresh = camera.render_view(old), camera.render_view(new)
    moved = camera.rejitter(before, new)
    assert moved.view == new and moved.rgb.dtype == np.uint8
    error = np.abs(moved.rgb.astype(int) - fresh.rgb).mean()
    assert error < 0.5 * np.abs(before.rgb.astype(int) - fresh.rgb).mean()
    assert np.median(np.abs(moved.depth - fresh.depth)) < 0.001
    found = [scene.nearest_on_desk(c.centroid) for c in segmenter.segment(moved)]
    assert found == [scene.nearest_on_desk(c.centroid) for c in segmenter.segment(fresh)]


def test_ik_solutions_are_remembered_exactly(scene: Scene, monkeypatch) -> None:
    """Arm.solve remembers a solution by the pose and the joints it starts from: the same
    angles as solving afresh, without pybullet's IK the second time; other joints, a new solve."""
    arm = scene.arm
    start = arm.joints
    position, _ = arm.tool_pose()
    pose = Pose(tuple((position + np.array([0.047, -0.031, -0.052])).tolist()), 0.21)
    fresh = arm._solve(pose)
    assert np.array_equal(arm.joints, start)  # solving moves nothing
    calls = []
    real = p.calculateInverseKinematics
    monkeypatch.setattr(
        arm_module.p,
        "calculateInverseKinematics",
        lambda *args, **kwargs: calls.append(1) or real(*args, **kwargs),
    )
    first = arm.solve(pose)
    assert len(calls) == 3 and np.array_equal(first, fresh)  # three solves, each from the last
    first[0] += 1.0  # the caller's copy: the memory keeps its own
    assert np.array_equal(arm.solve(pose), fresh) and len(calls) == 3
    arm.set_joints(start + 0.01)
    try:
        arm.solve(pose)
        assert len(calls) == 6
    finally:
        arm.set_joints(start)
