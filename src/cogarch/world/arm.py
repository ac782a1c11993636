"""Kinematic robot arm: a KUKA iiwa with a two-finger gripper from pybullet_data.

The arm is driven kinematically: inverse kinematics (with joint limits, joint ranges and rest
poses for the null space) gives a joint configuration per Cartesian waypoint, and the joints are
set directly (``resetJointState``) along a few linearly interpolated configurations between
waypoints. No physics is simulated, so a whole motion costs milliseconds. A held object follows
the gripper: after every joint update its pose is the tool pose composed with the grasp offset
recorded when it was attached.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

__all__ = ["REST", "Arm", "Pose"]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

_SDF = "kuka_iiwa/kuka_with_gripper2.sdf"
_EE_LINK = 6  # lbr_iiwa_link_7, the flange the gripper is mounted on
_N_ARM = 7
_TOOL_OFFSET = 0.255  # flange -> point between the finger tips, along the flange z axis (m)
_LEFT_FINGER, _RIGHT_FINGER = 8, 11
_LEFT_TIP, _RIGHT_TIP = 10, 13
_FINGER_OPEN, _FINGER_HOLD, _FINGER_SQUEEZE = 0.30, 0.06, 0.0
_LOWER = (-2.96, -2.09, -2.96, -2.09, -2.96, -2.09, -3.05)
_UPPER = (2.96, 2.09, 2.96, 2.09, 2.96, 2.09, 3.05)
#: Rest configuration (elbow up, wrist over the desk in front): the IK null-space target.
REST = (0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0)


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
        self.set_joints(np.asarray(REST))
        self.set_gripper(_FINGER_OPEN)

    # -- state -------------------------------------------------------------------------------

    @property
    def joints(self) -> np.ndarray:
        """Current arm joint angles (7,)."""
        states = p.getJointStates(self.body, range(_N_ARM), physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def set_joints(self, q: np.ndarray) -> None:
        """Set the arm joints and carry the held bodies along."""
        for j in range(_N_ARM):
            p.resetJointState(self.body, j, float(q[j]), physicsClientId=self.client)
        self._carry()

    def set_gripper(self, angle: float) -> None:
        """Open (``0.3``) or close (``0``) the fingers kinematically."""
        c = self.client
        p.resetJointState(self.body, _LEFT_FINGER, -angle, physicsClientId=c)
        p.resetJointState(self.body, _RIGHT_FINGER, angle, physicsClientId=c)
        p.resetJointState(self.body, _LEFT_TIP, 0.0, physicsClientId=c)
        p.resetJointState(self.body, _RIGHT_TIP, 0.0, physicsClientId=c)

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
        """Joint angles (7,) putting the tool at ``pose``, from IK with limits and rest poses."""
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
            for j in range(_N_ARM):
                p.resetJointState(self.body, j, float(q[j]), physicsClientId=self.client)
        for j in range(_N_ARM):
            p.resetJointState(self.body, j, float(saved[j]), physicsClientId=self.client)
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
