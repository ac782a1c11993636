"""Hungarian matching of categories to labels (cogarch.matching; paper §5.1, Table 1)."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.errors import InputError
from cogarch.matching import hungarian_accuracy, hungarian_matching, matched_accuracy, matching


def test_hungarian_matching_is_one_to_one_and_maximises_agreement() -> None:
    truth = ["ball", "ball", "ball", "car", "car", "doll", "doll", "doll"]
    predicted = np.array([2, 2, 0, 0, 0, 1, 1, 2])
    # Greedy majority would name both 0 and 2 "ball"; one-to-one gives 0 → car, 2 → ball.
    assert hungarian_matching(truth, predicted) == {0: "car", 1: "doll", 2: "ball"}
    assert hungarian_accuracy(truth, predicted) == pytest.approx(6 / 8)


def test_leftover_categories_count_as_wrong_only_in_the_strict_accuracy() -> None:
    truth = np.array([0, 0, 0, 0, 1, 1])
    predicted = np.array([0, 0, 2, 2, 1, 1])  # category 2 splits label 0
    mapping = hungarian_matching(truth, predicted)
    assert len(mapping) == 2 and mapping[1] == 1
    assert hungarian_accuracy(truth, predicted) == pytest.approx(4 / 6)
    names = matching(truth.tolist(), predicted, [0, 1])  # the leftover is named by overlap
    assert names == [0, 1, 0] and matched_accuracy(truth.tolist(), predicted, names) == 1.0


def test_relabelled_categories_score_perfectly() -> None:
    rng = np.random.default_rng(0)
    truth = rng.integers(0, 4, 60)
    permutation = np.array([3, 0, 2, 1])
    assert hungarian_accuracy(truth, permutation[truth]) == 1.0
    assert hungarian_matching(truth, permutation[truth]) == {3: 0, 0: 1, 2: 2, 1: 3}


def test_no_steps_is_an_error() -> None:
    with pytest.raises(InputError, match="no steps"):
        hungarian_accuracy([], np.array([], dtype=int))
