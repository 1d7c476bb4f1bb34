"""Time-optimal timing of a joint path within velocity, acceleration and effort limits.

:func:`time_optimal` finds the fastest s(t) along a :class:`~pinarm.control.paths.JointPath`,
at rest at both ends, with TOPP-RA (H. Pham and Q.-C. Pham, "A New Approach to Time-Optimal
Path Parameterization Based on Reachability Analysis", IEEE T-RO 34(3), 2018; the ``toppra``
package). On the path q(s), with x = ṡ² and u = s̈ (Pham & Pham eq. (2)),

    v = q'(s) ṡ,   a = q'(s) u + q''(s) x,
    τ = M(q) a + C(q, v) v + g(q) + f_e(q, v) = A(s) u + B(s) x + c(s) + D q'(s) ṡ,

linear in (u, x) except for the viscous term D q' ṡ of the force elements (the Panda's URDF
damping): it enters toppra's effort constraint as a known offset at each gridpoint, taken from
the previous solution's ṡ, and the check below closes the loop.

toppra enforces the limits at its gridpoints (collocation for the velocities, its
first-order interpolation for the accelerations and efforts); the constant-s̈ timing between
gridpoints lets peaks through (up to 1.002× the velocity limit measured on Panda paths at
401 gridpoints). Here the
result is sampled every ``check_dt`` [s] and each limit that a sample exceeds is tightened by
the ratio found, for that joint only, and the timing solved again, until every sample is
within the limits: the result holds them at 1 kHz at the cost of a slightly longer duration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.paths import JointPath
from pinarm.control.references import Reference, Triple, Waypoints
from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.validation import describe, floats, frozen

__all__ = [
    "CHECK_DT",
    "GRIDPOINTS",
    "KINDS",
    "ROUNDING",
    "ROUNDS",
    "STRETCH",
    "BindingPart",
    "LimitRatios",
    "TimeOptimal",
    "fastest_waypoints",
    "time_optimal",
]

GRIDPOINTS = 401
"""Default number of toppra gridpoints along s (the waypoints' s are added to them)."""
CHECK_DT = 1e-3
"""Default sample period of the limit check [s] (1 kHz)."""
ROUNDS = 12
"""How many times the timing is solved again at most while a sample exceeds a limit."""
_MARGIN = 1e-4  # a tightened limit goes that far below the ratio that exceeded it
ROUNDING = 1e-9
"""A sample holds a limit when |x| <= (1 + ROUNDING) · limit (toppra's LPs solve to rounding)."""
KINDS = ("velocity", "acceleration", "effort")


@dataclass(frozen=True)
class BindingPart:
    """A stretch of the timing where one limit is (nearly) reached.

    Attributes:
        kind: ``"velocity"``, ``"acceleration"`` or ``"effort"``.
        joint: the velocity coordinate's name (its joint).
        s_start: the path parameter where the stretch starts, in [0, 1].
        s_end: where it ends.
        t_start: the time where it starts [s].
        t_end: where it ends [s].
        ratio: the largest |value| / limit over the stretch.
    """

    kind: str
    joint: str
    s_start: float
    s_end: float
    t_start: float
    t_end: float
    ratio: float


@dataclass(frozen=True)
class LimitRatios:
    """|v_i| / v_max,i, |a_i| / a_max,i and |τ_i| / τ_max,i at sample times (0 without a limit).

    Attributes:
        t: sample times [s], shape (m,).
        s: the path parameter at those times, shape (m,).
        velocity: velocity ratios, shape (m, nv).
        acceleration: acceleration ratios, shape (m, nv).
        effort: effort ratios (efforts by ``robot.rnea``, force elements included), (m, nv).
        names: the velocity coordinates' names, shape (nv,).
    """

    t: NDArray[np.float64]
    s: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    effort: NDArray[np.float64]
    names: tuple[str, ...]

    def peak(self) -> dict[str, float]:
        """The largest ratio of each kind over every sample and joint."""
        return {kind: float(getattr(self, kind).max(initial=0.0)) for kind in KINDS}

    def binding(self, threshold: float = 0.99) -> tuple[BindingPart, ...]:
        """The stretches where a limit binds, in the order of the path.

        At each sample the largest ratio names its limit (kind and joint) when it is at least
        ``threshold``; samples below it are skipped, and the samples that name the same limit
        one after the other (skipped ones aside) form one part.
        """
        stacked = np.stack([self.velocity, self.acceleration, self.effort], axis=1)  # (m, 3, nv)
        flat = stacked.reshape(stacked.shape[0], -1)
        best = flat.argmax(axis=1)
        value = flat[np.arange(flat.shape[0]), best]
        keep = np.flatnonzero(value >= threshold)
        nv = len(self.names)
        parts = []
        for run in np.split(keep, np.flatnonzero(np.diff(best[keep]) != 0) + 1):
            if run.size == 0:
                continue
            first, last = int(run[0]), int(run[-1])
            kind, joint = divmod(int(best[first]), nv)
            parts.append(
                BindingPart(
                    KINDS[kind],
                    self.names[joint],
                    float(self.s[first]),
                    float(self.s[last]),
                    float(self.t[first]),
                    float(self.t[last]),
                    float(value[run].max()),
                )
            )
        return tuple(parts)


class TimeOptimal(Reference):
    """A joint path timed by :func:`time_optimal`: (q_d, v_d, a_d) at time t.

    Between gridpoints s̈ is constant (toppra's ``ParametrizeConstAccel``), on intervals closed on
    the left: at t = 0 the velocity is zero and the acceleration the first interval's; before
    t = 0 it holds the path's start, from ``duration`` on its end, at rest.

    Attributes:
        path: the :class:`~pinarm.control.paths.JointPath`.
        duration: the motion time [s].
        gridpoints: the path parameters s_k of the timing, shape (N + 1,).
        sd: ṡ at the gridpoints [1/s], shape (N + 1,); 0 at both ends.
        times: the time at each gridpoint [s], shape (N + 1,).
        velocity_limits: the limits held [rad/s, m/s], shape (nv,); inf where none.
        acceleration_limits: [rad/s², m/s²], shape (nv,); inf where none.
        effort_limits: [N m, N], shape (nv,); inf where none.
        factors: the factors toppra's limits were scaled by so that the 1 kHz samples hold the
            limits, shape (3, nv) (rows velocity, acceleration, effort; 1 where untouched).
        rounds: how many times the timing was solved.
    """

    def __init__(
        self,
        path: JointPath,
        gridpoints: np.ndarray,
        sd: np.ndarray,
        limits: np.ndarray,
        factors: np.ndarray,
        rounds: int,
    ) -> None:
        self.path = path
        self.nq = self.nv = path.nq
        self.gridpoints = frozen(gridpoints)
        self.sd = frozen(sd)
        ds = np.diff(gridpoints)
        self._u = frozen((sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds))
        times = np.concatenate([[0.0], np.cumsum(2 * ds / (sd[:-1] + sd[1:]))])
        self.times = frozen(times)
        self.duration = float(times[-1])
        self.velocity_limits, self.acceleration_limits, self.effort_limits = (
            frozen(x) for x in limits
        )
        self.factors = frozen(factors)
        self.rounds = rounds
        zero = frozen(np.zeros(self.nv))
        self._before = (path.waypoints[0], zero, zero)
        self._after = (path.waypoints[-1], zero, zero)

    def _parameter(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """s, ṡ, s̈ at times t in [0, duration], shape (m,) each."""
        i = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self._u.shape[0] - 1)
        dt = t - self.times[i]
        u = self._u[i]
        s = np.clip(self.gridpoints[i] + dt * (self.sd[i] + 0.5 * u * dt), 0.0, 1.0)
        return s, self.sd[i] + u * dt, u

    def sample(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q_d, v_d, a_d at the times t [s], shape (m,): three arrays of shape (m, nq)."""
        times = floats(t, "t", "a 1-D array of times [s]")
        if times.ndim != 1 or not np.isfinite(times).all():
            raise InputError("t", "a 1-D array of finite times [s]", describe(t))
        inside = np.clip(times, 0.0, self.duration)
        s, sd, sdd = self._parameter(inside)
        spline = self.path.spline
        d1 = spline(s, 1)
        q = spline(s)
        v = d1 * sd[:, None]
        a = d1 * sdd[:, None] + spline(s, 2) * (sd * sd)[:, None]
        q[times >= self.duration] = self.path.waypoints[-1]
        outside = (times < 0.0) | (times >= self.duration)  # rates right-continuous in t
        v[outside] = 0.0
        a[outside] = 0.0
        return q, v, a

    def __call__(self, t: float) -> Triple:
        if t < 0.0:
            return self._before
        if t >= self.duration:
            return self._after
        q, v, a = self.sample(np.array([t]))
        return q[0], v[0], a[0]

    def ratios(self, robot: Robot, dt: float = CHECK_DT) -> LimitRatios:
        """The limit ratios every ``dt`` [s] from 0 to ``duration`` (both included)."""
        return _ratios(robot, self, dt)


def _ratios(robot: Robot, timing: TimeOptimal, dt: float) -> LimitRatios:
    steps = math.ceil(timing.duration / dt - 1e-9)
    t = np.minimum(np.arange(steps + 1) * dt, timing.duration)
    q, v, a = timing.sample(t)
    limited = bool(np.isfinite(timing.effort_limits).any())
    tau = robot.rnea(q, v, a) if limited else np.zeros_like(v)  # no limit: ratios 0 anyway
    s = timing._parameter(t)[0]
    return LimitRatios(
        t,
        s,
        np.abs(v) / timing.velocity_limits,
        np.abs(a) / timing.acceleration_limits,
        np.abs(tau) / timing.effort_limits,
        robot.limits.v_names,
    )


def _limits(value: Any, name: str, robot: Robot, urdf: np.ndarray | None) -> np.ndarray:
    """A limit argument as shape (nv,), inf where there is none."""
    nv = robot.nv
    if value is None:
        return np.full(nv, np.inf)
    if isinstance(value, str):
        if value != "urdf" or urdf is None:
            expected = (
                "'urdf', None or an array of shape (nv,)"
                if urdf is not None
                else ("None or an array of shape (nv,)")
            )
            raise InputError(name, expected, describe(value))
        if not robot.info.urdf_limits:
            raise InputError(
                name,
                "explicit limits (an array of shape (nv,)) or None",
                "'urdf'",
                f"{robot.name} declares no limits: its URDF's <limit> values are placeholders "
                "(urdf_limits = false)",
            )
        return np.array(urdf, dtype=np.float64)
    limits = floats(value, name, f"an array of shape ({nv},) of limits > 0")
    if limits.shape != (nv,):
        raise InputError(name, f"an array of shape ({nv},)", describe(value))
    if not (limits > 0).all():  # NaN fails too
        i = int(np.flatnonzero(~(limits > 0))[0])
        raise InputError(
            name,
            "limits > 0 (inf where there is none)",
            f"{limits[i]} for {robot.limits.v_names[i]}",
        )
    return limits


def _effort_constraint(robot: Robot) -> Any:
    """toppra's ``JointTorqueConstraint`` on the rigid-body dynamics plus the springs and the
    Coulomb friction of the force elements (its ``fs_coef``); ``constraint.limit(tau_max,
    offset)`` sets the limits [N m, N], shape (nv,), and the damping term at the gridpoints,
    shape (N + 1, nv), added to its c(s). Its coefficients a, b, c are computed once (the first
    solve) and kept: one constraint serves one path and one grid."""
    from toppra.constraint import (
        DiscretizationType,
        JointTorqueConstraint,
        canlinear_colloc_to_interpolate,
    )

    model, data = robot.model, robot.model.createData()
    elements = robot.force_elements
    springs = elements.stiffness if elements.stiffness.any() else None

    def inverse_dynamics(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        tau = pin.rnea(model, data, q, v, a)
        if springs is not None:
            tau = tau + springs @ q[elements.q_index]
        return tau

    class Effort(JointTorqueConstraint):
        offset: np.ndarray
        _rigid: Any = None

        def limit(self, tau_max: np.ndarray, offset: np.ndarray) -> None:
            self.tau_lim = np.column_stack([-tau_max, tau_max])
            self.offset = offset

        def compute_constraint_params(self, path: Any, gridpoints: np.ndarray) -> Any:
            if self._rigid is None:
                self._rigid = super().compute_constraint_params(path, gridpoints)
            a, b, c, F, _, _, _ = self._rigid
            g = np.concatenate([self.tau_lim[:, 1], -self.tau_lim[:, 0]])
            return canlinear_colloc_to_interpolate(
                a, b, c + self.offset, F, g, None, None, gridpoints, identical=True
            )

    nv = robot.nv
    limits = np.column_stack([-np.ones(nv), np.ones(nv)])
    return Effort(inverse_dynamics, limits, elements.coulomb, DiscretizationType.Collocation)


class _Solver:
    """TOPP-RA on one path and grid: ``solver(limits, offset)`` gives ṡ at the gridpoints with
    the limits (rows velocity, acceleration, effort; inf where none) and the damping offset, or
    None when toppra finds no timing. toppra's path and effort coefficients are built once."""

    def __init__(self, robot: Robot, path: JointPath, gridpoints: np.ndarray) -> None:
        import toppra

        self._algorithm = toppra.algorithm.TOPPRA
        self._path = toppra.SplineInterpolator(path.s, path.waypoints)
        self._grid = gridpoints
        self._effort = _effort_constraint(robot)

    def __call__(self, limits: np.ndarray, offset: np.ndarray) -> np.ndarray | None:
        from toppra.constraint import JointAccelerationConstraint, JointVelocityConstraint

        velocity, acceleration, effort = (np.where(np.isfinite(x), x, _UNBOUNDED) for x in limits)
        constraints: list[Any] = [JointVelocityConstraint(np.column_stack([-velocity, velocity]))]
        if np.isfinite(limits[1]).any():
            constraints.append(
                JointAccelerationConstraint(np.column_stack([-acceleration, acceleration]))
            )
        if np.isfinite(limits[2]).any():
            self._effort.limit(effort, offset)
            constraints.append(self._effort)
        algorithm = self._algorithm(constraints, self._path, gridpoints=self._grid)
        _, sd, _, _ = algorithm.compute_parameterization(0.0, 0.0, return_data=True)
        if sd is None or not np.isfinite(sd).all():
            return None
        return np.maximum(np.asarray(sd, dtype=np.float64), 0.0)


_UNBOUNDED = 1e12  # what an absent limit becomes in toppra's linear programs


def _infeasible(
    robot: Robot, path: JointPath, gridpoints: np.ndarray, effort: np.ndarray
) -> InputError:
    """The error for a path toppra cannot time: the first gridpoint where holding the path at
    rest needs more than the effort limits, if there is one."""
    q = path(gridpoints)
    static = np.abs(robot.rnea(q, np.zeros_like(q), np.zeros_like(q))) / effort
    names = robot.limits.v_names
    if (static > 1.0).any():
        k, i = (int(x) for x in np.argwhere(static > 1.0)[0])
        return InputError(
            "effort_limits",
            "effort limits above the efforts that hold the path against gravity and springs",
            f"{names[i]} needs |τ| = {static[k, i] * effort[i]:.4g} at rest at s = "
            f"{gridpoints[k]:.4g} (q = {np.round(q[k], 4).tolist()}), beyond its limit "
            f"{effort[i]:.4g}",
            "no timing can follow this path",
        )
    return InputError(
        "path",
        "a path that some timing can follow within the limits",
        "a path for which TOPP-RA found no controllable path velocity",
        "check the limits; more gridpoints may help",
    )


def time_optimal(
    robot: Robot,
    path: JointPath,
    *,
    velocity_limits: ArrayLike | str | None = "urdf",
    acceleration_limits: ArrayLike | None = None,
    effort_limits: ArrayLike | str | None = "urdf",
    gridpoints: int = GRIDPOINTS,
    check_dt: float = CHECK_DT,
) -> TimeOptimal:
    """The fastest timing of ``path`` within joint velocity, acceleration and effort limits.

    TOPP-RA (toppra) on ``gridpoints`` evenly spaced values of s plus the waypoints' own; efforts
    are ``robot.rnea`` (force elements included); at rest at both ends. The result is sampled
    every ``check_dt`` and re-timed with tightened limits until every sample holds them (see
    the module's notes), at most ``ROUNDS`` times.

    Args:
        robot: a robot whose configuration is a vector (nq = nv), fully actuated when efforts are
            limited.
        path: the geometric path, of robot.nq coordinates.
        velocity_limits: [rad/s, m/s]: ``"urdf"`` (``robot.limits.velocity``), None (none) or
            shape (nv,), > 0 (inf: none on that joint).
        acceleration_limits: [rad/s², m/s²]: None (none; a URDF declares no accelerations) or
            shape (nv,), > 0.
        effort_limits: [N m, N]: ``"urdf"`` (``robot.limits.effort``), None or shape (nv,), > 0.
        gridpoints: number of evenly spaced gridpoints along s, >= 10.
        check_dt: sample period of the limit check [s], > 0.

    Returns:
        A :class:`TimeOptimal` reference (``.duration``, ``(q_d, v_d, a_d) = timing(t)``).

    Raises:
        InputError: naming the argument: a wrong robot or path, limits that are not > 0,
            ``"urdf"`` on a robot that declares no limits, no limit at all; naming
            ``effort_limits``, the joint and s when the path cannot be held at rest within them;
            naming ``path`` when toppra finds no timing otherwise.
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm Robot", describe(robot))
    if not isinstance(path, JointPath):
        raise InputError("path", "a pinarm.control.JointPath", describe(path))
    if robot.nq != robot.nv or path.nq != robot.nq:
        raise InputError(
            "path",
            f"a path of {robot.nq} coordinates on a robot whose configuration is a vector "
            f"(nq = nv; {robot.name} has nq = {robot.nq}, nv = {robot.nv})",
            f"a path of {path.nq} coordinates",
        )
    if (
        isinstance(gridpoints, bool)
        or not isinstance(gridpoints, int | np.integer)
        or gridpoints < 10
    ):
        raise InputError("gridpoints", "an integer >= 10", describe(gridpoints))
    if not (isinstance(check_dt, int | float) and math.isfinite(check_dt) and check_dt > 0):
        raise InputError("check_dt", "a sample period > 0 [s]", describe(check_dt))
    urdf = robot.limits
    limits = np.array(
        [
            _limits(velocity_limits, "velocity_limits", robot, urdf.velocity),
            _limits(acceleration_limits, "acceleration_limits", robot, None),
            _limits(effort_limits, "effort_limits", robot, urdf.effort),
        ]
    )
    if not np.isfinite(limits).any():
        raise InputError(
            "velocity_limits",
            "at least one finite velocity, acceleration or effort limit",
            "no limit at all (the fastest timing would take no time)",
        )
    if np.isfinite(limits[2]).any() and robot.nu != robot.nv:
        raise InputError(
            "effort_limits",
            f"None on an underactuated robot ({robot.name}: {robot.nu} of {robot.nv} joints "
            "actuated; its passive joints cannot follow an arbitrary path)",
            describe(effort_limits),
        )
    grid = np.union1d(np.linspace(0.0, 1.0, int(gridpoints)), path.s)
    damping = robot.force_elements.damping
    has_damping = bool(damping.any())  # its offset: from the previous solve's ṡ, else zero
    slope = path(grid, 1)
    factors = np.ones((3, robot.nv))
    offset = np.zeros((grid.shape[0], robot.nv))
    solve = _Solver(robot, path, grid)
    for rounds in range(1, ROUNDS + 1):
        sd = solve(factors * limits, offset)
        if sd is None:
            raise _infeasible(robot, path, grid, limits[2])
        timing = TimeOptimal(path, grid, sd, limits, factors, rounds)
        found = _ratios(robot, timing, check_dt)
        peaks = np.array(
            [x.max(axis=0) for x in (found.velocity, found.acceleration, found.effort)]
        )
        over = peaks > 1.0 + ROUNDING
        if not over.any():
            return timing
        factors[over] *= (1.0 - _MARGIN) / peaks[over]
        if has_damping:
            offset = (slope @ damping.T) * sd[:, None]
    raise InputError(
        "gridpoints",
        f"a grid fine enough for the timing to hold the limits within {ROUNDS} re-timings",
        f"{gridpoints} gridpoints (peak ratios {peaks.max(axis=1).tolist()})",
    )


STRETCH = 1e3
"""The largest uniform stretch :func:`fastest_waypoints` tries on the time-optimal times."""


def fastest_waypoints(
    robot: Robot,
    positions: ArrayLike,
    *,
    kind: str = "quintic",
    velocity_limits: ArrayLike | str | None = "urdf",
    acceleration_limits: ArrayLike | None = None,
    effort_limits: ArrayLike | str | None = "urdf",
    check_dt: float = CHECK_DT,
) -> Waypoints:
    """:class:`~pinarm.control.references.Waypoints` through ``positions`` with times chosen
    within the limits: the times at which the :func:`time_optimal` timing of the
    :class:`~pinarm.control.paths.JointPath` through them passes them, stretched by the one
    factor k that makes the Waypoints spline (another curve through the same points, at rest at
    both ends only) the fastest that holds the limits at every ``check_dt`` (k found to 1e-4 by
    bisection; the efforts are not monotone in k, and the bisection takes the limits as such).

    Args:
        robot: as for :func:`time_optimal`.
        positions: waypoints [rad, m], shape (m, nq), m >= 2, consecutive ones distinct.
        kind: the Waypoints spline, ``"quintic"`` or ``"cubic"``.
        velocity_limits: as for :func:`time_optimal`.
        acceleration_limits: as for :func:`time_optimal`.
        effort_limits: as for :func:`time_optimal`.
        check_dt: as for :func:`time_optimal`.

    Raises:
        InputError: as :func:`time_optimal` and :class:`~pinarm.control.paths.JointPath` do;
            naming ``effort_limits`` when no stretch up to ``STRETCH`` holds them.
    """
    if kind not in Waypoints.KINDS:
        raise InputError("kind", "'quintic' or 'cubic'", describe(kind))
    try:
        path = JointPath(positions)
    except InputError as error:
        raise InputError("positions", error.expected, error.received) from None
    timing = time_optimal(
        robot,
        path,
        velocity_limits=velocity_limits,
        acceleration_limits=acceleration_limits,
        effort_limits=effort_limits,
        check_dt=check_dt,
    )
    limits = np.array([timing.velocity_limits, timing.acceleration_limits, timing.effort_limits])[
        :, None, :
    ]
    times = timing.times[np.searchsorted(timing.gridpoints, path.s)]

    def peak(k: float) -> float:
        reference = Waypoints(k * times, path.waypoints, kind)
        duration = float(k * times[-1])
        t = np.minimum(np.arange(math.ceil(duration / check_dt - 1e-9) + 1) * check_dt, duration)
        spline = reference.spline
        q, v, a = spline(t), spline(t, 1), spline(t, 2)
        return float((np.abs(np.array([v, a, robot.rnea(q, v, a)])) / limits).max())

    low, high = 1.0, 1.0
    if peak(1.0) > 1.0:
        while peak(high) > 1.0:
            low, high = high, 2.0 * high
            if high > STRETCH:
                raise InputError(
                    "effort_limits",
                    "limits that the Waypoints spline can hold when slowed down",
                    f"limits exceeded with the time-optimal times stretched {STRETCH:g} times",
                )
    else:
        while peak(low) <= 1.0 and low > 1.0 / STRETCH:
            low, high = low / 2.0, low
    while high / low > 1.0 + 1e-4:
        middle = math.sqrt(low * high)
        low, high = (low, middle) if peak(middle) <= 1.0 else (middle, high)
    return Waypoints(high * times, path.waypoints, kind)
