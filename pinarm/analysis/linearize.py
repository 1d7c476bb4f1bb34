"""Jacobian linearization ẋ ≈ f(x0, u0) + A (x − x0) + B (u − u0) in the state x = (q, v).

The notes' §31 and §40: with x = (q, q̇) and the nonlinear state equation

    ẋ = f(x, u) = ( v ,  M(q)⁻¹ (S u − C(q, v) v − g(q) − f_e(q, v)) ),

the Jacobians at (x0, u0) are

    A = [[0, I], [∂a/∂q, ∂a/∂v]]   (2 nv × 2 nv),     B = [[0], [M⁻¹ S]]   (2 nv × nu).

∂a/∂q and ∂a/∂v come from Pinocchio's analytic ``computeABADerivatives`` evaluated with the
joint force S u − f_e(q, v), plus the force elements' own contribution: f_e = K x(q) + D v
gives −M⁻¹ K and −M⁻¹ D blocks. Coulomb friction F_c sign(v) has no derivative at v = 0 (the
only velocity an equilibrium has): :func:`linearize` refuses robots that have any.

Only robots with nq = nv (revolute and prismatic joints, no quaternions or unit complexes) are
accepted: there x = (q, v) is a vector space and A is the plain Jacobian. Pass a robot with
nq ≠ nv and :func:`linearize` raises, since a tangent-space linearization would need a state
x = (δq ∈ T_q Q, v) that the notes do not use.

Away from an equilibrium (v0 ≠ 0 or a0 = aba(q0, v0, u0) ≠ 0) A and B are still the Jacobians
of f, and the affine drift f0 = f(x0, u0) is returned; by default a
:class:`~pinarm.errors.NotAnEquilibriumWarning` is issued and the result says
``equilibrium=False`` (``on_non_equilibrium="raise"`` refuses instead, ``"ignore"`` keeps quiet).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis._arrays import vector_space_robot
from pinarm.errors import InputError, NotAnEquilibriumError, NotAnEquilibriumWarning
from pinarm.robot import Robot
from pinarm.validation import vector

__all__ = [
    "EQUILIBRIUM_TOL",
    "Linearization",
    "finite_difference_linearization",
    "linearize",
    "state_derivative",
]

#: Default equilibrium tolerance on ‖ẋ‖∞ = max(‖v‖∞, ‖a‖∞) [m/s, rad/s, m/s², rad/s²].
EQUILIBRIUM_TOL = 1e-8

_POLICIES = ("warn", "raise", "ignore")


@dataclass(frozen=True)
class Linearization:
    """The Jacobian linearization of a robot's state equation at (x0, u0).

    Attributes:
        A: state Jacobian ∂f/∂x, shape (2 nv, 2 nv) [1/s, 1/s²].
        B: input Jacobian ∂f/∂u, shape (2 nv, nu) [1/kg, 1/(kg m²)].
        x0: the state (q0, v0), shape (2 nv,) [rad or m, rad/s or m/s].
        u0: the input tau0, shape (nu,) [N m or N].
        f0: the drift f(x0, u0) = (v0, a0), shape (2 nv,); zero at an equilibrium.
        equilibrium: True when ‖f0‖∞ ≤ ``tol``.
        residual: ‖f0‖∞.
        tol: the tolerance used for ``equilibrium``.
        nq: number of configuration coordinates (= nv).
        M: the inertia matrix at q0, shape (nv, nv).
    """

    A: np.ndarray
    B: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    f0: np.ndarray
    equilibrium: bool
    residual: float
    tol: float
    nq: int
    M: np.ndarray

    @property
    def q0(self) -> NDArray[np.float64]:
        """Configuration part of x0, shape (nq,)."""
        return self.x0[: self.nq]

    @property
    def v0(self) -> NDArray[np.float64]:
        """Velocity part of x0, shape (nv,)."""
        return self.x0[self.nq :]

    @property
    def A_q(self) -> NDArray[np.float64]:
        """Lower-left block ∂a/∂q, shape (nv, nv) (the notes' A_θ)."""
        return self.A[self.nq :, : self.nq]

    @property
    def A_v(self) -> NDArray[np.float64]:
        """Lower-right block ∂a/∂v, shape (nv, nv) (the notes' A_θ̇)."""
        return self.A[self.nq :, self.nq :]

    def f(self, x: ArrayLike, u: ArrayLike) -> NDArray[np.float64]:
        """The affine model f0 + A (x − x0) + B (u − u0), shape (2 nv,)."""
        x = vector(x, self.A.shape[0], "x")
        u = vector(u, self.B.shape[1], "u")
        return self.f0 + self.A @ (x - self.x0) + self.B @ (u - self.u0)


def _check_robot(robot: Robot) -> None:
    vector_space_robot(
        robot,
        "the state x = (q, v) of the notes is not a vector space for quaternion or "
        "unit-complex joints; linearize in the tangent space instead",
    )
    if robot.force_elements.has_coulomb:
        raise InputError(
            "robot",
            "a robot without Coulomb friction",
            f"{robot.name} with Coulomb coefficients {robot.force_elements.coulomb.tolist()}",
            "F_c sign(v) is not differentiable at v = 0; drop the coulomb elements "
            "(pinarm.analysis.with_force_elements) to linearize the smooth part",
        )


def _force_element_jacobians(robot: Robot) -> tuple[np.ndarray, np.ndarray] | None:
    fe = robot.force_elements
    if fe.empty:
        return None
    n = robot.nv
    selector = np.zeros((n, robot.nq))  # ∂x(q)/∂q: x = q[q_index] on one-coordinate joints
    selector[np.arange(n), fe.q_index] = 1.0
    return fe.stiffness @ selector, fe.damping


def linearize(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike | None = None,
    tau: ArrayLike | None = None,
    *,
    on_non_equilibrium: str = "warn",
    tol: float = EQUILIBRIUM_TOL,
) -> Linearization:
    """Linearize ẋ = f(x, u) at x0 = (q, v), u0 = tau (notes §31, §40).

    Args:
        robot: a robot with nq = nv and no Coulomb friction.
        q: configuration [rad or m], shape (nq,).
        v: velocity [rad/s or m/s], shape (nv,); default zero.
        tau: actuator efforts [N m or N], shape (nu,); default: S⁺ (g(q) + K x(q)), the
            least-squares solution of S tau = g(q) + K x(q) (the equilibrium effort at q when
            one exists).
        on_non_equilibrium: ``"warn"`` (default: warn with NotAnEquilibriumWarning and return
            the Jacobians with ``equilibrium=False``), ``"raise"`` (NotAnEquilibriumError) or
            ``"ignore"``.
        tol: equilibrium tolerance on ‖f(x0, u0)‖∞ (default 1e-8).

    Returns:
        A :class:`Linearization`.

    Raises:
        InputError: a robot with nq ≠ nv or with Coulomb friction, bad shapes, unknown policy.
        NotAnEquilibriumError: off an equilibrium with ``on_non_equilibrium="raise"``.
    """
    _check_robot(robot)
    if on_non_equilibrium not in _POLICIES:
        raise InputError("on_non_equilibrium", f"one of {', '.join(_POLICIES)}", on_non_equilibrium)
    q = np.array(vector(q, robot.nq, "q"))
    n = robot.nv
    v = np.zeros(n) if v is None else np.array(vector(v, n, "v"))
    u0: np.ndarray
    if tau is None:
        static = robot.g(q) + robot.force_element_force(q, np.zeros(n))
        u0 = np.linalg.lstsq(robot.S, static, rcond=None)[0]
    else:
        u0 = np.array(vector(tau, robot.nu, "tau"))
    force = robot.S @ u0 - robot.force_element_force(q, v)
    da_dq, da_dv, minv = pin.computeABADerivatives(robot.model, robot.data, q, v, force)
    da_dq = np.array(da_dq)
    da_dv = np.array(da_dv)
    minv = np.triu(minv) + np.triu(minv, 1).T
    a0 = robot.aba(q, v, u0)
    jac = _force_element_jacobians(robot)
    if jac is not None:
        dfe_dq, dfe_dv = jac
        # Pinocchio differentiated a(q, v, force) at fixed force; the force depends on (q, v).
        da_dq = da_dq - minv @ dfe_dq
        da_dv = da_dv - minv @ dfe_dv
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = da_dq
    A[n:, n:] = da_dv
    B = np.zeros((2 * n, robot.nu))
    B[n:] = minv @ robot.S
    f0 = np.concatenate([v, a0])
    residual = float(np.max(np.abs(f0))) if f0.size else 0.0
    equilibrium = residual <= tol
    if not equilibrium:
        message = (
            f"linearize: (q, v, tau) is not an equilibrium of {robot.name} "
            f"(‖f(x0, u0)‖∞ = {residual:.3g} > tol = {tol:g}); A and B are the Jacobians "
            "there, the model is affine (drift f0), and eig(A) does not decide stability"
        )
        if on_non_equilibrium == "raise":
            raise NotAnEquilibriumError("(q, v, tau)", residual, f"tol = {tol:g}")
        if on_non_equilibrium == "warn":
            warnings.warn(NotAnEquilibriumWarning(message, residual), stacklevel=2)
    M = robot.M(q).copy()
    return Linearization(
        A=A,
        B=B,
        x0=np.concatenate([q, v]),
        u0=u0,
        f0=f0,
        equilibrium=equilibrium,
        residual=residual,
        tol=tol,
        nq=robot.nq,
        M=M,
    )


def state_derivative(robot: Robot, x: ArrayLike, u: ArrayLike) -> NDArray[np.float64]:
    """The nonlinear state equation f(x, u) = (v, aba(q, v, u)), shape (2 nv,) (notes §26)."""
    n = robot.nv
    x = vector(x, robot.nq + n, "x")
    q, v = x[: robot.nq], x[robot.nq :]
    return np.concatenate([v, robot.aba(q, v, u)])


def finite_difference_linearization(
    robot: Robot, q: ArrayLike, v: ArrayLike, tau: ArrayLike, step: float = 1e-6
) -> tuple[np.ndarray, np.ndarray]:
    """Central finite differences of :func:`state_derivative`: (A, B), a check for linearize.

    Args:
        step: the perturbation of each coordinate [SI units].
    """
    _check_robot(robot)
    n = robot.nv
    x0 = np.concatenate([vector(q, robot.nq, "q"), vector(v, n, "v")])
    u0 = np.array(vector(tau, robot.nu, "tau"))
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, robot.nu))
    for j in range(2 * n):
        dx = np.zeros(2 * n)
        dx[j] = step
        A[:, j] = (state_derivative(robot, x0 + dx, u0) - state_derivative(robot, x0 - dx, u0)) / (
            2 * step
        )
    for j in range(robot.nu):
        du = np.zeros(robot.nu)
        du[j] = step
        B[:, j] = (state_derivative(robot, x0, u0 + du) - state_derivative(robot, x0, u0 - du)) / (
            2 * step
        )
    return A, B
