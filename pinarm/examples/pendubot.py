"""Exam Ex. 4: the Pendubot's forced equilibria and their local stabilization by state feedback.

pinarm finds the forced equilibria numerically (root finding of the unactuated row of g(q) over
a grid of q̄1, :func:`pinarm.analysis.forced_equilibria`) and checks them against the exam's
families q̄2 = −q̄1 ± π/2, τ̄ = a4 cos q̄1 with a4 = g0 (m1 dc1 + m2 l1) (eqs. (21)–(22)). It
linearizes at the upright equilibrium (π/2, 0) and at the forced one (π/4, π/4) (link 2
vertical up, τ̄ = a4 cos(π/4)), tests controllability (eq. (23) and the 4 × 4 matrix 𝒞),
designs an LQR gain and a pole placement, simulates the closed loop from a perturbation, and
estimates the region of attraction of the upright equilibrium on a grid of initial angles.

The exam's footnote says controllability "is generically satisfied"; pinarm finds the
exceptions: on the families, 𝒞 drops to rank 2 exactly where cos q̄2 = 0, i.e. at
q̄ = (0, ±π/2) and (π, ±π/2) (link 1 horizontal).

With an output folder it draws the region of attraction, the eigenvalues at the upright
equilibrium (open loop, LQR, pole placement) and the joint errors and torques of the LQR
stabilization; the LQR and pole-placement stabilizations from the perturbation are played back.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pinarm
from pinarm.analysis import (
    Linearization,
    RegionOfAttraction,
    StateFeedback,
    classify,
    controllability,
    forced_equilibria,
    forced_equilibrium,
    grid_samples,
    linearize,
    lqr,
    place,
    region_of_attraction,
)
from pinarm.examples.report import Motion, Report, Row, compare, computed
from pinarm.files import writer
from pinarm.sim import Trajectory, simulate

__all__ = [
    "KEY",
    "PERTURBATION",
    "POLES",
    "Q_FORCED",
    "Q_WEIGHT",
    "ROA_TOL",
    "ROBOT",
    "R_WEIGHT",
    "exam_a4_a5",
    "exam_model",
    "exam_state_space",
    "family_deviation",
    "run",
]

KEY = "pendubot"
ROBOT = "pendubot"
Q_FORCED = np.array([np.pi / 4, np.pi / 4])  # link 2 vertical up, link 1 at 45°
Q_WEIGHT = np.diag([10.0, 10.0, 1.0, 1.0])
R_WEIGHT = 1.0
POLES = np.array([-3.0, -4.0, -5.0, -6.0])  # [1/s]
PERTURBATION = np.array([0.1, -0.1])  # [rad]
T_FINAL, DT = 6.0, 2e-3  # [s]
ROA_SPAN, ROA_POINTS, ROA_T = 0.6, 9, 6.0  # ±rad, points per axis, horizon [s]
ROA_TOL = 1e-3


def exam_a4_a5(p: dict[str, float]) -> tuple[float, float]:
    """a4 = g0 (m1 dc1 + m2 l1) (eq. (22)) and a5 = g0 m2 dc2 [N m]."""
    return p["g0"] * (p["m1"] * p["dc1"] + p["m2"] * p["l1"]), p["g0"] * p["m2"] * p["dc2"]


def exam_model(
    p: dict[str, float], q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, c (with q̇ where eq. (20) prints q̈) and g of eq. (20), a1…a5 from the parameters."""
    m1, m2, l1, dc1, dc2, I1, I2 = (p[k] for k in ("m1", "m2", "l1", "dc1", "dc2", "I1", "I2"))
    a1 = I1 + m1 * dc1**2 + I2 + m2 * (l1**2 + dc2**2)
    a2 = m2 * l1 * dc2
    a3 = I2 + m2 * dc2**2
    a4, a5 = exam_a4_a5(p)
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    M = np.array([[a1 + 2 * a2 * c2, a3 + a2 * c2], [a3 + a2 * c2, a3]])
    c = np.array([-a2 * s2 * (v[1] ** 2 + 2 * v[0] * v[1]), a2 * s2 * v[0] ** 2])
    g = np.array([a4 * np.cos(q[0]) + a5 * np.cos(q[0] + q[1]), a5 * np.cos(q[0] + q[1])])
    return M, c, g


