"""Hybrid force/position control of a constrained arm: MLS §6.2–§6.3, eq. (4.63).

For an arm held on a constraint h(θ) = 0 parameterized by θ = f(φ) (the slot: φ = s, the
position along the slot), MLS's control law is

    τ = τ_φ + λ_d(t) ∇h(θ)                                                         (4.63)
    τ_φ = M(θ) J (φ̈_d − K_v ė − K_p e) + (C(θ, θ̇) J + M(θ) J̇) φ̇ + N(θ, θ̇)

with J = ∂f/∂φ, J̇ = d/dt J, e = φ − φ_d, and N the gravity and force-element terms. τ_φ moves
the arm along the surface without pushing on it; λ_d ∇h pushes on it without moving the arm
(MLS's slot example writes this term λ n, with n the slot's normal in the plane: the
joint-space direction is ∇h = J_pᵀ n). With the constrained dynamics M θ̈ + C θ̇ + N = τ − λ ∇h
(λ: the normal force the tip exerts on the slot along n [N], see :mod:`pinarm.sim.constrained`),
a perfect model gives ë + K_v ė + K_p e = 0 and λ = λ_d. The force has no feedback: with a model
error, the force error is not corrected (MLS's remark after eq. (4.63)).

:class:`HybridQP` chooses the same torque by a QP, τ = τ_0 + M J a + ∇h λ, minimizing
½ w_m (a − a*)² + ½ w_f (λ − λ_d)² over (a, λ) under τ_min <= τ <= τ_max (and optionally
λ >= λ_min, to keep pushing against a surface the arm could leave); without active limits it
returns eq. (4.63) exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.constraints import Slot
from pinarm.control.base import JointSpaceController
from pinarm.control.references import as_reference
from pinarm.errors import InputError, QPError
from pinarm.qp import DenseQP, QPResult, parse_bounds
from pinarm.robot import Robot
from pinarm.validation import describe, scalar

__all__ = ["HybridCommand", "HybridForcePosition", "HybridQP"]


def _force_function(force: Any) -> Callable[[float], float]:
    if callable(force):
        return force
    value = scalar(force, "force")
    return lambda t: value


@dataclass(frozen=True)
class HybridCommand:
    """What the hybrid controller computed at one state.

    Attributes:
        t: time [s].
        s: the slot coordinate of the state [m]; sdot: its rate [m/s].
        s_d: desired s [m]; error: e = s − s_d [m]; error_rate: ė [m/s].
        acceleration: the commanded s̈ (φ̈_d − K_v ė − K_p e, or the QP's choice) [m/s²].
        force: the commanded normal force λ (λ_d(t), or the QP's choice) [N].
        force_desired: λ_d(t) [N].
        tau_phi: τ_φ [N m], shape (nv,); tau: the applied τ [N m], shape (nv,).
        qp: the QP's result (HybridQP only).
    """

    t: float
    s: float
    sdot: float
    s_d: float
    error: float
    error_rate: float
    acceleration: float
    force: float
    force_desired: float
    tau_phi: np.ndarray
    tau: np.ndarray
    qp: QPResult | None = None


class HybridForcePosition(JointSpaceController):
    """MLS eq. (4.63) for the slot: computed torque along s plus the desired normal force.

    Args:
        robot: the model the controller uses (not necessarily the simulated plant).
        slot: the :class:`~pinarm.constraints.Slot` (its robot gives nothing but geometry).
        reference: s_d(t): a set-point [m] (shape (1,)), a
            :class:`~pinarm.control.references.Reference` of one coordinate or a callable
            t -> (s_d, ṡ_d, s̈_d) (arrays of shape (1,)).
        force: λ_d(t) [N]: a number or a function of t.
        Kp: [1/s²] and Kv: [1/s]: the gains on e = s − s_d (> 0).

    Attributes:
        last: the :class:`HybridCommand` of the latest call.
    """

    def __init__(
        self,
        robot: Robot,
        slot: Slot,
        reference: Any,
        force: Any,
        Kp: float,
        Kv: float,
    ) -> None:
        super().__init__(robot)
        if not isinstance(slot, Slot):
            raise InputError("slot", "a pinarm.constraints.Slot", describe(slot))
        if robot.nv != slot.robot.nv or robot.nu != robot.nv:
            raise InputError(
                "robot", "a fully actuated arm of the slot's size", f"{robot.name} (nu={robot.nu})"
            )
        self.slot = slot
        self.reference = as_reference(reference, 1, 1)
        self.force = _force_function(force)
        self.Kp = scalar(Kp, "Kp", positive=True)
        self.Kv = scalar(Kv, "Kv", positive=True)
        self.last: HybridCommand | None = None

    def _terms(
        self, t: float, q: np.ndarray, v: np.ndarray
    ) -> tuple[float, float, float, float, float, np.ndarray, np.ndarray, np.ndarray, float]:
        """(s, ṡ, s_d, e, ė, M J, τ_0, ∇h, φ̈_d − K_v ė − K_p e) at the state."""
        slot = self.slot
        s = slot.coordinate(q)
        sdot = slot.coordinate_rate(q, v)
        s_d, sdot_d, sddot_d = self.reference(t)
        e = s - float(s_d[0])
        edot = sdot - float(sdot_d[0])
        a_star = float(sddot_d[0]) - self.Kv * edot - self.Kp * e
        point = slot.at(s)
        J = point.J
        Jdot = point.d2f * sdot
        model, data = self._model, self._data
        M = pin.crba(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, v)
        N = pin.computeGeneralizedGravity(model, data, q)
        if self._fe is not None:
            N = N + self._fe(q, v)
        MJ = M @ J
        tau0 = (C @ J + M @ Jdot) * sdot + N
        grad = slot.gradient(q)[0]
        return s, sdot, float(s_d[0]), e, edot, MJ, tau0, grad, a_star

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ of eq. (4.63) [N m], shape (nv,)."""
        s, sdot, s_d, e, edot, MJ, tau0, grad, a_star = self._terms(t, q, v)
        lam = float(self.force(t))
        tau_phi = MJ * a_star + tau0
        tau = tau_phi + lam * grad
        self.last = HybridCommand(t, s, sdot, s_d, e, edot, a_star, lam, lam, tau_phi, tau)
        return tau


class HybridQP(HybridForcePosition):
    """Eq. (4.63) as a QP under torque limits: τ = τ_0 + M J a + ∇h λ.

        minimize over (a, λ)   ½ w_m (a − a*)² + ½ w_f (λ − λ_d)²
        subject to             τ_min <= τ_0 + M J a + ∇h λ <= τ_max,   λ >= λ_min (optional)

    with a* = φ̈_d − K_v ė − K_p e the computed-torque acceleration along s and τ_0 the rest of
    τ_φ. Without active limits, (a, λ) = (a*, λ_d) and τ is eq. (4.63)'s.

    Args:
        robot: as :class:`HybridForcePosition`.
        slot: as :class:`HybridForcePosition`.
        reference: as :class:`HybridForcePosition`.
        force: as :class:`HybridForcePosition`.
        Kp: as :class:`HybridForcePosition` [1/s²].
        Kv: as :class:`HybridForcePosition` [1/s].
        torque_bounds: |τ| <= limit (a number or shape (nv,)) or a tuple (lower, upper) [N m].
        motion_weight: w_m [1/(m/s²)²] (default 1).
        force_weight: w_f [1/N²] (default 1e-2: 10 N of force error cost as much as 1 m/s² of
            acceleration error).
        min_force: λ_min [N], or None.
        eps_abs: solver tolerance.

    Raises (at a call):
        QPError: the limits admit no torque (with min_force, or contradictory limits).
    """

    def __init__(
        self,
        robot: Robot,
        slot: Slot,
        reference: Any,
        force: Any,
        Kp: float,
        Kv: float,
        torque_bounds: ArrayLike,
        motion_weight: float = 1.0,
        force_weight: float = 1e-2,
        min_force: float | None = None,
        eps_abs: float = 1e-10,
    ) -> None:
        super().__init__(robot, slot, reference, force, Kp, Kv)
        bounds = parse_bounds(torque_bounds, robot.nv, "torque_bounds")
        if bounds is None:
            raise InputError("torque_bounds", "limits of τ [N m]", "None")
        self.torque_bounds = bounds
        self.motion_weight = scalar(motion_weight, "motion_weight", positive=True)
        self.force_weight = scalar(force_weight, "force_weight", positive=True)
        self.min_force = None if min_force is None else scalar(min_force, "min_force")
        nv = robot.nv
        n_in = nv + (self.min_force is not None)
        self._qp = DenseQP(2, 0, n_in, eps_abs=eps_abs, problem="hybrid force/position QP")
        self._H = np.diag([self.motion_weight, self.force_weight])
        self._C = np.zeros((n_in, 2))
        self._l = np.zeros(n_in)
        self._u = np.zeros(n_in)
        if self.min_force is not None:
            self._C[nv] = (0.0, 1.0)
            self._l[nv] = self.min_force
            self._u[nv] = math.inf
        self._first = True

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ [N m], shape (nv,): eq. (4.63) where the limits allow it, the QP's best otherwise."""
        s, sdot, s_d, e, edot, MJ, tau0, grad, a_star = self._terms(t, q, v)
        lam_d = float(self.force(t))
        nv = self._nv
        C, lower, upper = self._C, self._l, self._u
        C[:nv, 0] = MJ
        C[:nv, 1] = grad
        lower[:nv] = self.torque_bounds[0] - tau0
        upper[:nv] = self.torque_bounds[1] - tau0
        g_vec = np.array([-self.motion_weight * a_star, -self.force_weight * lam_d])
        if self._first:
            result = self._qp.solve(H=self._H, g_vec=g_vec, C=C, l=lower, u=upper)
            self._first = False
        else:
            result = self._qp.solve(g_vec=g_vec, C=C, l=lower, u=upper)
        if not result.found:
            raise QPError(
                self._qp.problem,
                result.status,
                f"no torque within the limits at t = {t:.6g} s, s = {s:.6g} m",
                result,
            )
        a, lam = float(result.x[0]), float(result.x[1])
        tau_phi = MJ * a + tau0
        tau = tau_phi + lam * grad
        self.last = HybridCommand(t, s, sdot, s_d, e, edot, a, lam, lam_d, tau_phi, tau, result)
        return tau
