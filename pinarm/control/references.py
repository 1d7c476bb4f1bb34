"""Desired trajectories: a reference gives (q_d, v_d, a_d) at time t.

A reference is a callable ``reference(t) -> (q_d, v_d, a_d)``: position [rad, m], shape (nq,),
velocity [rad/s, m/s] and acceleration [rad/s², m/s²], shape (nv,). For the workspace controller
the same objects give tip coordinates x_d [m], ẋ_d, ẍ_d, shape (p,).

The classes here return read-only float64 arrays and are trusted by the controllers;
:func:`as_reference` wraps any other callable so that a wrong shape is refused with an
:class:`~pinarm.errors.InputError` naming ``reference``.
"""

from __future__ import annotations

import bisect
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import make_interp_spline

from pinarm.errors import InputError, ResourceLimitError
from pinarm.validation import array, describe, frozen, matrix, scalar, vector

WAYPOINT_MEMORY = 2**30
"""Memory budget of a :class:`Waypoints` spline [bytes] (1 GiB; ``Waypoints(max_memory=)``)."""
_BYTES_PER_VALUE = 256
"""Peak memory of the spline per waypoint coordinate [bytes] (measured: 250–255 B for 10⁵ and
4·10⁵ waypoints of 7 joints)."""
__all__ = [
    "Analytic",
    "Constant",
    "Quintic",
    "Reference",
    "Sinusoid",
    "Step",
    "Waypoints",
    "as_reference",
    "notes_reference",
]

Triple = tuple[np.ndarray, np.ndarray, np.ndarray]


def _points(value: Any, name: str, n: int | None = None) -> NDArray[np.float64]:
    """A position vector; its length fixes n unless n is given."""
    if n is None:
        shape = np.shape(value) if isinstance(value, np.ndarray | list | tuple) else ()
        if len(shape) != 1 or shape[0] == 0:
            raise InputError(name, "a non-empty 1-D vector of positions", describe(value))
        n = shape[0]
    return vector(value, n, name)


class Reference(ABC):
    """Base class of the references: sizes ``nq`` (positions) and ``nv`` (rates)."""

    nq: int
    nv: int

    @abstractmethod
    def __call__(self, t: float) -> Triple:
        """(q_d, v_d, a_d) at time t [s]: shapes (nq,), (nv,), (nv,)."""


class Constant(Reference):
    """A set-point: q_d = ``position``, v_d = a_d = 0 (MLS Prop. 4.9's θ̇_d ≡ 0).

    Args:
        position: the set-point [rad, m], shape (nq,).
        nv: number of rates (default nq; fewer for robots whose configuration is not a vector
            space, e.g. unbounded revolute joints stored as (cos, sin)).
    """

    def __init__(self, position: Sequence[float] | np.ndarray, nv: int | None = None) -> None:
        q = _points(position, "position")
        self.nq = q.shape[0]
        self.nv = self.nq if nv is None else int(nv)
        self._triple = (frozen(q), frozen(np.zeros(self.nv)), frozen(np.zeros(self.nv)))

    @property
    def position(self) -> NDArray[np.float64]:
        """The constant q_d [rad, m], shape (n,)."""
        return self._triple[0]

    def __call__(self, t: float) -> Triple:
        return self._triple


class Step(Reference):
    """A step of the set-point at time ``at``: q_d = ``before`` for t < at, ``after`` from then on.

    The derivatives are zero on both sides (MLS Example 4.8's step response).

    Args:
        before: the set-point before the step, shape (nq,).
        after: the set-point from ``at`` on, shape (nq,).
        at: time of the step [s].
        nv: number of rates (default nq).
    """

    def __init__(
        self,
        before: Sequence[float] | np.ndarray,
        after: Sequence[float] | np.ndarray,
        at: float = 0.0,
        nv: int | None = None,
    ) -> None:
        q0 = _points(before, "before")
        q1 = _points(after, "after", q0.shape[0])
        self.at = scalar(at, "at")
        self.nq = q0.shape[0]
        self.nv = self.nq if nv is None else int(nv)
        zero = frozen(np.zeros(self.nv))
        self._before = (frozen(q0), zero, zero)
        self._after = (frozen(q1), zero, zero)

    def __call__(self, t: float) -> Triple:
        return self._before if t < self.at else self._after


