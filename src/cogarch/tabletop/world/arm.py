"""Kinematic robot arm: a KUKA iiwa with a two-finger gripper from pybullet_data.

The arm is driven kinematically: inverse kinematics (with joint limits, joint ranges and rest
poses for the null space) gives a joint configuration per Cartesian waypoint, and the joints are
set directly (``resetJointState``) along a few linearly interpolated configurations between
waypoints. No physics is simulated, so a whole motion costs milliseconds. A held object follows
the gripper: after every joint update its pose is the tool pose composed with the grasp offset
recorded when it was attached.

What the robot senses of its own motion is the executed trajectory (:func:`execute`): the
commanded path (:meth:`Arm.recording`) timed at the arm's speeds and recorded by the joint
encoders at a fixed rate, with the execution noise of a real arm (:class:`Execution`).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import pybullet as p

from cogarch.errors import InputError

__all__ = ["CONFIGURATION_RANGE", "REST", "Arm", "Execution", "Pose", "execute"]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

_SDF = "kuka_iiwa/kuka_with_gripper2.sdf"
_EE_LINK = 6  # lbr_iiwa_link_7, the flange the gripper is mounted on
_N_ARM = 7
_ARM_JOINTS = list(range(_N_ARM))
_TOOL_OFFSET = 0.255  # flange -> point between the finger tips, along the flange z axis (m)
_LEFT_FINGER, _RIGHT_FINGER = 8, 11
_LEFT_TIP, _RIGHT_TIP = 10, 13
_FINGER_OPEN, _FINGER_HOLD, _FINGER_SQUEEZE = 0.30, 0.06, 0.0
_MAX_SOLUTIONS = 4096  # IK solutions remembered by Arm.solve
_LOWER = (-2.96, -2.09, -2.96, -2.09, -2.96, -2.09, -3.05)
_UPPER = (2.96, 2.09, 2.96, 2.09, 2.96, 2.09, 3.05)
#: Rest configuration (elbow up, wrist over the desk in front): the IK null-space target.
REST = (0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0)
#: Lowest and highest value of every entry of :attr:`Arm.configuration` (radians): the seven
#: joints' limits and the gripper's opening, closed to open.
CONFIGURATION_RANGE: tuple[tuple[float, ...], tuple[float, ...]] = (
    (*_LOWER, _FINGER_SQUEEZE),
    (*_UPPER, _FINGER_OPEN),
)


@dataclass(frozen=True)
class Execution:
    """How the arm executes a commanded path and how its joint encoders record it (rad, s).

    A segment between consecutive commanded configurations lasts as long as its slowest entry
    needs at the nominal speeds (``joint_speed`` for the arm joints, ``gripper_speed`` for the
    fingers); the configuration is recorded ``rate`` times a second while the arm moves. A step
    in which the arm does not move (a pick-up while holding does nothing) records nothing.

    Execution noise, drawn anew for every execution: each segment's duration is scaled by
    ``exp(N(0, speed_jitter²))``, and every entry deviates from the commanded path by a smooth
    tracking error, a stationary Gauss-Markov process (AR(1) at the recording rate) with
    correlation time ``correlation`` and standard deviation ``noise`` for the arm joints
    (scaled by ``gripper_speed / joint_speed`` for the fingers). ``noise = speed_jitter = 0``
    records the nominal trajectory.
    """

    rate: float = 20.0
    joint_speed: float = 1.0
    gripper_speed: float = 0.1
    noise: float = 0.02
    speed_jitter: float = 0.15
    correlation: float = 0.5

    def __post_init__(self) -> None:
        positive = ("rate", "joint_speed", "gripper_speed", "correlation")
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise InputError(f"Execution.{name} must be positive, got {getattr(self, name)}")
        for name in ("noise", "speed_jitter"):
            if not getattr(self, name) >= 0.0:
                raise InputError(f"Execution.{name} must be >= 0, got {getattr(self, name)}")

    @property
    def speeds(self) -> np.ndarray:
        """The nominal speed of every entry of :attr:`Arm.configuration` (8,)."""
        return np.array([self.joint_speed] * _N_ARM + [self.gripper_speed])


def execute(
    path: Sequence[np.ndarray] | np.ndarray,
    execution: Execution,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """The recorded trajectory (n, 8) of the commanded ``path`` (m, 8) of configurations:
    samples ``1 / execution.rate`` s apart, the first at the start and the last at the end;
    ``(0, 8)`` if the path does not move.

    ``rng`` draws the execution noise (:class:`Execution`); ``None`` records the nominal
    trajectory, the same on every call.
    """
    q = np.asarray(path, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != _N_ARM + 1 or len(q) < 1:
        raise InputError(f"a path is (m, {_N_ARM + 1}) configurations, got shape {q.shape}")
    speeds = execution.speeds
    durations = np.max(np.abs(np.diff(q, axis=0)) / speeds, axis=1)
    if not np.any(durations > 0.0):
        return np.zeros((0, q.shape[1]))
    noisy = rng is not None
    if noisy and execution.speed_jitter > 0.0:
        durations = durations * np.exp(rng.normal(0.0, execution.speed_jitter, len(durations)))
    moving = durations > 0.0  # repeated configurations take no time
    q, durations = q[np.append(True, moving)], durations[moving]
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    dt = 1.0 / execution.rate
    t = np.append(np.arange(0.0, knots[-1], dt), knots[-1])
    samples = np.column_stack([np.interp(t, knots, q[:, j]) for j in range(q.shape[1])])
    if noisy and execution.noise > 0.0:
        rho = float(np.exp(-dt / execution.correlation))
        scale = execution.noise * speeds / execution.joint_speed
        shocks = rng.normal(0.0, 1.0, samples.shape)
        error = np.empty_like(samples)
        error[0] = shocks[0]
        for i in range(1, len(samples)):
            error[i] = rho * error[i - 1] + np.sqrt(1.0 - rho**2) * shocks[i]
        low, high = (np.asarray(r) for r in CONFIGURATION_RANGE)
        samples = np.clip(samples + error * scale, low, high)
    return samples


@dataclass(frozen=True)
class Pose:
    """A tool pose: ``position`` of the point between the finger tips and gripper ``yaw`` about
    the vertical; the gripper always points down.
    """

    position: Vec3
    yaw: float = 0.0


class Arm:
    """KUKA iiwa + gripper with its base link frame at ``base`` (world, metres), turned by
    ``yaw`` about the vertical (0 = facing +x).
    """

    def __init__(self, client: int, base: Vec3, yaw: float = 0.0, scale: float = 1.0) -> None:
        self.client = client
        self.scale = scale
        (self.body,) = p.loadSDF(_SDF, globalScaling=scale, physicsClientId=client)
        # pybullet places a body by its base inertial frame; shift so the link frame is at base.
        inertial = p.getDynamicsInfo(self.body, -1, physicsClientId=client)[3]
        orn = p.getQuaternionFromEuler((0.0, 0.0, yaw))
        pos, _ = p.multiplyTransforms(base, orn, inertial, (0.0, 0.0, 0.0, 1.0))
        p.resetBasePositionAndOrientation(self.body, pos, orn, physicsClientId=client)
        self._movable = [
            j
            for j in range(p.getNumJoints(self.body, physicsClientId=client))
            if p.getJointInfo(self.body, j, physicsClientId=client)[2] != p.JOINT_FIXED
        ]
        self._held: tuple[int, Vec3, Quat] | None = None  # body, its pose relative to the tool
        self._gripper = _FINGER_OPEN
        self._path: list[np.ndarray] | None = None  # configurations set while recording
        self._solutions: dict[tuple, np.ndarray] = {}  # :meth:`solve`'s, by pose and joints
        self.set_joints(np.asarray(REST))
        self.set_gripper(_FINGER_OPEN)

    # -- state -------------------------------------------------------------------------------

    @property
    def joints(self) -> np.ndarray:
        """Current arm joint angles (7,)."""
        states = p.getJointStates(self.body, range(_N_ARM), physicsClientId=self.client)
        return np.array([s[0] for s in states])

    @property
    def configuration(self) -> np.ndarray:
        """The arm's joint angles and the gripper's opening angle (8,)."""
        return np.append(self.joints, self._gripper)

    def set_joints(self, q: np.ndarray) -> None:
        """Set the arm joints and carry the held bodies along."""
        self._reset_arm(q)
        self._carry()
        self._record()

    def _reset_arm(self, q: np.ndarray) -> None:
        """The seven arm joints at ``q``, at rest: one simulator call, five times cheaper than
        one per joint, for the same state."""
        p.resetJointStatesMultiDof(
            self.body,
            _ARM_JOINTS,
            [[float(q[j])] for j in _ARM_JOINTS],
            physicsClientId=self.client,
        )

    def set_gripper(self, angle: float) -> None:
        """Open (``0.3``) or close (``0``) the fingers kinematically."""
        c = self.client
        p.resetJointState(self.body, _LEFT_FINGER, -angle, physicsClientId=c)
        p.resetJointState(self.body, _RIGHT_FINGER, angle, physicsClientId=c)
        p.resetJointState(self.body, _LEFT_TIP, 0.0, physicsClientId=c)
        p.resetJointState(self.body, _RIGHT_TIP, 0.0, physicsClientId=c)
        self._gripper = float(angle)
        self._record()

    @contextmanager
    def recording(self) -> Iterator[list[np.ndarray]]:
        """Collect the commanded path: the configuration (:attr:`configuration`) at the start
        and after every joint or gripper command inside the block, in order."""
        if self._path is not None:
            raise RuntimeError("the arm is already recording")
        self._path = [self.configuration]
        try:
            yield self._path
        finally:
            self._path = None

    def _record(self) -> None:
        if self._path is not None:
            self._path.append(self.configuration)

    def tool_pose(self) -> tuple[np.ndarray, Quat]:
        """World position of the tool point (between the finger tips) and flange orientation."""
        state = p.getLinkState(
            self.body, _EE_LINK, computeForwardKinematics=True, physicsClientId=self.client
        )
        pos, orn = state[4], state[5]
        axis = np.asarray(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        return np.asarray(pos) + self.scale * _TOOL_OFFSET * axis, orn

    # -- holding -----------------------------------------------------------------------------

    def attach(self, body: int) -> None:
        """Hold ``body``: from now on it keeps its current pose relative to the tool."""
        if self._held is not None:
            raise ValueError(f"the gripper already holds body {self._held[0]}")
        tool, orn = self.tool_pose()
        inv_pos, inv_orn = p.invertTransform(tool.tolist(), orn)
        pos, rot = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        rel_pos, rel_orn = p.multiplyTransforms(inv_pos, inv_orn, pos, rot)
        self._held = (body, rel_pos, rel_orn)
        self.grip()

    def grip(self) -> None:
        """Close the fingers to the holding width (on a toy, or on nothing)."""
        self.set_gripper(_FINGER_HOLD)

    def release(self) -> None:
        """Let go of the held body and open the fingers."""
        self._held = None
        self.set_gripper(_FINGER_OPEN)

    def _carry(self) -> None:
        if self._held is None:
            return
        body, rel_pos, rel_orn = self._held
        tool, orn = self.tool_pose()
        pos, rot = p.multiplyTransforms(tool.tolist(), orn, rel_pos, rel_orn)
        p.resetBasePositionAndOrientation(body, pos, rot, physicsClientId=self.client)

    # -- motion ------------------------------------------------------------------------------

    def solve(self, pose: Pose) -> np.ndarray:
        """Joint angles (7,) putting the tool at ``pose``, from IK with limits and rest poses.

        pybullet's IK is a deterministic function of the target and of the joints it starts
        from, so a solution is remembered by the pose and every movable joint's angle (exact
        floats): a desk laid out again the same way (the instruction evaluation's trials) asks
        for the same motions from the same configuration, nine times in ten, and gets the same
        angles without three IK solves. The memory holds at most ``_MAX_SOLUTIONS`` entries
        (emptied when full)."""
        states = p.getJointStates(self.body, self._movable, physicsClientId=self.client)
        key = (tuple(pose.position), float(pose.yaw), tuple(s[0] for s in states))
        known = self._solutions.get(key)
        if known is not None:
            return known.copy()
        if len(self._solutions) >= _MAX_SOLUTIONS:
            self._solutions.clear()
        q = self._solve(pose)
        self._solutions[key] = q.copy()
        return q

    def _solve(self, pose: Pose) -> np.ndarray:
        """:meth:`solve` without the memory: three IK solves, each from the one before."""
        orn = p.getQuaternionFromEuler((0.0, -np.pi, pose.yaw))
        axis = np.asarray(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        flange = np.asarray(pose.position) - self.scale * _TOOL_OFFSET * axis
        n = len(self._movable)
        lower = list(_LOWER) + [-1.0] * (n - _N_ARM)
        upper = list(_UPPER) + [1.0] * (n - _N_ARM)
        rest = list(REST) + [0.0] * (n - _N_ARM)
        saved = self.joints
        q = saved
        for _ in range(3):  # re-linearize from the previous solution for accuracy
            sol = p.calculateInverseKinematics(
                self.body,
                _EE_LINK,
                flange.tolist(),
                orn,
                lowerLimits=lower,
                upperLimits=upper,
                jointRanges=[u - lo for u, lo in zip(upper, lower, strict=True)],
                restPoses=rest,
                maxNumIterations=60,
                residualThreshold=1e-4,
                physicsClientId=self.client,
            )
            q = np.clip(np.asarray(sol[:_N_ARM]), _LOWER, _UPPER)
            self._reset_arm(q)
        self._reset_arm(saved)
        return q

    def move(self, waypoints: Sequence[Pose | np.ndarray], steps: int = 3) -> float:
        """Go through ``waypoints`` (tool poses or joint vectors), ``steps`` interpolated
        configurations per segment; returns the largest tool position error at a pose waypoint.
        """
        error = 0.0
        for wp in waypoints:
            start = self.joints
            goal = self.solve(wp) if isinstance(wp, Pose) else np.asarray(wp, dtype=float)
            for s in range(1, steps + 1):
                self.set_joints(start + (goal - start) * (s / steps))
            if isinstance(wp, Pose):
                reached = self.tool_pose()[0]
                error = max(error, float(np.linalg.norm(reached - np.asarray(wp.position))))
        return error

    def squeeze(self, times: int = 2) -> None:
        """Close the fingers on the held object and relax them, ``times`` times (grasp)."""
        for _ in range(times):
            self.set_gripper(_FINGER_SQUEEZE)
            self.set_gripper(_FINGER_HOLD)
