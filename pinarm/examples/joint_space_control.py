"""MLS §5.2–§5.3 on the two-link arm of eq. (4.11): computed torque, PD, augmented PD.

All laws use K_p = 100 and K_v = 25 (diagonal; in 1/s² and 1/s for computed torque, in N m/rad
and N m s/rad for the PD laws) and start at rest at θ = 0; RK4, dt = 1 ms (2 ms for the long
runs).

- Computed torque (4.49) tracking θ_d = (sin t, 0.5 cos t): ë + K_v ė + K_p e = 0, poles −5 and
  −20 s⁻¹, so the error decays at 5 s⁻¹ (Prop. 4.8).
- PD (4.51) to the set-point θ_d = (1.0, 0.5) rad without gravity: converges (Prop. 4.9, LaSalle);
  its local rate is that of the linearization M(θ_d) ë + K_v ė + K_p e = 0.
- The same on a copy with gravity (0, −9.81, 0) m/s²: plain PD settles where
  K_p e = −g(θ_d + e); PD plus g(θ) converges to θ_d with the rate above.
- Augmented PD (4.53) tracking θ_d(t): exponential tracking (Prop. 4.10).
- The notes' §19 law u = −K x, x = (θ − θ_d, θ̇), K = [K_p K_v]: no feedforward, so it lags:
  the error settles to A |1 − H(j)| per joint, H(s) = K_p / (s² + K_v s + K_p), lag
  −arg H(j) / ω at ω = 1 rad/s.

Rates are measured as the least-squares slope of ln ‖(e, ė)‖ over the samples where the norm
lies between 1e-2 and 1e-9 of its maximum.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.optimize import fsolve

import pinarm
from pinarm.control import (
    PD,
    AugmentedPD,
    ComputedTorque,
    NaiveStateFeedback,
    PDGravityCompensation,
    notes_reference,
)
from pinarm.examples.report import Motion, Report, computed, save_trajectories
from pinarm.sim import Trajectory, decay_rate, simulate

__all__ = [
    "GRAVITY",
    "KEY",
    "OMEGA",
    "ROBOT",
    "SET_POINT",
    "errors",
    "lag",
    "linearized_rate",
    "measured_rate",
    "run",
    "steady_error",
]

KEY = "joint_space_control"
ROBOT = "planar_2r"
KP, KV = 100.0, 25.0
SET_POINT = np.array([1.0, 0.5])
GRAVITY = (0.0, -9.81, 0.0)
OMEGA = 1.0  # rad/s, of the notes' reference


def errors(trajectory: Trajectory, reference) -> tuple[np.ndarray, np.ndarray]:
    """e = q − q_d and ė = v − v_d along the trajectory, shapes (N, nv)."""
    desired = [reference(t) for t in trajectory.t]
    q_d = np.array([d[0] for d in desired])
    v_d = np.array([d[1] for d in desired])
    return trajectory.q - q_d, trajectory.v - v_d


def measured_rate(t: np.ndarray, e: np.ndarray, e_dot: np.ndarray) -> float:
    """Exponential rate of ‖(e, ė)‖ [1/s] between 1e-2 and 1e-9 of its maximum."""
    x = np.hstack([e, e_dot])
    norm = np.linalg.norm(x, axis=1)
    window = (norm < 1e-2 * norm.max()) & (norm > 1e-9 * norm.max())
    first = int(np.argmax(window))
    window[:first] = False
    last = first + int(np.argmin(window[first:])) if not window[first:].all() else len(t)
    return decay_rate(t[first:last], x[first:last])


def linearized_rate(robot: pinarm.Robot, q: np.ndarray) -> float:
    """min |Re λ| of [[0, I], [−M⁻¹K_p, −M⁻¹K_v]] at q [1/s] (PD about a set-point)."""
    n = robot.nv
    M_inv = np.linalg.inv(robot.M(q))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-M_inv * KP, -M_inv * KV]])
    return float(-np.linalg.eigvals(A).real.max())


def steady_error(t: np.ndarray, e: np.ndarray, t_from: float) -> float:
    """max |e_1| over t >= t_from [rad]."""
    return float(np.abs(e[t >= t_from, 0]).max())


def lag(t: np.ndarray, q: np.ndarray, t_from: float) -> float:
    """Time lag [s] of q_1(t) ≈ a sin ωt + b cos ωt behind sin ωt, over t >= t_from."""
    mask = t >= t_from
    basis = np.column_stack([np.sin(OMEGA * t[mask]), np.cos(OMEGA * t[mask])])
    (a, b), *_ = np.linalg.lstsq(basis, q[mask, 0], rcond=None)
    return float(-math.atan2(b, a) / OMEGA)


def run(out: Path | None = None) -> Report:
    """Simulate the four laws and the naive one; rows of errors and rates."""
    robot = pinarm.load(ROBOT)
    heavy = robot.with_gravity(GRAVITY)
    reference = notes_reference()
    zero = np.zeros(2)
    runs: dict[str, Trajectory] = {}

    ct = ComputedTorque(robot, reference, KP, KV)
    runs["computed_torque"] = simulate(robot, ct, zero, zero, 5.0, 1e-3)
    e_ct, ed_ct = errors(runs["computed_torque"], reference)

    pd = PD(robot, SET_POINT, KP, KV)
    runs["pd"] = simulate(robot, pd, zero, zero, 15.0, 2e-3)
    e_pd, ed_pd = errors(runs["pd"], pd.reference)

    pd_plain_heavy = PD(heavy, SET_POINT, KP, KV)
    runs["pd_gravity_uncompensated"] = simulate(heavy, pd_plain_heavy, zero, zero, 15.0, 2e-3)
    e_pdh, _ = errors(runs["pd_gravity_uncompensated"], pd.reference)

    def offset_equation(e: np.ndarray) -> np.ndarray:
        return KP * e + heavy.g(SET_POINT + e)

    predicted_offset = fsolve(offset_equation, np.zeros(2), xtol=1e-13)

    pdg = PDGravityCompensation(heavy, SET_POINT, KP, KV)
    runs["pd_gravity_compensation"] = simulate(heavy, pdg, zero, zero, 15.0, 2e-3)
    e_pdg, ed_pdg = errors(runs["pd_gravity_compensation"], pd.reference)

    apd = AugmentedPD(robot, reference, KP, KV)
    runs["augmented_pd"] = simulate(robot, apd, zero, zero, 15.0, 2e-3)
    e_apd, ed_apd = errors(runs["augmented_pd"], reference)

    naive = NaiveStateFeedback.from_gains(robot, reference, KP, KV)
    t_naive = 10.0 + 4 * math.pi
    runs["naive"] = simulate(robot, naive, zero, zero, t_naive, 2e-3)
    e_nv, _ = errors(runs["naive"], reference)

    H = KP / (KP - OMEGA**2 + 1j * KV * OMEGA)
    naive_amplitude = abs(1 - H)  # joint 1, amplitude 1 rad
    naive_lag = -np.angle(H) / OMEGA

    rate_ct = measured_rate(runs["computed_torque"].t, e_ct, ed_ct)
    rate_ct_predicted = float(-np.roots([1.0, KV, KP]).real.max())
    rate_pd = measured_rate(runs["pd"].t, e_pd, ed_pd)
    rate_pd_predicted = linearized_rate(robot, SET_POINT)
    rate_pdg = measured_rate(runs["pd_gravity_compensation"].t, e_pdg, ed_pdg)
    rate_apd = measured_rate(runs["augmented_pd"].t, e_apd, ed_apd)

    def norms(e: np.ndarray) -> tuple[float, float]:
        n = np.linalg.norm(e, axis=1)
        return float(n.max()), float(n[-1])

    ct_max, ct_final = norms(e_ct)
    pd_max, pd_final = norms(e_pd)
    pdg_max, pdg_final = norms(e_pdg)
    apd_max, apd_final = norms(e_apd)
    t_nv = runs["naive"].t
    naive_measured = steady_error(t_nv, e_nv, 10.0)
    naive_lag_measured = lag(t_nv, runs["naive"].q, 10.0)
    ct_after = float(np.linalg.norm(e_ct[runs["computed_torque"].t >= 3.0], axis=1).max())

    rows = [
        computed("gains", "K_p = 100, K_v = 25 (diagonal), all laws"),
        computed("computed torque: max ‖e‖ [rad]", ct_max),
        computed("computed torque: final ‖e(5 s)‖ [rad]", ct_final),
        computed("computed torque: measured rate [1/s]", rate_ct),
        computed("computed torque: rate of ë + Kv ė + Kp e = 0 [1/s]", rate_ct_predicted),
        computed("PD set-point, no gravity: max ‖e‖ [rad]", pd_max),
        computed("PD set-point, no gravity: final ‖e(15 s)‖ [rad]", pd_final),
        computed("PD set-point: measured rate [1/s]", rate_pd),
        computed(
            "PD set-point: rate of the linearization at θ_d [1/s]",
            rate_pd_predicted,
            "min |Re λ| of M(θ_d) ë + Kv ė + Kp e = 0",
        ),
        computed(
            "plain PD under gravity: final e [rad]",
            e_pdh[-1],
            "settles off the set-point",
        ),
        computed("plain PD under gravity: solution of Kp e = −g(θ_d + e) [rad]", predicted_offset),
        computed("PD + gravity compensation: max ‖e‖ [rad]", pdg_max),
        computed("PD + gravity compensation: final ‖e(15 s)‖ [rad]", pdg_final),
        computed("PD + gravity compensation: measured rate [1/s]", rate_pdg),
        computed("augmented PD: max ‖e‖ [rad]", apd_max),
        computed("augmented PD: final ‖e(15 s)‖ [rad]", apd_final),
        computed("augmented PD: measured rate [1/s]", rate_apd),
        computed(
            "naive u = −K x: steady error amplitude, joint 1 [rad]",
            naive_measured,
            "max |e_1| over t >= 10 s",
        ),
        computed("naive u = −K x: predicted |1 − H(j)| [rad]", naive_amplitude),
        computed("naive u = −K x: measured lag [s]", naive_lag_measured),
        computed("naive u = −K x: predicted lag −arg H(j)/ω [s]", naive_lag),
        computed("computed torque: max ‖e‖ over t >= 3 s [rad]", ct_after, "beside the naive lag"),
    ]
    checks: dict[str, bool] = {
        "computed torque: rate within 2 % of 5 1/s": abs(rate_ct - rate_ct_predicted)
        < 0.02 * rate_ct_predicted,
        "computed torque: final error < 1e-8 rad": ct_final < 1e-8,
        "PD set-point converges (final error < 1e-6 rad)": pd_final < 1e-6,
        "PD set-point: rate within 5 % of its linearization": abs(rate_pd - rate_pd_predicted)
        < 0.05 * rate_pd_predicted,
        "plain PD under gravity: offset as predicted (1e-6 rad)": bool(
            np.abs(e_pdh[-1] - predicted_offset).max() < 1e-6
        ),
        "PD + gravity compensation converges (final error < 1e-6 rad)": pdg_final < 1e-6,
        "PD + gravity compensation: same rate as without gravity (5 %)": abs(rate_pdg - rate_pd)
        < 0.05 * rate_pd,
        "augmented PD tracks exponentially (rate > 0.5 1/s, final error < 1e-6 rad)": rate_apd > 0.5
        and apd_final < 1e-6,
        "naive law: steady error as predicted (2 %)": abs(naive_measured - naive_amplitude)
        < 0.02 * naive_amplitude,
        "naive law: lag as predicted (2 %)": bool(
            abs(naive_lag_measured - naive_lag) < 0.02 * naive_lag
        ),
    }
    save_trajectories(out, **runs)
    # What each run should follow: the notes' reference θ_d(t), or the set-point. The copy
    # with gravity has the arm's kinematics: every run is played with ROBOT.
    titles = {
        "computed_torque": "computed torque (4.49) tracking θ_d = (sin t, 0.5 cos t)",
        "pd": f"PD (4.51) to θ_d = {SET_POINT.tolist()} rad, no gravity",
        "pd_gravity_uncompensated": "plain PD under gravity: settles off the set-point",
        "pd_gravity_compensation": "PD + g(θ) under gravity: converges to the set-point",
        "augmented_pd": "augmented PD (4.53) tracking θ_d(t)",
        "naive": "notes' §19 u = −K x: no feedforward, lags θ_d(t)",
    }
    tracking = {"computed_torque", "augmented_pd", "naive"}
    motions = []
    for name, trajectory in runs.items():
        if name in tracking:
            q_d = np.array([reference(t)[0] for t in trajectory.t])
        else:
            q_d = np.tile(SET_POINT, (len(trajectory), 1))
        desired_tip = np.array([robot.tip_position(q) for q in q_d])
        motions.append(
            Motion(name, ROBOT, trajectory, titles[name], desired_q=q_d, desired_tip=desired_tip)
        )
    return Report(
        key=KEY,
        title="Computed torque, PD (set-point, gravity compensation) and augmented PD",
        source="mls-ch4-robot-dynamics-and-control.txt §5.2–§5.3, Props. 4.8–4.10; notes §19",
        rows=tuple(rows),
        checks=checks,
        motions=tuple(motions),
    )
