"""Numerical helpers: largest-remainder rounding and the log-gamma function.

:func:`largest_remainder` turns real amounts into integer counts with a prescribed total; used
where histograms become token counts (:func:`cogarch.concepts.tokens.scale_counts`, the
modality weights ω of the mMLDA) and where the colour histogram of an object is scaled to a
fixed number of counts (a task's feature extractor). :func:`gammaln` is scipy's, imported when
first called, so that a command that never evaluates a Dirichlet-multinomial likelihood
(``cogarch understand``) does not pay for importing ``scipy.special``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["gammaln", "largest_remainder"]


def gammaln(x: np.ndarray | float) -> np.ndarray:
    """``log Γ(x)`` elementwise: :func:`scipy.special.gammaln`, imported on first use."""
    from scipy.special import gammaln as log_gamma

    return log_gamma(x)


def largest_remainder(values: np.ndarray, totals: np.ndarray | None = None) -> np.ndarray:
    """Integer counts (int64, shape of ``values``) close to ``values``, summing to ``totals``.

    ``values`` is one row (1-D) or one row per line (2-D) of non-negative amounts; ``totals`` the
    integer sum wanted per row (default: each row's sum, rounded). Every entry is floored, then
    the entries with the largest fractional parts (ties: the first) get one more until the row
    sums to its total. A row whose floors already reach its total is left floored.
    """
    x = np.asarray(values, dtype=np.float64)
    rows = np.atleast_2d(x)
    want = np.rint(rows.sum(axis=1) if totals is None else np.asarray(totals, dtype=np.float64))
    counts = np.floor(rows).astype(np.int64)
    short = want.astype(np.int64).reshape(-1) - counts.sum(axis=1)
    if np.any(short > 0):
        order = np.argsort(-(rows - counts), axis=1, kind="stable")
        rank = np.empty_like(order)
        np.put_along_axis(rank, order, np.arange(rows.shape[1])[None, :], axis=1)
        counts += rank < short[:, None]
    return counts.reshape(x.shape)