class Quintic(Reference):
    """Point-to-point motion with zero velocity and acceleration at both ends.

    q_d = start + (goal − start) s(τ), τ = (t − t0) / duration clipped to [0, 1],
    s = 10τ³ − 15τ⁴ + 6τ⁵ (the minimum-jerk quintic); before t0 it holds ``start``, after
    t0 + duration it holds ``goal``.

    Args:
        start: initial position, shape (n,).
        goal: final position, shape (n,).
        duration: motion time [s], > 0.
        t0: start time [s].
    """

    def __init__(
        self,
        start: Sequence[float] | np.ndarray,
        goal: Sequence[float] | np.ndarray,
        duration: float,
        t0: float = 0.0,
    ) -> None:
        self._start = frozen(_points(start, "start"))
        self._goal = frozen(_points(goal, "goal", self._start.shape[0]))
        self.duration = scalar(duration, "duration", positive=True)
        self.t0 = scalar(t0, "t0")
        self.nq = self.nv = self._start.shape[0]
        self._delta = self._goal - self._start
        zero = frozen(np.zeros(self.nv))
        self._before = (self._start, zero, zero)
        self._after = (self._goal, zero, zero)

    def __call__(self, t: float) -> Triple:
        T = self.duration
        tau = (t - self.t0) / T
        if tau <= 0.0:
            return self._before
        if tau >= 1.0:
            return self._after
        tau2 = tau * tau
        s = tau2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
        ds = 30.0 * tau2 * (1.0 - tau) ** 2 / T
        dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T)
        d = self._delta
        return self._start + s * d, ds * d, dds * d


class Sinusoid(Reference):
    """q_d = offset + amplitude · sin(ω t + phase), each entry with its own parameters.

    Args:
        amplitude: [rad, m], shape (n,).
        frequency: ω [rad/s], scalar or shape (n,).
        phase: [rad], scalar or shape (n,).
        offset: [rad, m], scalar or shape (n,).
    """

    def __init__(
        self,
        amplitude: Sequence[float] | np.ndarray,
        frequency: float | Sequence[float] | np.ndarray = 1.0,
        phase: float | Sequence[float] | np.ndarray = 0.0,
        offset: float | Sequence[float] | np.ndarray = 0.0,
    ) -> None:
        A = frozen(_points(amplitude, "amplitude"))
        n = A.shape[0]
        w = frozen(self._broadcast(frequency, n, "frequency"))
        self._A = A
        self._w = w
        self._phase = frozen(self._broadcast(phase, n, "phase"))
        self._offset = frozen(self._broadcast(offset, n, "offset"))
        self._Aw = A * w
        self._Aw2 = -A * w * w
        # one frequency for all: ω t is a Python float, one numpy operation fewer per call
        self._omega = float(w[0]) if (w == w[0]).all() else None
        self._hot = (self._omega, self._w, self._phase, self._offset, A, self._Aw, self._Aw2)
        self.nq = self.nv = n

    @staticmethod
    def _broadcast(value: Any, n: int, name: str) -> NDArray[np.float64]:
        if isinstance(value, int | float | np.floating) and not isinstance(value, bool):
            return np.full(n, scalar(value, name))
        return vector(value, n, name)

    def __call__(self, t: float) -> Triple:
        omega, w, phase, offset, A, Aw, Aw2 = self._hot
        angle = phase + omega * t if omega is not None else w * t + phase
        s = np.sin(angle)
        return offset + A * s, Aw * np.cos(angle), Aw2 * s


