"""Inverse kinematics: :func:`solve` (one pose, restarts within a time budget) and :func:`track`
(a sequence of poses, each warm-started from the previous answer)."""

from pinarm.ik.solver import IKResult, PositionLimits, position_limits, solve
from pinarm.ik.targets import pose, reach

__all__ = ["IKResult", "PositionLimits", "pose", "position_limits", "reach", "solve"]
