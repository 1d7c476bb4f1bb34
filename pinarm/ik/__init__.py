"""Inverse kinematics: :func:`solve` (one pose, restarts within a time budget), :func:`solve_all`
(several distinct answers of one pose) and :func:`track` (a sequence of poses, each warm-started
from the previous answer)."""

from pinarm.ik.solutions import solve_all
from pinarm.ik.solver import IKResult, PositionLimits, position_limits, solve
from pinarm.ik.targets import pose, reach
from pinarm.ik.tracking import IKTrack, track

__all__ = [
    "IKResult",
    "IKTrack",
    "PositionLimits",
    "pose",
    "position_limits",
    "reach",
    "solve",
    "solve_all",
    "track",
]
