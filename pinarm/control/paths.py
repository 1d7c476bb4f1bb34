"""Geometric joint paths: q(s) through waypoints, in a path parameter s ∈ [0, 1].

A :class:`JointPath` is the not-a-knot cubic spline through the waypoints (scipy's
``CubicSpline(s, waypoints, bc_type="not-a-knot")``, the path of toppra's
``SplineInterpolator``), C² in s; it fixes the geometry only. A timing s(t) turns it into a
reference: :func:`pinarm.control.timing.time_optimal`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from pinarm.errors import InputError
from pinarm.validation import array, describe, floats, frozen, matrix, vector

__all__ = [
    "MIN_SEGMENT",
    "JointPath",
]

MIN_SEGMENT = 1e-9
"""Consecutive waypoints closer than this (Euclidean norm [rad, m]) are refused as repeated."""


class JointPath:
    """The path q(s) through joint waypoints, a not-a-knot cubic spline in s ∈ [0, 1].

    q(s_i) = waypoints[i]; q, q' = dq/ds and q'' = d²q/ds² are continuous. Through two waypoints
    it is the straight segment, through three the parabola (not-a-knot with so few points).

    Args:
        waypoints: joint positions [rad, m], shape (n, nq), n >= 2, consecutive rows distinct.
        s: the path parameter of each waypoint, shape (n,), strictly increasing from 0 to 1;
            default ``linspace(0, 1, n)`` (toppra's convention).

    Raises:
        InputError: naming ``waypoints`` (not 2-D, fewer than two rows, NaN or inf, two
            consecutive rows closer than ``MIN_SEGMENT``) or ``s`` (wrong length, not strictly
            increasing, not from 0 to 1).
    """

    def __init__(self, waypoints: ArrayLike, *, s: ArrayLike | None = None) -> None:
        W = array(waypoints, 2, "waypoints")
        if W.shape[0] < 2 or W.shape[1] == 0:
            raise InputError(
                "waypoints", "an array of shape (n, nq), n >= 2 and nq >= 1", describe(waypoints)
            )
        W = matrix(W, W.shape, "waypoints")
        n = W.shape[0]
        steps = np.linalg.norm(np.diff(W, axis=0), axis=1)
        if (steps < MIN_SEGMENT).any():
            i = int(np.flatnonzero(steps < MIN_SEGMENT)[0]) + 1
            raise InputError(
                "waypoints",
                f"consecutive waypoints at least {MIN_SEGMENT:g} apart (a path of non-zero length)",
                f"waypoints[{i}] {steps[i - 1]:.3g} from waypoints[{i - 1}]",
            )
        if s is None:
            grid = np.linspace(0.0, 1.0, n)
        else:
            grid = vector(s, n, "s")
            if grid[0] != 0.0 or grid[-1] != 1.0:
                raise InputError(
                    "s", "values from s[0] = 0 to s[-1] = 1", f"{grid[0]:g} to {grid[-1]:g}"
                )
            if not (np.diff(grid) > 0).all():
                i = int(np.flatnonzero(np.diff(grid) <= 0)[0]) + 1
                raise InputError(
                    "s", "strictly increasing values", f"s[{i}] = {grid[i]:g} after {grid[i - 1]:g}"
                )
        self.waypoints = frozen(W)
        self.s = frozen(grid)
        self.nq = W.shape[1]
        self._spline = CubicSpline(grid, W, bc_type="not-a-knot")

    @property
    def spline(self) -> CubicSpline:
        """The scipy ``CubicSpline`` of q(s) (vector-valued, shape (nq,))."""
        return self._spline

    def __call__(self, s: ArrayLike, order: int = 0) -> NDArray[np.float64]:
        """q(s) (order 0) [rad, m], q'(s) (1) or q''(s) (2) [rad, m per unit s (squared)].

        Args:
            s: a path parameter in [0, 1], a scalar or shape (m,).
            order: the derivative in s, 0, 1 or 2.

        Returns:
            Shape (nq,) for a scalar s, (m, nq) for an array.
        """
        if order not in (0, 1, 2):
            raise InputError("order", "0, 1 or 2", describe(order))
        x = floats(s, "s", "a path parameter in [0, 1] or an array of them")
        if x.ndim > 1:
            raise InputError("s", "a scalar or a 1-D array", describe(s))
        if not ((x >= 0.0) & (x <= 1.0)).all():  # NaN fails too
            bad = x[~((x >= 0.0) & (x <= 1.0))].ravel()[0]
            raise InputError("s", "values in [0, 1]", f"{bad}")
        return np.asarray(self._spline(x, order), dtype=np.float64)
