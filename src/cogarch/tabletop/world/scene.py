"""The tabletop scene: desk, robot arm, clean-up box, the 24 toys and the head camera.

pybullet runs in DIRECT mode (no GUI, no physics stepping): every pose is set kinematically, so
the world is deterministic and cheap. A toy is a pybullet body only while it is on the desk, in
the hand or in the box; toys in storage are taken out of the simulation, because the CPU
renderer pays for every body it holds. A toy dropped into the box (beside the robot, out of the
camera's view) stays a body where the hand let go of it, since the next layout of its group
moves it back to the desk: moving a body is free, creating one costs a few renders.

Layout (:meth:`Scene.lay_out`): the toys of one group are put on the desk at random positions,
yaw angles and small tilts from the given generator, resting on the table, apart from each other
on the desk, inside the camera image, and overlapping in the image only partly: a toy may hide a
part of a neighbour that stands well behind it (so that perception can still tell them apart by
depth), never most of it. Motions (:meth:`Scene.pick_up`,
:meth:`Scene.grasp`, :meth:`Scene.shake`, :meth:`Scene.clean_up`) are the four hand-designed
trajectories of paper Fig. 6C, executed by :class:`~cogarch.tabletop.world.arm.Arm`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import cv2
import numpy as np
import pybullet as p
import pybullet_data

from cogarch.tabletop.world.arm import REST, Arm, Pose
from cogarch.tabletop.world.camera import Camera, CameraConfig, Frame
from cogarch.tabletop.world.objects import CATALOGUE, Part, Toy, group_toys, outline, support, toy

__all__ = ["TABLE_TOP", "WORKSPACE", "Scene"]

TABLE_TOP = 0.625  # height of the table surface (pybullet_data table/table.urdf)
#: Desk area where toys are laid out: (x_min, x_max, y_min, y_max), metres.
WORKSPACE = (-0.32, 0.32, -0.24, 0.16)
_ROBOT_BASE = (0.0, -0.82, TABLE_TOP)
_ROBOT_SCALE = 1.3  # KUKA iiwa scaled to a Baxter-like reach (about 1 m)
_BOX_CENTRE = (0.62, -0.78, 0.40)  # clean-up box beside the robot, below the desk, out of view
_BOX_SCALE = 0.55
# Hand beside the robot, gripper down, outside the camera's view (tool near (0.6, -0.8, 1.05)).
_HOME = np.array([-1.44, 0.19, -0.12, -1.66, 0.02, 1.29, 0.01])
# Arm over the desk: the via point of every desk motion, so IK always starts from the same side.
_READY = np.asarray(REST)
_LIFT = 0.15  # approach and lift height above the grasp point (m)
_SHOW = (0.25, -0.5, TABLE_TOP + 0.4)  # where grasp and shake hold the toy, in front of the robot
_GAP = 0.02  # minimum clearance between the footprints of toys on the desk (m)
_DEPTH_GAP = 0.07  # ... of toys that overlap in the image: one stands well behind the other
_PIXEL_GAP = 2  # minimum pixels between the silhouettes of toys that do not overlap
_TILT = math.radians(2.5)  # standard deviation of a toy's roll and pitch on the desk
_MAX_TILT = math.radians(5.0)
_MAX_OVERLAP = 0.25  # largest share of a toy's image silhouette that a neighbour may cover
_IMAGE_MARGIN = 8  # minimum pixels between a toy's silhouette and the image border
_MM = 1000.0  # footprints are compared in millimetres
_LAYOUTS_KEPT = 256  # layouts remembered by lay_out, the oldest forgotten first
_Pose = tuple[tuple[float, ...], tuple[float, ...]]  # position, orientation quaternion


@dataclass
class _Body:
    """Bookkeeping for one toy: its visual shapes (made once) and its body while it has one."""

    toy: Toy
    shapes: tuple[int, ...]
    body: int | None = None
    place: str = "storage"  # storage | desk | hand | box


class Scene:
    """The simulated experiment room (paper §4.1, Fig. 6; docs/world.md).

    Args:
        camera: head camera configuration.
    """

    def __init__(self, camera: CameraConfig | None = None) -> None:
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        self.table = p.loadURDF("table/table.urdf", useFixedBase=True, physicsClientId=c)
        self._pedestal = self._pedestal_body()
        self.box = p.loadURDF(
            "tray/traybox.urdf",
            _BOX_CENTRE,
            useFixedBase=True,
            globalScaling=_BOX_SCALE,
            physicsClientId=c,
        )
        self.arm = Arm(c, _ROBOT_BASE, yaw=math.pi / 2, scale=_ROBOT_SCALE)
        self.arm.set_joints(_HOME)
        self.camera = Camera(camera or CameraConfig(), c)
        self._textures: dict[str, int] = {}
        self._bodies = {
            t.id: _Body(t, tuple(self._visual(part) for part in t.parts)) for t in CATALOGUE
        }
        self.held: str | None = None
        self._in_box = 0
        #: Layouts drawn (:meth:`lay_out`): (group, tries, generator state) -> (poses, state after).
        self._layouts: dict[tuple[str, int, str], tuple[list[_Pose], dict[str, Any]]] = {}

    # -- construction ------------------------------------------------------------------------

    def _pedestal_body(self) -> int:
        c = self.client
        half = (0.14, 0.14, TABLE_TOP / 2)
        vis = p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=(0.25, 0.25, 0.28, 1.0), physicsClientId=c
        )
        pos = (_ROBOT_BASE[0], _ROBOT_BASE[1], TABLE_TOP / 2)
        return p.createMultiBody(0.0, -1, vis, pos, physicsClientId=c)

    def _visual(self, part: Part) -> int:
        frame = {
            "rgbaColor": part.rgba,
            "visualFramePosition": part.position,
            "visualFrameOrientation": p.getQuaternionFromEuler(part.euler),
            "physicsClientId": self.client,
        }
        if part.kind == "mesh":
            return p.createVisualShape(
                p.GEOM_MESH, fileName=part.mesh, meshScale=part.scale, **frame
            )
        if part.kind == "sphere":
            return p.createVisualShape(p.GEOM_SPHERE, radius=part.radius, **frame)
        if part.kind in ("cylinder", "capsule"):
            kind = p.GEOM_CYLINDER if part.kind == "cylinder" else p.GEOM_CAPSULE
            return p.createVisualShape(kind, radius=part.radius, length=part.length, **frame)
        return p.createVisualShape(p.GEOM_BOX, halfExtents=part.half_extents, **frame)

    def _spawn(
        self, object_id: str, position: Sequence[float], orientation: Sequence[float]
    ) -> None:
        """Put the toy at a pose, creating its body (the first part is the base, the rest fixed
        links) unless it has one."""
        c = self.client
        b = self._bodies[object_id]
        if b.body is not None:
            p.resetBasePositionAndOrientation(b.body, position, orientation, physicsClientId=c)
            return
        n = len(b.shapes) - 1
        identity = (0.0, 0.0, 0.0, 1.0)
        b.body = p.createMultiBody(
            0.0,
            -1,
            b.shapes[0],
            position,
            orientation,
            linkMasses=[0.0] * n,
            linkCollisionShapeIndices=[-1] * n,
            linkVisualShapeIndices=b.shapes[1:],
            linkPositions=[(0.0, 0.0, 0.0)] * n,
            linkOrientations=[identity] * n,
            linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n,
            linkInertialFrameOrientations=[identity] * n,
            linkParentIndices=[0] * n,
            linkJointTypes=[p.JOINT_FIXED] * n,
            linkJointAxis=[(0.0, 0.0, 1.0)] * n,
            physicsClientId=c,
        )
        for link, part in enumerate(b.toy.parts, start=-1):
            if part.texture is not None:
                if part.texture not in self._textures:
                    self._textures[part.texture] = p.loadTexture(part.texture, physicsClientId=c)
                texture = self._textures[part.texture]
                p.changeVisualShape(b.body, link, textureUniqueId=texture, physicsClientId=c)

    def _despawn(self, object_id: str, place: str) -> None:
        """Take the toy's body out of the simulation; it is now in ``place``."""
        b = self._bodies[object_id]
        if b.body is not None:
            p.removeBody(b.body, physicsClientId=self.client)
            b.body = None
        b.place = place

    def close(self) -> None:
        """Disconnect the simulator (idempotent)."""
        if self.client >= 0 and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = -1

    # -- state -------------------------------------------------------------------------------

    def body_id(self, object_id: str) -> int:
        """pybullet body id of toy ``object_id`` (for tests against the segmentation mask)."""
        b = self._bodies[toy(object_id).id]
        if b.body is None:
            raise ValueError(f"{object_id!r} is not in the simulation (it is in the {b.place})")
        return b.body

    def place(self, object_id: str) -> str:
        """Where the toy is: ``"storage"``, ``"desk"``, ``"hand"`` or ``"box"``."""
        return self._bodies[toy(object_id).id].place

    def on_desk(self) -> tuple[str, ...]:
        """Ids of the toys on the desk, in catalogue order."""
        return tuple(i for i, b in self._bodies.items() if b.place == "desk")

    def pose(self, object_id: str) -> tuple[np.ndarray, tuple[float, ...]]:
        """World position of the toy's frame (its footprint centre on the desk) and its
        orientation quaternion.
        """
        pos, orn = p.getBasePositionAndOrientation(
            self.body_id(object_id), physicsClientId=self.client
        )
        return np.asarray(pos), tuple(orn)

    def view_key(self) -> tuple[object, ...]:
        """What the head camera can see, to tell whether a render would change: every toy on
        the desk (id, position, orientation) and the arm's joints. The table, the pedestal and
        the box never move; the hand and what it holds are out of view at home, where every
        motion ends, and so are the toys in the box (``tests/test_world_scene.py``). Which
        pybullet body shows a toy does not matter: the renders are the same."""
        desk = tuple(
            (
                i,
                self._bodies[i].body,
                *p.getBasePositionAndOrientation(self.body_id(i), physicsClientId=self.client),
            )
            for i in self.on_desk()
        )
        return desk, tuple(np.round(self.arm.joints, 9).tolist())

    def nearest_on_desk(self, point: np.ndarray) -> str:
        """The toy on the desk whose footprint centre is nearest to ``point`` (x, y)."""
        desk = self.on_desk()
        if not desk:
            raise ValueError("the desk is empty")
        xy = np.asarray(point, dtype=float)[:2]
        dist = [float(np.linalg.norm(self.pose(i)[0][:2] - xy)) for i in desk]
        return desk[int(np.argmin(dist))]

    # -- layout ------------------------------------------------------------------------------

    def lay_out(self, group: str, rng: np.random.Generator, max_tries: int = 500) -> None:
        """Put the eight toys of ``group`` on the desk at random poses (see the module docstring).

        Every other toy goes back to storage (the partner empties the box); the hand must be
        empty. Positions, yaws and tilts come from ``rng`` only: the same generator state gives
        the same layout. A layout drawn before from the same generator state is not drawn again
        (the generator is left in the state the drawing left it in).
        """
        if self.held is not None:
            raise ValueError(f"cannot lay out the desk while holding {self.held!r}")
        toys = group_toys(group)
        key = (group, max_tries, repr(rng.bit_generator.state))
        if key in self._layouts:
            poses, after = self._layouts[key]
            rng.bit_generator.state = after
        else:
            for poses in (self._sample_layout(toys, rng) for _ in range(max_tries)):
                if poses is not None:
                    break
            else:
                raise RuntimeError(f"could not lay out group {group!r} in {max_tries} tries")
            if len(self._layouts) >= _LAYOUTS_KEPT:
                del self._layouts[next(iter(self._layouts))]
            self._layouts[key] = (poses, rng.bit_generator.state)
        in_group = {t.id for t in toys}
        for object_id in self._bodies:
            if object_id not in in_group:
                self._despawn(object_id, "storage")
        self._in_box = 0
        for t, (position, orientation) in zip(toys, poses, strict=True):
            self._spawn(t.id, position, orientation)
            self._bodies[t.id].place = "desk"

    def _sample_layout(
        self, toys: tuple[Toy, ...], rng: np.random.Generator, tries_per_toy: int = 60
    ) -> list[_Pose] | None:
        """Poses (position, quaternion) for ``toys``, or None if stuck: footprints at least
        :data:`_GAP` apart, silhouettes inside the image, and neighbours either apart in the
        image or, with footprints at least :data:`_DEPTH_GAP` apart, overlapping by at most
        :data:`_MAX_OVERLAP` of the smaller silhouette. The largest toys are placed first."""
        poses: dict[int, _Pose] = {}
        placed: list[_Placement] = []
        for i in sorted(range(len(toys)), key=lambda i: -toys[i].radius):
            t = toys[i]
            for _ in range(tries_per_toy):
                r = t.radius
                x = float(rng.uniform(WORKSPACE[0] + r, WORKSPACE[1] - r))
                y = float(rng.uniform(WORKSPACE[2] + r, WORKSPACE[3] - r))
                yaw = float(rng.uniform(-math.pi, math.pi))
                roll, pitch = (
                    float(a) for a in np.clip(rng.normal(0, _TILT, 2), -_MAX_TILT, _MAX_TILT)
                )
                turn = _rotation_matrix(roll, pitch, yaw)
                turned = outline(t.id) @ turn.T
                # First with the outline's lowest point on the table (it over-covers round
                # parts a little), then with the toy's own lowest point (its support, the
                # dearer one, found only for a pose that passed the first check).
                low = -float(turned[:, 2].min())
                if not self._fits(self._placement(turned, (x, y, TABLE_TOP + low)), placed):
                    continue
                position = (x, y, TABLE_TOP + support(t.id, -turn[2]))
                resting = self._placement(turned, position)
                if self._fits(resting, placed):
                    poses[i] = (position, p.getQuaternionFromEuler((roll, pitch, yaw)))
                    placed.append(resting)
                    break
            else:
                return None
        return [poses[i] for i in range(len(toys))]

    def _placement(self, turned: np.ndarray, position: tuple[float, float, float]) -> _Placement:
        """The hulls of a turned toy's outline at ``position``."""
        world = turned + position
        return _Placement(_hull(world[:, :2] * _MM, 0.0), _hull(self.camera.project(world), 0.0))

    def _fits(self, candidate: _Placement, placed: list[_Placement]) -> bool:
        return self._inside_image(candidate.silhouette) and all(
            candidate.apart(other) for other in placed
        )

    def _inside_image(self, hull: np.ndarray) -> bool:
        m, c = _IMAGE_MARGIN, self.camera.config
        lo, hi = hull.min(axis=0), hull.max(axis=0)
        return bool(lo[0] >= m and lo[1] >= m and hi[0] <= c.width - m and hi[1] <= c.height - m)

    @contextmanager
    def alone(self, object_id: str, yaw: float = 0.0) -> Iterator[None]:
        """Temporarily show only ``object_id`` on the desk, at the workspace centre.

        The toys on the desk are taken away meanwhile and put back at their poses afterwards.
        """
        t = toy(object_id)
        own_place = self._bodies[t.id].place
        if own_place == "hand":
            raise ValueError(f"{object_id!r} is in the hand; release it before showing it alone")
        saved = {i: self.pose(i) for i in self.on_desk()}
        for i in saved:
            self._despawn(i, "storage")
        cx, cy = (WORKSPACE[0] + WORKSPACE[1]) / 2, (WORKSPACE[2] + WORKSPACE[3]) / 2
        self._spawn(t.id, (cx, cy, TABLE_TOP), p.getQuaternionFromEuler((0.0, 0.0, yaw)))
        self._bodies[t.id].place = "desk"
        try:
            yield
        finally:
            self._despawn(t.id, own_place)
            for i, (pos, orn) in saved.items():
                self._spawn(i, pos, orn)
                self._bodies[i].place = "desk"

    # -- sensing -----------------------------------------------------------------------------

    def render(self, segmentation: bool = False, rng: np.random.Generator | None = None) -> Frame:
        """Render the head camera (``segmentation`` for tests only; ``rng`` jitters the head's
        pose and the light, :meth:`~cogarch.tabletop.world.camera.Camera.render`)."""
        return self.camera.render(segmentation, rng)

    # -- motions (paper Fig. 6C) -------------------------------------------------------------

    def pick_up(self, object_id: str) -> float:
        """Reach the toy from above, close the gripper on it and lift it to the home pose.

        The fingers close across the toy's x axis, a little below its top (around the middle of
        balls and maracas). Returns the tool's position error at the grasp (metres).
        """
        if self.held is not None:
            raise ValueError(f"already holding {self.held!r}; pick-up while holding does nothing")
        b = self._bodies[toy(object_id).id]
        if b.place != "desk":
            raise ValueError(f"{object_id!r} is not on the desk (it is in the {b.place})")
        pos, orn = self.pose(object_id)
        yaw = _wrap(p.getEulerFromQuaternion(orn)[2] + math.pi / 2)
        t = b.toy
        middle = t.category in ("ball", "maraca")
        below_top = 0.5 * t.height if middle else min(0.2 * t.height, 0.04)
        point = (pos[0], pos[1], TABLE_TOP + t.height - below_top)
        # The two fingers are symmetric: of the two grasps across the toy, take the one for
        # which the wrist turns least from the ready pose.
        grasp = min(
            (Pose(point, _wrap(yaw + turn)) for turn in (0.0, math.pi)),
            key=lambda g: abs(self.arm.solve(g)[-1] - _READY[-1]),
        )
        error = self._reach_and_lift(grasp, self.body_id(object_id))
        b.place, self.held = "hand", object_id
        return error

    def grasp(self, times: int = 2) -> None:
        """Squeeze the held toy: hold it up in front of the robot, close and relax the fingers."""
        self._require_held("grasp")
        self._squeeze(times)

    def shake(self, times: int = 3) -> None:
        """Shake the held toy: swing it up and down while twisting the wrist, ``times`` times."""
        self._require_held("shake")
        self._swing(times)

    def clean_up(self) -> str:
        """Carry the held toy to the box, let go of it there and return home; returns its id."""
        object_id = self._require_held("clean_up")
        self._drop(self._in_box % 4, self._bodies[object_id].toy.height)
        self._bodies[object_id].place = "box"  # the body stays where the hand let go of it
        self.held = None
        self._in_box += 1
        return object_id

    def motor_programs(self) -> dict[str, list[np.ndarray]]:
        """The commanded path (:meth:`Arm.recording`) of each motion, as designed: a pick-up
        of a 10 cm toy at the desk centre, grasp, shake, and a clean-up into the box's first
        slot, from home with nothing in the hand. Only the arm moves, and it is put back.
        """
        if self.held is not None:
            raise ValueError(f"cannot run the motor programs while holding {self.held!r}")
        start = self.arm.configuration
        cx, cy = (WORKSPACE[0] + WORKSPACE[1]) / 2, (WORKSPACE[2] + WORKSPACE[3]) / 2
        height = 0.10
        programs = {
            "pick_up": lambda: self._reach_and_lift(
                Pose((cx, cy, TABLE_TOP + 0.8 * height), math.pi / 2), None
            ),
            "grasp": self._squeeze,
            "shake": self._swing,
            "clean_up": lambda: self._drop(0, height),
        }
        paths = {}
        for motion, program in programs.items():
            with self.arm.recording() as path:
                program()
            paths[motion] = path
        self.arm.set_joints(start[:-1])
        self.arm.set_gripper(float(start[-1]))
        return paths

    def _reach_and_lift(self, grasp: Pose, body: int | None) -> float:
        """Pick-up's trajectory: via the ready pose to above ``grasp``, down, close the fingers
        (on ``body``), lift and go home; returns the tool's position error at the grasp."""
        above = Pose((grasp.position[0], grasp.position[1], grasp.position[2] + _LIFT), grasp.yaw)
        self.arm.move([_READY, above])
        error = self.arm.move([grasp], steps=2)
        if body is None:
            self.arm.grip()
        else:
            self.arm.attach(body)
        self.arm.move([above, _READY, _HOME])
        return error

    def _squeeze(self, times: int = 2) -> None:
        """Grasp's trajectory: up in front of the robot, close and relax the fingers, home."""
        self.arm.move([Pose(_SHOW)], steps=2)
        self.arm.squeeze(times)
        self.arm.move([_HOME], steps=2)

    def _swing(self, times: int = 3) -> None:
        """Shake's trajectory: up in front of the robot, up and down twisting the wrist, home."""
        x, y, z = _SHOW
        self.arm.move([Pose(_SHOW)], steps=2)
        for _ in range(times):
            self.arm.move([Pose((x, y, z + 0.08), 0.6), Pose((x, y, z - 0.04), -0.6)], steps=1)
        self.arm.move([_HOME], steps=2)

    def _drop(self, slot: int, height: float) -> None:
        """Clean-up's trajectory: over the box's ``slot`` (0-3), down to drop a toy ``height``
        tall, open the fingers, back up and home."""
        bx, by, bz = _BOX_CENTRE
        x, y = bx + 0.07 * (slot % 2 - 0.5), by + 0.07 * (slot // 2 - 0.5)
        drop = Pose((x, y, bz + height + 0.05))
        over = Pose((x, y, drop.position[2] + _LIFT))
        self.arm.move([over, drop], steps=2)
        self.arm.release()
        self.arm.move([over, _HOME], steps=2)

    def _require_held(self, motion: str) -> str:
        if self.held is None:
            raise ValueError(f"{motion} needs a held object; the hand is empty")
        return self.held


def _rotation_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix (3, 3) of roll/pitch/yaw angles (pybullet's convention)."""
    quaternion = p.getQuaternionFromEuler((roll, pitch, yaw))
    return np.asarray(p.getMatrixFromQuaternion(quaternion)).reshape(3, 3)


def _hull(points: np.ndarray, grow: float) -> np.ndarray:
    """Convex polygon (k, 2) float32 around 2-D ``points``, grown outwards by at least ``grow``
    (the hull of a circumscribed octagon of radius ``grow`` around every point)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if grow > 0.0:
        a = np.radians(np.arange(0, 360, 45))
        ring = np.column_stack([np.cos(a), np.sin(a)]) * grow / math.cos(math.pi / 8)
        pts = (pts[:, None, :] + ring[None]).reshape(-1, 2)
    return cv2.convexHull(pts.astype(np.float32)).reshape(-1, 2)


@dataclass
class _Placement:
    """A toy's footprint on the desk (millimetres: OpenCV's polygon routines want large units)
    and its silhouette in the image (pixels), convex hulls of its outline, and grown copies."""

    footprint: np.ndarray
    silhouette: np.ndarray

    # The grown copies are made when first needed: most poses tried leave the image or meet
    # a neighbour's spacing first.
    @cached_property
    def spaced(self) -> np.ndarray:
        return _hull(self.footprint, _GAP * _MM / 2)

    @cached_property
    def deep(self) -> np.ndarray:
        return _hull(self.footprint, _DEPTH_GAP * _MM / 2)

    @cached_property
    def margin(self) -> np.ndarray:
        return _hull(self.silhouette, _PIXEL_GAP / 2)

    @cached_property
    def area(self) -> float:
        return float(cv2.contourArea(self.silhouette))

    def apart(self, other: _Placement) -> bool:
        """Whether two toys may stand so (see :meth:`Scene._sample_layout`)."""
        if _overlap(self.spaced, other.spaced) > 0.0:
            return False
        if _overlap(self.margin, other.margin) <= 0.0:
            return True
        if _overlap(self.deep, other.deep) > 0.0:
            return False
        overlap = _overlap(self.silhouette, other.silhouette)
        return overlap <= _MAX_OVERLAP * min(self.area, other.area)


def _overlap(a: np.ndarray, b: np.ndarray) -> float:
    """Area of the intersection of two convex polygons (0 when their boxes are apart)."""
    if np.any(a.min(axis=0) > b.max(axis=0)) or np.any(b.min(axis=0) > a.max(axis=0)):
        return 0.0
    return float(cv2.intersectConvexConvex(a, b)[0])


def _wrap(angle: float) -> float:
    """Angle in [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi
