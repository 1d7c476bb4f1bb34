"""Equilibria of M a + C v + g + f_e = S tau: states (q̄, 0) held by a constant effort tau̅.

At v = a = 0 the equation of motion reduces to (notes §27, eq. (13); exam eqs. (9), (21))

    S tau̅ = g(q̄) + K x(q̄)           (gravity plus the springs of the force elements).

* Fully actuated robots (S invertible): every q̄ is a forced equilibrium, with
  tau̅ = S⁻¹ (g(q̄) + K x(q̄)) (:func:`forced_equilibrium`); the unforced ones (tau̅ = 0) are the
  zeros of g + K x (:func:`unforced_equilibria`).
* Underactuated robots: the unactuated rows, S⊥ᵀ (g(q̄) + K x(q̄)) = 0, must vanish. They are
  nv − nu equations in nv unknowns, so the equilibria form families of dimension nu, which
  :func:`forced_equilibria` parametrizes by the actuated coordinates: for each value of them on
  a grid it scans the unactuated coordinates and polishes every sign change with
  ``scipy.optimize.brentq`` (one unactuated coordinate) or ``scipy.optimize.root`` (several),
  then tau̅ follows from the actuated rows. For the Pendubot (exam eq. (21)–(22)) the families
  are q̄2 = −q̄1 ± π/2 with tau̅ = a4 cos q̄1, a4 = g0 (m1 dc1 + m2 l1); for the elastic
  two-mass system (eq. (9)) q̄ = θ̄ + M g0 / K with tau̅ = −M g0.

Revolute coordinates are scanned over [−π, π) and roots are identified modulo 2π; prismatic
ones over their joint limits (or ``bounds``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import product

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from pinarm.analysis._arrays import vector_space_robot
from pinarm.errors import InputError, NotAnEquilibriumError
from pinarm.robot import Robot
from pinarm.validation import describe, floats, vector

#: Residual tolerance on the unactuated rows of g + K x [N or N m].
RESIDUAL_TOL = 1e-9

_PHASE = (np.sqrt(5.0) - 1.0) / 2.0 - 0.5  # grid offset, a fraction of a step


@dataclass(frozen=True)
class Equilibria:
    """Equilibrium configurations and the constant efforts that hold them.

    Attributes:
        q: configurations q̄, shape (k, nq) [rad or m].
        tau: efforts tau̅, shape (k, nu) [N m or N].
        parameter: the free parameter of each point (the actuated coordinates for
            :func:`forced_equilibria`, empty columns otherwise), shape (k, p).
        residual: ‖S tau̅ − g(q̄) − K x(q̄)‖∞ of each point, shape (k,) [N or N m].
        free: indices (in q) of the free coordinates, shape (p,).
    """

    q: np.ndarray
    tau: np.ndarray
    parameter: np.ndarray
    residual: np.ndarray
    free: tuple[int, ...]

    def __len__(self) -> int:
        return self.q.shape[0]


def static_force(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """g(q) + K x(q): the joint force an equilibrium at q must balance [N or N m], shape (nv,)."""
    q = vector(q, robot.nq, "q")
    return robot.g(q) + robot.force_element_force(q, np.zeros(robot.nv))


def _split(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    actuated = np.flatnonzero(robot.S.any(axis=1))
    unactuated = np.flatnonzero(~robot.S.any(axis=1))
    return actuated, unactuated


def unactuated_residual(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """The unactuated rows of g(q) + K x(q), shape (nv − nu,): zero exactly at equilibria."""
    _, unactuated = _split(robot)
    return static_force(robot, q)[unactuated]


def forced_equilibrium(
    robot: Robot, q: ArrayLike, tol: float = RESIDUAL_TOL
) -> NDArray[np.float64]:
    """tau̅ holding q̄ = q at rest: the solution of S tau̅ = g(q̄) + K x(q̄), shape (nu,).

    For fully actuated robots this is g(q̄) + K x(q̄) (notes eq. (13)).

    Raises:
        NotAnEquilibriumError: an underactuated robot whose unactuated rows of g + K x do not
            vanish at q (no constant tau̅ holds it).
    """
    vector_space_robot(robot)
    force = static_force(robot, q)
    tau = np.linalg.lstsq(robot.S, force, rcond=None)[0]
    residual = float(np.max(np.abs(robot.S @ tau - force)))
    if residual > tol * max(1.0, float(np.max(np.abs(force)))):
        a = robot.aba(q, np.zeros(robot.nv), tau)
        raise NotAnEquilibriumError(
            "q",
            float(np.max(np.abs(a))),
            f"the unactuated rows of g + K x are {unactuated_residual(robot, q).tolist()}",
        )
    return np.asarray(tau, dtype=np.float64)


def _is_revolute(robot: Robot, index: int) -> bool:
    model = robot.model
    for jid in range(1, model.njoints):
        if model.idx_vs[jid] == index and model.nvs[jid] == 1:
            name = model.joints[jid].shortname()
            return name.startswith("JointModelR") and not name.startswith("JointModelRUB")
    return False


def _ranges(
    robot: Robot, indices: Sequence[int] | np.ndarray, bounds: dict[int, tuple[float, float]] | None
) -> list[tuple[float, float, bool]]:
    out = []
    for i in indices:
        if bounds and i in bounds:
            lo, hi = bounds[i]
            out.append((float(lo), float(hi), False))
        elif _is_revolute(robot, i):
            out.append((-np.pi, np.pi, True))
        else:
            lo = float(robot.model.lowerPositionLimit[i])
            hi = float(robot.model.upperPositionLimit[i])
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                lo, hi = -1.0, 1.0
            out.append((lo, hi, False))
    return out


def _wrap(x: float) -> float:
    return float((x + np.pi) % (2 * np.pi) - np.pi)


def _dedupe(points: list[np.ndarray], periodic: np.ndarray, tol: float) -> list[np.ndarray]:
    kept: list[np.ndarray] = []
    for p in points:
        for k in kept:
            d = p - k
            d[periodic] = (d[periodic] + np.pi) % (2 * np.pi) - np.pi
            if np.max(np.abs(d)) <= tol:
                break
        else:
            kept.append(p)
    return kept


def _solve_unactuated(
    robot: Robot,
    q: np.ndarray,
    unactuated: np.ndarray,
    ranges: list[tuple[float, float, bool]],
    n_grid: int,
    xtol: float,
) -> list[np.ndarray]:
    periodic = np.array([r[2] for r in ranges])

    def residual(z: np.ndarray) -> NDArray[np.float64]:
        trial = q.copy()
        trial[unactuated] = z
        return unactuated_residual(robot, trial)

    roots: list[np.ndarray] = []
    if unactuated.size == 1:
        lo, hi, per = ranges[0]
        if per:
            # An irrational phase keeps the grid off the nice angles where roots often sit (a
            # root exactly on a grid point shows no sign change amid rounding noise); the last
            # interval closes the circle.
            step = (hi - lo) / n_grid
            grid = lo + step * (_PHASE + np.arange(n_grid + 1))
        else:
            grid = np.linspace(lo, hi, n_grid + 1)
        values = np.array([residual(np.array([z]))[0] for z in grid])
        for k in range(n_grid):
            a, b = values[k], values[k + 1]
            if a == 0.0:
                roots.append(np.array([grid[k]]))
            elif a * b < 0.0:
                z = optimize.brentq(
                    lambda s: residual(np.array([s]))[0], grid[k], grid[k + 1], xtol=xtol
                )
                roots.append(np.array([z]))
        if values[-1] == 0.0:
            roots.append(np.array([grid[-1]]))
    else:
        axes = [
            np.linspace(lo, hi, max(3, round(n_grid ** (1 / unactuated.size))))
            for lo, hi, _ in ranges
        ]
        for start in product(*axes):
            sol = optimize.root(residual, np.array(start), tol=xtol)
            if sol.success:  # polish once more from the converged point
                sol = optimize.root(residual, sol.x, method="lm", tol=xtol)
            if sol.success and np.max(np.abs(residual(sol.x))) <= RESIDUAL_TOL:
                roots.append(np.array(sol.x))
    wrapped = []
    for z in roots:
        z = z.copy()
        z[periodic] = [_wrap(s) for s in z[periodic]]
        wrapped.append(z)
    return _dedupe(wrapped, periodic, 1e3 * xtol if unactuated.size == 1 else 1e-6)


def forced_equilibria(
    robot: Robot,
    free_values: ArrayLike,
    *,
    n_grid: int = 72,
    bounds: dict[int, tuple[float, float]] | None = None,
    xtol: float = 1e-13,
) -> Equilibria:
    """The equilibrium families of an underactuated robot, sampled at given actuated coordinates.

    Args:
        robot: a robot with nq = nv.
        free_values: values of the actuated coordinates (in their velocity order) [rad or m],
            shape (k, nu) or (k,) when nu = 1.
        n_grid: number of grid intervals scanned per unactuated coordinate (72 intervals of 5°
            over [−π, π) for revolute joints); several unactuated coordinates share
            ``n_grid`` starting points in total for ``scipy.optimize.root``.
        bounds: ``{index: (lo, hi)}`` scan ranges overriding the defaults.
        xtol: root tolerance [rad or m].

    Returns:
        :class:`Equilibria`, every point found (several per free value: the Pendubot has two,
        link 2 up and down), sorted by free value then by the unactuated coordinates.
    """
    vector_space_robot(robot)
    actuated, unactuated = _split(robot)
    values = floats(free_values, "free_values", f"values of shape (k, {actuated.size})")
    if values.ndim == 1 and actuated.size == 1:
        values = values[:, None]
    if values.ndim != 2 or values.shape[1] != actuated.size or not np.isfinite(values).all():
        raise InputError(
            "free_values", f"finite values of shape (k, {actuated.size})", describe(free_values)
        )
    qs, taus, params, residuals = [], [], [], []
    if unactuated.size == 0:
        for value in values:
            q = np.zeros(robot.nq)
            q[actuated] = value
            tau = forced_equilibrium(robot, q)
            qs.append(q)
            taus.append(tau)
            params.append(value)
            residuals.append(float(np.max(np.abs(robot.S @ tau - static_force(robot, q)))))
    else:
        ranges = _ranges(robot, unactuated, bounds)
        for value in values:
            q = np.zeros(robot.nq)
            q[actuated] = value
            for z in _solve_unactuated(robot, q, unactuated, ranges, n_grid, xtol):
                point = q.copy()
                point[unactuated] = z
                force = static_force(robot, point)
                tau = np.linalg.lstsq(robot.S[actuated], force[actuated], rcond=None)[0]
                qs.append(point)
                taus.append(np.atleast_1d(tau))
                params.append(value)
                residuals.append(float(np.max(np.abs(robot.S @ tau - force))))
    order = sorted(range(len(qs)), key=lambda i: (tuple(params[i]), tuple(qs[i])))
    qs = [qs[i] for i in order]
    taus = [taus[i] for i in order]
    params = [params[i] for i in order]
    residuals = [residuals[i] for i in order]
    k = len(qs)
    return Equilibria(
        q=np.array(qs).reshape(k, robot.nq),
        tau=np.array(taus).reshape(k, robot.nu),
        parameter=np.array(params).reshape(k, actuated.size),
        residual=np.array(residuals),
        free=tuple(int(i) for i in actuated),
    )


def unforced_equilibria(
    robot: Robot,
    *,
    n_starts: int = 64,
    rng: np.random.Generator | None = None,
    xtol: float = 1e-12,
) -> Equilibria:
    """Configurations q̄ with g(q̄) + K x(q̄) = 0 (rest with tau̅ = 0), from multi-start root finding.

    Starting points are a grid of 8 points per coordinate for robots with nq <= 2, else
    ``n_starts`` random configurations; each is polished with ``scipy.optimize.root``
    (Levenberg–Marquardt, which also handles the continua of equilibria of arms whose wrist
    joints feel no gravity: it returns one point of each continuum it reaches).

    Returns:
        :class:`Equilibria` with tau̅ = 0 (points deduplicated modulo 2π on revolute joints).
    """
    vector_space_robot(robot)
    rng = np.random.default_rng(0) if rng is None else rng
    n = robot.nq
    ranges = _ranges(robot, range(n), None)
    periodic = np.array([r[2] for r in ranges])
    if n <= 2:
        axes = [
            np.linspace(lo, hi, 9)[:-1] if per else np.linspace(lo, hi, 8) for lo, hi, per in ranges
        ]
        starts = [np.array(s) for s in product(*axes)]
    else:
        starts = [robot.random_configuration(rng) for _ in range(n_starts)]
    found = []
    for start in starts:
        sol = optimize.root(lambda z: static_force(robot, z), start, method="lm", tol=xtol)
        if np.max(np.abs(static_force(robot, sol.x))) <= 1e3 * RESIDUAL_TOL:
            z = np.array(sol.x)
            z[periodic] = [_wrap(s) for s in z[periodic]]
            found.append(z)
    points = _dedupe(found, periodic, 1e-6)
    points.sort(key=lambda p: tuple(p.round(9).tolist()))
    k = len(points)
    q = np.array(points).reshape(k, n)
    residual = np.array([float(np.max(np.abs(static_force(robot, p)))) for p in q])
    return Equilibria(q, np.zeros((k, robot.nu)), np.zeros((k, 0)), residual, ())


def is_equilibrium(robot: Robot, q: ArrayLike, tau: ArrayLike, tol: float = 1e-8) -> bool:
    """Whether (q, v = 0) stays at rest under tau: ‖aba(q, 0, tau)‖∞ ≤ tol [m/s², rad/s²]."""
    q = vector(q, robot.nq, "q")
    a = robot.aba(q, np.zeros(robot.nv), tau)
    return bool(np.max(np.abs(a)) <= tol)


__all__ = [
    "Equilibria",
    "forced_equilibria",
    "forced_equilibrium",
    "is_equilibrium",
    "static_force",
    "unactuated_residual",
    "unforced_equilibria",
]
