"""IK targets: poses checked as rigid transforms, and how far an arm can reach."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.validation import describe, floats, vector

__all__ = [
    "ORTHONORMAL",
    "pose",
    "reach",
    "reach_hint",
]

#: A 4×4 target's rotation must be orthonormal to this tolerance.
ORTHONORMAL = 1e-9


def pose(target: Any, name: str = "target", *, position_only: bool = False) -> pin.SE3:
    """``target`` as a ``pinocchio.SE3`` (itself when it is one), checked to be a rigid
    transform.

    Args:
        target: a ``pinocchio.SE3`` or a 4×4 homogeneous matrix [m]; with ``position_only``,
            also a position, shape (3,) [m] (its rotation is then the identity, unused).
        name: the argument's name in error messages.
        position_only: accept a position.

    Raises:
        InputError: not a pose, NaN or inf entries, a last row other than (0, 0, 0, 1), or a
            rotation block R with |RᵀR − I| > ORTHONORMAL or det R <= 0.
    """
    if isinstance(target, pin.SE3):
        R, p = target.rotation.tolist(), target.translation.tolist()
    else:
        T = floats(target, name, "a pinocchio.SE3 or a 4×4 homogeneous matrix")
        if T.shape == (3,):
            if not position_only:
                raise InputError(
                    name,
                    "a pinocchio.SE3 or a 4×4 homogeneous matrix",
                    "a position of shape (3,)",
                    "pass position_only=True to reach a position",
                )
            return pin.SE3(np.eye(3), vector(T, 3, name))
        if T.shape != (4, 4):
            expected = "a pinocchio.SE3, a 4×4 homogeneous matrix" + (
                " or a position of shape (3,)" if position_only else ""
            )
            raise InputError(name, expected, describe(target))
        rows = T.tolist()
        if not math.isfinite(math.fsum(map(math.fsum, rows))):
            raise InputError(name, "finite values", "NaN or inf entries")
        if rows[3] != [0.0, 0.0, 0.0, 1.0]:
            raise InputError(name, "a homogeneous matrix with last row (0, 0, 0, 1)", rows[3])
        R, p = [row[:3] for row in rows[:3]], [row[3] for row in rows[:3]]
    # |RᵀR − I| and det R in plain floats: a dozen numpy calls would cost more than a solve step
    (a, b, c), (d, e, f), (g, h, i) = R
    deviation = max(
        abs(a * a + d * d + g * g - 1.0),
        abs(b * b + e * e + h * h - 1.0),
        abs(c * c + f * f + i * i - 1.0),
        abs(a * b + d * e + g * h),
        abs(a * c + d * f + g * i),
        abs(b * c + e * f + h * i),
    )
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if not (deviation <= ORTHONORMAL and det > 0.0 and math.isfinite(math.fsum(p))):
        if not (math.isfinite(deviation) and math.isfinite(math.fsum(p))):
            raise InputError(name, "finite values", "NaN or inf entries")
        raise InputError(
            name,
            f"a rotation block R with |RᵀR − I| <= {ORTHONORMAL:g} and det R = +1",
            f"|RᵀR − I| = {deviation:.3g}, det R = {det:.6g}",
            "orthonormalize it, e.g. with pinocchio.SE3(pinocchio.Quaternion(R).normalized()...)",
        )
    if isinstance(target, pin.SE3):
        return target  # checked; pinarm never modifies it
    return pin.SE3(np.array(R), np.array(p))


def reach(robot: Robot, fid: int) -> tuple[np.ndarray, float]:
    """An upper bound on how far frame ``fid`` gets from the first joint of its chain.

    Returns:
        (origin, radius): the first joint's origin in the base [m], shape (3,), and the sum of
        the distances between consecutive joint origins along the chain, the frame's offset
        from its joint and, for prismatic joints, the largest |limit| [m] (inf when a prismatic
        or multi-coordinate joint is unbounded). The frame never leaves the ball of that radius
        about that origin, whatever q.
    """
    model = robot.model
    frame = model.frames[fid]
    radius = float(np.linalg.norm(frame.placement.translation))
    joint = frame.parentJoint
    chain = []
    while joint > 0:
        chain.append(joint)
        joint = model.parents[joint]
    if not chain:  # a frame on the base never moves
        return np.array(frame.placement.translation), 0.0
    for j in chain:
        if model.parents[j] > 0:
            radius += float(np.linalg.norm(model.jointPlacements[j].translation))
        shortname = model.joints[j].shortname()
        if not (shortname.startswith("JointModelR") or "Spherical" in shortname):
            i, n = model.idx_qs[j], model.nqs[j]  # a joint that translates its child
            bounds = np.concatenate(
                [model.lowerPositionLimit[i : i + n], model.upperPositionLimit[i : i + n]]
            )
            radius += float(np.abs(bounds).max()) if np.isfinite(bounds).all() else math.inf
    return np.array(model.jointPlacements[chain[-1]].translation), radius


def reach_hint(robot: Robot, fid: int, target: pin.SE3) -> str:
    """A sentence for a target beyond the arm's reach ("" when it may be within it); when the
    target is more than 100 times the reach away but within it once divided by 1000, it asks
    whether the target was given in millimetres."""
    origin, radius = reach(robot, fid)
    distance = float(np.linalg.norm(target.translation - origin))
    if not distance > radius:
        return ""
    text = (
        f"the target is {distance:.4g} m from the arm's first joint, which its frame "
        f"{robot.model.frames[fid].name!r} never gets farther from than about {radius:.3g} m"
    )
    if distance >= 100.0 * radius and distance / 1000.0 <= radius:  # a unit slip, likely
        text += ": was the target in millimetres?"
    return text
