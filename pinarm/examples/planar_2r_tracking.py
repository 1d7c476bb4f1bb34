"""Notes §14–§17: computed-torque tracking of θ_d = (sin t, 0.5 cos t) by the point-mass 2R arm.

The arm starts at rest at θ(0) = 0 (§20.1) under the computed-torque law (notes eqs. (2)–(4),
MLS (4.49)) with K_p = 100 I, K_v = 20 I. With a perfect model the error e = θ − θ_d obeys
ë + K_v ė + K_p e = 0 (eq. (5)); with K_v² = 4 K_p each joint is critically damped, double pole
at −10 s⁻¹, so e(t) = (e0 + (ė0 + 10 e0) t) e^{−10 t} with e0 = θ(0) − θ_d(0) = (0, −0.5) rad
and ė0 = θ̇(0) − θ̇_d(0) = (−1, 0) rad/s. The simulated error (RK4, dt = 1 ms) is set beside it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pinarm
from pinarm.control import ComputedTorque, notes_reference
from pinarm.examples.report import Motion, Report, computed, save_trajectories
from pinarm.sim import simulate

__all__ = ["KEY", "SAMPLES", "analytic_error", "run"]

KEY = "planar_2r_tracking"
KP, KV = 100.0, 20.0
T_FINAL, DT = 5.0, 1e-3
SAMPLES = (0.1, 0.5, 1.0)


def analytic_error(t: np.ndarray, e0: np.ndarray, e_dot0: np.ndarray) -> np.ndarray:
    """e(t) = (e0 + (ė0 + ω e0) t) e^{−ω t}, ω = √K_p = K_v / 2 = 10 s⁻¹, shape (N, 2) [rad]."""
    omega = KV / 2.0
    t = np.asarray(t, dtype=float)[:, None]
    return (e0 + (e_dot0 + omega * e0) * t) * np.exp(-omega * t)


def run(out: Path | None = None) -> Report:
    """Simulate the tracking and compare its error with the analytic solution of eq. (5)."""
    robot = pinarm.load("planar_2r_point_mass")
    reference = notes_reference()
    controller = ComputedTorque(robot, reference, KP * np.eye(2), KV * np.eye(2))
    trajectory = simulate(robot, controller, np.zeros(2), np.zeros(2), T_FINAL, DT)
    desired = [reference(t) for t in trajectory.t]
    q_d = np.array([d[0] for d in desired])
    v_d = np.array([d[1] for d in desired])
    e = trajectory.q - q_d
    e_dot = trajectory.v - v_d
    expected = analytic_error(trajectory.t, e[0], e_dot[0])
    deviation = float(np.abs(e - expected).max())
    final_error = float(np.linalg.norm(e[-1]))
    index = {t: round(t / DT) for t in (*SAMPLES, 1.0)}
    theta_1 = trajectory.q[index[1.0]]

    rows = [
        computed("K_p, K_v", "100 I [1/s²], 20 I [1/s]: double pole at −10 1/s per joint"),
        computed("e(0) = θ(0) − θ_d(0) [rad]", e[0]),
        computed("ė(0) [rad/s]", e_dot[0]),
    ]
    for t in SAMPLES:
        k = index[t]
        rows.append(computed(f"e({t:g} s), simulated [rad]", e[k]))
        rows.append(computed(f"e({t:g} s), (e0 + (ė0 + 10 e0) t) e^(−10 t) [rad]", expected[k]))
    rows += [
        computed(
            "max |e − e_analytic| over 0–5 s [rad]",
            deviation,
            "RK4, dt = 1 ms, controller evaluated at every stage",
        ),
        computed(
            "θ(1 s) of the closed loop [rad]",
            theta_1,
            "the notes' §20.3 takes θ(1) = (0.5, 0.2) rad as an assumed measured state; from "
            "rest at θ = 0 the error has decayed by ~e^−10 at t = 1 s, so θ(1) ≈ θ_d(1)",
        ),
        computed("θ_d(1 s) [rad]", q_d[index[1.0]]),
        computed("final error ‖e(5 s)‖ [rad]", final_error),
        computed("peak |τ| [N m]", float(np.abs(trajectory.tau).max())),
    ]
    checks = {
        "error follows the analytic solution of ë + Kv ė + Kp e = 0 to 1e-6 rad": deviation < 1e-6,
        "final error below 1e-9 rad": final_error < 1e-9,
        "θ(1 s) within 1e-3 rad of θ_d(1 s)": bool(np.abs(theta_1 - q_d[index[1.0]]).max() < 1e-3),
    }
    save_trajectories(out, planar_2r_tracking=trajectory)
    desired_tip = np.array([robot.tip_position(q) for q in q_d])
    motion = Motion(
        "planar_2r_tracking",
        robot.name,
        trajectory,
        "computed torque from rest: θ_d = (sin t, 0.5 cos t)",
        desired_q=q_d,
        desired_tip=desired_tip,
    )
    return Report(
        key=KEY,
        title="Computed-torque tracking of θ_d = (sin t, 0.5 cos t) from rest",
        source="planar-2dof-arm-notes.txt §14–§17, §20",
        rows=tuple(rows),
        checks=checks,
        motions=(motion,),
    )
