"""Input checks: fast path, conversions, and the messages that name the argument."""

from __future__ import annotations

import numpy as np
import pytest

from pinarm.errors import InputError
from pinarm.validation import matrix, scalar, vector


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
