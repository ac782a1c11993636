"""Tabletop segmentation from the head camera's depth (paper §3.1.1, §4.1).

The classic tabletop pipeline: back-project the depth image to a point cloud, fit the table plane
(RANSAC on a pixel subsample, then least squares on the inliers), keep the points that lie above
the plane and over the table (inside the convex hull of the plane inliers, a "polygonal prism"),
and cluster them into object candidates: neighbouring pixels belong to one object when their
points are closer than a tolerance (PCL's Euclidean cluster extraction on the organised cloud),
so a toy that hides part of a neighbour stays apart from it. Tiny clusters are dropped, and so
are clusters cut by the image border (partial views). Each candidate yields a square crop of the
colour image, of the height map and of the region mask, resized to a fixed size. Nothing here
looks at the simulator's segmentation mask.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

from cogarch.errors import InputError
from cogarch.tabletop.world.camera import Camera, Frame

__all__ = [
    "Candidate",
    "Crop",
    "SegmenterConfig",
    "TabletopSegmenter",
    "euclidean_clusters",
    "fit_plane",
]

_BACKGROUND = 128  # grey written over the pixels of a crop that are not the object


@dataclass(frozen=True)
class Crop:
    """A candidate's square crop: ``rgb`` (S, S, 3) uint8 with non-object pixels set to grey,
    ``height`` (S, S) float32 metres above the table (0 off the object), ``mask`` (S, S) bool.
    """

    rgb: np.ndarray
    height: np.ndarray
    mask: np.ndarray


@dataclass(frozen=True)
class Candidate:
    """One object region: full-image ``mask`` (H, W) bool, ``bbox`` (row0, col0, row1, col1)
    exclusive, ``centroid`` (3,) world point, the mean of the region's points, and its ``crop``.
    """

    mask: np.ndarray
    bbox: tuple[int, int, int, int]
    centroid: np.ndarray
    crop: Crop


@dataclass(frozen=True)
class SegmenterConfig:
    """Segmentation parameters (metres, pixels).

    ``min_height`` / ``max_height`` bound the height above the plane of object points,
    ``plane_tolerance`` is the RANSAC inlier distance, ``ransac_iterations`` and ``subsample``
    (pixel stride) set the plane fit's effort, ``cluster_tolerance`` is the largest distance
    between the points of neighbouring pixels of one object, ``min_area`` drops smaller regions,
    ``crop_size`` is the side of the resized crops and ``crop_margin`` the relative margin
    around the region.
    """

    min_height: float = 0.004
    max_height: float = 0.6
    plane_tolerance: float = 0.003
    ransac_iterations: int = 40
    subsample: int = 4
    cluster_tolerance: float = 0.05
    min_area: int = 40
    crop_size: int = 64
    crop_margin: float = 0.15

    def __post_init__(self) -> None:
        if not 0.0 < self.min_height < self.max_height:
            raise InputError(
                f"need 0 < min_height < max_height, got {self.min_height}, {self.max_height}"
            )
        if self.plane_tolerance <= 0.0 or self.cluster_tolerance <= 0.0:
            raise InputError(
                "plane_tolerance and cluster_tolerance must be positive, got "
                f"{self.plane_tolerance}, {self.cluster_tolerance}"
            )
        if self.ransac_iterations < 1 or self.subsample < 1 or self.min_area < 1:
            raise InputError("ransac_iterations, subsample and min_area must be at least 1")
        if self.crop_size < 16:
            raise InputError(f"crop_size must be at least 16, got {self.crop_size}")


def fit_plane(
    points: np.ndarray, tolerance: float, iterations: int, rng: np.random.Generator
) -> tuple[np.ndarray, float]:
    """Fit a plane to ``points`` (n, 3): RANSAC, then least squares on the inliers.

    Returns the unit normal ``n`` and offset ``d`` of ``n . x + d = 0``.
    """
    if len(points) < 3:
        raise InputError(f"need at least 3 points to fit a plane, got {len(points)}")
    # All hypotheses at once: one plane through each random triple of points.
    triples = points[rng.integers(0, len(points), size=(iterations, 3))]
    normals = np.cross(triples[:, 1] - triples[:, 0], triples[:, 2] - triples[:, 0])
    norms = np.linalg.norm(normals, axis=1)
    ok = norms > 1e-9
    if not ok.any():
        raise InputError("no plane found in the depth image (degenerate points)")
    normals = normals[ok] / norms[ok, None]
    offsets = np.einsum("ij,ij->i", normals, triples[ok, 0])
    counts = (np.abs(_times(points, normals.T) - offsets) < tolerance).sum(axis=0)
    k = int(np.argmax(counts))
    best = np.abs(_times(points, normals[k]) - offsets[k]) < tolerance
    if best.sum() < 3:
        raise InputError("no plane found in the depth image (is the table in view?)")
    inl = points[best]
    centre = inl.mean(axis=0)
    normal = np.linalg.svd(inl - centre, full_matrices=False)[2][-1]
    return normal, float(-normal @ centre)


class TabletopSegmenter:
    """Finds the objects on the table in a :class:`~cogarch.tabletop.world.camera.Frame`."""

    def __init__(self, camera: Camera, config: SegmenterConfig | None = None) -> None:
        self.camera = camera
        self.config = config or SegmenterConfig()

    def segment(self, frame: Frame) -> list[Candidate]:
        """Candidates in ``frame``, ordered left to right by their image centroid."""
        cfg = self.config
        points = self.camera.back_project(frame.depth)
        valid = frame.depth < 0.999 * self.camera.config.far  # something was hit
        s = cfg.subsample
        sample = points[::s, ::s][valid[::s, ::s]].astype(np.float64)
        # Fixed seed: the segmentation is a deterministic function of the image.
        rng = np.random.default_rng(0)
        normal, offset = fit_plane(sample, cfg.plane_tolerance, cfg.ransac_iterations, rng)
        if normal @ np.asarray(self.camera.config.eye) + offset < 0.0:  # point up, to the camera
            normal, offset = -normal, -offset
        n = normal.astype(np.float32)
        height = points[..., 0] * n[0] + points[..., 1] * n[1] + points[..., 2] * n[2] + offset
        above = valid & (height > cfg.min_height) & (height < cfg.max_height)
        table = sample[np.abs(_times(sample, normal) + offset) < cfg.plane_tolerance]
        above[above] = _over_hull(points[above], table, normal)
        mask = cv2.morphologyEx(above.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
        labels = euclidean_clusters(mask.astype(bool), points, cfg.cluster_tolerance)
        h, w = mask.shape
        windows = ndimage.find_objects(labels)
        area = np.bincount(labels.ravel(), minlength=len(windows) + 1)[1:]
        cols = np.broadcast_to(np.arange(w), (h, w)).ravel()
        column = np.bincount(labels.ravel(), weights=cols, minlength=len(windows) + 1)[1:]
        out = []
        for k in np.argsort(column / np.maximum(area, 1)) + 1:
            window = windows[k - 1]
            if window is None:
                continue
            (y, y1), (x, x1) = ((sl.start, sl.stop) for sl in window)
            if area[k - 1] < cfg.min_area or x == 0 or y == 0 or x1 == w or y1 == h:
                continue
            local = labels[window] == k
            region = np.zeros((h, w), dtype=bool)
            region[window] = local
            bbox = (y, x, y1, x1)
            crop = self._crop(frame.rgb, height, region, bbox)
            out.append(Candidate(region, bbox, points[window][local].mean(axis=0), crop))
        return out

    def _crop(
        self,
        rgb: np.ndarray,
        height: np.ndarray,
        region: np.ndarray,
        bbox: tuple[int, int, int, int],
    ) -> Crop:
        """Square crop around ``bbox`` with a margin (zero-padded at the border), resized."""
        cfg = self.config
        r0, c0, r1, c1 = bbox
        side = int(np.ceil(max(r1 - r0, c1 - c0) * (1.0 + 2.0 * cfg.crop_margin)))
        top, left = (r0 + r1 - side) // 2, (c0 + c1 - side) // 2
        m = _window(region, top, left, side)
        colour = np.where(m[..., None], _window(rgb, top, left, side), np.uint8(_BACKGROUND))
        relief = np.where(m, _window(height, top, left, side), np.float32(0.0))
        size = (cfg.crop_size, cfg.crop_size)
        return Crop(
            cv2.resize(colour.astype(np.uint8), size, interpolation=cv2.INTER_AREA),
            cv2.resize(relief.astype(np.float32), size, interpolation=cv2.INTER_AREA),
            cv2.resize(m.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST).astype(bool),
        )


def euclidean_clusters(mask: np.ndarray, points: np.ndarray, tolerance: float) -> np.ndarray:
    """Labels (H, W) int32 of the clusters of the ``mask``'s pixels, 0 off the mask.

    Two 8-neighbouring pixels of the mask are joined when their ``points`` (H, W, 3) are less
    than ``tolerance`` apart; a cluster is a connected set of joined pixels (Euclidean cluster
    extraction on an organised point cloud, as in PCL's tabletop pipeline).
    """
    h, w = mask.shape
    ids = np.full((h, w), -1, dtype=np.int64)
    ids[mask] = np.arange(int(mask.sum()))
    first, second = [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = (slice(0, h - dy), slice(max(0, -dx), w - max(0, dx)))
        b = (slice(dy, h), slice(max(0, dx), w - max(0, -dx)))
        gap = points[a] - points[b]
        joined = mask[a] & mask[b] & (np.einsum("ijk,ijk->ij", gap, gap) < tolerance**2)
        first.append(ids[a][joined])
        second.append(ids[b][joined])
    n = int(mask.sum())
    edges = np.concatenate(first), np.concatenate(second)
    graph = sparse.coo_matrix((np.ones(len(edges[0]), dtype=np.int8), edges), shape=(n, n))
    _, cluster = csgraph.connected_components(graph, directed=False)
    labels = np.zeros((h, w), dtype=np.int32)
    labels[mask] = cluster + 1
    return labels


def _window(img: np.ndarray, top: int, left: int, side: int) -> np.ndarray:
    """The ``side`` x ``side`` window of ``img`` at (top, left), zero outside the image."""
    out = np.zeros((side, side) + img.shape[2:], dtype=img.dtype)
    h, w = img.shape[:2]
    r0, c0 = max(top, 0), max(left, 0)
    r1, c1 = min(top + side, h), min(left + side, w)
    if r0 < r1 and c0 < c1:
        out[r0 - top : r1 - top, c0 - left : c1 - left] = img[r0:r1, c0:c1]
    return out


def _over_hull(points: np.ndarray, table: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Which ``points`` (n, 3) project onto the plane inside the convex hull of ``table``."""
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    basis = np.stack([u, np.cross(normal, u)], axis=1)
    flat = _times(table, basis).astype(np.float32)
    # A 2 mm simplification keeps the hull to a handful of edges.
    hull = cv2.approxPolyDP(cv2.convexHull(flat), 0.002, True).reshape(-1, 2).astype(np.float64)
    query = _times(points, basis)
    edges = np.roll(hull, -1, axis=0) - hull
    rel = query[:, None, :] - hull[None, :, :]
    cross = edges[None, :, 0] * rel[:, :, 1] - edges[None, :, 1] * rel[:, :, 0]
    # Inside a convex polygon: on the same side of every edge, whichever the orientation.
    return np.all(cross <= 0.0, axis=1) | np.all(cross >= 0.0, axis=1)


def _times(points: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``points @ matrix`` for (n, 3) points, written out: numpy's BLAS product of such thin
    matrices stalls on OpenBLAS threads when the 2-core machine is loaded.
    """
    m = matrix.reshape(3, -1)
    out = points[:, 0:1] * m[0] + points[:, 1:2] * m[1] + points[:, 2:3] * m[2]
    return out if matrix.ndim == 2 else out[:, 0]
