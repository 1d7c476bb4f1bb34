"""MLS Example 4.8, Figs. 4.10–4.11: a step of the tip target under joint-space and workspace
computed torque on the two-link arm (planar_2r, no gravity).

The arm rests at θ0 = (−0.5, 1.8) rad; the goal is θ1 = (0.6, 1.1) rad, i.e. the tip moves
from x0 = f(θ0) to x1 = f(θ1) (f: the tip's xy position). Both controllers use K_p = 100,
K_v = 10 (diagonal, ζ = 0.5: underdamped, as in the figures).

- Joint space (4.49) with a step θ_d: 0 → θ1: every joint follows the same scalar response, so
  θ(t) moves along the straight segment θ0 → θ1 (and overshoots along it), while the tip path
  is curved (Fig. 4.10).
- Workspace (MLS §5.4) with a step x_d: x0 → x1: ë + K_v ė + K_p e = 0 in tip coordinates, so
  the tip moves on the straight line through x0 and x1, overshoot included, while θ(t) is
  curved (Fig. 4.11).

Reported: the largest distance of each path from the straight line through its start and goal
(perpendicular distance; the overshoot along the line, e^{−πζ/√(1−ζ²)} = 16.3 % of the step for
both, is reported apart, since it lies on the line and beyond the segment's end).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import pinarm
from pinarm.control import ComputedTorque, Step, WorkspaceComputedTorque
from pinarm.examples.report import Motion, Report, computed, save_trajectories, tip_positions
from pinarm.sim import simulate

__all__ = ["KEY", "THETA0", "THETA1", "line_deviation", "run"]

KEY = "workspace_vs_joint"
THETA0 = np.array([-0.5, 1.8])
THETA1 = np.array([0.6, 1.1])
KP, KV = 100.0, 10.0
T_FINAL, DT = 3.0, 1e-3


def line_deviation(path: np.ndarray, start: np.ndarray, goal: np.ndarray) -> tuple[float, float]:
    """Largest perpendicular distance of ``path`` (N, k) from the line start → goal, and the
    largest progress along it as a fraction of |goal − start| (1 = reached, > 1 = overshoot)."""
    length = float(np.linalg.norm(goal - start))
    direction = (goal - start) / length
    relative = path - start
    along = relative @ direction
    perpendicular = relative - np.outer(along, direction)
    return float(np.linalg.norm(perpendicular, axis=1).max()), float(along.max() / length)


def run(out: Path | None = None) -> Report:
    """Simulate both step responses; rows of path deviations and overshoots."""
    robot = pinarm.load("planar_2r")
    x0 = robot.tip_position(THETA0)[:2]
    x1 = robot.tip_position(THETA1)[:2]
    joint = ComputedTorque(robot, Step(THETA0, THETA1), KP, KV)
    workspace = WorkspaceComputedTorque(robot, Step(x0, x1), KP, KV)
    v0 = np.zeros(2)
    tj = simulate(robot, joint, THETA0, v0, T_FINAL, DT)
    tw = simulate(robot, workspace, THETA0, v0, T_FINAL, DT)
    joint_tips, work_tips = tip_positions(tj), tip_positions(tw)

    joint_tip, _ = line_deviation(joint_tips[:, :2], x0, x1)
    joint_theta, joint_theta_progress = line_deviation(tj.q, THETA0, THETA1)
    work_tip, work_tip_progress = line_deviation(work_tips[:, :2], x0, x1)
    work_theta, _ = line_deviation(tw.q, THETA0, THETA1)
    zeta = KV / (2 * math.sqrt(KP))
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    reach = float(np.linalg.norm(work_tips[:, :2], axis=1).max())

    rows = [
        computed("start tip x0 = f(θ0) [m]", x0),
        computed("goal tip x1 = f(θ1) [m]", x1),
        computed("gains", "K_p = 100, K_v = 10 (ζ = 0.5) in both"),
        computed(
            "joint-space CT: max distance of the tip path from the line x0 → x1 [m]",
            joint_tip,
            "curved (Fig. 4.10)",
        ),
        computed(
            "workspace CT: max distance of the tip path from the line x0 → x1 [m]",
            work_tip,
            "straight (Fig. 4.11)",
        ),
        computed(
            "joint-space CT: max distance of θ(t) from the line θ0 → θ1 [rad]",
            joint_theta,
            "straight in joint space",
        ),
        computed(
            "workspace CT: max distance of θ(t) from the line θ0 → θ1 [rad]",
            work_theta,
            "curved in joint space",
        ),
        computed("joint-space CT: overshoot along θ0 → θ1 [-]", joint_theta_progress - 1.0),
        computed("workspace CT: overshoot along x0 → x1 [-]", work_tip_progress - 1.0),
        computed("overshoot of ë + Kv ė + Kp e = 0, e^(−πζ/√(1−ζ²)) [-]", overshoot),
        computed("workspace CT: largest tip radius reached [m]", reach, "reach l1 + l2 = 1.8 m"),
        computed(
            "joint-space CT: final tip error [m]", float(np.linalg.norm(joint_tips[-1, :2] - x1))
        ),
        computed(
            "workspace CT: final tip error [m]", float(np.linalg.norm(work_tips[-1, :2] - x1))
        ),
    ]
    checks = {
        "workspace tip path straight (< 1e-6 m from the line)": work_tip < 1e-6,
        "joint-space tip path curved (> 1 cm from the line)": joint_tip > 1e-2,
        "joint-space θ path straight (< 1e-6 rad)": joint_theta < 1e-6,
        "workspace θ path curved (> 1e-2 rad)": work_theta > 1e-2,
        "both overshoot by e^(−πζ/√(1−ζ²)) (1e-3)": abs(joint_theta_progress - 1 - overshoot) < 1e-3
        and abs(work_tip_progress - 1 - overshoot) < 1e-3,
    }
    save_trajectories(out, joint_space=tj, workspace=tw)
    segment = np.array([[*x0, 0.0], [*x1, 0.0]])  # the straight line the workspace law follows
    motions = (
        Motion(
            "joint_space",
            robot.name,
            tj,
            "joint-space CT: curved tip path (Fig. 4.10)",
            desired_tip=segment,
        ),
        Motion(
            "workspace",
            robot.name,
            tw,
            "workspace CT: straight tip path (Fig. 4.11)",
            desired_tip=segment,
        ),
    )
    return Report(
        key=KEY,
        title="Step response of joint-space and workspace computed torque",
        source="mls-ch4-robot-dynamics-and-control.txt §5.4, Example 4.8, Figs. 4.10–4.11",
        rows=tuple(rows),
        checks=checks,
        motions=motions,
    )