class Analytic(Reference):
    """A reference from three functions of time: position, velocity and acceleration.

    The outputs are checked at every call (shape and finiteness) and refused with an
    :class:`~pinarm.errors.InputError` naming ``reference``.

    Args:
        position: t -> q_d [rad, m], shape (nq,).
        velocity: t -> v_d [rad/s, m/s], shape (nv,).
        acceleration: t -> a_d [rad/s², m/s²], shape (nv,).
        nq: number of positions.
        nv: number of rates (default nq).
    """

    def __init__(
        self,
        position: Callable[[float], Any],
        velocity: Callable[[float], Any],
        acceleration: Callable[[float], Any],
        nq: int,
        nv: int | None = None,
    ) -> None:
        for name, f in (
            ("position", position),
            ("velocity", velocity),
            ("acceleration", acceleration),
        ):
            if not callable(f):
                raise InputError(name, "a function of time t [s]", describe(f))
        self._f = (position, velocity, acceleration)
        self.nq = int(nq)
        self.nv = self.nq if nv is None else int(nv)

    def __call__(self, t: float) -> Triple:
        position, velocity, acceleration = self._f
        return (
            vector(position(t), self.nq, "reference"),
            vector(velocity(t), self.nv, "reference"),
            vector(acceleration(t), self.nv, "reference"),
        )


def _notes_position(t: float) -> NDArray[np.float64]:
    return np.array([math.sin(t), 0.5 * math.cos(t)])


def _notes_velocity(t: float) -> NDArray[np.float64]:
    return np.array([math.cos(t), -0.5 * math.sin(t)])


def _notes_acceleration(t: float) -> NDArray[np.float64]:
    return np.array([-math.sin(t), -0.5 * math.cos(t)])


def notes_reference() -> Analytic:
    """The notes' eq. (6): θ_d(t) = (sin t, 0.5 cos t) [rad], with its two derivatives."""
    return Analytic(_notes_position, _notes_velocity, _notes_acceleration, 2)


class _Checked(Reference):
    """Any callable t -> (q_d, v_d, a_d), its outputs checked at every call."""

    def __init__(self, function: Callable[[float], Any], nq: int, nv: int) -> None:
        self._function = function
        self.nq = nq
        self.nv = nv

    def __call__(self, t: float) -> Triple:
        out = self._function(t)
        if not isinstance(out, tuple | list) or len(out) != 3:
            raise InputError(
                "reference",
                "a function returning a tuple (q_d, v_d, a_d)",
                f"{describe(out)} at t = {t}",
            )
        q_d, v_d, a_d = out
        return (
            vector(q_d, self.nq, "reference"),
            vector(v_d, self.nv, "reference"),
            vector(a_d, self.nv, "reference"),
        )


def as_reference(reference: Any, nq: int, nv: int | None = None) -> Reference:
    """Turn a set-point, a :class:`Reference` or a callable into a checked reference.

    Args:
        reference: a position (shape (nq,): a :class:`Constant` set-point), a
            :class:`Reference`, or any callable ``t -> (q_d, v_d, a_d)``.
        nq: the number of positions the controller needs.
        nv: the number of rates (default nq).

    Returns:
        A :class:`Reference` of the right sizes; it has been evaluated once at t = 0.

    Raises:
        InputError: naming ``reference``, when its sizes are wrong or it returns wrong shapes.
    """
    nv = nq if nv is None else nv
    if isinstance(reference, Reference):
        if (reference.nq, reference.nv) != (nq, nv):
            raise InputError(
                "reference",
                f"a reference of {nq} positions and {nv} rates",
                f"{type(reference).__name__} of {reference.nq} positions and {reference.nv} rates",
            )
        out = reference
    elif callable(reference):
        out = _Checked(reference, nq, nv)
    elif isinstance(reference, np.ndarray | list | tuple):
        if np.shape(reference) != (nq,):
            raise InputError("reference", f"a set-point of shape ({nq},)", describe(reference))
        out = Constant(vector(reference, nq, "reference"), nv)
    else:
        raise InputError(
            "reference",
            "a set-point array, a pinarm.control Reference or a callable t -> (q_d, v_d, a_d)",
            describe(reference),
        )
    q_d, v_d, a_d = out(0.0)
    if (q_d.shape, v_d.shape, a_d.shape) != ((nq,), (nv,), (nv,)):
        raise InputError(
            "reference",
            f"shapes ({nq},), ({nv},), ({nv},)",
            f"{q_d.shape}, {v_d.shape}, {a_d.shape}",
        )
    return out


