"""The notes' §19 state feedback u = −K x, kept for comparison with computed torque.

The law feedback-linearizes like computed torque (the notes' eq. (2)) but commands

    u = −K x,   x = (q − q_d, v),   K = [K_p  K_v] of shape (nv, 2 nv),
    τ = M(q) u + C(q, v) v + g(q) + f_e(q, v),

so it lacks the feedforward θ̈_d and the reference velocity θ̇_d. The error then obeys
ë + K_v ė + K_p e = −(θ̈_d + K_v θ̇_d) instead of the homogeneous eq. (5): it regulates a
set-point but lags a moving reference (for θ_d = A sin ωt the steady error has amplitude
A |1 − K_p / (K_p − ω² + j K_v ω)| per joint with diagonal gains).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.base import JointSpaceController, gain_matrix
from pinarm.control.references import as_reference
from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.validation import frozen, matrix

__all__ = ["NaiveStateFeedback"]


class NaiveStateFeedback(JointSpaceController):
    """u = −K x with x = (q − q_d, v) through the feedback linearization (notes §19).

    Args:
        robot: the model the controller uses.
        reference: the desired trajectory (only its position q_d is used).
        K: the state-feedback gain [1/s², 1/s], shape (nv, 2 nv).
    """

    def __init__(self, robot: Robot, reference: Any, K: ArrayLike) -> None:
        super().__init__(robot)
        self.reference = as_reference(reference, robot.nq, robot.nv)
        n = robot.nv
        self.K = frozen(matrix(K, (n, 2 * n), "K"))
        self._Kq = np.array(self.K[:, :n])
        self._Kv = np.array(self.K[:, n:])

    @classmethod
    def from_gains(
        cls, robot: Robot, reference: Any, Kp: ArrayLike, Kv: ArrayLike
    ) -> NaiveStateFeedback:
        """K = [K_p  K_v] from the gains of computed torque (scalars, vectors or matrices)."""
        if not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot", type(robot).__name__)
        n = robot.nv
        return cls(
            robot, reference, np.hstack([gain_matrix(Kp, n, "Kp"), gain_matrix(Kv, n, "Kv")])
        )

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ [N m, N], shape (nu,)."""
        q_d = self.reference(t)[0]
        u = -(self._Kq @ self._error(q, q_d)) - self._Kv @ v
        tau = pin.rnea(self._model, self._data, q, v, u)
        if self._fe is not None:
            tau += self._fe(q, v)
        return self._actuated(tau)
