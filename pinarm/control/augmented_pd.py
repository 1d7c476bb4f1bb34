"""Augmented PD control, MLS eq. (4.53).

    τ = M(q) a_d + C(q, v) v_d + N(q, v) − K_v ė − K_p e,   e = q − q_d,  ė = v − v_d

with N = g + f_e (gravity and the force elements). The Coriolis term multiplies v_d, not v: the
closed loop is then M ë + C ė + K_v ė + K_p e = 0 (eq. (4.54)), whose skewed energy
V = ½ ėᵀ M ė + ½ eᵀ K_p e + ε eᵀ M ė proves exponential tracking for K_v, K_p > 0
(MLS Prop. 4.10). With θ̇_d ≡ 0 it reduces to PD (4.51) plus N.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pinarm.control.base import TrackingController

__all__ = ["AugmentedPD"]


class AugmentedPD(TrackingController):
    """Augmented PD, MLS eq. (4.53).

    Args:
        robot: the model the controller uses.
        reference: the desired trajectory: set-point, Reference or callable.
        Kp: proportional gain [N m/rad, N/m]: scalar, shape (nv,) or (nv, nv), symmetric
            positive definite.
        Kv: derivative gain [N m s/rad, N s/m]: same forms.
    """

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ of eq. (4.53) [N m, N], shape (nu,)."""
        model, data = self._model, self._data
        q_d, v_d, a_d = self.reference(t)
        e = q - q_d if self._euclidean else pin.difference(model, q_d, q)
        M = pin.crba(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, v)
        tau = M @ a_d + C @ v_d + pin.computeGeneralizedGravity(model, data, q)
        tau -= self._kv(v - v_d) + self._kp(e)
        if self._fe is not None:
            tau += self._fe(q, v)
        return tau if self._fully_actuated else self._St @ tau
