"""Computed torque (feedback linearization): the notes' eqs. (2)–(4), MLS eq. (4.49).

    τ = M(q) (a_d − K_v ė − K_p e) + C(q, v) v + g(q) + f_e(q, v),   e = q − q_d,  ė = v − v_d

With a perfect model, substituting τ into M a + C v + g + f_e = τ leaves the linear error
equation ë + K_v ė + K_p e = 0 (MLS eq. (4.50), the notes' eq. (5)), exponentially stable for
symmetric positive-definite K_p, K_v (MLS Prop. 4.8). The notes write the error the other way,
e = θ_d − θ, and their eq. (4) prints K_v twice, u = θ̈_d + K_v(θ̇_d − θ̇) + K_v(θ_d − θ); the
second gain is K_p, as their eq. (5) requires. Both sign conventions give the same law.

The torque is one recursive Newton–Euler call, rnea(q, v, u) = M(q) u + C(q, v) v + g(q), plus
the force elements: the same value as ``robot.rnea(q, v, u)``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.base import TrackingController, checked_states

__all__ = ["ComputedTorque"]


class ComputedTorque(TrackingController):
    """Joint-space computed torque, MLS eq. (4.49).

    Args:
        robot: the model the controller uses (not necessarily the simulated plant).
        reference: the desired joint trajectory: a set-point [rad, m], shape (nq,), a
            :class:`~pinarm.control.references.Reference` or a callable t -> (q_d, v_d, a_d).
        Kp: proportional gain [1/s²]: scalar, shape (nv,) or (nv, nv), symmetric positive
            definite.
        Kv: derivative gain [1/s]: same forms.

    Attributes:
        Kp, Kv: the gains as (nv, nv) matrices.
        reference: the checked reference.
    """

    def command(self, t: float, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """The commanded acceleration u = a_d − K_v ė − K_p e [rad/s², m/s²], shape (nv,)."""
        q, v = self._checked(q, v)
        q_d, v_d, a_d = self.reference(t)
        return a_d - self._kv(v - v_d) - self._kp(self._error(q, q_d))

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ of eq. (4.49) [N m, N], shape (nu,), for checked q and v."""
        set_point = self._set_point
        if set_point is not None:  # u = −K_v v − K_p e: three array operations fewer
            u = self._minus_kv(v) - self._kp(q - set_point)
        else:
            q_d, v_d, a_d = self.reference(t)
            u = a_d - self._kv(v - v_d) - self._kp(self._error(q, q_d))
        tau = pin.rnea(self._model, self._data, q, v, u)
        if self._fe is not None:
            tau += self._fe(q, v)
        return tau if self._fully_actuated else self._St @ tau

    def batch(self, t: float, Q: ArrayLike, V: ArrayLike) -> NDArray[np.float64]:
        """τ of eq. (4.49) for N states: Q, shape (N, nq), V, shape (N, nv) -> [N m, N],
        shape (N, nu) (row i: ``self(t, Q[i], V[i])``): the robot's batch ``rnea`` (Pinocchio's
        ``rneaInParallel``, force elements added)."""
        return self.unchecked_batch(t, *checked_states(self._model, Q, V))

    def unchecked_batch(self, t: float, Q: np.ndarray, V: np.ndarray) -> NDArray[np.float64]:
        """:meth:`batch` for checked Q and V (the contract of ``unchecked``, row by row)."""
        F, a_d = self._pd_rows(t, Q, V)
        return self._actuated_rows(self.robot.rnea_rows(Q, V, a_d + F))
