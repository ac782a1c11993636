"""The robot's RGB-D head camera: pose, intrinsics, rendering and back-projection.

The camera renders with pybullet's CPU renderer (``ER_TINY_RENDERER``), so it works headless
and deterministically. :meth:`Camera.render` returns a :class:`Frame` with the colour image,
metric depth along the optical axis and, for tests only, the simulator's segmentation mask;
:meth:`Camera.back_project` turns a depth image into world-frame points (the "point cloud of the
RGB-D sensor installed on the head", paper §4.1).

Given a random generator, a render is jittered as a real head camera's are: the head's pose
wobbles by a centimetre or so (the robot still back-projects with its nominal pose, as a robot
does with its calibration), and the light's direction and brightness change from render to
render.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from cogarch.errors import InputError

__all__ = ["Camera", "CameraConfig", "Frame"]


@dataclass(frozen=True)
class CameraConfig:
    """Camera placement and optics (metres, degrees).

    The default looks over the robot's base at the desk, like Baxter's head camera. The light
    comes from ``light_azimuth`` / ``light_elevation``; a jittered render (:meth:`Camera.render`
    with a generator) moves the eye and the target by ``pose_jitter`` (standard deviation per
    axis), the light's azimuth by ``light_jitter`` and its elevation by half of it, and scales
    the ambient and diffuse light by ``exp(N(0, brightness_jitter²))``.
    """

    width: int = 320
    height: int = 240
    fov: float = 32.0  # vertical field of view
    eye: tuple[float, float, float] = (0.0, -0.6, 1.7)
    target: tuple[float, float, float] = (0.0, -0.05, 0.625)
    near: float = 0.1
    far: float = 3.0
    light_azimuth: float = -60.0
    light_elevation: float = 60.0
    pose_jitter: float = 0.008
    light_jitter: float = 30.0
    brightness_jitter: float = 0.1

    def __post_init__(self) -> None:
        if self.width < 32 or self.height < 32:
            raise InputError(f"camera image must be at least 32x32, got {self.width}x{self.height}")
        if not 0.0 < self.fov < 170.0:
            raise InputError(f"camera fov must be in (0, 170) degrees, got {self.fov}")
        if not 0.0 < self.near < self.far:
            raise InputError(f"need 0 < near < far, got near={self.near}, far={self.far}")
        if min(self.pose_jitter, self.light_jitter, self.brightness_jitter) < 0.0:
            raise InputError("pose_jitter, light_jitter and brightness_jitter must be >= 0")


@dataclass(frozen=True)
class Frame:
    """One camera image: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres along the
    optical axis (``far`` where nothing was hit), ``segmentation`` (H, W) int32 body ids or None.
    """

    rgb: np.ndarray
    depth: np.ndarray
    segmentation: np.ndarray | None = None


class Camera:
    """A pinhole RGB-D camera in one pybullet client."""

    def __init__(self, config: CameraConfig, client: int) -> None:
        self.config = config
        self.client = client
        c = config
        self._view = p.computeViewMatrix(c.eye, c.target, (0.0, 0.0, 1.0))
        self._proj = p.computeProjectionMatrixFOV(c.fov, c.width / c.height, c.near, c.far)
        view = np.asarray(self._view, dtype=np.float64).reshape(4, 4).T
        proj = np.asarray(self._proj, dtype=np.float64).reshape(4, 4).T
        self._world_to_clip = proj @ view
        self._clip_to_world = np.linalg.inv(self._world_to_clip)
        # Ray of every pixel centre, scaled to unit length along the optical axis, so that a
        # pixel at metric depth d sees the world point eye + d * ray.
        u = (np.arange(c.width) + 0.5) / c.width * 2.0 - 1.0
        v = 1.0 - (np.arange(c.height) + 0.5) / c.height * 2.0
        ndc_x, ndc_y = np.meshgrid(u, v)
        far = np.stack([ndc_x, ndc_y, np.ones_like(ndc_x), np.ones_like(ndc_x)], axis=-1)
        far = far @ self._clip_to_world.T
        eye = np.asarray(c.eye, dtype=np.float64)
        axis = np.asarray(c.target, dtype=np.float64) - eye
        axis /= np.linalg.norm(axis)
        rays = far[..., :3] / far[..., 3:4] - eye
        self._rays = (rays / (rays @ axis)[..., None]).astype(np.float32)
        self._eye = eye.astype(np.float32)

    def render(self, segmentation: bool = False, rng: np.random.Generator | None = None) -> Frame:
        """Render the scene; ``segmentation=True`` also returns the simulator's mask (tests).

        With ``rng``, the head's pose and the light are jittered (:class:`CameraConfig`); without
        it, the render is the nominal one.
        """
        c = self.config
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        view, azimuth, elevation, brightness = self._view, c.light_azimuth, c.light_elevation, 1.0
        if rng is not None:
            eye = np.asarray(c.eye) + rng.normal(0.0, c.pose_jitter, 3)
            target = np.asarray(c.target) + rng.normal(0.0, c.pose_jitter, 3)
            view = p.computeViewMatrix(eye.tolist(), target.tolist(), (0.0, 0.0, 1.0))
            azimuth += float(rng.normal(0.0, c.light_jitter))
            elevation = float(np.clip(elevation + rng.normal(0.0, c.light_jitter / 2), 20, 90))
            brightness = float(np.exp(rng.normal(0.0, c.brightness_jitter)))
        a, e = np.radians(azimuth), np.radians(elevation)
        light = (np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e))
        _, _, rgba, zbuf, seg = p.getCameraImage(
            c.width,
            c.height,
            view,
            self._proj,
            renderer=p.ER_TINY_RENDERER,
            flags=flags,
            shadow=0,
            lightDirection=light,
            lightAmbientCoeff=0.6 * brightness,
            lightDiffuseCoeff=0.35 * brightness,
            lightSpecularCoeff=0.05,
            physicsClientId=self.client,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(c.height, c.width, 4)[:, :, :3].copy()
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(c.height, c.width)
        depth = (c.far * c.near / (c.far - (c.far - c.near) * zbuf)).astype(np.float32)
        mask = np.asarray(seg, dtype=np.int32).reshape(c.height, c.width) if segmentation else None
        return Frame(rgb, depth, mask)

    def back_project(self, depth: np.ndarray) -> np.ndarray:
        """World-frame points (H, W, 3) float32 of every pixel of a metric ``depth`` image."""
        c = self.config
        if depth.shape != (c.height, c.width):
            raise InputError(f"depth must be {(c.height, c.width)}, got {depth.shape}")
        return self._eye + depth[..., None].astype(np.float32) * self._rays

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (n, 2) as (column, row) floats of world points (n, 3)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        homogeneous = np.concatenate([pts, np.ones((len(pts), 1))], axis=1)
        clip = np.einsum("ij,kj->ik", homogeneous, self._world_to_clip)
        ndc = clip[:, :2] / clip[:, 3:4]
        col = (ndc[:, 0] + 1.0) / 2.0 * self.config.width
        row = (1.0 - ndc[:, 1]) / 2.0 * self.config.height
        return np.stack([col, row], axis=1)
