"""IK along a sequence of poses: each sample warm-started from the previous answer, continuous.

:func:`track` solves sample i by the local iteration of :func:`pinarm.ik.solve` from the answer
of sample i − 1 (the first from ``q0``), without random restarts: a restart may land on another
branch of the inverse kinematics (elbow up instead of down, a wrist flip), and a branch switch
between two close poses is a jump of the arm, not a motion. A sample fails when its pose is not
reached within the tolerance, or when its answer differs from the previous one by more than
``max_step`` in some joint (the largest |Δq_j| [rad, m], the ∞-norm of ``q_i ⊖ q_{i−1}``): a
jump that large between consecutive samples means the path crossed a singularity or left the
branch, which interpolated joint motion between the two samples would not follow.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError
from pinarm.ik.solver import _configuration, _solve, _workspace
from pinarm.ik.targets import pose
from pinarm.robot import Robot
from pinarm.validation import describe, scalar

__all__ = [
    "MAX_STEP",
    "IKTrack",
    "track",
]

#: Default bound on the joint step between consecutive samples [rad, m] (∞-norm).
MAX_STEP = 0.2


@dataclass(frozen=True)
class IKTrack:
    """The answer of :func:`track`, one row per pose.

    Attributes:
        q: the configurations, shape (n, nq), within the joint limits.
        position_error: distance of the frame's origin from each target [m], shape (n,).
        orientation_error: angle between the frame's and each target's orientation [rad],
            shape (n,); NaN with ``position_only`` (not measured).
        reached: per sample, pose within the tolerance and step within ``max_step``, shape (n,).
        joint_step: the ∞-norm of q_i ⊖ q_{i−1} [rad, m], shape (n,); 0 for the first sample
            (its start q0 is a warm start, not a sample of the motion).
        success: every sample reached.
        message: "" on success; otherwise the first failing sample and why.
    """

    q: NDArray[np.float64]
    position_error: NDArray[np.float64]
    orientation_error: NDArray[np.float64]
    reached: NDArray[np.bool_]
    joint_step: NDArray[np.float64]
    success: bool
    message: str

    @property
    def max_joint_step(self) -> float:
        """The largest joint step between consecutive samples [rad, m]."""
        return float(self.joint_step.max())


def track(
    robot: Robot,
    poses: Sequence[pin.SE3 | ArrayLike] | ArrayLike,
    q0: ArrayLike,
    *,
    frame: str | None = None,
    position_only: bool = False,
    tolerance: float = 1e-9,
    max_step: float = MAX_STEP,
    time_budget: float = 0.02,
) -> IKTrack:
    """Inverse kinematics along ``poses``, each sample warm-started from the previous answer.

    Args:
        robot: the robot (its ``data`` is used: not thread-safe).
        poses: n >= 1 target poses of the frame in the base: ``pinocchio.SE3`` objects or 4×4
            homogeneous matrices [m] (a sequence, or an array of shape (n, 4, 4)); with
            ``position_only``, also positions, shape (n, 3) [m].
        q0: the start of the first sample, shape (nq,).
        frame: name of the frame (default: the robot's tip).
        position_only: reach the positions only.
        tolerance: a pose is reached when its position error [m] and orientation error [rad]
            are both at most this, > 0.
        max_step: the largest joint step allowed between consecutive samples [rad, m], > 0
            (default :data:`MAX_STEP`).
        time_budget: wall time per sample [s], > 0.

    Returns:
        The :class:`IKTrack`: every sample is solved even after a failure (from the previous
        answer); ``success`` and ``message`` say whether and where the track broke.

    Raises:
        InputError: no poses, a pose that is not a rigid transform (argument ``poses``, the
            index in the message), a wrong q0, non-positive tolerance, max_step or budget.
        UnknownNameError: an unknown frame name.
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (pinarm.load(...))", describe(robot))
    fid = robot.frame_id(frame)
    targets = _poses(poses, position_only)
    q = _configuration(robot, q0, "q0").copy()
    tolerance = scalar(tolerance, "tolerance", positive=True)
    max_step = scalar(max_step, "max_step", positive=True)
    time_budget = scalar(time_budget, "time_budget", positive=True)
    work = _workspace(robot)
    n = len(targets)
    Q = np.empty((n, robot.nq))
    position_error, orientation_error = np.empty(n), np.empty(n)
    reached, joint_step = np.zeros(n, dtype=bool), np.zeros(n)
    message = ""
    for i, target in enumerate(targets):
        result = _solve(
            robot,
            work,
            fid,
            target,
            q,
            position_only=position_only,
            time_budget=time_budget,
            tolerance=tolerance,
            max_restarts=0,
            rng=None,
            q_ref=None,
            weight=1.0,
        )
        if i:
            joint_step[i] = float(np.abs(pin.difference(robot.model, q, result.q)).max())
        jumped = joint_step[i] > max_step
        reached[i] = result.success and not jumped
        if not reached[i] and not message:
            if not result.success:
                error = f"position error {result.position_error:.3g} m" + (
                    ""
                    if position_only
                    else f", orientation error {result.orientation_error:.3g} rad"
                )
                message = (
                    f"sample {i}: the pose was not reached from sample {i - 1}'s answer ({error})"
                )
            else:
                message = (
                    f"sample {i}: a joint step of {joint_step[i]:.3g} from sample {i - 1} exceeds "
                    f"max_step = {max_step:g} (a branch switch or a singularity on the path)"
                )
        Q[i], q = result.q, result.q
        position_error[i], orientation_error[i] = result.position_error, result.orientation_error
    return IKTrack(
        Q,
        position_error,
        orientation_error,
        reached,
        joint_step,
        bool(reached.all()),
        message,
    )


def _poses(poses: Any, position_only: bool) -> list[pin.SE3]:
    """The poses checked one by one; errors name ``poses`` and the index."""
    if isinstance(poses, pin.SE3 | str | bytes) or poses is None:
        raise InputError("poses", "a sequence of poses", describe(poses))
    try:
        items = list(poses)
    except TypeError:
        raise InputError("poses", "a sequence of poses", describe(poses)) from None
    if not items:
        raise InputError("poses", "at least one pose", "an empty sequence")
    out = []
    for i, item in enumerate(items):
        try:
            out.append(pose(item, "poses", position_only=position_only))
        except InputError as exc:
            raise InputError("poses", exc.expected, f"poses[{i}]: {exc.received}") from None
    return out