def family_deviation(q: np.ndarray) -> float:
    """|q̄2 − (−q̄1 ± π/2)| (mod 2π), the nearer of the two families [rad]."""
    d = [(q[1] + q[0] - s * np.pi / 2 + np.pi) % (2 * np.pi) - np.pi for s in (1.0, -1.0)]
    return float(min(abs(x) for x in d))


def exam_state_space(M: np.ndarray, G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The exam's realization in Δx = (Δq, M̄ Δq̇): A = [[0, M̄⁻¹], [−Ḡ, 0]], b = (0, 0, 1, 0)."""
    Z = np.zeros((2, 2))
    A = np.block([[Z, np.linalg.inv(M)], [-G, Z]])
    return A, np.array([[0.0], [0.0], [1.0], [0.0]])


def _pair(lin: Linearization) -> tuple[np.ndarray, np.ndarray]:
    return lin.A, lin.B


def _eig_pairs(values: np.ndarray) -> list[list[float]]:
    return [[float(z.real), float(z.imag)] for z in values]


def _figure(roa: RegionOfAttraction, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 4))
    d = roa.samples[:, :2] - roa.x_eq[:2]
    ax.scatter(d[roa.attracted, 0], d[roa.attracted, 1], c="tab:green", s=18, label="attracted")
    ax.scatter(d[~roa.attracted, 0], d[~roa.attracted, 1], c="tab:red", s=18, label="not")
    ax.set_xlabel("Δq1 [rad]")
    ax.set_ylabel("Δq2 [rad]")
    ax.set_title("Pendubot LQR, upright: region of attraction")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=8)
    fig.tight_layout()
    path = out / "pendubot_roa.png"
    with writer(path) as fh:
        fig.savefig(fh, format="png", dpi=120)
    plt.close(fig)
    return path


def _figures(
    out: Path,
    robot: pinarm.Robot,
    eigenvalues: dict[str, np.ndarray],
    stabilized: Trajectory,
    q_up: np.ndarray,
) -> list[Path]:
    """Eigenvalues at the upright equilibrium, joint errors and torques of the LQR loop."""
    from pinarm.viz import plots

    folder = Path(out)
    label = f"LQR from Δq = {PERTURBATION.tolist()} rad"
    made = [
        plots.eigenvalues(
            None,
            folder / "eigenvalues_upright_open_vs_closed_loop.png",
            labels=eigenvalues,
            title="Upright q̄ = (π/2, 0): eigenvalues, open and closed loop",
        ),
        plots.joint_tracking(
            stabilized,
            np.tile(q_up, (len(stabilized), 1)),
            folder / "lqr_joint_error.png",
            robot=robot,
            title=f"{label}: joint error q̄ − q",
        ),
        plots.torques(stabilized, folder / "lqr_torque.png", robot=robot, title=f"{label}: torque"),
    ]
    return [saved.path for saved in made]


