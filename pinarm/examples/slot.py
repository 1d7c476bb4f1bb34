"""MLS §6.2–§6.3: hybrid force/position control of a planar 2R arm whose tip moves in a slot.

The arm is ``planar_2r`` (l1 = 1.0, l2 = 0.8 m); the slot is the line through (1.2, 0) m at
α = 60°. The controller is eq. (4.63), τ = τ_φ + λ_d(t) ∇h(θ), with computed torque on the slot
coordinate s (K_p = 625 s⁻², K_v = 50 s⁻¹: a double pole at −25), s_d(t) = 0.3 sin t m and
λ_d(t) = 10 + 2 sin 2t N, from s(0) = 0.02 m (a 2 cm position error). The arm is simulated
held in the slot (:func:`pinarm.sim.constrained.simulate_constrained`: Gauss's principle as a
proxsuite QP, which returns the constraint force λ), and its s(t) compared with the reduced
model of eq. (4.62). Then the plant is 10 % heavier than the controller's model: the position
loop corrects the error, the force, which has no feedback, does not (MLS's remark after eq.
(4.63)). Last, :class:`~pinarm.control.hybrid.HybridQP` chooses τ under |τ| <= 10 N m.

Errata of the printed slot example (pinarm uses the corrected forms; both values shown):
the first entry of J = ∂f/∂s lacks a square under its root, and the control law's λ n is
λ ∇h (n is the 2-D normal; the joint-space direction is ∇h = J_pᵀ n).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin

import pinarm
from pinarm.constraints import Slot, printed_gradient, printed_h, printed_jacobian
from pinarm.control.hybrid import HybridForcePosition, HybridQP
from pinarm.control.references import Sinusoid
from pinarm.examples.report import Motion, Report, compare, computed
from pinarm.sim.constrained import (
    ConstrainedDynamics,
    ConstrainedTrajectory,
    simulate_constrained,
    simulate_reduced,
)
from pinarm.sim.trajectory import save_npz

__all__ = [
    "ALPHA",
    "AMPLITUDE",
    "KEY",
    "MASS_SCALE",
    "POINT",
    "ROBOT",
    "SETTLED",
    "TORQUE_LIMIT",
    "force_desired",
    "run",
]

KEY = "slot"
ROBOT = "planar_2r"
POINT = (1.2, 0.0)  # (l, 0) [m]
ALPHA = math.pi / 3  # [rad]
AMPLITUDE = 0.3  # s_d = 0.3 sin t [m]
KP, KV = 625.0, 50.0  # [1/s², 1/s]
S0, SDOT0 = 0.02, 0.3  # initial s [m] and ṡ [m/s] (s_d(0) = 0, ṡ_d(0) = 0.3)
T_FINAL, DT = 4.0, 2e-3  # [s]
SETTLED = 0.5  # errors are measured from this time on [s]
MASS_SCALE = 1.1
TORQUE_LIMIT = 10.0  # [N m]


def force_desired(t: float) -> float:
    """λ_d(t) = 10 + 2 sin 2t [N]."""
    return 10.0 + 2.0 * math.sin(2.0 * t)


def _max(x: np.ndarray) -> float:
    return float(np.max(np.abs(x)))


def _errors(slot: Slot, run: ConstrainedTrajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = run.trajectory.t
    s = np.array([slot.coordinate(q) for q in run.trajectory.q])
    position = s - AMPLITUDE * np.sin(t)
    force = run.force[:, 0] - (10.0 + 2.0 * np.sin(2.0 * t))
    return s, position, force


def run(out: Path | None = None) -> Report:
    """The slot at s = 0, then the three constrained simulations and the reduced model."""
    robot = pinarm.load(ROBOT)
    slot = Slot(robot, POINT, ALPHA)
    q_0 = slot.f(0.0)
    J_0 = slot.jacobian(0.0)
    J_printed = printed_jacobian(slot, 0.0)
    h = 1e-6
    J_fd = (slot.f(h) - slot.f(-h)) / (2 * h)
    grad_0 = slot.gradient(q_0)[0]
    reference = Sinusoid([AMPLITUDE], 1.0)
    q0, v0 = slot.state(S0, SDOT0)

    def controller(model: pinarm.Robot) -> HybridForcePosition:
        return HybridForcePosition(model, slot, reference, force_desired, KP, KV)

    perfect = simulate_constrained(robot, controller(robot), slot, q0, v0, T_FINAL, DT)
    s, e_pos, e_force = _errors(slot, perfect)
    settled = perfect.t >= SETTLED
    reduced = simulate_reduced(robot, controller(robot), slot, S0, SDOT0, T_FINAL, DT)
    reduced_gap = float(np.max(np.abs(reduced.s - s)))

    # λ of the simulation's QP against the KKT system and Pinocchio's constrained dynamics.
    k = len(perfect.t) // 3
    qk, vk, tauk = perfect.trajectory.q[k], perfect.trajectory.v[k], perfect.trajectory.tau[k]
    gauss = ConstrainedDynamics(robot, slot)
    a_qp, lam_qp, _ = gauss(qk, vk, tauk)
    a_kkt, lam_kkt = gauss.kkt(qk, vk, tauk)
    G = slot.gradient(qk)
    drift = slot.gradient_dot_v(qk, vk) + gauss.omega * (
        2.0 * G @ vk + gauss.omega * slot.value(qk)
    )
    a_pin = pin.forwardDynamics(robot.model, robot.data, qk, vk, tauk, G, drift)
    lam_pin = -np.array(robot.data.lambda_c)  # Pinocchio's λ is the reaction on the robot

    plant = robot.with_scaled_inertias(MASS_SCALE)
    heavy = simulate_constrained(robot, controller(robot), slot, q0, v0, T_FINAL, DT, plant=plant)
    _, e_pos_heavy, e_force_heavy = _errors(slot, heavy)

    limited_controller = HybridQP(
        robot, slot, reference, force_desired, KP, KV, torque_bounds=TORQUE_LIMIT, min_force=1.0
    )
    limited = simulate_constrained(robot, limited_controller, slot, q0, v0, T_FINAL, DT)
    _, e_pos_lim, e_force_lim = _errors(slot, limited)
    # Without active limits the QP is eq. (4.63).
    loose = HybridQP(robot, slot, reference, force_desired, KP, KV, torque_bounds=1e6)
    law = controller(robot)
    samples = perfect.trajectory
    loose_gap = max(
        float(np.max(np.abs(loose(t, q, v) - law(t, q, v))))
        for t, q, v in zip(samples.t[::100], samples.q[::100], samples.v[::100], strict=True)
    )

    if out is not None:
        folder = Path(out)
        perfect.save(folder / "perfect_model.npz")
        heavy.save(folder / "mass_error.npz")
        limited.save(folder / "torque_limited_qp.npz")
        arrays = {"t": reduced.t, "s": reduced.s, "sdot": reduced.sdot}
        save_npz(folder / "reduced_model.npz", arrays)

    M_0 = robot.M(q_0)
    p = robot.parameters
    iz1 = p["m1"] * (p["l1"] ** 2 + p["w"] ** 2) / 12
    iz2 = p["m2"] * (p["l2"] ** 2 + p["w"] ** 2) / 12
    a_ = iz1 + iz2 + p["m1"] * p["r1"] ** 2 + p["m2"] * (p["l1"] ** 2 + p["r2"] ** 2)
    b_ = p["m2"] * p["l1"] * p["l2"]
    d_ = iz2 + p["m2"] * p["r2"] ** 2
    c2 = math.cos(q_0[1])
    M_printed = np.array([[a_ + b_ * c2, d_ + 0.5 * b_ * c2], [d_ + 0.5 * b_ * c2, d_]])

    rows = (
        computed("slot normal n = (sin α, −cos α)", slot.normal),
        computed("θ = f(0), elbow down as printed [rad]", q_0, "θ2 = π + cos⁻¹(…) ≡ cos⁻¹(…) − π"),
        compare(
            "J(0) = ∂f/∂s [rad/m]",
            J_0,
            [f"{x:.4f}" for x in J_printed],
            "printed J1's root is √(1 − (R² + l1² − l2²)/(4 l1² R²)), R² = s² + 2ls cos α + l²; "
            "the numerator must be squared (the printed formula is evaluated beside)",
        ),
        compare(
            "joint-space direction of the normal force at s = 0",
            grad_0,
            [f"{x:.4f}" for x in slot.normal],
            "the slot law prints λ n (2-D normal); eq. (4.63) and the physics need λ ∇h = J_pᵀ n",
        ),
        computed("∇h(f(0)) = J_pᵀ n [m/rad]", grad_0),
        computed("perfect model: max |s − s_d| for t >= 0.5 s [m]", _max(e_pos[settled])),
        computed("perfect model: max |λ − λ_d| for t >= 0.5 s [N]", _max(e_force[settled])),
        computed("perfect model: max |λ − λ_d| over the run [N]", _max(e_force)),
        computed("perfect model: max |h(θ)| (constraint residual) [m]", perfect.max_residual),
        computed("perfect model: max |∇h·θ̇| [m/s]", _max(perfect.velocity_residual)),
        computed("max |s_full − s_reduced (eq. 4.62)| [m]", reduced_gap),
        computed(
            f"λ at t = {perfect.t[k]:.3g} s: QP, KKT, Pinocchio [N]",
            [float(lam_qp[0]), float(lam_kkt[0]), float(lam_pin[0])],
        ),
        computed(
            "10 % heavier plant: max |s − s_d| for t >= 0.5 s [m]", _max(e_pos_heavy[settled])
        ),
        computed(
            "10 % heavier plant: max |λ − λ_d| for t >= 0.5 s [N]",
            _max(e_force_heavy[settled]),
            "no force feedback: the error follows the model error and does not decay",
        ),
        computed("10 % heavier plant: |λ − λ_d| at the end [N]", abs(float(e_force_heavy[-1]))),
        computed("eq. (4.63): max |τ| over the run [N m]", _max(perfect.trajectory.tau)),
        computed(
            f"HybridQP, |τ| <= {TORQUE_LIMIT:g} N m: max |τ| [N m]", _max(limited.trajectory.tau)
        ),
        computed("HybridQP: max |s − s_d| for t >= 0.5 s [m]", _max(e_pos_lim[settled])),
        computed(
            "HybridQP: max |λ − λ_d| over the run [N]",
            _max(e_force_lim),
            "the force gives way while the limit is active (the initial transient)",
        ),
    )
    checks = {
        "f(0) lies in the slot (printed h(f(0)) = 0)": abs(printed_h(slot, q_0)) < 1e-12,
        "J(0) equals the finite difference of f": bool(np.max(np.abs(J_0 - J_fd)) < 1e-7),
        "the printed J(0) does not": bool(np.max(np.abs(J_printed - J_fd)) > 1e-3),
        "∇h from Pinocchio equals the printed ∇h(θ)": bool(
            np.max(np.abs(grad_0 - printed_gradient(slot, q_0))) < 1e-12
        ),
        "the printed M(θ) (β = m2 l1 l2) equals Pinocchio's (r2 = l2/2)": bool(
            np.max(np.abs(M_0 - M_printed)) < 1e-12
        ),
        "perfect model: position error < 1e-5 m after 0.5 s": bool(
            np.max(np.abs(e_pos[settled])) < 1e-5
        ),
        "perfect model: force error < 1e-3 N after 0.5 s": bool(
            np.max(np.abs(e_force[settled])) < 1e-3
        ),
        "constraint drift < 1e-8 m": perfect.max_residual < 1e-8 and heavy.max_residual < 1e-8,
        "full simulation and reduced model (4.62) agree to 1e-6 m": reduced_gap < 1e-6,
        "λ: QP equals the KKT system and Pinocchio": bool(
            abs(float(lam_qp[0] - lam_kkt[0])) < 1e-8 and abs(float(lam_qp[0] - lam_pin[0])) < 1e-8
        )
        and bool(np.max(np.abs(a_qp - a_kkt)) < 1e-8 and np.max(np.abs(a_qp - a_pin)) < 1e-8),
        "heavier plant: force error not corrected (> 100x the perfect model's)": bool(
            np.max(np.abs(e_force_heavy[settled])) > 100 * np.max(np.abs(e_force[settled]))
        ),
        "HybridQP: torque limit met": bool(
            np.max(np.abs(limited.trajectory.tau)) <= TORQUE_LIMIT + 1e-6
        ),
        "HybridQP without active limits equals eq. (4.63)": loose_gap < 1e-8,
    }
    ends = np.array([[*slot.point, 0.0]] * 2) + np.outer([-0.45, 0.45], [*slot.direction, 0.0])
    normal = np.array([*slot.normal, 0.0])

    def motion(name: str, run: ConstrainedTrajectory, title: str) -> Motion:
        # The force the tip presses on the slot's wall: λ along the slot normal.
        return Motion(
            name, ROBOT, run.trajectory, title, slot=ends, force=run.force[:, :1] * normal
        )

    motions = (
        motion(
            "perfect_model",
            perfect,
            "eq. (4.63), perfect model: s_d = 0.3 sin t, λ_d = 10 + 2 sin 2t",
        ),
        motion("mass_error", heavy, "eq. (4.63), plant 10 % heavier: the force is not corrected"),
        motion("torque_limited_qp", limited, "HybridQP under |τ| ≤ 10 N m"),
    )
    return Report(
        key=KEY,
        title="hybrid force/position control of a 2R arm in a slot",
        source="mls-ch4-robot-dynamics-and-control, §6.1–§6.3, eqs. (4.57)–(4.63)",
        rows=rows,
        checks=checks,
        motions=motions,
    )
