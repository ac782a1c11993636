"""Hungarian matching of unsupervised categories to ground-truth labels (paper §5.1, Table 1).

The paper scores a concept by "the degree of agreement between the concept class estimated by the
model and the ground truth" (§5.1). The categories are unnamed, so they are named by the
one-to-one naming that maximises that agreement, found by scipy's ``linear_sum_assignment`` on
the confusion table (labels x categories).

- :func:`matching` / :func:`matched_accuracy`: the naming of a concept's categories from
  training steps, and the accuracy of a naming (the experiment's Table 1, where every category,
  matched or not, gets a name);
- :func:`hungarian_matching` / :func:`hungarian_accuracy`: the strict one-to-one map and the
  accuracy under it, where a category left over (more categories than labels) counts as wrong.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

from cogarch.errors import InputError

__all__ = ["hungarian_accuracy", "hungarian_matching", "matched_accuracy", "matching"]


def _confusion(
    truth: Sequence[Hashable], predicted: np.ndarray, labels: Sequence[Hashable], n_k: int
) -> np.ndarray:
    """Counts (len(labels), n_k) of every (true label, predicted category) pair."""
    table = np.zeros((len(labels), n_k))
    index = {name: i for i, name in enumerate(labels)}
    for name, k in zip(truth, predicted, strict=True):
        table[index[name], k] += 1
    return table


def matching(
    truth: Sequence[str],
    predicted: np.ndarray,
    labels: Sequence[str],
    n_categories: int | None = None,
) -> list[str]:
    """The one-to-one naming of categories that maximises agreement (Hungarian; paper §5.1).

    Returns a name per category index, for ``n_categories`` categories (default: the largest
    index in ``predicted`` + 1; give the concept's K, so that a category no training step fell
    in still has a name when test steps fall in it). Categories left unmatched (more
    categories than labels) are named by the label they overlap most.
    """
    predicted = np.asarray(predicted)
    n_k = int(max(predicted.max() + 1, 1)) if predicted.size else 1
    if n_categories is not None:
        if n_categories < n_k:
            raise InputError(f"category index {n_k - 1} out of range for {n_categories}")
        n_k = n_categories
    table = _confusion(truth, predicted, labels, n_k)
    from scipy.optimize import linear_sum_assignment  # a heavy import: here, when used

    rows, cols = linear_sum_assignment(-table)
    names = [labels[int(np.argmax(table[:, k]))] for k in range(n_k)]
    for r, c in zip(rows, cols, strict=True):
        names[c] = labels[r]
    return names


def matched_accuracy(truth: Sequence[str], predicted: np.ndarray, names: Sequence[str]) -> float:
    """Share of steps whose category, named by ``names``, equals the truth."""
    if len(truth) == 0:
        raise InputError("no steps to score")
    return float(np.mean([names[int(k)] == t for t, k in zip(truth, predicted, strict=True)]))


def hungarian_matching(truth: Sequence[Hashable], predicted: np.ndarray) -> dict[int, Hashable]:
    """The one-to-one map category index → true label that maximises agreement.

    Only matched categories are keys: with more categories than labels, the rest are left out.
    """
    truth = np.asarray(truth).tolist()
    predicted = np.asarray(predicted, dtype=np.int64)
    labels = sorted(set(truth))
    n_k = int(predicted.max()) + 1 if predicted.size else 1
    from scipy.optimize import linear_sum_assignment

    rows, cols = linear_sum_assignment(-_confusion(truth, predicted, labels, n_k))
    return {int(c): labels[r] for r, c in zip(rows, cols, strict=True)}


def hungarian_accuracy(truth: Sequence[Hashable], predicted: np.ndarray) -> float:
    """Accuracy of ``predicted`` categories against ``truth`` under :func:`hungarian_matching`.

    Steps in a category matched to no label count as errors.
    """
    if len(truth) == 0:
        raise InputError("no steps to score")
    mapping = hungarian_matching(truth, predicted)
    pairs = zip(np.asarray(truth).tolist(), np.asarray(predicted).tolist(), strict=True)
    return float(np.mean([mapping.get(k) == t for t, k in pairs]))
