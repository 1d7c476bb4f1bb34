"""Notes §20–§22: the computed-torque command of the point-mass 2R arm at t = 1 s.

θ_d(t) = (sin t, 0.5 cos t) (eq. (6)), K_p = 100 I, K_v = 20 I, and the state the notes take at
t = 1 s, θ = (0.5, 0.2) rad, θ̇ = (0.8, −0.3) rad/s. pinarm computes u = θ̈_d + K_v ė + K_p e
(eq. (4) with its second K_v read as K_p, as eq. (5) requires), M, C, G and τ = M u + C θ̇ + G
(eq. (2)) by two routes — Pinocchio through :class:`~pinarm.control.ComputedTorque` and the
hand-written closed form of :mod:`pinarm.closed_form.planar_2r_point_mass` — and sets the notes'
printed numbers beside them.
"""

from __future__ import annotations

import math

import numpy as np

import pinarm
from pinarm.closed_form import for_robot
from pinarm.control import ComputedTorque
from pinarm.control.references import notes_reference
from pinarm.examples.report import Report, compare, computed

__all__ = ["AGREE", "KEY", "THETA", "THETA_DOT", "TIME", "run"]

KEY = "planar_2r_computed_torque"
TIME = 1.0
THETA = np.array([0.5, 0.2])
THETA_DOT = np.array([0.8, -0.3])
KP, KV = 100.0, 20.0
AGREE = 1e-12  # two routes, relative


def _notes_coriolis(robot: pinarm.Robot, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
    """The notes' §22.2 factorization [[−2h θ̇2, −h θ̇2], [h θ̇1, 0]], h = m2 L1 L2 sin θ2."""
    p = robot.parameters
    h = p["m2"] * p["L1"] * p["L2"] * math.sin(theta[1])
    return np.array([[-2 * h * theta_dot[1], -h * theta_dot[1]], [h * theta_dot[0], 0.0]])


def run() -> Report:
    """Compute the §20–§22 numbers by two routes and compare them with the printed ones."""
    robot = pinarm.load("planar_2r_point_mass")
    closed = for_robot(robot)
    reference = notes_reference()
    q_d, v_d, a_d = reference(TIME)
    e, e_dot = q_d - THETA, v_d - THETA_DOT  # the notes' sign: e = θ_d − θ
    controller = ComputedTorque(robot, reference, Kp=KP, Kv=KV)
    u = controller.command(TIME, THETA, THETA_DOT)
    u_by_hand = a_d + KV * e_dot + KP * e
    tau = controller(TIME, THETA, THETA_DOT)

    M, C, g = robot.M(THETA), robot.C(THETA, THETA_DOT), robot.g(THETA)
    M_cf, C_cf, g_cf = closed.M(THETA), closed.C(THETA, THETA_DOT), closed.g(THETA)
    tau_cf = M_cf @ u_by_hand + C_cf @ THETA_DOT + g_cf
    C_notes = _notes_coriolis(robot, THETA, THETA_DOT)
    u_printed = np.array([25.7, 8.3])
    tau_from_printed_u = M @ u_printed + C @ THETA_DOT + g

    def close(a: np.ndarray, b: np.ndarray) -> bool:
        return bool(np.linalg.norm(a - b) <= AGREE * (1 + np.linalg.norm(b)))

    rows = (
        compare("θ_d(1) [rad]", q_d, ["0.841", "0.270"]),
        compare(
            "θ̇_d(1) [rad/s]",
            v_d,
            ["0.540", "-0.420"],
            "θ̇_d2 = −0.5 sin 1 = −0.42074 rounds to −0.421",
        ),
        compare("θ̈_d(1) [rad/s²]", a_d, ["-0.841", "-0.270"]),
        compare("e = θ_d − θ [rad]", e, ["0.341", "0.070"]),
        compare("ė = θ̇_d − θ̇ [rad/s]", e_dot, ["-0.260", "-0.120"], "ė2 = −0.12074 → −0.121"),
        compare(
            "u = θ̈_d + K_v ė + K_p e [rad/s²]",
            u,
            ["25.7", "8.3"],
            "the printed sum of the printed terms is (28.06, 4.33); the notes' u is wrong",
        ),
        compare("M(θ) [kg m²]", M, [["6.81", "2.14"], ["2.14", "0.96"]]),
        compare(
            "C(θ, θ̇), the notes' factorization [N m s]",
            C_notes,
            [["0.0285", "0.0142"], ["0.1904", "0"]],
            "−2(1.5)(1)(0.8)(−0.3) = 0.72, printed 0.144; and 0.96 sin 0.2 = 0.19072",
        ),
        computed(
            "C(θ, θ̇), Christoffel (MLS eq. 4.23) [N m s]",
            C,
            "the notes' C gives the same C θ̇ but Ṁ − 2C is not skew for it",
        ),
        compare("C θ̇ [N m]", C @ THETA_DOT, ["0.0185", "0.1523"], "follows from the 0.144 slip"),
        compare("G(θ) [N m]", g, ["39.14", "9.00"]),
        compare(
            "τ with the printed u [N m]",
            tau_from_printed_u,
            ["231.96", "72.15"],
            "the C θ̇ slip removed; the notes also round M u to (192.8, 63.0)",
        ),
        compare("τ = M u + C θ̇ + G [N m]", tau, ["231.96", "72.15"], "the printed u is wrong"),
        computed("τ, closed form of notes §7.3 [N m]", tau_cf),
    )
    checks = {
        "u: ComputedTorque equals θ̈_d + K_v ė + K_p e": close(u, u_by_hand),
        "M: Pinocchio equals the closed form": close(M, M_cf),
        "C: Pinocchio equals the closed form": close(C, C_cf),
        "G: Pinocchio equals the closed form": close(g, g_cf),
        "τ: Pinocchio's rnea equals the closed form": close(tau, tau_cf),
        "C θ̇: the notes' factorization equals Christoffel's": close(
            C_notes @ THETA_DOT, C @ THETA_DOT
        ),
        "Ṁ − 2C skew for Christoffel's C": close(
            (robot.Mdot(THETA, THETA_DOT) - 2 * C) + (robot.Mdot(THETA, THETA_DOT) - 2 * C).T,
            np.zeros((2, 2)),
        ),
    }
    return Report(
        key=KEY,
        title="computed torque of the point-mass 2R arm at t = 1 s",
        source="planar-2dof-arm-notes §20–§22, eqs. (2)–(7)",
        rows=rows,
        checks=checks,
    )
