"""Input checks shared by the analysis functions: finite arrays, square matrices, nq = nv robots."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.validation import describe, floats


def finite(arr: np.ndarray, name: str) -> NDArray[np.float64]:
    """``arr`` if every entry is finite, else InputError naming ``name``."""
    if not np.isfinite(arr).all():
        raise InputError(name, "finite values", "an array with NaN or inf")
    return arr


def square(x: ArrayLike, name: str) -> NDArray[np.float64]:
    """``x`` as a finite float64 square matrix of shape (n, n), n >= 1."""
    arr = floats(x, name, "a square matrix of shape (n, n)")
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise InputError(name, "a square matrix of shape (n, n)", describe(x))
    return finite(arr, name)


def vector_space_robot(robot: Any, hint: str = "") -> Robot:
    """``robot`` if it is a Robot with nq = nv (revolute and prismatic joints only).

    Raises InputError naming ``robot`` otherwise (``hint`` is appended to the message).
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot", type(robot).__name__)
    if robot.nq != robot.nv:
        raise InputError(
            "robot",
            "a robot with nq = nv (revolute and prismatic joints only)",
            f"{robot.name} with nq = {robot.nq}, nv = {robot.nv}",
            hint,
        )
    return robot
