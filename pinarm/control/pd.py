"""PD control, MLS eq. (4.51), and PD with gravity compensation.

    τ = −K_v ė − K_p e,            e = q − q_d,  ė = v − v_d        (4.51)
    τ = g(q) − K_v ė − K_p e       (gravity compensation)

With θ̇_d ≡ 0 and K_v, K_p > 0, (4.51) makes the set-point θ_d globally asymptotically stable
for a robot without gravity (MLS Prop. 4.9: V = ½ vᵀ M v + ½ eᵀ K_p e, V̇ = −vᵀ K_v v, LaSalle).
Under gravity plain PD settles where K_p e = −g(q_d + e), off the set-point; adding g(q) cancels
gravity and restores Prop. 4.9. The law has no feedforward term, so it cannot track a moving
reference exactly.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.base import TrackingController, checked_states

__all__ = ["PD", "PDGravityCompensation"]

_gravity = pin.computeGeneralizedGravity


class PD(TrackingController):
    """PD control, MLS eq. (4.51): τ = −K_v ė − K_p e [N m, N], shape (nu,).

    Args:
        robot: the robot (its actuation selects the efforts returned).
        reference: set-point [rad, m], shape (nq,), a Reference or a callable.
        Kp: proportional gain [N m/rad, N/m]: scalar, shape (nv,) or (nv, nv), symmetric
            positive definite.
        Kv: derivative gain [N m s/rad, N s/m]: same forms.
    """

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ of eq. (4.51) [N m, N], shape (nu,), for checked q and v."""
        tau = self._pd(t, q, v)
        return tau if self._fully_actuated else self._St @ tau

    def batch(self, t: float, Q: ArrayLike, V: ArrayLike) -> NDArray[np.float64]:
        """τ of eq. (4.51) for N states: Q, shape (N, nq), V, shape (N, nv) -> [N m, N],
        shape (N, nu) (row i: ``self(t, Q[i], V[i])``)."""
        return self.unchecked_batch(t, *checked_states(self._model, Q, V))

    def unchecked_batch(self, t: float, Q: np.ndarray, V: np.ndarray) -> NDArray[np.float64]:
        """:meth:`batch` for checked Q and V (the contract of ``unchecked``, row by row)."""
        return self._actuated_rows(self._pd_rows(t, Q, V)[0])


class PDGravityCompensation(PD):
    """PD with gravity compensation: τ = g(q) − K_v ė − K_p e [N m, N], shape (nu,) (arguments
    as :class:`PD`)."""

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ [N m, N], shape (nu,), for checked q and v."""
        set_point = self._set_point
        if set_point is not None:  # PD._pd's set-point line inlined: the simulators' hot path
            tau = self._minus_kv(v) - self._kp(q - set_point)
        else:
            tau = self._pd(t, q, v)
        tau += _gravity(self._model, self._data, q)
        return tau if self._fully_actuated else self._St @ tau

    def unchecked_batch(self, t: float, Q: np.ndarray, V: np.ndarray) -> NDArray[np.float64]:
        """τ for N checked states: Q, shape (N, nq), V, shape (N, nv) -> [N m, N], shape
        (N, nu); g of every row from the robot's batch ``g`` (Pinocchio's ``rneaInParallel``)."""
        F = self._pd_rows(t, Q, V)[0]
        F += self.robot.g_rows(Q)
        return self._actuated_rows(F)
