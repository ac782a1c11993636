"""How far apart the categories of labelled feature rows are (docs/world.md, the world tests).

Rows are compared as the concept models see them, normalised to sum to one (a zero row, a step
without motion, stays zero).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["distance_ratio", "nearest_centroid_accuracy"]


def _normalised(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    total = x.sum(axis=1, keepdims=True)
    return np.divide(x, total, out=np.zeros_like(x), where=total > 0)


def nearest_centroid_accuracy(
    train: np.ndarray, train_labels: Sequence[str], test: np.ndarray, test_labels: Sequence[str]
) -> float:
    """Share of ``test`` rows whose nearest training-label centroid (Euclidean) is their own."""
    a, b = _normalised(train), _normalised(test)
    names = sorted(set(train_labels))
    ya = np.asarray(train_labels)
    centroids = np.stack([a[ya == n].mean(axis=0) for n in names])
    nearest = np.argmin(((b[:, None, :] - centroids[None]) ** 2).sum(axis=-1), axis=1)
    return float(np.mean([names[k] == y for k, y in zip(nearest, test_labels, strict=True)]))


def distance_ratio(x: np.ndarray, labels: Sequence[str]) -> float:
    """Mean Euclidean distance between rows of one label over the mean between rows of two
    different labels: 0 for labels that are points, about 1 for labels that do not separate."""
    rows = _normalised(x)
    y = np.asarray(labels)
    gram = rows @ rows.T
    square = np.diag(gram)[:, None] + np.diag(gram)[None, :] - 2.0 * gram
    dist = np.sqrt(np.maximum(square, 0.0))
    same = y[:, None] == y[None, :]
    off = ~np.eye(len(y), dtype=bool)
    return float(dist[same & off].mean() / dist[~same].mean())
