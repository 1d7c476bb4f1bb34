"""The velocity damper: linear inequalities G δq ≤ h that keep every link pair apart.

Faverjon and Tournassoud (1987), Kanehiro et al. (2008, eq. (8)): for a pair at signed distance
d below the influence distance d_i, with closest points p_a, p_b and unit normal n̂ from a to b
(p_b − p_a = d n̂),

    ḋ = n̂ᵀ (J_b − J_a) q̇,    and the damper asks   ḋ ≥ −ξ (d − d_s),

J_a, J_b the world-aligned Jacobians of the closest points taken as fixed on their links
(J = J_v − [p − o]ₓ J_ω from the joint's Jacobian at its origin o). As rows of G δq ≤ h:

    G = −n̂ᵀ (J_b − J_a),    h = ξ (d − d_s).

A step δq (IK) may close at most the fraction ξ of the gap d − d_s, so d stays ≥ d_s (to first
order), and a pair already closer than d_s is pushed out. For a velocity command q̇ held for a
period dt, pass ``gain = ξ / dt`` and read G q̇ ≤ h. IK (:func:`pinarm.ik.solve` with
``avoid_collisions``) and the QP controllers add these rows to their inequality constraints.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError
from pinarm.geometry.collision import CollisionModel, Distance
from pinarm.validation import scalar, vector

if TYPE_CHECKING:
    from pinarm.robot import Robot

__all__ = [
    "DistanceConstraints",
    "damper",
    "distance_constraints",
    "point_jacobian",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class DistanceConstraints(NamedTuple):
    """The velocity-damper rows G δq ≤ h (unpacks as ``G, h, pairs``).

    Attributes:
        G: −n̂ᵀ (J_b − J_a) per pair, shape (m, nv) [m/rad or 1 per joint coordinate].
        h: ξ (d − d_s) per pair [m], shape (m,).
        pairs: the pairs, one per row (:class:`pinarm.geometry.Distance`: links, distance,
            closest points, normal).
    """

    G: NDArray[np.float64]
    h: NDArray[np.float64]
    pairs: tuple[Distance, ...]


def point_jacobian(
    model: pin.Model, data: pin.Data, joint: int, point: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Jacobian of a point fixed on ``joint``'s body, in base axes [m/rad], shape (3, nv), from
    the joint Jacobians already in ``data`` (``computeJointJacobians``); zero for joint 0."""
    if joint == 0:
        return np.zeros((3, model.nv))
    J = pin.getJointJacobian(model, data, joint, _LWA)
    r = point - data.oMi[joint].translation
    # v_p = v_o + ω × r = J_v q̇ − [r]ₓ J_ω q̇
    return J[:3] - pin.skew(r) @ J[3:]


def damper(
    collision: CollisionModel,
    q: NDArray[np.float64],
    influence: float,
    safety: float,
    gain: float,
) -> DistanceConstraints:
    """:func:`distance_constraints` on a collision model, q already checked."""
    model, data = collision.model, collision.data
    pairs = collision.closest(q, below=influence)
    G = np.zeros((len(pairs), model.nv))
    h = np.zeros(len(pairs))
    if pairs:
        pin.computeJointJacobians(model, data, q)
    for row, pair in enumerate(pairs):
        ja, jb = pair.joints
        J = point_jacobian(model, data, jb, pair.point_b) - point_jacobian(
            model, data, ja, pair.point_a
        )
        G[row] = -(pair.normal @ J)
        h[row] = gain * (pair.distance - safety)
    return DistanceConstraints(G, h, pairs)


def distance_constraints(
    robot: Robot,
    q: ArrayLike,
    *,
    influence: float = 0.05,
    safety: float = 0.01,
    gain: float = 0.5,
) -> DistanceConstraints:
    """The velocity-damper inequality G δq ≤ h for every checked pair closer than ``influence``.

    Args:
        robot: a robot with collision geometry (its obstacles included).
        q: configuration, shape (nq,).
        influence: pairs at a signed distance below it get a row [m] (> safety).
        safety: the distance the rows keep [m] (≥ 0).
        gain: ξ, the fraction of the gap d − d_s a step δq may close (0 < ξ ≤ 1 for IK steps;
            ξ/dt [1/s] for velocities).

    Returns:
        ``DistanceConstraints(G, h, pairs)``, G of shape (m, nv), h and pairs of length m (m = 0
        when nothing is within ``influence``).
    """
    q = vector(q, robot.nq, "q")
    safety = scalar(safety, "safety", nonnegative=True)
    influence = scalar(influence, "influence", positive=True)
    gain = scalar(gain, "gain", positive=True)
    if influence <= safety:
        raise InputError("influence", f"a distance > safety = {safety:g} m", influence)
    return damper(robot.collision_model, q, influence, safety, gain)
