"""JointPath: through the waypoints, the not-a-knot spline of scipy and toppra, its derivatives
by finite differences and in closed form, and every refusal."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from pinarm.control import JointPath
from pinarm.errors import InputError

WAYPOINTS = np.array([[0.0, 0.0, 1.0], [0.4, -0.2, 1.3], [0.9, 0.1, 1.2], [1.0, 0.5, 0.7]])


def test_through_the_waypoints_at_the_default_parameters() -> None:
    path = JointPath(WAYPOINTS)
    assert np.array_equal(path.s, np.linspace(0, 1, 4))
    assert np.allclose(path(path.s), WAYPOINTS, rtol=0, atol=1e-15)
    assert path.nq == 3
    assert path(0.5).shape == (3,)
    assert path(np.array([0.1, 0.2]), 2).shape == (2, 3)


def test_the_not_a_knot_spline_of_scipy_and_toppra() -> None:
    import toppra

    s = np.array([0.0, 0.2, 0.7, 1.0])
    path = JointPath(WAYPOINTS, s=s)
    peer = toppra.SplineInterpolator(s, WAYPOINTS)
    scipy_spline = CubicSpline(s, WAYPOINTS, bc_type="not-a-knot")
    grid = np.linspace(0, 1, 37)
    for order in range(3):
        assert np.allclose(path(grid, order), peer(grid, order), rtol=0, atol=1e-12)
        assert np.allclose(path(grid, order), scipy_spline(grid, order), rtol=0, atol=1e-12)
    # not-a-knot: the third derivative does not jump at the second and last-but-one knots
    third = path.spline.c[0] * 6  # (intervals, nq)
    assert np.allclose(third[0], third[1]) and np.allclose(third[-1], third[-2])


def test_derivatives_by_finite_differences() -> None:
    path = JointPath(WAYPOINTS)
    h = 1e-6
    for s in (0.1, 0.45, 0.8):
        assert np.allclose((path(s + h) - path(s - h)) / (2 * h), path(s, 1), atol=1e-7)
        assert np.allclose((path(s + h, 1) - path(s - h, 1)) / (2 * h), path(s, 2), atol=1e-6)


def test_two_waypoints_give_the_straight_segment() -> None:
    a, b = np.array([0.2, -1.0]), np.array([0.7, 0.5])
    path = JointPath([a, b])
    for s in (0.0, 0.3, 1.0):
        assert np.allclose(path(s), a + s * (b - a), rtol=0, atol=1e-15)
        assert np.allclose(path(s, 1), b - a, rtol=0, atol=1e-15)
        assert np.allclose(path(s, 2), 0.0, rtol=0, atol=1e-14)


@pytest.mark.parametrize(
    ("waypoints", "s", "argument", "words"),
    [
        ([[0.0, 1.0], [0.0, 1.0]], None, "waypoints", "waypoints[1]"),  # zero-length path
        ([[0.0, 1.0], [0.5, 1.0], [0.5, 1.0]], None, "waypoints", "waypoints[2]"),
        ([[0.0, np.nan], [0.5, 1.0]], None, "waypoints", "nan"),
        ([[0.0, np.inf], [0.5, 1.0]], None, "waypoints", "inf"),
        ([0.0, 0.5], None, "waypoints", "2-D"),
        ([[0.0, 1.0], [0.5, 1.0, 2.0]], None, "waypoints", "2-D array of numbers"),  # ragged
        ([[0.0, 1.0]], None, "waypoints", "n >= 2"),
        (np.zeros((3, 0)), None, "waypoints", "nq >= 1"),
        ([["a", "b"], [0.5, 1.0]], None, "waypoints", "numbers"),
        (WAYPOINTS, [0.0, 0.5, 0.4, 1.0], "s", "strictly increasing"),
        (WAYPOINTS, [0.0, 0.5, 0.5, 1.0], "s", "strictly increasing"),
        (WAYPOINTS, [0.1, 0.2, 0.5, 1.0], "s", "from s[0] = 0"),
        (WAYPOINTS, [0.0, 0.2, 0.5, 2.0], "s", "s[-1] = 1"),
        (WAYPOINTS, [0.0, 0.5, 1.0], "s", "length 4"),
        (WAYPOINTS, [0.0, np.nan, 0.5, 1.0], "s", "nan"),
    ],
)
def test_refusals_name_the_argument(waypoints, s, argument: str, words: str) -> None:
    with pytest.raises(InputError, match=re.escape(words)) as caught:
        JointPath(waypoints, s=s)
    assert caught.value.argument == argument


@pytest.mark.parametrize(
    ("s", "order", "argument"),
    [
        (1.5, 0, "s"),
        (-0.1, 1, "s"),
        (np.nan, 0, "s"),
        ([[0.1]], 0, "s"),
        ("x", 0, "s"),
        (0.5, 3, "order"),
    ],
)
def test_evaluation_refusals(s, order: int, argument: str) -> None:
    with pytest.raises(InputError) as caught:
        JointPath(WAYPOINTS)(s, order)
    assert caught.value.argument == argument
