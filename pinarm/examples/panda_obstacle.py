"""The Panda reaches around a box: collision-free waypoints, a timed motion that keeps clear, and
the same motion without avoidance shown to collide.

``panda_arm`` stands on a table (a slab 1 cm below its base) with a 30 cm tall wall-like box in
front of it; the hand, pointing down, goes from one side of the box to the other.

1. Inverse kinematics (:func:`pinarm.ik.solve` with ``avoid_collisions=True``: its steps carry
   the velocity damper and its restarts discard answers in contact) of the start and goal hand
   poses; each answer is confirmed free of contact with itself, the table and the box
   (:meth:`pinarm.Robot.in_collision`), and solved again from a seeded random start otherwise.
2. Without avoidance: a quintic :class:`~pinarm.control.references.Waypoints` reference start →
   goal in joint space. Its samples touch the box; simulated under computed torque with
   ``collisions="stop"``, the run stops at the first contact (a SimulationError of kind
   ``"collision"`` carrying the partial motion).
3. With avoidance: a via pose above the box (IK with the same rejection), raised until every
   sample of the reference start → via → goal is free; simulated with ``collisions="stop"``: it
   runs to the end, and the smallest distance to the obstacles and to itself over the motion is
   reported.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from pinarm import ik
from pinarm.control import ComputedTorque, Waypoints
from pinarm.errors import SimulationError
from pinarm.examples.report import Motion, Report, computed
from pinarm.geometry import Box
from pinarm.sim import Trajectory, simulate

__all__ = [
    "CHECKED_SAMPLES",
    "DOWN",
    "DT",
    "DURATION",
    "GOAL",
    "IK_OPTIONS",
    "KEY",
    "MAX_REJECTIONS",
    "READY",
    "ROBOT",
    "SETTLE",
    "START",
    "TABLE",
    "VIA_HEIGHTS",
    "WALL",
    "around_the_box",
    "clearance",
    "collision_free_ik",
    "first_contact",
    "run",
    "scene",
]

KEY = "panda_obstacle"
ROBOT = "panda_arm"
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
DOWN = np.diag([1.0, -1.0, -1.0])  # the hand's z axis pointing down
START = np.array([0.4, -0.3, 0.2])  # hand positions [m]
GOAL = np.array([0.4, 0.3, 0.2])
VIA_HEIGHTS = (0.45, 0.5, 0.6, 0.7)  # via hand heights tried, lowest first [m]
TABLE = (Box(1.2, 1.4, 0.04), np.array([0.3, 0.0, -0.03]))  # top 1 cm below the base
WALL = (Box(0.3, 0.1, 0.3), np.array([0.45, 0.0, 0.13]))  # on the table, top at 0.28 m
DURATION = 3.0  # [s]
SETTLE = 0.5  # [s]
DT = 2e-3  # [s]
KP, KV = 100.0, 20.0
CHECKED_SAMPLES = 301  # reference samples checked for contact
IK_OPTIONS: dict[str, Any] = {
    "time_budget": 1.0,
    "max_restarts": 50,
    "rng": 0,
    "avoid_collisions": True,
}
MAX_REJECTIONS = 20


def scene() -> pinarm.Robot:
    """panda_arm with the table and the box."""
    robot = pinarm.load(ROBOT)
    for name, (shape, centre) in (("table", TABLE), ("box", WALL)):
        robot.add_obstacle(name, shape, pin.SE3(np.eye(3), centre))
    return robot


def collision_free_ik(
    robot: pinarm.Robot, position: np.ndarray, q0: np.ndarray
) -> tuple[ik.IKResult, int]:
    """IK of the hand pointing down at ``position`` from ``q0``, then from seeded random starts
    until the answer touches nothing; the answer and how many were rejected."""
    rng = np.random.default_rng(1)
    start = q0
    for rejected in range(MAX_REJECTIONS):
        answer = ik.solve(robot, pin.SE3(DOWN, position), q0=start, **IK_OPTIONS)
        if answer.success and not robot.in_collision(answer.q):
            return answer, rejected
        start = robot.random_configuration(rng)
    raise pinarm.PinarmError(f"no collision-free IK answer at {position} in {MAX_REJECTIONS}")


def first_contact(robot: pinarm.Robot, reference: Waypoints, duration: float) -> float | None:
    """The first of ``CHECKED_SAMPLES`` times of the reference at which the arm touches
    something [s], or None."""
    for t in np.linspace(0.0, duration, CHECKED_SAMPLES):
        if robot.in_collision(reference(t)[0]):
            return float(t)
    return None


def around_the_box(
    robot: pinarm.Robot, start: np.ndarray, goal: np.ndarray
) -> tuple[ik.IKResult, float, Waypoints]:
    """The lowest via pose of :data:`VIA_HEIGHTS` above the box whose reference start → via →
    goal is free at every checked sample: its IK answer, height [m] and reference."""
    for height in VIA_HEIGHTS:
        via, _ = collision_free_ik(robot, np.array([START[0], 0.0, height]), start)
        reference = Waypoints((0.0, DURATION / 2, DURATION), [start, via.q, goal])
        if first_contact(robot, reference, DURATION) is None:
            return via, height, reference
    raise pinarm.PinarmError(f"no via height of {VIA_HEIGHTS} m clears the box")


def _simulate(robot: pinarm.Robot, reference: Waypoints) -> Trajectory | SimulationError:
    controller = ComputedTorque(robot, reference, KP, KV)
    q0 = reference(0.0)[0]
    try:
        return simulate(
            robot, controller, q0, np.zeros(robot.nv), DURATION + SETTLE, DT, collisions="stop"
        )
    except SimulationError as error:
        if error.kind != "collision":
            raise
        return error


def clearance(robot: pinarm.Robot, trajectory: Trajectory, to: str) -> float:
    """The smallest signed distance of the arm to the obstacle ``to`` over the motion's
    samples [m]."""
    return min(d.distance for q in trajectory.q for d in robot.distances(q) if d.links[1] == to)


def run(out: Path | None = None) -> Report:
    """Solve, check and simulate both motions; rows and checks."""
    robot = scene()
    start, start_rejected = collision_free_ik(robot, START, READY)
    goal, goal_rejected = collision_free_ik(robot, GOAL, start.q)

    direct = Waypoints((0.0, DURATION), [start.q, goal.q])
    direct_contact = first_contact(robot, direct, DURATION)
    crashed = _simulate(robot, direct)

    via, height, reference = around_the_box(robot, start.q, goal.q)
    around = _simulate(robot, reference)
    if isinstance(around, SimulationError):
        raise around  # the checked reference, tracked, touched something: a bug
    gap = clearance(robot, around, "box")
    gap_table = clearance(robot, around, "table")
    gap_any = min(robot.min_distance(q) for q in around.q)
    final = float(np.linalg.norm(robot.tip_position(around.q[-1]) - GOAL))

    rows = [
        computed(
            "IK start: position error [m], rejected answers", [start.position_error, start_rejected]
        ),
        computed(
            "IK goal: position error [m], rejected answers", [goal.position_error, goal_rejected]
        ),
        computed("without avoidance: first reference sample in contact [s]", direct_contact),
    ]
    if isinstance(crashed, SimulationError):
        contact = crashed.trajectory.collisions()[0]
        rows += [
            computed("without avoidance: simulation stopped at t [s]", crashed.t),
            computed("without avoidance: first contact", "–".join(contact.links)),
        ]
        direct_motion = crashed.trajectory
    else:
        direct_motion = crashed
    rows += [
        computed("with avoidance: via hand height [m]", height),
        computed("with avoidance: IK via position error [m]", via.position_error),
        computed("with avoidance: smallest distance to the box [m]", gap),
        computed("with avoidance: smallest distance to the table [m]", gap_table, "link0: 1 cm"),
        computed("with avoidance: smallest distance of any checked pair [m]", gap_any),
        computed("with avoidance: final hand position error [m]", final),
    ]
    checks = {
        "IK answers reached (1e-9) and collision-free": start.success
        and goal.success
        and via.success,
        "without avoidance the motion hits the box": direct_contact is not None
        and isinstance(crashed, SimulationError)
        and "box" in crashed.trajectory.collisions()[0].links,
        "with avoidance the motion runs to the end without contact": len(around.t) > 1
        and around.t[-1] == DURATION + SETTLE
        and gap_any > 0.0,
        "with avoidance the hand reaches the goal (< 1 mm)": final < 1e-3,
    }
    motions = (
        Motion("around", ROBOT, around, "the Panda reaches around the box (collision-free)"),
        Motion("direct", ROBOT, direct_motion, "without avoidance: stopped at the first contact"),
    )
    return Report(
        key=KEY,
        title="Panda obstacle: collision-free waypoints around a box, the direct motion collides",
        source="pinarm: pinarm.geometry (coal through Pinocchio), pinarm.ik, simulate collisions=",
        rows=tuple(rows),
        checks=checks,
        figures=(),
        motions=motions,
    )