class Waypoints(Reference):
    """A C² reference through joint waypoints, at rest at both ends.

    q_d(t) is a spline with q_d(times[i]) = positions[i] and zero velocity and acceleration at
    ``times[0]`` and ``times[-1]``; before the first time it holds the first waypoint, after the
    last one the last waypoint (with zero rates: C² across both ends too).

    - ``kind="quintic"`` (default): the quintic B-spline interpolant with those four end
      conditions (scipy's ``make_interp_spline``, k = 5, two derivatives given at each end),
      C⁴; through two waypoints it is the minimum-jerk :class:`Quintic`.
    - ``kind="cubic"``: a cubic B-spline, C², with one extra knot at the middle of the first and
      of the last interval (at a third and two thirds of it with two waypoints): a cubic
      interpolant has room for one end condition per end, the two knots give the second one
      (the classical two free points of L. Biagiotti and C. Melchiorri, *Trajectory Planning
      for Automatic Machines and Robots*, Springer 2008, §4.4).

    Each interval's polynomial is stored in a power basis about its middle, so that a call is
    one small matrix product (the spline's values agree with scipy's to rounding).

    Args:
        times: waypoint times [s], shape (m,), m >= 2, strictly increasing.
        positions: waypoints [rad, m], shape (m, n).
        kind: ``"quintic"`` or ``"cubic"``.
        max_memory: memory budget of the spline [bytes] (about 256 bytes per waypoint
            coordinate): more waypoints are refused before the spline is built.

    Raises:
        InputError: times not strictly increasing, fewer than two waypoints, shapes that do not
            match, NaN or inf, an unknown kind, times so close that the spline is not finite.
        ResourceLimitError: more waypoints than fit in ``max_memory``.
    """

    KINDS = ("quintic", "cubic")

    def __init__(
        self,
        times: ArrayLike,
        positions: ArrayLike,
        kind: str = "quintic",
        max_memory: float = WAYPOINT_MEMORY,
    ) -> None:
        if kind not in self.KINDS:
            raise InputError("kind", "'quintic' or 'cubic'", describe(kind))
        _fits_in_memory(positions, max_memory)
        t = array(times, 1, "times")
        if t.shape[0] < 2:
            raise InputError("times", "at least two waypoint times", describe(times))
        t = vector(t, t.shape[0], "times")
        steps = np.diff(t)
        if not (steps > 0).all():
            i = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise InputError(
                "times",
                "strictly increasing times [s]",
                f"times[{i}] = {t[i]:g} after times[{i - 1}] = {t[i - 1]:g}",
            )
        p = array(positions, 2, "positions")
        if p.shape[0] != t.shape[0] or p.shape[1] == 0:
            raise InputError(
                "positions",
                f"an array of shape ({t.shape[0]}, n): one row per time, n >= 1",
                describe(positions),
            )
        p = matrix(p, p.shape, "positions")
        self.kind = kind
        self.times = frozen(t)
        self.positions = frozen(p)
        self.nq = self.nv = p.shape[1]
        try:
            spline = _end_at_rest_spline(t, p, 5 if kind == "quintic" else 3)
            knots = np.unique(spline.t)
            middles = (knots[:-1] + knots[1:]) / 2
            with np.errstate(all="ignore"):
                coefficients = _power_basis(spline, middles)
            finite = bool(np.isfinite(coefficients).all())
        except (ValueError, np.linalg.LinAlgError):
            finite = False
        if not finite:
            i = int(np.argmin(steps))
            raise InputError(
                "times",
                "waypoint times far enough apart for a finite spline",
                f"times[{i + 1}] − times[{i}] = {steps[i]:.3g} s",
            )
        self._spline = spline
        self._breaks = knots[1:-1].tolist()  # interval i: knots[i] <= t < knots[i + 1]
        self._middles = middles.tolist()
        self._coefficients = coefficients
        self._degree = spline.k
        zero = frozen(np.zeros(self.nv))
        self._before = (self.positions[0], zero, zero)
        self._after = (self.positions[-1], zero, zero)
        self._t0, self._t1 = float(t[0]), float(t[-1])

    @classmethod
    def fastest(
        cls,
        robot: Any,
        positions: ArrayLike,
        *,
        kind: str = "quintic",
        velocity_limits: Any = "urdf",
        acceleration_limits: ArrayLike | None = None,
        effort_limits: Any = "urdf",
    ) -> Waypoints:
        """Waypoints through ``positions`` without choosing times: the fastest times (from the
        time-optimal timing, stretched uniformly) within the robot's joint velocity,
        acceleration and effort limits, starting at t = 0
        (:func:`pinarm.control.timing.fastest_waypoints`, which says how).

        Args:
            robot: a pinarm Robot with the limits.
            positions: waypoints [rad, m], shape (m, nq), consecutive ones distinct.
            kind: ``"quintic"`` or ``"cubic"``.
            velocity_limits: [rad/s, m/s]: ``"urdf"``, None or shape (nv,), > 0.
            acceleration_limits: [rad/s², m/s²]: None or shape (nv,), > 0.
            effort_limits: [N m, N]: ``"urdf"``, None or shape (nv,), > 0.
        """
        from pinarm.control.timing import fastest_waypoints  # timing builds on this module

        return fastest_waypoints(
            robot,
            positions,
            kind=kind,
            velocity_limits=velocity_limits,
            acceleration_limits=acceleration_limits,
            effort_limits=effort_limits,
        )

    @property
    def spline(self) -> Any:
        """The scipy ``BSpline`` of q_d on [times[0], times[-1]] (vector-valued, shape (n,))."""
        return self._spline

    def __call__(self, t: float) -> Triple:
        if t <= self._t0:
            return self._before
        if t >= self._t1:
            return self._after
        i = bisect.bisect_right(self._breaks, t)
        tau = t - self._middles[i]
        powers = [1.0]
        for _ in range(self._degree):
            powers.append(powers[-1] * tau)
        out = np.dot(powers, self._coefficients[i])
        n = self.nq
        return out[:n], out[n : 2 * n], out[2 * n :]


