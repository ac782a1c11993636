"""Object features: one non-negative integer histogram per crop (paper §3.1.1).

The paper fed each crop through AlexNet and kept fc7 as a histogram. Without downloadable
weights we use a classical stand-in behind the same interface, :class:`FeatureExtractor`:

- a bag of visual words over dense SIFT: Lowe's descriptor on a fixed grid of the grey crop and
  of its height map (the depth crop as height above the table), each quantized with its own
  k-means codebook learnt from the data1 + data2 renders only; it captures shape (silhouette,
  shading, relief);
- an HSV colour histogram of the object's pixels, scaled to a fixed number of counts.

The parts are concatenated into one count vector. :func:`dense_sift` computes the descriptors
directly (as VLFeat's ``vl_dsift`` does) rather than through ``cv2.SIFT_create().compute``,
which builds a full scale-space pyramid per crop and costs about 5 ms per 64 x 64 crop, against
0.3 ms here. A CNN extractor can be added later as another class with the same ``fit`` /
``transform`` / ``dim``.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Protocol, Self, runtime_checkable

import cv2
import numpy as np
from scipy.cluster.vq import kmeans2

from cogarch.errors import InputError
from cogarch.numerics import largest_remainder
from cogarch.tabletop.world.perception import Crop

__all__ = ["BovwColourExtractor", "FeatureExtractor", "dense_sift", "kmeans", "nearest"]


@runtime_checkable
class FeatureExtractor(Protocol):
    """Turns crops into non-negative integer histograms of a fixed dimension ``dim``."""

    @property
    def dim(self) -> int:
        """Length of a feature vector."""
        ...

    def fit(self, crops: Sequence[Crop]) -> Self:
        """Learn whatever the extractor needs (e.g. a codebook) from training crops."""
        ...

    def transform(self, crops: Sequence[Crop]) -> np.ndarray:
        """Features (n, dim) int64 of ``crops``."""
        ...


def nearest(points: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index (n,) of the nearest centre of every point and the squared distance (n,) to it.

    The cross products go through OpenCV's ``gemm`` rather than numpy's BLAS: on a loaded
    2-core machine OpenBLAS threads make back-to-back small products over ten times slower.
    """
    x = np.ascontiguousarray(points, dtype=np.float32)
    c = np.ascontiguousarray(centres, dtype=np.float32)
    dist = cv2.gemm(x, c, -2.0, None, 0.0, flags=cv2.GEMM_2_T) + np.einsum("ij,ij->i", c, c)
    index = np.argmin(dist, axis=1)
    closest = dist[np.arange(len(x)), index] + np.einsum("ij,ij->i", x, x)
    return index, np.maximum(closest, 0.0)


