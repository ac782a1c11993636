"""The robot's RGB-D head camera: pose, intrinsics, rendering and back-projection.

The camera renders with pybullet's CPU renderer (``ER_TINY_RENDERER``), so it works headless
and deterministically. :meth:`Camera.render` returns a :class:`Frame` with the colour image,
metric depth along the optical axis and, for tests only, the simulator's segmentation mask;
:meth:`Camera.back_project` turns a depth image into world-frame points (the "point cloud of the
RGB-D sensor installed on the head", paper §4.1).

Given a random generator, a render is jittered as a real head camera's are: the head's pose
wobbles by a centimetre or so (the robot still back-projects with its nominal pose, as a robot
does with its calibration), and the light's direction and brightness change from render to
render. A :class:`View` holds one such draw. :meth:`Camera.rejitter` shows a rendered frame
from another view without rendering again: each pixel is moved to where its 3-D point falls
in the new view and its shading is recomputed for the new light (Lambertian, with normals
from the depth); docs/world.md says how close that comes to a fresh render.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import pybullet as p

from cogarch.errors import InputError

__all__ = ["Camera", "CameraConfig", "Frame", "View"]

# The renderer's light coefficients (ambient, diffuse, specular) at brightness 1.
_AMBIENT, _DIFFUSE, _SPECULAR = 0.6, 0.35, 0.05
_UP = (0.0, 0.0, 1.0)
_EDGE = 0.01  # depth step (m) between neighbouring pixels taken as an edge between surfaces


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

    @property
    def nominal(self) -> View:
        """The head's calibrated pose and the light's nominal direction, at brightness 1."""
        return View(self.eye, self.target, self.light_azimuth, self.light_elevation, 1.0)

    def draw(self, rng: np.random.Generator) -> View:
        """A jittered view (the class docstring): eye, target, azimuth, elevation, brightness,
        drawn from ``rng`` in that order."""
        eye = np.asarray(self.eye) + rng.normal(0.0, self.pose_jitter, 3)
        target = np.asarray(self.target) + rng.normal(0.0, self.pose_jitter, 3)
        azimuth = self.light_azimuth + float(rng.normal(0.0, self.light_jitter))
        elevation = self.light_elevation + rng.normal(0.0, self.light_jitter / 2)
        brightness = float(np.exp(rng.normal(0.0, self.brightness_jitter)))
        return View(
            tuple(float(v) for v in eye),
            tuple(float(v) for v in target),
            azimuth,
            float(np.clip(elevation, 20, 90)),
            brightness,
        )


@dataclass(frozen=True)
class View:
    """Where the head camera was and how the light fell for one image (metres, degrees)."""

    eye: tuple[float, ...]
    target: tuple[float, ...]
    azimuth: float
    elevation: float
    brightness: float

    @property
    def light(self) -> np.ndarray:
        """Unit vector (3,) towards the light."""
        a, e = np.radians(self.azimuth), np.radians(self.elevation)
        return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


@dataclass(frozen=True)
class Frame:
    """One camera image: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres along the
    optical axis (``far`` where nothing was hit), ``segmentation`` (H, W) int32 body ids or None,
    and the ``view`` it was taken from.
    """

    rgb: np.ndarray
    depth: np.ndarray
    segmentation: np.ndarray | None = None
    view: View | None = None


class Camera:
    """A pinhole RGB-D camera in one pybullet client."""

    def __init__(self, config: CameraConfig, client: int) -> None:
        self.config = config
        self.client = client
        c = config
        self._proj = p.computeProjectionMatrixFOV(c.fov, c.width / c.height, c.near, c.far)
        self._world_to_clip = self._clip_matrix(c.nominal)
        u = (np.arange(c.width) + 0.5) / c.width * 2.0 - 1.0
        v = 1.0 - (np.arange(c.height) + 0.5) / c.height * 2.0
        ndc_x, ndc_y = np.meshgrid(u, v)
        ones = np.ones_like(ndc_x)
        self._far_ndc = np.stack([ndc_x, ndc_y, ones, ones], -1).astype(np.float32)
        self._rays = self._pixel_rays(c.nominal)
        self._eye = np.asarray(c.eye, dtype=np.float32)
        self._grid = np.meshgrid(
            np.arange(c.width, dtype=np.float32), np.arange(c.height, dtype=np.float32)
        )
        self._surfaces: tuple[Frame, tuple[np.ndarray, np.ndarray]] | None = None

    def _clip_matrix(self, view: View) -> np.ndarray:
        """World-to-clip matrix (4, 4) of the camera at ``view``'s pose."""
        matrix = p.computeViewMatrix(view.eye, view.target, _UP)
        world_to_eye = np.asarray(matrix, dtype=np.float64).reshape(4, 4).T
        return np.asarray(self._proj, dtype=np.float64).reshape(4, 4).T @ world_to_eye

    def _pixel_rays(self, view: View) -> np.ndarray:
        """Ray (H, W, 3) float32 of every pixel centre at ``view``'s pose, scaled to unit length
        along the optical axis: a pixel at metric depth d sees the world point eye + d * ray."""
        far = cv2.transform(self._far_ndc, np.linalg.inv(self._clip_matrix(view)))
        rays = far[..., :3] / far[..., 3:4] - np.asarray(view.eye, dtype=np.float64)
        return (rays / cv2.transform(rays, _axis(view)[None])[..., None]).astype(np.float32)

    def render(self, segmentation: bool = False, rng: np.random.Generator | None = None) -> Frame:
        """Render the scene; ``segmentation=True`` also returns the simulator's mask (tests).

        With ``rng``, the head's pose and the light are jittered (:meth:`CameraConfig.draw`);
        without it, the render is the nominal one.
        """
        view = self.config.nominal if rng is None else self.config.draw(rng)
        return self.render_view(view, segmentation)

    def render_view(self, view: View, segmentation: bool = False) -> Frame:
        """Render the scene from ``view`` (pybullet's CPU renderer, no shadows)."""
        c = self.config
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        matrix = p.computeViewMatrix(view.eye, view.target, _UP)
        _, _, rgba, zbuf, seg = p.getCameraImage(
            c.width,
            c.height,
            matrix,
            self._proj,
            renderer=p.ER_TINY_RENDERER,
            flags=flags,
            shadow=0,
            lightDirection=tuple(view.light),
            lightAmbientCoeff=_AMBIENT * view.brightness,
            lightDiffuseCoeff=_DIFFUSE * view.brightness,
            lightSpecularCoeff=_SPECULAR,
            physicsClientId=self.client,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(c.height, c.width, 4)[:, :, :3].copy()
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(c.height, c.width)
        depth = (c.far * c.near / (c.far - (c.far - c.near) * zbuf)).astype(np.float32)
        mask = np.asarray(seg, dtype=np.int32).reshape(c.height, c.width) if segmentation else None
        return Frame(rgb, depth, mask, view)

    def rejitter(self, frame: Frame, view: View) -> Frame:
        """``frame`` as the camera would see it from ``view``, without rendering again.

        Every pixel's 3-D point (from ``frame``'s depth and its own view) is projected into
        ``view``; the new image takes, at each pixel, the nearest source pixel whose point
        lands there (the inverse of that motion, refined once), so the image keeps a render's
        hard edges. The shading is redone for the new light: the renderer's Lambertian
        ``colour = albedo * brightness * (ambient + diffuse * max(0, n . l))`` with the
        normals ``n`` of the depth's surface, so each pixel is scaled by the ratio of its new
        shading to its old. A frame without a view (the nominal render) is taken as nominal.
        """
        c = self.config
        old = c.nominal if frame.view is None else frame.view
        points, normals = self._surface(frame, old)
        clip = cv2.transform(points, self._clip_matrix(view))
        col = (clip[..., 0] / clip[..., 3] + 1.0) / 2.0 * c.width - 0.5
        row = (1.0 - clip[..., 1] / clip[..., 3]) / 2.0 * c.height - 0.5
        grid_col, grid_row = self._grid
        flow_col, flow_row = col - grid_col, row - grid_row
        # Pixel u of the new image shows the source pixel s with s + flow(s) = u: start from
        # s = u - flow(u) and correct the flow once at that estimate.
        map_col, map_row = grid_col - flow_col, grid_row - flow_row
        linear = dict(interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        map_col, map_row = (
            grid_col - cv2.remap(flow_col, map_col, map_row, **linear),
            grid_row - cv2.remap(flow_row, map_col, map_row, **linear),
        )
        nearest = dict(interpolation=cv2.INTER_NEAREST, borderMode=cv2.BORDER_REPLICATE)
        shading = _shading(normals, view) / _shading(normals, old)
        lit = cv2.multiply(frame.rgb, cv2.merge([shading] * 3), dtype=cv2.CV_8U)
        rgb = cv2.remap(lit, map_col, map_row, **nearest)
        moved = cv2.remap(points, map_col, map_row, **nearest)
        depth = cv2.transform(moved - np.asarray(view.eye, np.float32), _axis(view)[None])
        return Frame(rgb, depth.astype(np.float32), None, view)

    def _surface(self, frame: Frame, view: View) -> tuple[np.ndarray, np.ndarray]:
        """World points (H, W, 3) of ``frame``'s pixels seen from ``view`` and the unit normals
        (H, W, 3) of their surface, turned towards the camera; the last frame's are kept, as a
        desk that did not change is seen again and again from new views."""
        if self._surfaces is not None and self._surfaces[0] is frame:
            return self._surfaces[1]
        points = np.asarray(view.eye, np.float32) + frame.depth[..., None] * self._pixel_rays(view)
        normals = np.cross(np.gradient(points, axis=1), np.gradient(points, axis=0))
        normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-12)
        towards = np.einsum("ijk,ijk->ij", normals, np.asarray(view.eye, np.float32) - points)
        normals *= np.where(towards < 0.0, -1.0, 1.0).astype(np.float32)[..., None]
        # Across a depth edge the differences join two surfaces: no normal there (zero, so
        # only the ambient and the brightness change).
        step = np.maximum(
            np.abs(np.gradient(frame.depth, axis=0)), np.abs(np.gradient(frame.depth, axis=1))
        )
        normals[step > _EDGE] = 0.0
        self._surfaces = (frame, (points, normals))
        return points, normals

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


def _axis(view: View) -> np.ndarray:
    """Unit optical axis (3,) of the camera at ``view``."""
    axis = np.asarray(view.target, dtype=np.float64) - np.asarray(view.eye, dtype=np.float64)
    return axis / np.linalg.norm(axis)


def _shading(normals: np.ndarray, view: View) -> np.ndarray:
    """The renderer's light factor (H, W) of surfaces with unit ``normals`` (H, W, 3) under
    ``view``'s light: ``brightness * (ambient + diffuse * max(0, n . l))``."""
    lambert = np.maximum(cv2.transform(normals, view.light[None]), 0.0)
    return view.brightness * (_AMBIENT + _DIFFUSE * lambert)