def _fits_in_memory(positions: ArrayLike, max_memory: float) -> None:
    """ResourceLimitError when the spline through ``positions`` (m, n) would need more than
    ``max_memory`` bytes (about :data:`_BYTES_PER_VALUE` per coordinate), before any check
    or copy of the m × n values."""
    max_memory = scalar(max_memory, "max_memory", positive=True)
    shape = np.shape(positions)
    estimate = float(np.prod(shape)) * _BYTES_PER_VALUE
    if estimate > max_memory:
        m, n = (*shape, 1)[:2] if len(shape) < 2 else shape[:2]
        raise ResourceLimitError(
            "waypoints",
            f"{m} waypoints of {n} coordinates need about {estimate / 2**20:.4g} MiB for "
            "their spline",
            estimate,
            f"max_memory = {max_memory / 2**20:.4g} MiB (Waypoints(max_memory=...))",
        )


def _end_at_rest_spline(t: np.ndarray, p: np.ndarray, k: int) -> Any:
    """The B-spline of degree k (3 or 5) through (t, p) with zero first and second derivatives
    at both ends."""
    zero = np.zeros(p.shape[1])
    at_rest = [(1, zero), (2, zero)]
    knots = None
    if k == 3:
        if t.shape[0] == 2:
            extra = [t[0] + (t[1] - t[0]) / 3, t[0] + 2 * (t[1] - t[0]) / 3]
        else:
            extra = [(t[0] + t[1]) / 2, (t[-2] + t[-1]) / 2]
        inner = np.sort(np.concatenate([t[1:-1], extra]))
        knots = np.concatenate([[t[0]] * 4, inner, [t[-1]] * 4])
    return make_interp_spline(t, p, k=k, t=knots, bc_type=(at_rest, at_rest))


def _power_basis(spline: Any, middles: np.ndarray) -> NDArray[np.float64]:
    """Per interval, the coefficients of τ^j (τ = t − middle) of q_d, v_d and a_d side by side:
    shape (intervals, k + 1, 3n), from the spline's derivatives at the middles (Taylor)."""
    k = spline.k
    derivatives = np.stack([spline(middles, nu=j) for j in range(k + 1)], axis=1)  # (I, k+1, n)
    intervals, _, n = derivatives.shape
    out = np.zeros((intervals, k + 1, 3 * n))
    factorial = [math.factorial(j) for j in range(k + 1)]
    for j in range(k + 1):
        for order in range(3):
            if j + order <= k:
                out[:, j, order * n : (order + 1) * n] = derivatives[:, j + order] / factorial[j]
    out.flags.writeable = False
    return out
