"""Computed torque with a model error: the plant's masses are 10 % above the controller's.

MLS §5.3 (after Prop. 4.10): "asymptotic tracking requires exact cancellation ... In practice,
errors in modeling will result in errors in tracking." The point-mass 2R arm of the notes tracks
θ_d = (sin t, 0.5 cos t) from rest with K_p = 100 I, K_v = 20 I (as in ``planar_2r_tracking``),
once with a perfect model and once with the plant ``robot.with_scaled_inertias(1.1)``.

With point masses M, C and g all scale with the masses, so the plant is s (M a + h) = τ with
s = 1.1 and h = C v + g. Substituting τ = M u + h, u = a_d − K_v ė − K_p e:

    s ë + K_v ė + K_p e = (1 − s) (a_d + M⁻¹ h),

a stable linear filter driven by a bounded input: the error stays bounded but not zero. The
prediction integrates this equation (scipy) with its input evaluated along the reference, an
independent route to the simulated error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import pinarm
from pinarm.control import ComputedTorque, notes_reference
from pinarm.examples.report import Motion, Report, computed, save_trajectories
from pinarm.sim import simulate

__all__ = ["KEY", "ROBOT", "SCALE", "SETTLED", "predicted_error", "run"]

KEY = "model_error"
ROBOT = "planar_2r_point_mass"
SCALE = 1.1
KP, KV = 100.0, 20.0
T_FINAL, DT = 10.0, 1e-3
SETTLED = 3.0  # s: the initial transient has decayed (by ~e^−30) by then


def predicted_error(robot: pinarm.Robot, reference, t: np.ndarray, e0, e_dot0) -> np.ndarray:
    """e(t) of s ë + K_v ė + K_p e = (1 − s)(a_d + M⁻¹ h(θ_d, θ̇_d)), shape (N, 2) [rad]."""

    def rhs(time: float, x: np.ndarray) -> np.ndarray:
        q_d, v_d, a_d = reference(time)
        forcing = (1 - SCALE) * (a_d + np.linalg.solve(robot.M(q_d), robot.nle(q_d, v_d)))
        e, e_dot = x[:2], x[2:]
        return np.concatenate([e_dot, (forcing - KV * e_dot - KP * e) / SCALE])

    solution = solve_ivp(
        rhs, (t[0], t[-1]), np.concatenate([e0, e_dot0]), t_eval=t, rtol=1e-10, atol=1e-12
    )
    return solution.y[:2].T


def run(out: Path | None = None) -> Report:
    """Simulate with and without the model error; rows of the tracking errors."""
    robot = pinarm.load(ROBOT)
    plant = robot.with_scaled_inertias(SCALE)
    reference = notes_reference()
    controller = ComputedTorque(robot, reference, KP, KV)
    zero = np.zeros(2)
    perfect = simulate(robot, controller, zero, zero, T_FINAL, DT)
    mismatch = simulate(robot, controller, zero, zero, T_FINAL, DT, plant=plant)

    desired = [reference(t) for t in perfect.t]
    q_d = np.array([d[0] for d in desired])
    v_d = np.array([d[1] for d in desired])
    e_perfect = perfect.q - q_d
    e_mismatch = mismatch.q - q_d
    settled = perfect.t >= SETTLED
    worst_perfect = float(np.linalg.norm(e_perfect[settled], axis=1).max())
    worst_mismatch = float(np.linalg.norm(e_mismatch[settled], axis=1).max())
    prediction = predicted_error(robot, reference, perfect.t, e_mismatch[0], mismatch.v[0] - v_d[0])
    worst_predicted = float(np.linalg.norm(prediction[settled], axis=1).max())
    agreement = float(np.abs(e_mismatch - prediction).max())

    rows = [
        computed("plant masses ÷ model masses", SCALE),
        computed("perfect model: max ‖e‖ over t >= 3 s [rad]", worst_perfect),
        computed("10 % heavier plant: max ‖e‖ over t >= 3 s [rad]", worst_mismatch),
        computed("10 % heavier plant: final e(10 s) [rad]", e_mismatch[-1]),
        computed(
            "predicted max ‖e‖ over t >= 3 s [rad]",
            worst_predicted,
            "s ë + Kv ė + Kp e = (1 − s)(a_d + M⁻¹h) along θ_d, scipy solve_ivp",
        ),
        computed("max |e_simulated − e_predicted| over 0–10 s [rad]", agreement),
    ]
    checks = {
        "perfect model: error vanishes (< 1e-8 rad after 3 s)": worst_perfect < 1e-8,
        "model error: error bounded (< 0.1 rad after 3 s)": worst_mismatch < 0.1,
        "model error: error not zero (> 1e-3 rad after 3 s)": worst_mismatch > 1e-3,
        "model error: simulated error within 10 % of the predicted one": abs(
            worst_mismatch - worst_predicted
        )
        < 0.1 * worst_predicted,
    }
    save_trajectories(out, perfect_model=perfect, heavier_plant=mismatch)
    # Both runs follow θ_d(t); the heavier plant has the arm's kinematics (played with ROBOT).
    desired_tip = np.array([robot.tip_position(q) for q in q_d])
    motions = (
        Motion(
            "perfect_model",
            ROBOT,
            perfect,
            "computed torque, perfect model: the error vanishes",
            desired_q=q_d,
            desired_tip=desired_tip,
        ),
        Motion(
            "heavier_plant",
            ROBOT,
            mismatch,
            f"computed torque, plant masses × {SCALE:g}: bounded, non-zero error",
            desired_q=q_d,
            desired_tip=desired_tip,
        ),
    )
    return Report(
        key=KEY,
        title="Computed torque with the plant's masses 10 % off: bounded, non-zero error",
        source="mls-ch4-robot-dynamics-and-control.txt §5.3 (after Prop. 4.10); notes §14–§17",
        rows=tuple(rows),
        checks=checks,
        motions=motions,
    )
