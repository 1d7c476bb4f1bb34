"""Straight tool lines in SE(3): :class:`CartesianLine`.

Between two poses (R0, p0) and (R1, p1) of a frame, the line is the decoupled interpolation

    p(s) = p0 + s (p1 − p0),   R(s) = R0 exp(s [ω]×),   ω = log(R0ᵀ R1),   s ∈ [0, 1],

the position on the straight segment and the orientation on the geodesic of SO(3) (its angle
from R0 grows linearly, s ‖ω‖). This is not the screw interpolation exp6(s log6(T0⁻¹ T1))
(Pinocchio's ``SE3.Interpolate``): that one has the same rotations, but its position follows a
helix whenever the rotation changes, and a tool line must be straight.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.references import Quintic, Reference, Triple
from pinarm.errors import InputError
from pinarm.ik import pose as rigid_transform
from pinarm.validation import describe, floats, scalar

__all__ = [
    "CartesianLine",
]


class CartesianLine(Reference):
    """The straight line of a frame from ``start`` to ``goal``, its orientation on the geodesic.

    Geometry: :meth:`pose` at s ∈ [0, 1] and :meth:`poses` (n samples, for
    :func:`pinarm.ik.track`). With a ``duration`` it is also timed by the minimum-jerk scaling
    s(t) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t0)/duration (at rest at both ends): called at t it gives
    the position reference (x_d, ẋ_d, ẍ_d) of the frame's origin, restricted to ``axes``, which
    the workspace controllers take
    (:class:`~pinarm.control.workspace.WorkspaceComputedTorque`,
    :class:`~pinarm.control.redundancy.RedundancyController` with a
    :class:`~pinarm.control.redundancy.TipTask` on the same axes); :meth:`motion` gives the whole
    pose with its spatial velocity and acceleration.

    Args:
        start: the pose at s = 0, a ``pinocchio.SE3`` or a 4×4 homogeneous matrix [m].
        goal: the pose at s = 1, likewise; not equal to ``start``.
        duration: motion time [s], > 0, or None (geometry only).
        t0: start time [s].
        axes: the coordinates of the position reference among (x, y, z), default all three.

    Attributes:
        length: ‖p1 − p0‖ [m].
        angle: the rotation angle ‖log(R0ᵀ R1)‖ [rad], in [0, π].

    Raises:
        InputError: naming ``start`` or ``goal`` (not rigid transforms, equal poses),
            ``duration``, ``t0`` or ``axes``.
    """

    def __init__(
        self,
        start: Any,
        goal: Any,
        *,
        duration: float | None = None,
        t0: float = 0.0,
        axes: Sequence[int] = (0, 1, 2),
    ) -> None:
        self.start = rigid_transform(start, "start").copy()  # the caller's object may change
        self.goal = rigid_transform(goal, "goal").copy()
        self._p0 = self.start.translation.copy()
        self._delta = self.goal.translation - self._p0
        self._R0 = self.start.rotation.copy()
        self._omega = pin.log3(self._R0.T @ self.goal.rotation)
        self.length = float(np.linalg.norm(self._delta))
        self.angle = float(np.linalg.norm(self._omega))
        if self.length <= 1e-12 and self.angle <= 1e-12:
            raise InputError("goal", "a pose other than start", "the start pose")
        try:
            chosen = tuple(int(i) for i in axes)
        except (TypeError, ValueError):
            raise InputError("axes", "indices among 0, 1, 2 (x, y, z)", describe(axes)) from None
        if not chosen or len(set(chosen)) != len(chosen) or not set(chosen) <= {0, 1, 2}:
            raise InputError("axes", "distinct indices among 0, 1, 2 (x, y, z)", chosen)
        self.axes = chosen
        self.nq = self.nv = len(chosen)
        self.duration = None if duration is None else scalar(duration, "duration", positive=True)
        self._scaling = (
            None
            if self.duration is None
            else Quintic([0.0], [1.0], self.duration, scalar(t0, "t0"))
        )

    def pose(self, s: float) -> pin.SE3:
        """The pose at s ∈ [0, 1]."""
        s = scalar(s, "s")
        if not 0.0 <= s <= 1.0:
            raise InputError("s", "a path parameter in [0, 1]", s)
        return pin.SE3(self._R0 @ pin.exp3(s * self._omega), self._p0 + s * self._delta)

    def poses(self, n: int) -> list[pin.SE3]:
        """n >= 2 poses at s = linspace(0, 1, n) (the first is ``start``, the last ``goal``)."""
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
            raise InputError("n", "an integer >= 2", describe(n))
        out = [self.pose(float(s)) for s in np.linspace(0.0, 1.0, int(n))]
        out[-1] = self.goal.copy()
        return out

    def positions(self, s: ArrayLike) -> NDArray[np.float64]:
        """The frame origin p(s) [m] at path parameters s in [0, 1], shape (m,) -> (m, 3)."""
        x = floats(s, "s", "a 1-D array of path parameters in [0, 1]")
        if x.ndim != 1 or not ((x >= 0.0) & (x <= 1.0)).all():
            raise InputError("s", "a 1-D array of path parameters in [0, 1]", describe(s))
        return self._p0 + np.outer(x, self._delta)

    def _timing(self, t: float) -> tuple[float, float, float]:
        if self._scaling is None:
            raise InputError(
                "duration",
                "a duration [s] given to CartesianLine to use it in time",
                None,
            )
        s, sd, sdd = self._scaling(t)
        return float(s[0]), float(sd[0]), float(sdd[0])

    def motion(self, t: float) -> tuple[pin.SE3, NDArray[np.float64], NDArray[np.float64]]:
        """The pose at time t [s], its velocity and acceleration (linear [m/s, m/s²] then angular
        [rad/s, rad/s²], in the world-aligned axes at the frame origin), shape (6,) each.

        The angular velocity is R(s) ω ṡ = R0 ω ṡ (exp(s[ω]×) leaves ω unchanged): a fixed axis.
        """
        s, sd, sdd = self._timing(t)
        axis = self._R0 @ self._omega
        velocity = np.concatenate([self._delta * sd, axis * sd])
        acceleration = np.concatenate([self._delta * sdd, axis * sdd])
        return self.pose(s), velocity, acceleration

    def __call__(self, t: float) -> Triple:
        s, sd, sdd = self._timing(t)
        rows = list(self.axes)
        d = self._delta[rows]
        return self._p0[rows] + s * d, sd * d, sdd * d
