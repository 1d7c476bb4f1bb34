"""Several distinct IK answers of one pose: :func:`solve_all`.

A 6-DoF arm has up to 16 isolated answers (8 for the UR5's geometry) and a redundant one a
continuum: :func:`solve_all` runs the local iteration of :func:`pinarm.ik.solve` from the given
seeds, then from random configurations within the limits, and keeps every answer that differs
from those already kept by at least ``separation`` in some joint (∞-norm of q_a ⊖ q_b).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from pinarm.errors import InputError
from pinarm.ik.solver import IKResult, _configuration, _solve, _workspace
from pinarm.ik.targets import pose
from pinarm.robot import Robot
from pinarm.validation import describe, floats, scalar

__all__ = [
    "SEPARATION",
    "solve_all",
]

#: Answers closer than this in every joint count as one [rad, m].
SEPARATION = 0.1


def solve_all(
    robot: Robot,
    target: pin.SE3 | ArrayLike,
    frame: str | None = None,
    *,
    seeds: ArrayLike | None = None,
    n_solutions: int = 4,
    separation: float = SEPARATION,
    position_only: bool = False,
    time_budget: float = 0.1,
    tolerance: float = 1e-9,
    rng: np.random.Generator | int | None = None,
) -> tuple[IKResult, ...]:
    """Up to ``n_solutions`` distinct answers that put ``frame`` at ``target``.

    Args:
        robot: the robot (its ``data`` is used: not thread-safe).
        target: as for :func:`pinarm.ik.solve`.
        frame: name of the frame (default: the robot's tip).
        seeds: starts tried first, shape (m, nq) or (nq,); then random configurations.
        n_solutions: how many answers to look for, >= 1.
        separation: two answers are distinct when some joint differs by at least this
            [rad, m], > 0 (default :data:`SEPARATION`).
        position_only: reach the target's position only.
        time_budget: wall time for all the starts [s], > 0.
        tolerance: as for :func:`pinarm.ik.solve`.
        rng: a ``numpy.random.Generator`` or a seed for the random starts.

    Returns:
        The distinct successful answers (:class:`IKResult`, each with ``restarts`` = 0 and its
        own ``iterations``), in the order found: fewer than ``n_solutions`` when the budget ran
        out first, none for an unreachable target.

    Raises:
        InputError: wrong seeds, n_solutions, separation, or the arguments
            :func:`pinarm.ik.solve` refuses.
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (pinarm.load(...))", describe(robot))
    fid = robot.frame_id(frame)
    oMt = pose(target, "target", position_only=position_only)
    if isinstance(n_solutions, bool) or not isinstance(n_solutions, int) or n_solutions < 1:
        raise InputError("n_solutions", "an integer >= 1", describe(n_solutions))
    separation = scalar(separation, "separation", positive=True)
    time_budget = scalar(time_budget, "time_budget", positive=True)
    tolerance = scalar(tolerance, "tolerance", positive=True)
    if isinstance(rng, bool) or not (
        rng is None or isinstance(rng, np.random.Generator | int | np.integer)
    ):
        raise InputError("rng", "None, a seed or a numpy.random.Generator", describe(rng))
    starts = _seeds(robot, seeds)
    generator = np.random.default_rng(rng)
    work = _workspace(robot)
    deadline = time.perf_counter() + time_budget
    found: list[IKResult] = []
    while len(found) < n_solutions:
        left = deadline - time.perf_counter()
        if left <= 0.0:
            break
        q = starts.pop(0) if starts else robot.random_configuration(generator)
        result = _solve(
            robot,
            work,
            fid,
            oMt,
            q,
            position_only=position_only,
            time_budget=left,
            tolerance=tolerance,
            max_restarts=0,
            rng=None,
            q_ref=None,
            weight=1.0,
        )
        if result.success and all(
            np.abs(pin.difference(robot.model, other.q, result.q)).max() >= separation
            for other in found
        ):
            found.append(result)
    return tuple(found)


def _seeds(robot: Robot, seeds: Any) -> list[np.ndarray]:
    """The seeds as a list of checked configurations."""
    if seeds is None:
        return []
    arr = floats(seeds, "seeds", f"configurations, shape (m, {robot.nq})")
    if arr.ndim == 1:
        arr = arr[None]
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] != robot.nq:
        raise InputError("seeds", f"configurations, shape (m, {robot.nq})", describe(seeds))
    return [_configuration(robot, row, f"seeds[{i}]").copy() for i, row in enumerate(arr)]
