"""Simulation of a robot under holonomic constraints h(q) = 0 (MLS §6.1), e.g. the slot.

The constrained forward dynamics follow Gauss's principle of least constraint: the acceleration
is the one closest, in the metric of M(q), to the unconstrained a_free = M⁻¹ (τ − n) among those
that keep the constraint,

    minimize    ½ (a − a_free)ᵀ M (a − a_free)         (= ½ aᵀ M a + (n − τ)ᵀ a + const)
    subject to  G a = −Ġ v − 2ω ḣ − ω² h                (G = ∂h/∂q, ḣ = G v; Baumgarte)

solved as an equality-constrained proxsuite QP (:class:`pinarm.qp.DenseQP`, built once,
warm-started). Its KKT conditions M a + n − τ + Gᵀ y = 0 are the constrained equations of motion

    M(q) a + C(q, v) v + g(q) + f_e(q, v) = τ − Gᵀ λ,      λ = y,

so λ is the force the robot exerts on the constraint along the rows of G (for the slot: the
normal force of the tip on the slot along n [N], MLS's λ in eq. (4.63)); the constraint's
reaction on the robot is −Gᵀ λ.

Drift: the acceleration-level constraint holds to the QP tolerance, the position level only
through integration. Baumgarte's terms (ω = 20 rad/s by default) pull h and ḣ back to zero, and
after every step the state is projected back onto h = 0, G v = 0 (minimum-norm Newton steps),
which keeps |h| at rounding level (< 1e-12 m for the slot).

:func:`simulate_reduced` integrates instead the projected one-coordinate model of MLS eq.
(4.62) for the slot, M̃ s̈ + C̃ ṡ + Ñ = Jᵀ τ: the same motion, computed by another route.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.constraints import HolonomicConstraint, Slot, reduced_dynamics
from pinarm.errors import InputError, SimulationError
from pinarm.force_elements import force_function
from pinarm.qp import DenseQP, raise_for_status
from pinarm.robot import Robot
from pinarm.sim.integrators import integrator_named, time_grid
from pinarm.sim.simulate import control_of, plant_of, raised, record_trajectory
from pinarm.sim.trajectory import Trajectory, save_npz
from pinarm.validation import FLOAT64, describe, scalar, vector

__all__ = [
    "ConstrainedDynamics",
    "ConstrainedTrajectory",
    "ReducedTrajectory",
    "simulate_constrained",
    "simulate_reduced",
]

# A consistent initial state: |h(q0)| and |G v0| below this; projected to rounding level then.
_CONSISTENT = 1e-6


class ConstrainedDynamics:
    """a and λ of a robot under constraints, from Gauss's principle as a warm-started QP.

    Args:
        robot: the simulated robot (the plant), fully actuated or not (tau has shape (nu,)).
        constraint: a :class:`~pinarm.constraints.HolonomicConstraint` (the slot...).
        baumgarte: ω [rad/s] of the stabilization ḧ + 2ω ḣ + ω² h = 0 (0: none).
        eps_abs: QP tolerance.
    """

    def __init__(
        self,
        robot: Robot,
        constraint: HolonomicConstraint,
        baumgarte: float = 20.0,
        eps_abs: float = 1e-10,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
        for method in ("value", "gradient", "gradient_dot_v", "evaluate"):
            if not callable(getattr(constraint, method, None)):
                raise InputError(
                    "constraint",
                    "a holonomic constraint (value, gradient, gradient_dot_v, evaluate)",
                    describe(constraint),
                )
        self.robot = robot
        self.constraint = constraint
        self.k = int(constraint.dim)
        self.omega = scalar(baumgarte, "baumgarte", nonnegative=True)
        self._two_omega = 2.0 * self.omega
        self._omega2 = self.omega * self.omega
        self._model, self._data = robot.model, robot.data
        self._nv = robot.nv
        self._S = np.array(robot.S)
        self._fully_actuated = robot.fully_actuated
        self._fe = force_function(robot.force_elements)
        self._qp = DenseQP(
            robot.nv, self.k, 0, eps_abs=eps_abs, problem=f"constrained dynamics ({robot.name})"
        )

    def __call__(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(a, λ, h) at a trusted state: shapes (nv,), (k,), (k,).

        Raises:
            QPError: the QP was not solved (a singular G, i.e. dependent constraints).
        """
        model, data = self._model, self._data
        M = pin.crba(model, data, q)
        n = pin.nonLinearEffects(model, data, q, v)
        if self._fe is not None:
            n = n + self._fe(q, v)
        force = tau if self._fully_actuated else self._S @ tau
        h, G, Gdot_v = self.constraint.evaluate(q, v)
        rhs = -Gdot_v - self._two_omega * (G @ v) - self._omega2 * h
        result = self._qp.solve(H=M, g_vec=n - force, A=G, b=rhs)
        if not result.found:
            raise_for_status(result, self._qp.problem, f"at q = {q.tolist()}")
        return result.x, result.y, h

    def kkt(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(a, λ) from the KKT system ``[[M, Gᵀ], [G, 0]] [a; λ] = [τ − n; rhs]``, solved by numpy.

        The same problem as :meth:`__call__`, by a direct linear solve (for checks).
        """
        robot = self.robot
        q = vector(q, robot.nq, "q")
        v = vector(v, robot.nv, "v")
        tau = vector(tau, robot.nu, "tau")
        M = robot.M(q)
        n = robot.nle(q, v)
        h = self.constraint.value(q)
        G = self.constraint.gradient(q)
        Gdot_v = self.constraint.gradient_dot_v(q, v)
        rhs = -Gdot_v - self._two_omega * (G @ v) - self._omega2 * h
        nv, k = self._nv, self.k
        K = np.zeros((nv + k, nv + k))
        K[:nv, :nv] = M
        K[:nv, nv:] = G.T
        K[nv:, :nv] = G
        solution = np.linalg.solve(K, np.concatenate([robot.generalized_force(tau) - n, rhs]))
        return solution[:nv], solution[nv:]

    def project(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) moved back onto h(q) = 0 and G(q) v = 0 by minimum-norm corrections."""
        constraint = self.constraint
        model = self._model
        for _ in range(4):
            h, G, _ = constraint.evaluate(q, v)
            if float(np.max(np.abs(h))) < 1e-14:
                break
            q = pin.integrate(model, q, -G.T @ np.linalg.solve(G @ G.T, h))
        _, G, _ = constraint.evaluate(q, v)
        v = v - G.T @ np.linalg.solve(G @ G.T, G @ v)
        return q, v


@dataclass(frozen=True)
class ConstrainedTrajectory:
    """A constrained simulation: the motion and the constraint's force and residuals.

    Attributes:
        trajectory: the :class:`~pinarm.sim.Trajectory` (t, q, v, a, tau, tip, energy).
        force: λ at each sample [N for the slot], shape (N, k): the force on the constraint.
        residual: h(q) at each sample [m for the slot], shape (N, k).
        velocity_residual: G(q) v at each sample [m/s], shape (N, k).
    """

    trajectory: Trajectory
    force: np.ndarray
    residual: np.ndarray
    velocity_residual: np.ndarray

    @property
    def t(self) -> NDArray[np.float64]:
        """Sample times [s], shape (N,)."""
        return self.trajectory.t

    @property
    def max_residual(self) -> float:
        """max |h(q(t))| over the samples [m]."""
        return float(np.max(np.abs(self.residual)))

    def save(self, path: str | Path) -> Path:
        """Write every array to a ``.npz`` file (the suffix is added if missing)."""
        arrays = {f.name: getattr(self.trajectory, f.name) for f in fields(self.trajectory)}
        arrays = {k: v for k, v in arrays.items() if v is not None}
        arrays.update(
            force=self.force, residual=self.residual, velocity_residual=self.velocity_residual
        )
        return save_npz(path, arrays)


def simulate_constrained(
    robot: Robot,
    controller: Callable[[float, np.ndarray, np.ndarray], Any] | None,
    constraint: HolonomicConstraint,
    q0: ArrayLike,
    v0: ArrayLike,
    t_final: float,
    dt: float,
    integrator: str = "rk4",
    plant: Robot | None = None,
    baumgarte: float = 20.0,
    projection: bool = True,
    eps_abs: float = 1e-10,
) -> ConstrainedTrajectory:
    """Simulate ``robot`` (or ``plant``) held on ``constraint`` under ``controller``.

    Args:
        robot: the robot (the controller's model when ``plant`` is given).
        controller: ``controller(t, q, v) -> tau`` [N m, N], shape (nu,); None: zero torque.
        constraint: the holonomic constraint (a :class:`~pinarm.constraints.Slot`...).
        q0: initial configuration, shape (nq,), with |h(q0)| <= 1e-6 (projected onto h = 0).
        v0: initial velocity, shape (nv,), with |G v0| <= 1e-6 (projected).
        t_final: duration [s] (>= 0); dt: step [s] (> 0; the last one is shortened).
        integrator: ``"rk4"`` or ``"semi_implicit_euler"`` (:mod:`pinarm.sim.integrators`).
        plant: the simulated robot (e.g. ``robot.with_scaled_inertias(1.1)``), default robot.
        baumgarte: ω [rad/s] of the Baumgarte stabilization (0: none).
        projection: project the state onto the constraint after every step.
        eps_abs: QP tolerance.

    Returns:
        A :class:`ConstrainedTrajectory`.

    Raises:
        InputError: bad arguments, an initial state off the constraint.
        SimulationError: the motion diverged or the controller raised an exception (chained
            to it); carries the partial trajectory, without the constraint arrays.
    """
    plant = plant_of(robot, plant)
    dynamics_qp = ConstrainedDynamics(plant, constraint, baumgarte, eps_abs)
    nq, nv, nu, k = plant.nq, plant.nv, plant.nu, dynamics_qp.k
    q = np.array(vector(q0, nq, "q0"))
    v = np.array(vector(v0, nv, "v0"))
    t_final = scalar(t_final, "t_final", nonnegative=True)
    dt = scalar(dt, "dt", positive=True)
    make_step = integrator_named(integrator)
    h0, G0, _ = constraint.evaluate(q, v)
    if not float(np.max(np.abs(h0))) <= _CONSISTENT:
        raise InputError(
            "q0",
            f"a configuration on the constraint (|h(q0)| <= {_CONSISTENT:g})",
            f"h(q0) = {h0.tolist()}",
        )
    if not float(np.max(np.abs(G0 @ v))) <= _CONSISTENT:
        raise InputError(
            "v0",
            f"a velocity tangent to the constraint (|G v0| <= {_CONSISTENT:g})",
            f"G v0 = {(G0 @ v).tolist()}",
        )
    q, v = dynamics_qp.project(q, v)
    control = control_of(controller, nu)

    first: list[np.ndarray] = []

    def dynamics(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        try:  # copies over immutable bytes: setflags(write=True) cannot reach the state
            tau = control(t, np.frombuffer(q.tobytes()), np.frombuffer(v.tobytes()))
        except Exception as exc:
            raise _StopError(t, q, v, raised("controller", exc)) from exc
        if type(tau) is not np.ndarray or tau.dtype is not FLOAT64 or tau.shape != (nu,):
            tau = vector(tau, nu, "controller")
        a, lam, _ = dynamics_qp(q, v, tau)
        if not a.dot(a) <= 1e200:
            raise _StopError(t, q, v, "the acceleration is not finite: the motion diverged")
        if not first:
            first.append(lam)
        return tau, a

    times = time_grid(t_final, dt, 8 * (nq + 2 * nv + nu + 3 * k + 4))
    n = len(times)
    Q, V = np.empty((n, nq)), np.empty((n, nv))
    A, TAU = np.full((n, nv), np.nan), np.full((n, nu), np.nan)
    LAM, RES, VRES = np.full((n, k), np.nan), np.empty((n, k)), np.empty((n, k))

    def record(i: int, q: np.ndarray, v: np.ndarray) -> None:
        Q[i], V[i] = q, v
        h, G, _ = constraint.evaluate(q, v)
        RES[i], VRES[i] = h, G @ v

    record(0, q, v)
    step = make_step(plant.model, dt)
    i = 0
    try:
        for i in range(n - 1):
            if i == n - 2:
                step = make_step(plant.model, times[-1] - times[-2])
            first.clear()
            q, v, tau, a = step(dynamics, times[i], q, v)
            if projection:
                q, v = dynamics_qp.project(q, v)
            TAU[i], A[i], LAM[i] = tau, a, first[0]
            record(i + 1, q, v)
        i = n - 1
        first.clear()
        TAU[i], A[i] = dynamics(times[i], q, v)
        LAM[i] = first[0]
    except _StopError as exc:
        partial = record_trajectory(plant, times[: i + 1], Q, V, A, TAU)
        raise SimulationError(exc.reason, exc.t, exc.q, exc.v, partial) from exc.__cause__
    trajectory = record_trajectory(plant, times, Q, V, A, TAU)
    for arr in (LAM, RES, VRES):
        arr.flags.writeable = False
    return ConstrainedTrajectory(trajectory, LAM, RES, VRES)


class _StopError(Exception):
    def __init__(self, t: float, q: np.ndarray, v: np.ndarray, reason: str) -> None:
        super().__init__(reason)
        self.t, self.q, self.v, self.reason = t, np.array(q), np.array(v), reason


@dataclass(frozen=True)
class ReducedTrajectory:
    """The slot coordinate from the reduced model of MLS eq. (4.62).

    Attributes:
        t: times [s], shape (N,).
        s: position along the slot [m], shape (N,).
        sdot: its rate [m/s], shape (N,).
        tau: the controller's torque at each sample [N m], shape (N, nu).
    """

    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    tau: np.ndarray


def simulate_reduced(
    robot: Robot,
    controller: Callable[[float, np.ndarray, np.ndarray], Any],
    slot: Slot,
    s0: float,
    sdot0: float,
    t_final: float,
    dt: float,
    integrator: str = "rk4",
    plant: Robot | None = None,
) -> ReducedTrajectory:
    """Integrate M̃(s) s̈ + C̃(s, ṡ) ṡ + Ñ = J(s)ᵀ τ(t, f(s), J ṡ) (MLS eq. (4.62)).

    The controller sees the arm's state (θ, θ̇) = (f(s), J(s) ṡ); ``plant`` (default
    ``robot``) gives M, C and N. The same integrators as :func:`simulate_constrained`, on a
    one-coordinate model.
    """
    if not isinstance(slot, Slot):
        raise InputError("slot", "a pinarm.constraints.Slot", describe(slot))
    plant = robot if plant is None else plant
    s0 = scalar(s0, "s0")
    sdot0 = scalar(sdot0, "sdot0")
    t_final = scalar(t_final, "t_final", nonnegative=True)
    dt = scalar(dt, "dt", positive=True)
    make_step = integrator_named(integrator)
    line = pin.Model()
    line.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "s")

    def dynamics(t: float, s: np.ndarray, sdot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        reduced = reduced_dynamics(plant, slot, float(s[0]), float(sdot[0]))
        tau = np.asarray(controller(t, reduced.q, reduced.v), dtype=float)
        return tau, np.array([reduced.acceleration(float(sdot[0]), tau)])

    times = time_grid(t_final, dt, 8 * (plant.nu + 3))
    n = len(times)
    S, SD = np.empty(n), np.empty(n)
    TAU = np.full((n, plant.nu), np.nan)
    s, sdot = np.array([s0]), np.array([sdot0])
    S[0], SD[0] = s0, sdot0
    step = make_step(line, dt)
    for i in range(n - 1):
        if i == n - 2:
            step = make_step(line, times[-1] - times[-2])
        s, sdot, tau, _ = step(dynamics, times[i], s, sdot)
        TAU[i] = tau
        S[i + 1], SD[i + 1] = s[0], sdot[0]
    TAU[n - 1] = dynamics(times[-1], s, sdot)[0]
    return ReducedTrajectory(np.array(times), S, SD, TAU)
