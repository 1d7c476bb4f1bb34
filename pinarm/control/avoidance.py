"""Collision avoidance for the acceleration-level controllers: the velocity damper of second order.

The velocity damper (Faverjon–Tournassoud 1987, Kanehiro et al. 2008) keeps a pair of bodies at
signed distance d from closing faster than ḋ ≥ −ξ (d − d_s). A controller commands q̈, not q̇,
so the rows here ask the distance to behave like a critically damped second-order system that
cannot cross the safety distance d_s:

    d̈ + 2ω ḋ + ω² (d − d_s) ≥ 0,        ḋ = −G q̇,   d̈ = −G q̈ − (J̇ q̇ terms),

with G = −n̂ᵀ(J_b − J_a) the rows of :func:`pinarm.geometry.distance_constraints` (J of the
closest points held fixed on their links). The curvature term (the points' own J̇ q̇, the turn
of the normal) is left out: the rows are first-order accurate in the motion of the closest
points, exact for a point moving along the normal. As rows of C q̈ ≤ u:

    G q̈ ≤ ω² (d − d_s) − 2ω G q̇.

Only pairs closer than the influence distance d_i get a row; the others are left free (±inf),
so a controller's QP keeps a fixed number of inequalities, one per checked pair. With the
critically damped rows the distance undershoots no equilibrium: it approaches d_s from above
without crossing it (to the accuracy above), wherever the task asks the arm to go.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pinarm.errors import InputError, PinarmError
from pinarm.geometry.constraints import damper
from pinarm.robot import Robot
from pinarm.validation import describe, scalar

__all__ = [
    "AVOIDANCE_TASK_WEIGHT",
    "AvoidanceRows",
    "AvoidanceSettings",
    "avoidance_settings",
]

AVOIDANCE_TASK_WEIGHT = 1e4
"""The task's weight (in the joint weight's units) while a pair is within the influence distance:
damped least squares with damping 1e-4, soft enough that the arm brakes and slides instead of
meeting the task with unbounded joint accelerations."""


@dataclass(frozen=True)
class AvoidanceSettings:
    """How a controller keeps its robot out of collision.

    Attributes:
        safety_distance: d_s [m], the distance every checked pair keeps (≥ 0).
        influence_distance: d_i [m], pairs closer than this get a row (> d_s).
        bandwidth: ω [rad/s], of the critically damped distance dynamics above: the larger, the
            later and harder the arm brakes in front of an obstacle.
    """

    safety_distance: float = 0.02
    influence_distance: float = 0.10
    bandwidth: float = 20.0


def avoidance_settings(
    robot: Robot, safety_distance: float, influence_distance: float, bandwidth: float
) -> AvoidanceSettings:
    """The checked settings for ``robot`` (it must have collision geometry)."""
    if not robot.has_collision_geometry:
        raise InputError(
            "avoid_collisions",
            "a robot with collision geometry (<collision> elements in its URDF) or obstacles",
            f"{robot.name}, which has none",
        )
    safety = scalar(safety_distance, "safety_distance", nonnegative=True)
    influence = scalar(influence_distance, "influence_distance", positive=True)
    omega = scalar(bandwidth, "bandwidth", positive=True)
    if influence <= safety:
        raise InputError(
            "influence_distance", f"a distance > safety_distance = {safety:g} m", influence
        )
    return AvoidanceSettings(safety, influence, omega)


class AvoidanceRows:
    """The damper rows of a robot, written into a fixed block of a QP's inequalities.

    Args:
        robot: the robot (with collision geometry; its obstacles as they are now).
        settings: the distances and the bandwidth.

    The block has one row per checked pair at construction (``robot.collision_pairs``); adding
    obstacles afterwards needs a new controller (a call then raises PinarmError).
    """

    def __init__(self, robot: Robot, settings: AvoidanceSettings) -> None:
        if not isinstance(settings, AvoidanceSettings):
            raise InputError("settings", "an AvoidanceSettings", describe(settings))
        self.robot = robot
        self.settings = settings
        self.rows = len(robot.collision_pairs)
        self._collision = robot.collision_model
        self.closest: tuple = ()

    def fill(
        self,
        q: NDArray[np.float64],
        v: NDArray[np.float64],
        C: NDArray[np.float64],
        lower: NDArray[np.float64],
        upper: NDArray[np.float64],
    ) -> int:
        """Write the rows at (q, v) into ``C``, ``lower``, ``upper`` (views of this block:
        shapes (rows, nv), (rows,), (rows,)); returns how many pairs are within reach."""
        s = self.settings
        omega = s.bandwidth
        G, h, pairs = damper(
            self._collision, q, s.influence_distance, s.safety_distance, omega * omega
        )
        m = len(pairs)
        if m > self.rows:
            raise PinarmError(
                f"{self.robot.name} has {len(self.robot.collision_pairs)} checked pairs now but "
                f"had {self.rows} when the controller was built: build the controller after "
                "adding obstacles"
            )
        C[:m] = G
        C[m:] = 0.0
        lower[:] = -math.inf
        upper[:m] = h - 2.0 * omega * (G @ v)
        upper[m:] = math.inf
        self.closest = pairs
        return m
