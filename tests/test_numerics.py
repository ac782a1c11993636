"""Largest-remainder rounding (cogarch.numerics), shared by the token counts and the features."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from cogarch.numerics import largest_remainder


def test_the_largest_fractions_get_the_missing_units() -> None:
    np.testing.assert_array_equal(largest_remainder(np.array([1.2, 2.5, 0.3])), [1, 3, 0])
    # ties go to the first entry; totals can be given per row
    rows = np.array([[0.5, 0.5, 0.0], [2.0, 0.0, 1.0]])
    np.testing.assert_array_equal(largest_remainder(rows, np.array([1, 3])), [[1, 0, 0], [2, 0, 1]])
    np.testing.assert_array_equal(
        largest_remainder(np.zeros((2, 3)), np.zeros(2)), np.zeros((2, 3))
    )


@given(
    arrays(np.float64, st.tuples(st.integers(1, 5), st.integers(1, 9)), elements=st.floats(0, 50))
)
def test_rows_keep_their_rounded_sums_and_stay_within_one(values: np.ndarray) -> None:
    counts = largest_remainder(values)
    assert counts.dtype == np.int64 and counts.shape == values.shape
    np.testing.assert_array_equal(counts.sum(axis=1), np.rint(values.sum(axis=1)))
    assert np.all(np.abs(counts - values) < 1.0 + 1e-9)
