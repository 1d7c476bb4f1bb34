"""Workspace computed torque, MLS §5.4 (eq. (4.55) and the control law after Lemma 4.11).

Workspace coordinates x = f(q): the tip position, restricted to ``axes`` (the xy-plane for the
planar arms), with ẋ = J(q) v. In them the dynamics read M̃ ẍ + C̃ ẋ + Ñ = F (4.55) with

    M̃ = J⁻ᵀ M J⁻¹,   C̃ = J⁻ᵀ (C J⁻¹ + M d/dt(J⁻¹)),   Ñ = J⁻ᵀ N,   F = J⁻ᵀ τ,

and the computed-torque law is

    F = M̃ (ẍ_d − K_v ė − K_p e) + C̃ ẋ + Ñ,   τ = Jᵀ F,   e = x − x_d,

which leaves ë + K_v ė + K_p e = 0 in the workspace: a set-point step moves the tip along a
straight line (MLS Example 4.8, Fig. 4.11). MLS prints the law with the joint-space C and N;
the effective C̃ and Ñ are meant (with C and N the error equation does not follow).

Since d/dt(J⁻¹) = −J⁻¹ J̇ J⁻¹, τ = Jᵀ F equals M J⁻¹ (ẍ* − J̇ v) + C v + N with
ẍ* = ẍ_d − K_v ė − K_p e: one linear solve and one RNEA, which is how it is computed here;
:meth:`WorkspaceComputedTorque.effective_dynamics` gives M̃, C̃, Ñ themselves.

J must be square (as many workspace coordinates as joints, MLS's n = p) and invertible:
otherwise :class:`~pinarm.errors.SingularityError`.

With ``avoid_collisions`` the joint acceleration u = J⁻¹(ẍ* − J̇ v) of the law passes through the
collision-avoidance rows of :mod:`pinarm.control.avoidance` whenever a pair is within the
influence distance: q̈ = argmin ½ (q̈ − u)ᵀ M (q̈ − u) subject to G q̈ ≤ ω²(d − d_s) − 2ω G q̇
(a proxsuite QP; the least change of the torque M(q̈ − u) in M⁻¹'s norm), then τ = rnea(q, v, q̈).
Far from every obstacle the law is the plain one, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.avoidance import AvoidanceRows, AvoidanceSettings, avoidance_settings
from pinarm.control.base import JointSpaceController, apply_gain, gain_matrix
from pinarm.control.references import as_reference
from pinarm.errors import InputError, MetadataError, QPError, SingularityError
from pinarm.qp import DenseQP
from pinarm.robot import Robot
from pinarm.validation import describe

__all__ = ["WorkspaceComputedTorque"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _default_axes(robot: Robot) -> tuple[int, ...]:
    """The tip coordinates that move: the rows of J that are not zero at random configurations."""
    rng = np.random.default_rng(0)
    norms = np.zeros(3)
    for _ in range(5):
        norms += np.abs(robot.tip_jacobian(robot.random_configuration(rng))).sum(axis=1)
    return tuple(int(i) for i in np.flatnonzero(norms > 1e-9 * max(1.0, norms.max())))


class WorkspaceComputedTorque(JointSpaceController):
    """Workspace computed torque on the tip position, MLS §5.4.

    Args:
        robot: the model the controller uses; it needs a tip frame.
        reference: desired tip coordinates x_d [m], shape (p,): a set-point, a
            :class:`~pinarm.control.references.Reference` or a callable t -> (x_d, ẋ_d, ẍ_d).
        Kp: workspace proportional gain [1/s²]: scalar, shape (p,) or (p, p), symmetric positive
            definite.
        Kv: workspace derivative gain [1/s]: same forms.
        axes: indices of the workspace coordinates among the tip's (x, y, z); default: those
            the joints move ((0, 1) for the planar arms in the xy-plane).
        singular_tolerance: J is refused as singular when σ_min(J) ≤ tolerance · σ_max(J).
        avoid_collisions: filter the joint acceleration through the collision-avoidance rows
            (module docstring; the robot needs collision geometry or obstacles).
        safety_distance: d_s [m] the rows keep (default 0.02).
        influence_distance: d_i [m]: pairs closer than it get a row (default 0.10).
        avoidance_bandwidth: ω [rad/s] of the distance dynamics (default 20).

    Attributes:
        last_shortfall: with ``avoid_collisions``, the workspace acceleration the rows took
            away at the latest call, J (u − q̈) [m/s²], shape (p,) (zero when no pair was
            within reach); None otherwise.

    Raises:
        SingularityError: when J is not square (p ≠ nv); at a call, when J(q) is singular.
        QPError: at a call, when the rows exclude every joint acceleration.
    """

    def __init__(
        self,
        robot: Robot,
        reference: Any,
        Kp: ArrayLike,
        Kv: ArrayLike,
        axes: Sequence[int] | None = None,
        singular_tolerance: float = 1e-6,
        *,
        avoid_collisions: bool = False,
        safety_distance: float = AvoidanceSettings.safety_distance,
        influence_distance: float = AvoidanceSettings.influence_distance,
        avoidance_bandwidth: float = AvoidanceSettings.bandwidth,
    ) -> None:
        super().__init__(robot)
        if not isinstance(avoid_collisions, bool):
            raise InputError("avoid_collisions", "True or False", describe(avoid_collisions))
        if robot.tip is None:
            raise MetadataError(f"{robot.name} has no tip frame: workspace control needs one")
        if axes is None:
            axes = _default_axes(robot)
        else:
            try:
                axes = tuple(int(i) for i in axes)
            except (TypeError, ValueError):
                raise InputError(
                    "axes", "indices among 0, 1, 2 (x, y, z)", describe(axes)
                ) from None
            if not axes or len(set(axes)) != len(axes) or not set(axes) <= {0, 1, 2}:
                raise InputError("axes", "distinct indices among 0, 1, 2 (x, y, z)", axes)
        self.axes = axes
        p = len(axes)
        if p != robot.nv:
            raise SingularityError(
                "J(q)",
                f"the workspace Jacobian of {robot.name} is {p} × {robot.nv} (tip coordinates "
                f"{axes} × joints), not square: workspace computed torque needs as many "
                f"workspace coordinates as joints (MLS §5.4, n = p)",
            )
        self._rows = list(axes)
        self._fid = robot.frame_id()
        self._zero = np.zeros(robot.nv)
        self.tolerance = float(singular_tolerance)
        self.reference = as_reference(reference, p, p)
        self.Kp = gain_matrix(Kp, p, "Kp")
        self.Kv = gain_matrix(Kv, p, "Kv")
        self._kp = apply_gain(self.Kp)
        self._kv = apply_gain(self.Kv)
        self.avoidance: AvoidanceRows | None = None
        self.last_shortfall: np.ndarray | None = None
        if avoid_collisions:
            settings = avoidance_settings(
                robot, safety_distance, influence_distance, avoidance_bandwidth
            )
            self.avoidance = rows = AvoidanceRows(robot, settings)
            self._filter = DenseQP(
                robot.nv,
                0,
                rows.rows,
                warm_start=False,
                problem=f"collision-avoidance filter ({robot.name})",
            )
            self._C = np.zeros((rows.rows, robot.nv))
            self._l = np.zeros(rows.rows)
            self._u = np.zeros(rows.rows)
            self.last_shortfall = np.zeros(p)

    def _kinematics(self, q: np.ndarray, v: np.ndarray):
        """x, ẋ [m, m/s] shape (p,), J shape (p, nv), J̇ v [m/s²] shape (p,) at (q, v)."""
        model, data, rows = self._model, self._data, self._rows
        J = pin.computeFrameJacobian(model, data, q, self._fid, _LWA)[rows]
        pin.forwardKinematics(model, data, q, v, self._zero)
        x = pin.updateFramePlacement(model, data, self._fid).translation[rows]
        bias = pin.getFrameClassicalAcceleration(model, data, self._fid, _LWA).linear[rows]
        sigma = np.linalg.svd(J, compute_uv=False)
        if not sigma[-1] > self.tolerance * sigma[0]:
            raise SingularityError(
                "J(q)",
                f"the workspace Jacobian of {self.robot.name} at q = {q.tolist()} has singular "
                f"values {sigma.tolist()}: the tip cannot move in every workspace direction",
                q.copy(),
            )
        return x, J @ v, J, bias

    def workspace_state(self, q: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """x = f(q) [m] and ẋ = J(q) v [m/s], shapes (p,)."""
        q, v = self._checked(q, v)
        x, xdot, _, _ = self._kinematics(q, v)
        return x, xdot

    def effective_dynamics(
        self, q: ArrayLike, v: ArrayLike
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M̃ [kg] (p, p), C̃ [kg/s] (p, p) and Ñ [N] (p,) of MLS eq. (4.55) at (q, v)."""
        q, v = self._checked(q, v)
        model, data = self._model, self._data
        _, _, J, _ = self._kinematics(q, v)
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        Jdot = pin.getFrameJacobianTimeVariation(model, data, self._fid, _LWA)[self._rows]
        M = self.robot.M(q)
        C = self.robot.C(q, v)
        N = self.robot.g(q) + self.robot.force_element_force(q, v)
        J_inv = np.linalg.inv(J)
        dJ_inv = -J_inv @ Jdot @ J_inv
        M_tilde = J_inv.T @ M @ J_inv
        C_tilde = J_inv.T @ (C @ J_inv + M @ dJ_inv)
        return 0.5 * (M_tilde + M_tilde.T), C_tilde, J_inv.T @ N

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ = Jᵀ F [N m, N], shape (nu,)."""
        x, xdot, J, bias = self._kinematics(q, v)
        x_d, xdot_d, xddot_d = self.reference(t)
        command = xddot_d - self._kv(xdot - xdot_d) - self._kp(x - x_d)
        u = np.linalg.solve(J, command - bias)
        if self.avoidance is not None:
            u = self._avoid(self.avoidance, q, v, u, J)
        tau = pin.rnea(self._model, self._data, q, v, u)
        if self._fe is not None:
            tau += self._fe(q, v)
        return tau if self._fully_actuated else self._St @ tau

    def _avoid(
        self, rows: AvoidanceRows, q: np.ndarray, v: np.ndarray, u: np.ndarray, J: np.ndarray
    ) -> NDArray[np.float64]:
        """The joint acceleration nearest u (in M's norm) that the avoidance rows allow."""
        near = rows.fill(q, v, self._C, self._l, self._u)
        if not near:
            self.last_shortfall = np.zeros(len(self.axes))
            return u
        M = pin.crba(self._model, self._data, q)
        result = self._filter.solve(H=M, g_vec=-(M @ u), C=self._C, l=self._l, u=self._u)
        if not result.found:
            raise QPError(
                self._filter.problem,
                result.status,
                f"the collision-avoidance rows exclude every joint acceleration at q = "
                f"{q.tolist()}",
                result,
            )
        self.last_shortfall = J @ (u - result.x)
        return result.x
