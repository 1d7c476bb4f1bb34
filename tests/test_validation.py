"""Input checks: fast path, conversions, and the messages that name the argument."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinarm.errors import InputError
from pinarm.validation import MAGNITUDE, matrix, rows, scalar, vector


def test_fast_path_returns_the_same_array() -> None:
    x = np.array([1.0, 2.0])
    assert vector(x, 2, "x") is x


def test_conversions() -> None:
    assert vector([1, 2], 2, "x").dtype == np.float64
    assert vector(np.arange(3, dtype=np.int8), 3, "x").tolist() == [0.0, 1.0, 2.0]
    assert matrix([[1, 0], [0, 1]], (2, 2), "K").shape == (2, 2)
    assert scalar(np.float32(2.5), "dt", positive=True) == 2.5


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: vector([1.0, 2.0], 3, "q"), "q: expected a vector of length 3, received list"),
        (lambda: vector(np.zeros((2, 2)), 2, "q"), "q: expected a 1-D vector of length 2"),
        (lambda: vector([1e101, 1e60], 2, "q"), "q: expected finite values of norm at most"),
        (lambda: vector(np.array([1.0, np.nan]), 2, "q"), "received nan at index 1"),
        (lambda: matrix(np.eye(3), (2, 2), "K"), r"K: expected an array of shape \(2, 2\)"),
        (lambda: matrix([[np.inf, 0], [0, 1]], (2, 2), "K"), r"at index \(0, 0\)"),
        (lambda: scalar("1", "dt"), "dt: expected a real number"),
        (lambda: scalar(True, "dt"), "dt: expected a real number"),
        (lambda: scalar(float("nan"), "dt"), "dt: expected a finite number"),
        (lambda: scalar(0.0, "dt", positive=True), "dt: expected a number > 0"),
        (lambda: scalar(-1.0, "t_final", nonnegative=True), "t_final: expected a number >= 0"),
    ],
)
def test_messages(call, match: str) -> None:
    with pytest.raises(InputError, match=match):
        call()


def test_rows_passes_every_row_within_the_bound_whatever_the_sum() -> None:
    """The one-pass test (the sum of all squares) fails on large but valid batches; the row by
    row test then passes them: only the rows decide."""
    x = np.zeros((5, 3))
    x[:, 0] = MAGNITUDE  # every row exactly at the bound: the sum of squares is 5e200
    assert rows(x, 3, "Q") is x
    x[:, 1] = 1e-300
    assert rows(x, 3, "Q") is x
    assert rows(np.empty((0, 3)), 3, "Q").shape == (0, 3)


@pytest.mark.parametrize(
    ("value", "received"),
    [
        (math.nan, "row 3: nan at index 2"),
        (-math.inf, "row 3: -inf at index 2"),
        (1e200, "row 3: norm 1e+200"),  # its square overflows: the sum is inf
        (1.0000001e100, "row 3: norm 1e+100"),  # just above the bound
    ],
)
def test_rows_names_the_first_bad_row(value: float, received: str) -> None:
    x = np.random.default_rng(0).standard_normal((6, 3))
    x[3, 2] = value
    x[5, 0] = math.nan
    with pytest.raises(InputError, match=r"^Q: expected finite values of norm at most") as info:
        rows(x, 3, "Q")
    assert str(info.value.received) == received