def kmeans(data: np.ndarray, k: int, rng: np.random.Generator, iterations: int = 30) -> np.ndarray:
    """The ``k`` centres (k, d) float32 of ``data``: k-means++ seeding, then SciPy's Lloyd
    iterations (``scipy.cluster.vq.kmeans2``); deterministic for a given generator state.

    The seeding draws each new centre with probability proportional to the squared distance to
    the nearest centre so far, keeping those distances up to date with one :func:`nearest` call
    per centre: ``kmeans2``'s own k-means++ recomputes the distances to every centre chosen so
    far and takes about 15 s for the 256-word relief codebook, against 0.5 s here. OpenCV's
    ``cv2.kmeans`` is as fast but seeds from its own generator; its codebooks made the default
    experiment (seed 0) worse, while these give the default run's results of the hand-written
    Lloyd loop they replace. An empty cluster keeps its previous centre.
    """
    x = np.ascontiguousarray(data, dtype=np.float32)
    if len(x) < k:
        raise InputError(f"k-means needs at least k={k} points, got {len(x)}")
    centres = np.empty((k, x.shape[1]), dtype=np.float32)
    centres[0] = x[rng.integers(len(x))]
    dist = nearest(x, centres[:1])[1].astype(np.float64)
    for j in range(1, k):
        total = dist.sum()
        idx = rng.choice(len(x), p=dist / total) if total > 0 else rng.integers(len(x))
        centres[j] = x[idx]
        dist = np.minimum(dist, nearest(x, centres[j : j + 1])[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "one of the clusters is empty"
        found, _ = kmeans2(x, centres, iter=iterations, minit="matrix", missing="warn")
    return np.ascontiguousarray(found, dtype=np.float32)


def dense_sift(image: np.ndarray, step: int, cell: int) -> np.ndarray:
    """SIFT descriptors (n, 128) float32 on a dense grid of ``image`` (H, W), one scale.

    Lowe's descriptor without the detector (as in VLFeat's ``vl_dsift``): gradient magnitudes
    are split between 8 orientation bins, pooled with a triangular (bilinear) spatial window
    over 4 x 4 cells of ``cell`` pixels around every grid point (``step`` apart, the whole
    4-cell patch inside the image), then L2-normalized, clipped at 0.2 and renormalized.
    Patches without contrast give all-zero descriptors.
    """
    img = np.asarray(image, dtype=np.float32) / 255.0  # grey levels 0..255
    gy, gx = np.gradient(img)
    mag, ang = cv2.cartToPolar(gx, gy)
    pos = ang * (8.0 / (2.0 * np.pi))
    low = np.floor(pos).astype(np.int64) % 8
    frac = pos - np.floor(pos)
    n = img.size
    pixel = np.arange(n)
    planes = np.bincount(
        np.concatenate([low.ravel() * n + pixel, (low.ravel() + 1) % 8 * n + pixel]),
        weights=np.concatenate([(mag * (1.0 - frac)).ravel(), (mag * frac).ravel()]),
        minlength=8 * n,
    )
    planes = planes.reshape((8,) + img.shape).astype(np.float32)
    tri = np.concatenate([np.arange(1, cell + 1), np.arange(cell - 1, 0, -1)]).astype(np.float32)
    tri /= tri.sum()
    pooled = np.stack(
        [cv2.sepFilter2D(pl, -1, tri, tri, borderType=cv2.BORDER_CONSTANT) for pl in planes]
    )
    h, w = img.shape
    half = 2 * cell  # patch half-size
    ys = np.arange(half, h - half + 1, step)
    xs = np.arange(half, w - half + 1, step)
    offsets = (np.arange(4) - 1.5) * cell
    cy = np.rint(ys[:, None] + offsets[None, :] - 0.5).astype(np.int64)  # (ny, 4)
    cx = np.rint(xs[:, None] + offsets[None, :] - 0.5).astype(np.int64)  # (nx, 4)
    # desc[y, x, i, j, b] = pooled[b, cy[y, i], cx[x, j]]
    desc = pooled[:, cy[:, None, :, None], cx[None, :, None, :]]  # (8, ny, nx, 4, 4)
    desc = np.moveaxis(desc, 0, -1).reshape(len(ys) * len(xs), 128)
    norm = np.linalg.norm(desc, axis=1, keepdims=True)
    flat = norm[:, 0] < 0.005  # (almost) no contrast in the patch (VLFeat PHOW threshold)
    desc = np.minimum(desc / np.maximum(norm, 1e-12), 0.2)
    desc /= np.maximum(np.linalg.norm(desc, axis=1, keepdims=True), 1e-12)
    desc[flat] = 0.0
    return desc.astype(np.float32)


class BovwColourExtractor:
    """Dense-SIFT bag of visual words (grey image + height map) plus an HSV colour histogram.

    The feature vector is ``[grey words | relief words | colour counts]``: the counts of the
    grey-image descriptors' nearest codewords (one descriptor every ``grid_step`` pixels), of
    the height-map descriptors' nearest codewords (every ``relief_step`` pixels; the relief is
    the most category-specific cue and colour-blind, so it is sampled densest), and an HSV
    histogram of the object's pixels scaled to ``colour_counts`` in total.

    Args:
        n_words: codebook size for the grey-image descriptors.
        n_relief_words: codebook size for the height-map descriptors (0 disables them).
        grid_step: grid spacing of the grey-image descriptors (pixels).
        relief_step: grid spacing of the height-map descriptors (pixels).
        cell: SIFT cell size (pixels); a descriptor covers 4 x 4 cells.
        relief_scale: height (metres) mapped to white in the height-map image.
        hue_bins: number of hue bins of the colour histogram (times two saturation levels,
            plus three grey levels for unsaturated pixels).
        colour_counts: total count of the colour histogram (0 disables colour).
        random_state: seed or Generator for the k-means codebooks.
    """

    def __init__(
        self,
        n_words: int = 48,
        n_relief_words: int = 256,
        grid_step: int = 8,
        relief_step: int = 4,
        cell: int = 4,
        relief_scale: float = 0.25,
        hue_bins: int = 12,
        colour_counts: int = 16,
        random_state: int | np.random.Generator | None = None,
    ) -> None:
        if n_words < 1 or n_relief_words < 0:
            raise InputError(
                f"need n_words >= 1 and n_relief_words >= 0, got {n_words}, {n_relief_words}"
            )
        if min(grid_step, relief_step, cell, hue_bins) < 1 or colour_counts < 0:
            raise InputError(
                "grid_step, relief_step, cell and hue_bins must be positive, colour_counts >= 0"
            )
        if relief_scale <= 0.0:
            raise InputError(f"relief_scale must be positive, got {relief_scale}")
        self.n_words = n_words
        self.n_relief_words = n_relief_words
        self.grid_step = grid_step
        self.relief_step = relief_step
        self.cell = cell
        self.relief_scale = relief_scale
        self.hue_bins = hue_bins
        self.colour_counts = colour_counts
        self.random_state = random_state

    @property
    def dim(self) -> int:
        """n_words + n_relief_words + colour bins (2 * hue_bins + 3)."""
        return self.n_words + self.n_relief_words + self._n_colour_bins

    @property
    def _n_colour_bins(self) -> int:
        return 2 * self.hue_bins + 3

    def fit(self, crops: Sequence[Crop]) -> Self:
        """Learn the codebooks ``codebook_`` and ``relief_codebook_`` from ``crops``."""
        if not crops:
            raise InputError("fit needs at least one crop")
        rng = np.random.default_rng(self.random_state)
        self.codebook_ = kmeans(np.concatenate([self._grey(c) for c in crops]), self.n_words, rng)
        if self.n_relief_words:
            relief = np.concatenate([self._relief(c) for c in crops])
            self.relief_codebook_ = kmeans(relief, self.n_relief_words, rng)
        return self

    def transform(self, crops: Sequence[Crop]) -> np.ndarray:
        """Features (n, dim) int64: grey words, relief words, colour counts."""
        if not hasattr(self, "codebook_"):
            raise InputError("BovwColourExtractor is not fitted; call fit(crops) first")
        out = np.zeros((len(crops), self.dim), dtype=np.int64)
        a, b = self.n_words, self.n_words + self.n_relief_words
        for i, crop in enumerate(crops):
            out[i, :a] = np.bincount(nearest(self._grey(crop), self.codebook_)[0], minlength=a)
            if self.n_relief_words:
                words = nearest(self._relief(crop), self.relief_codebook_)[0]
                out[i, a:b] = np.bincount(words, minlength=b - a)
            out[i, b:] = self._colour(crop)
        return out

    def _grey(self, crop: Crop) -> np.ndarray:
        grey = cv2.cvtColor(crop.rgb, cv2.COLOR_RGB2GRAY)
        return dense_sift(grey, self.grid_step, self.cell)

    def _relief(self, crop: Crop) -> np.ndarray:
        relief = np.clip(crop.height / self.relief_scale, 0.0, 1.0) * 255.0
        return dense_sift(relief, self.relief_step, self.cell)

    def _colour(self, crop: Crop) -> np.ndarray:
        """Colour histogram of the object's pixels, scaled to ``colour_counts`` in total."""
        counts = np.zeros(self._n_colour_bins)
        hsv = cv2.cvtColor(crop.rgb, cv2.COLOR_RGB2HSV)[crop.mask].astype(np.int64)
        if len(hsv) and self.colour_counts:
            h, s, v = hsv[:, 0], hsv[:, 1], hsv[:, 2]
            unsaturated = (s < 60) | (v < 50)
            hue = np.minimum(h * self.hue_bins // 180, self.hue_bins - 1)
            grey_level = np.minimum(v * 3 // 256, 2)
            bins = np.where(unsaturated, 2 * self.hue_bins + grey_level, 2 * hue + (s >= 150))
            counts = np.bincount(bins, minlength=self._n_colour_bins).astype(np.float64)
            counts *= self.colour_counts / counts.sum()
        return largest_remainder(counts)
