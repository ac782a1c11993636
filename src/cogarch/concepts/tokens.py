"""From per-modality histograms to the flat token arrays the Gibbs kernel reads (paper §3.1).

Serket scales each row of modality m to ``ω_m`` tokens and truncates to int, which loses up to
``dim_m - 1`` tokens per row. We round by largest remainder instead, so every non-empty row holds
exactly ``ω_m`` tokens.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.errors import InputError
from cogarch.numerics import largest_remainder


def check_histograms(
    X: Sequence[np.ndarray | None], dims: Sequence[int] | None, allow_missing: bool
) -> tuple[list[np.ndarray | None], int | None]:
    """Validate a list of per-modality ``(n_docs, dim_m)`` arrays; return them as float arrays.

    The number of documents is ``None`` when every modality is missing (``allow_missing``).

    Raises ``ValueError`` naming the modality for a wrong count of modalities, a wrong shape or
    dimension, negative, NaN or infinite entries, or disagreeing numbers of documents.
    """
    if isinstance(X, np.ndarray) or not isinstance(X, Sequence) or len(X) == 0:
        raise InputError("X must be a non-empty list of (n_docs, dim) arrays, one per modality")
    if dims is not None and len(X) != len(dims):
        raise InputError(f"expected {len(dims)} modalities, got {len(X)}")
    out: list[np.ndarray | None] = []
    n_docs: int | None = None
    for m, block in enumerate(X):
        if block is None:
            if not allow_missing:
                raise InputError(f"modality {m} is missing (None); every modality is needed here")
            out.append(None)
            continue
        arr = np.asarray(block, dtype=np.float64)
        if arr.ndim != 2:
            raise InputError(f"modality {m} must be 2-D (n_docs, dim), got shape {arr.shape}")
        if dims is not None and arr.shape[1] != dims[m]:
            raise InputError(f"modality {m} has dimension {arr.shape[1]}, expected {dims[m]}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"modality {m} contains NaN or infinite values")
        if np.any(arr < 0):
            raise InputError(f"modality {m} contains negative values")
        if n_docs is not None and arr.shape[0] != n_docs:
            raise InputError(f"modality {m} has {arr.shape[0]} documents, expected {n_docs}")
        n_docs = arr.shape[0]
        out.append(arr)
    if n_docs is None and not allow_missing:
        raise InputError("every modality is missing")
    return out, n_docs


def scale_counts(
    X: np.ndarray, weight: float | None, retained: np.ndarray | None = None
) -> np.ndarray:
    """Token counts of each row: ``X`` itself (integers) or normalised to ``weight`` tokens.

    ``retained`` (one value in [0, 1] per row) scales each row's token mass to
    ``round(weight · retained_j)`` instead (see :class:`~cogarch.concepts.ConceptSpec`).

    Without a weight every entry must be an integer up to an absolute 1e-6 (a relative tolerance
    would let large counts such as 100000.4 through and round them silently).

    With a weight, row j becomes ``round_LR(weight · X_j / Σ X_j)`` where round_LR is
    largest-remainder rounding (:func:`cogarch.numerics.largest_remainder`): floors, plus one for
    the entries with the largest fractional parts until the row sums exactly to
    ``round(weight)``. All-zero rows stay empty.
    """
    if weight is None:
        rounded = np.rint(X)
        if not np.allclose(X, rounded, rtol=0.0, atol=1e-6):
            raise InputError("without modality weights the counts must be integers")
        return rounded.astype(np.int64)
    total = np.rint(np.full(X.shape[0], float(weight)) if retained is None else weight * retained)
    sums = X.sum(axis=1)
    target = np.divide(
        X * total[:, None], sums[:, None], out=np.zeros_like(X), where=sums[:, None] > 0
    )
    return largest_remainder(target, np.where(sums > 0, total, 0.0))


@dataclass
class Tokens:
    """Flat token arrays, sorted by document then modality."""

    doc: np.ndarray
    feat: np.ndarray
    mod: np.ndarray

    @property
    def size(self) -> int:
        return int(self.doc.shape[0])


def tokenize(counts: Sequence[np.ndarray | None], offsets: np.ndarray, doc_offset: int) -> Tokens:
    """Expand integer count matrices into tokens, documents numbered from ``doc_offset``."""
    docs, feats, mods = [], [], []
    for m, block in enumerate(counts):
        if block is None:
            continue
        flat = block.ravel()
        cells = np.flatnonzero(flat)
        reps = flat[cells]
        docs.append(np.repeat(cells // block.shape[1] + doc_offset, reps))
        feats.append(np.repeat(cells % block.shape[1] + offsets[m], reps))
        mods.append(np.full(int(reps.sum()), m))
    if not docs:
        empty = np.zeros(0, dtype=np.int32)
        return Tokens(empty, empty.copy(), empty.copy())
    doc = np.concatenate(docs)
    feat = np.concatenate(feats)
    mod = np.concatenate(mods)
    order = np.argsort(doc * len(counts) + mod, kind="stable")
    return Tokens(
        doc[order].astype(np.int32), feat[order].astype(np.int32), mod[order].astype(np.int32)
    )