def run(out: Path | None = None) -> Report:
    """Equilibria, linearizations, controllability, LQR, simulation and region of attraction."""
    robot = pinarm.load(ROBOT)
    p = robot.parameters
    a4, a5 = exam_a4_a5(p)

    # Equilibrium families, found numerically.
    q1_grid = np.linspace(-np.pi, np.pi, 25)[:-1]
    eq = forced_equilibria(robot, q1_grid)
    deviation = max(family_deviation(q) for q in eq.q)
    tau_error = float(np.max(np.abs(eq.tau[:, 0] - a4 * np.cos(eq.q[:, 0]))))
    per_value = len(eq) / q1_grid.size

    # Eq. (20) against Pinocchio (a third route to the equilibria: its g has the same zeros).
    rng = np.random.default_rng(3)
    model_error = 0.0
    for _ in range(10):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-2, 2, 2)
        M20, c20, g20 = exam_model(p, q, v)
        model_error = max(
            model_error,
            float(np.abs(M20 - robot.M(q)).max()),
            float(np.abs(c20 - robot.C(q, v) @ v).max()),
            float(np.abs(g20 - robot.g(q)).max()),
        )

    # Upright equilibrium.
    q_up = robot.configuration("upright")
    zero = np.zeros(2)
    tau_up = forced_equilibrium(robot, q_up)
    lin_up = linearize(robot, q_up, zero, tau_up)
    st_up = classify(lin_up.A)
    ctrb_up = controllability(lin_up.A, lin_up.B)
    Mbar = robot.M(q_up)
    h = 1e-6
    Gbar = np.column_stack(
        [(robot.g(q_up + h * e) - robot.g(q_up - h * e)) / (2 * h) for e in np.eye(2)]
    )
    A_exam, b_exam = exam_state_space(Mbar, Gbar)
    ctrb_exam = controllability(A_exam, b_exam)
    e1 = np.array([1.0, 0.0])
    minv_e1 = np.linalg.solve(Mbar, e1)
    C_printed = np.zeros((4, 4))  # the exam's block layout of 𝒞 = (b, Ab, A²b, A³b)
    C_printed[:2, 1] = minv_e1
    C_printed[2:, 0] = e1
    C_printed[2:, 2] = -Gbar @ minv_e1
    C_printed[:2, 3] = -np.linalg.solve(Mbar, Gbar @ minv_e1)

    # A forced equilibrium.
    tau_f = forced_equilibrium(robot, Q_FORCED)
    lin_f = linearize(robot, Q_FORCED, zero, tau_f)
    st_f = classify(lin_f.A)
    ctrb_f = controllability(lin_f.A, lin_f.B)

    # The exceptions to "generically controllable".
    ranks = np.array(
        [
            controllability(*_pair(linearize(robot, q, zero, tau))).rank
            for q, tau in zip(eq.q, eq.tau, strict=True)
        ]
    )
    lost = eq.q[ranks < 4]
    horizontal = np.abs(np.cos(eq.q[:, 1])) < 1e-9

    # LQR and pole placement at the upright equilibrium; LQR at the forced one.
    design = lqr(lin_up.A, lin_up.B, Q_WEIGHT, R_WEIGHT)
    K_place = place(lin_up.A, lin_up.B, POLES)
    wrap = [True, True]
    controller = StateFeedback.about(lin_up, design.K, wrap=wrap)
    q0 = q_up + PERTURBATION
    traj = simulate(robot, controller, q0, zero, T_FINAL, DT)
    err_up = float(np.abs(np.hstack([traj.q[-1] - q_up, traj.v[-1]])).max())
    traj_pp = simulate(
        robot, StateFeedback.about(lin_up, K_place, wrap=wrap), q0, zero, T_FINAL, DT
    )
    err_pp = float(np.abs(np.hstack([traj_pp.q[-1] - q_up, traj_pp.v[-1]])).max())
    design_f = lqr(lin_f.A, lin_f.B, Q_WEIGHT, R_WEIGHT)
    traj_f = simulate(
        robot,
        StateFeedback.about(lin_f, design_f.K, wrap=wrap),
        Q_FORCED + PERTURBATION,
        zero,
        T_FINAL,
        DT,
    )
    err_f = float(np.abs(np.hstack([traj_f.q[-1] - Q_FORCED, traj_f.v[-1]])).max())
    # The exam's form: τ = τ̄ + (K1 K2)(q̄ − q) − (K3 K4) M̄ q̇, i.e. (K3 K4) = K_v M̄⁻¹.
    K_exam = np.concatenate([design.K[0, :2], design.K[0, 2:] @ np.linalg.inv(Mbar)])

    # Region of attraction of the LQR loop on a grid of initial angles (at rest).
    samples = grid_samples(lin_up.x0, [0, 1], [ROA_SPAN, ROA_SPAN], ROA_POINTS)
    roa = region_of_attraction(
        robot, controller, lin_up.x0, samples, t_final=ROA_T, dt=5e-3, tol=ROA_TOL, wrap=wrap
    )
    figures: tuple[str, ...] = ()
    if out is not None:
        closed_pp = np.linalg.eigvals(lin_up.A - lin_up.B @ K_place)
        more = _figures(
            out,
            robot,
            {
                "open loop": st_up.eigenvalues,
                "LQR": design.closed_loop_eigenvalues,
                f"pole placement at {POLES.tolist()}": closed_pp,
            },
            traj,
            q_up,
        )
        figures = tuple(str(f) for f in (_figure(roa, out), *more))
    upright = np.tile(q_up, (len(traj), 1))
    motions = (
        Motion(
            "lqr",
            ROBOT,
            traj,
            f"LQR at the upright equilibrium from Δq = {PERTURBATION.tolist()} rad",
            desired_q=upright,
        ),
        Motion(
            "pole_placement",
            ROBOT,
            traj_pp,
            f"pole placement at {POLES.tolist()} 1/s from Δq = {PERTURBATION.tolist()} rad",
            desired_q=np.tile(q_up, (len(traj_pp), 1)),
        ),
    )

    rows = (
        computed("a4 = g0 (m1 dc1 + m2 l1), a5 = g0 m2 dc2 [N m]", [a4, a5]),
        computed(
            f"equilibria found over {q1_grid.size} values of q̄1 (points per value)",
            [len(eq), per_value],
            "two per q̄1: link 2 vertical up and down",
        ),
        compare(
            "max |q̄2 − (−q̄1 ± π/2)| of the found equilibria [rad]",
            deviation,
            "0.000000",
            "eq. (21): the second link vertical",
        ),
        compare("max |τ̄ − a4 cos q̄1| [N m]", tau_error, "0.000000", "eq. (22)"),
        Row(
            "eq. (20): Coriolis and centrifugal terms",
            "(−a2 s2 (q̇2² + 2 q̇1 q̇2), a2 s2 q̇1²)",
            "(−a2 s2 (q̈2² + 2 q̇1 q̇2), a2 s2 q̈1²)",
            "erratum",
            "squared velocities, not accelerations; with q̇, eq. (20)'s M, c and g equal "
            f"Pinocchio's to {model_error:.1e}",
        ),
        computed("upright q̄ = (π/2, 0): τ̄ [N m]", tau_up),
        computed("upright: A", lin_up.A),
        computed("upright: B", lin_up.B),
        computed("upright: eigenvalues of A [1/s]", _eig_pairs(st_up.eigenvalues)),
        computed("upright: classification", st_up.classification),
        computed(
            "upright: controllability rank, condition of 𝒞",
            [ctrb_up.rank, ctrb_up.condition],
        ),
        computed(
            "upright: rank in the exam's state (Δq, M̄ Δq̇)",
            ctrb_exam.rank,
            "same rank: the exam's realization is a change of state coordinates",
        ),
        Row(
            "𝒞 = (b, Ab, A²b, A³b), the exam's layout",
            "(0, M̄⁻¹e1, 0, −M̄⁻¹ḠM̄⁻¹e1; e1, 0, −ḠM̄⁻¹e1, 0)",
            "(0, M̄⁻¹e1, 0, −M¹ḠM̄⁻¹e1; e1, 0, −ḠM̄⁻¹e1, 0)",
            "erratum",
            "the printed entry 'M^1' is M̄⁻¹ (a typo); with it the layout equals the computed "
            f"𝒞 to {np.abs(C_printed - ctrb_exam.matrix).max():.1e}",
        ),
        computed(f"forced q̄ = {Q_FORCED.round(6).tolist()}: τ̄ [N m]", tau_f),
        compare("forced: τ̄ = a4 cos(π/4) [N m]", tau_f, f"{a4 * np.cos(np.pi / 4):.6f}"),
        computed("forced: A", lin_f.A),
        computed("forced: B", lin_f.B),
        computed("forced: eigenvalues of A [1/s]", _eig_pairs(st_f.eigenvalues)),
        computed("forced: controllability rank", ctrb_f.rank),
        Row(
            "equilibria with an uncontrollable linearization",
            lost.round(6).tolist(),
            "'generically satisfied' (footnote 2)",
            "computed",
            "rank 2 where cos q̄2 = 0 (link 1 horizontal): there M̄⁻¹e1 has equal and "
            "opposite entries, so Ḡ M̄⁻¹e1 = 0",
        ),
        computed("upright LQR: K (Q = diag(10, 10, 1, 1), R = 1)", design.K),
        computed(
            "upright LQR: closed-loop eigenvalues [1/s]", _eig_pairs(design.closed_loop_eigenvalues)
        ),
        computed("upright LQR in the exam's form: (K1, K2, K3, K4)", K_exam),
        computed(f"upright pole placement at {POLES.tolist()}: K", K_place),
        computed(
            f"‖x(T) − x̄‖∞ from Δq = {PERTURBATION.tolist()} rad, T = {T_FINAL:g} s: LQR, "
            "poles, LQR at the forced equilibrium",
            [err_up, err_pp, err_f],
        ),
        computed(
            f"region of attraction (LQR, upright): share of a {ROA_POINTS}×{ROA_POINTS} grid "
            f"|Δq_i| ≤ {ROA_SPAN} rad attracted",
            roa.fraction,
        ),
        computed("region of attraction: inner radius ‖Δq‖∞ [rad]", roa.radius),
    )
    checks = {
        "eq. (20) (with q̇ for q̈) equals Pinocchio's M, C q̇, g": model_error < 1e-12,
        "found equilibria lie on the families q̄2 = −q̄1 ± π/2": deviation < 1e-9,
        "τ̄ = a4 cos q̄1 on every found equilibrium": tau_error < 1e-9,
        "two equilibria per value of q̄1": bool(per_value == 2),
        "upright and forced equilibria: linearization at an equilibrium": bool(
            lin_up.equilibrium and lin_f.equilibrium
        ),
        "upright: unstable open loop, controllable": bool(
            st_up.classification == "unstable" and ctrb_up.controllable
        ),
        "exam's realization: same rank, 𝒞 layout as printed (M̄⁻¹ read for M^1)": bool(
            ctrb_exam.rank == ctrb_up.rank and np.allclose(C_printed, ctrb_exam.matrix, atol=1e-6)
        ),
        "LQR and pole placement: closed loop stable": bool(
            design.closed_loop_eigenvalues.real.max() < 0
            and np.allclose(
                np.sort(np.linalg.eigvals(lin_up.A - lin_up.B @ K_place).real), np.sort(POLES)
            )
        ),
        "simulations converge (‖x(T) − x̄‖∞ < 1e-3)": max(err_up, err_pp, err_f) < 1e-3,
        "uncontrollable exactly where cos q̄2 = 0": bool(
            horizontal.any() and np.array_equal(ranks < 4, horizontal)
        ),
        "rank 2 there": bool((ranks[horizontal] == 2).all()),
        "the perturbation of the simulation lies in the estimated region": bool(
            np.abs(PERTURBATION).max() < roa.radius
        ),
    }
    return Report(
        key=KEY,
        title="Pendubot: forced equilibria, linearization, controllability, LQR",
        source="robotics2-exam-2024-07-08 Ex. 4, eqs. (20)–(23)",
        rows=rows,
        checks=checks,
        figures=figures,
        motions=motions,
    )
