"""Exam 2024-07-08, Exercise 2: the 2R arm's redundant 1-D task, solved as a proxsuite QP.

The arm is ``planar_2r_unit`` (equal links l = 1 m, no gravity; its masses are pinarm's choice and
matter only for torques). At the exam's state q = (π/4, −π/2) rad, q̇ = (1, −1) rad/s, with the
task r = p_x (J_r = first row of the tip Jacobian), r̈_d = 1 m/s² and q̈0 = −K_v q̇, K_v = diag(2, 2)
s⁻¹, pinarm computes q̈ by three routes — the task-acceleration QP
(:class:`~pinarm.control.redundancy.TaskAccelerationQP`), eq. (4) on Pinocchio's J_r and J̇_r q̇,
and eq. (4) written out with the exam's closed forms of J_r and h — and p̈ = J q̈ + J̇ q̇, with the
printed answer (5) beside. Then bounded variants (joint-acceleration bounds that the unbounded
answer violates, one that leaves the task feasible and one that does not; torque bounds), and
a simulation tracking r_d(t) = 1.2 + 0.2 sin 2t m from the exam's state (an initial task error
of 0.214 m) with the PD correction of eq. (6).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import pinarm
from pinarm.control.redundancy import RedundancyController, TaskAccelerationQP, TipTask
from pinarm.control.references import Sinusoid
from pinarm.examples.report import (
    Motion,
    Report,
    compare,
    computed,
    save_trajectories,
    tip_positions,
)
from pinarm.qp import QPData, kkt_residuals
from pinarm.sim import simulate

__all__ = [
    "AGREE",
    "BOUND_FEASIBLE",
    "BOUND_INFEASIBLE",
    "KEY",
    "KV",
    "QDOT",
    "RDD",
    "ROBOT",
    "TORQUE_LIMIT",
    "L",
    "Q",
    "exam_formula",
    "run",
]

KEY = "redundant_task"
ROBOT = "planar_2r_unit"
Q = np.array([math.pi / 4, -math.pi / 2])  # [rad]
QDOT = np.array([1.0, -1.0])  # [rad/s]
RDD = np.array([1.0])  # r̈_d [m/s²]
KV = 2.0  # K_v = diag(2, 2) [1/s]
L = 1.0  # [m]
# Bounded variants [rad/s², N m].
BOUND_FEASIBLE = (np.array([-1.5, -10.0]), np.array([1.5, 10.0]))  # |q̈1| <= 1.5
BOUND_INFEASIBLE = (np.array([-10.0, -2.2]), np.array([10.0, 2.2]))  # |q̈2| <= 2.2
TORQUE_LIMIT = 1.0
# Tracking simulation.
OFFSET, AMPLITUDE, OMEGA = 1.2, 0.2, 2.0  # r_d = OFFSET + AMPLITUDE sin(OMEGA t) [m, m, rad/s]
KP, KD = 25.0, 10.0  # [1/s², 1/s]: ë + 10 ė + 25 e = 0, a double pole at −5
T_FINAL, DT = 5.0, 1e-3  # [s]
AGREE = 1e-9


def exam_formula(q: np.ndarray, qdot: np.ndarray, rdd: float, kv: float) -> np.ndarray:
    """Eq. (4) written out with the exam's J_r = (−(l s1 + l s12), −l s12) and
    h = −(l c1 q̇1² + l c12 (q̇1 + q̇2)²), in plain floats (the third route)."""
    s1, s12 = math.sin(q[0]), math.sin(q[0] + q[1])
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    J = (-(L * s1 + L * s12), -L * s12)
    h = -(L * c1 * qdot[0] ** 2 + L * c12 * (qdot[0] + qdot[1]) ** 2)
    JJt = J[0] ** 2 + J[1] ** 2
    Jkv = J[0] * kv * qdot[0] + J[1] * kv * qdot[1]
    scale = (rdd - h + Jkv) / JJt
    return np.array([-kv * qdot[0] + J[0] * scale, -kv * qdot[1] + J[1] * scale])


def run(out: Path | None = None) -> Report:
    """The exam's numbers by three routes, the bounded variants and the tracking simulation."""
    robot = pinarm.load(ROBOT)
    qdd0 = -KV * QDOT
    problem = TaskAccelerationQP(robot)
    kin = problem.task.kinematics(Q, QDOT)
    qp = problem.solve(Q, QDOT, RDD, qdd0)
    closed = problem.closed_form(Q, QDOT, RDD, qdd0)
    by_hand = exam_formula(Q, QDOT, float(RDD[0]), KV)
    tip = TipTask(robot, (0, 1)).kinematics(Q, QDOT)
    pdd = tip.J @ qp.qdd + tip.Jdot_v
    h_exam = -(math.cos(Q[0]) * QDOT[0] ** 2 + math.cos(Q[0] + Q[1]) * (QDOT[0] + QDOT[1]) ** 2)

    # Bounded variants.
    feasible = TaskAccelerationQP(robot, acceleration_bounds=BOUND_FEASIBLE).solve(
        Q, QDOT, RDD, qdd0
    )
    infeasible = TaskAccelerationQP(robot, acceleration_bounds=BOUND_INFEASIBLE).solve(
        Q, QDOT, RDD, qdd0
    )
    torque_problem = TaskAccelerationQP(robot, torque_bounds=TORQUE_LIMIT)
    torque = torque_problem.solve(Q, QDOT, RDD, qdd0)
    tau_unbounded = robot.rnea(Q, QDOT, closed.qdd)

    def within(x: np.ndarray, bounds: tuple[np.ndarray, np.ndarray]) -> bool:
        return bool((x >= bounds[0] - 1e-9).all() and (x <= bounds[1] + 1e-9).all())

    data_feasible = QPData(
        H=np.eye(2), g_vec=-qdd0, A=kin.J, b=RDD - kin.Jdot_v, C=np.eye(2),
        l=BOUND_FEASIBLE[0], u=BOUND_FEASIBLE[1],
    )  # fmt: skip
    assert feasible.qp is not None  # the QP route answered
    kkt = kkt_residuals(data_feasible, feasible.qp).max()

    # Tracking simulation with eq. (6), by the QP and by the closed form.
    reference = Sinusoid([AMPLITUDE], OMEGA, offset=OFFSET)
    runs = {}
    for method in ("qp", "closed_form"):
        controller = RedundancyController(robot, reference, Kv=KV, KP=KP, KD=KD, method=method)
        runs[method] = simulate(robot, controller, Q, QDOT, T_FINAL, DT)
    traj = runs["qp"]
    r_d = OFFSET + AMPLITUDE * np.sin(OMEGA * traj.t)
    error = tip_positions(traj)[:, 0] - r_d
    after = traj.t >= 2.0
    route_gap = float(np.max(np.abs(runs["qp"].q - runs["closed_form"].q)))
    save_trajectories(out, tracking_qp=traj, tracking_closed_form=runs["closed_form"])
    # The task fixes p_x = r_d(t) only: the desired tip is (r_d(t), y(t), z(t)), the point of
    # the line x = r_d(t) at the tip's own height, so the tip error is e_x alone.
    motions = tuple(
        Motion(
            f"tracking_{method}",
            ROBOT,
            trajectory,
            f"{label}: p_x tracks r_d = {OFFSET:g} + {AMPLITUDE:g} sin {OMEGA:g}t m (y free)",
            desired_tip=np.column_stack(
                [
                    OFFSET + AMPLITUDE * np.sin(OMEGA * trajectory.t),
                    tip_positions(trajectory)[:, 1],
                    tip_positions(trajectory)[:, 2],
                ]
            ),
        )
        for method, label, trajectory in (
            ("qp", "task-acceleration QP", runs["qp"]),
            ("closed_form", "eq. (4)", runs["closed_form"]),
        )
    )

    rows = (
        computed("J_r(q) [m]", kin.J[0], "first row of Pinocchio's tip Jacobian"),
        computed(
            "h = J̇_r q̇ [m/s²]",
            kin.Jdot_v[0],
            f"the exam's closed form gives {h_exam:.12g}",
        ),
        compare("q̈, QP (proxsuite) [rad/s²]", qp.qdd, ["-2", "2.4142"]),
        compare("q̈, eq. (4) on Pinocchio's J_r [rad/s²]", closed.qdd, ["-2", "2.4142"]),
        compare("q̈, eq. (4) by hand [rad/s²]", by_hand, ["-2", "2.4142"]),
        compare("p̈ = J q̈ + J̇ q̇ [m/s²]", pdd, ["1", "-1.8284"]),
        computed(
            "q̈ with |q̈1| <= 1.5 (task feasible) [rad/s²]",
            feasible.qdd,
            "the unbounded q̈1 = −2 violates the bound; q̈2 is fixed by the task (J_r1 = 0)",
        ),
        computed("p̈_x with |q̈1| <= 1.5 [m/s²]", feasible.achieved[0]),
        computed(
            "q̈ with |q̈2| <= 2.2 (task infeasible: slack QP) [rad/s²]",
            infeasible.qdd,
            "the task needs q̈2 = 2.4142; the slack keeps the closest achievable p̈_x",
        ),
        computed("p̈_x with |q̈2| <= 2.2 (best achievable) [m/s²]", infeasible.achieved[0]),
        computed("τ of the unbounded answer [N m]", tau_unbounded),
        computed(f"τ with |τ| <= {TORQUE_LIMIT:g} N m [N m]", torque.torque),
        computed(f"q̈ with |τ| <= {TORQUE_LIMIT:g} N m [rad/s²]", torque.qdd),
        computed("tracking: |r − r_d| at t = 0 [m]", abs(error[0])),
        computed("tracking: max |r − r_d| for t >= 2 s [m]", float(np.max(np.abs(error[after])))),
        computed("tracking: |r − r_d| at t = 5 s [m]", abs(error[-1])),
        computed("tracking: max |q_QP − q_eq.(4)| over the run [rad]", route_gap),
    )
    checks = {
        "QP equals eq. (4) to 1e-9": bool(np.max(np.abs(qp.qdd - closed.qdd)) <= AGREE),
        "eq. (4) on Pinocchio equals eq. (4) by hand": bool(
            np.max(np.abs(closed.qdd - by_hand)) <= AGREE
        ),
        "J̇_r q̇ equals the exam's h": bool(abs(float(kin.Jdot_v[0]) - h_exam) <= 1e-12),
        "p̈_x equals r̈_d": abs(float(pdd[0]) - float(RDD[0])) <= AGREE,
        "q̈_i q̇_i < 0 (the damping of q̈0 is pursued)": bool((qp.qdd * QDOT < 0).all()),
        "the unbounded answer violates |q̈1| <= 1.5": not within(closed.qdd, BOUND_FEASIBLE),
        "bounded QP: bounds met and task met": within(feasible.qdd, BOUND_FEASIBLE)
        and feasible.task_met
        and abs(float(feasible.achieved[0]) - 1.0) <= AGREE,
        "bounded QP: KKT conditions hold": kkt <= 1e-8,
        "infeasible task: bounds met, shortfall reported": within(infeasible.qdd, BOUND_INFEASIBLE)
        and not infeasible.task_met
        and float(infeasible.slack[0]) > 0.1,
        "torque-bounded QP: |τ| <= limit and task met": torque.torque is not None
        and bool(np.max(np.abs(torque.torque)) <= TORQUE_LIMIT + 1e-8)
        and torque.task_met,
        "the unbounded τ violates the torque limit": bool(
            np.max(np.abs(tau_unbounded)) > TORQUE_LIMIT
        ),
        "tracking error below 1e-4 m after 2 s": bool(np.max(np.abs(error[after])) < 1e-4),
        "tracking: QP and eq. (4) give the same motion": route_gap <= 1e-8,
    }
    return Report(
        key=KEY,
        title="redundant 1-D task of a 2R arm: task-acceleration QP vs eq. (4)",
        source="robotics2-exam-2024-07-08, Exercise 2, eqs. (4)–(6)",
        rows=rows,
        checks=checks,
        motions=motions,
    )
