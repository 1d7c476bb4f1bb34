"""Exam Ex. 3: elastic two-mass system: equilibrium, regulation, non-collocation, inverse dynamics.

The robot ``two_mass_elastic`` has q = (θ, q): mass B moved by θ (actuated), mass M moved by q
(positive downward, under gravity), a spring K and a damper D on q − θ, viscous friction F_θ,
F_q (eqs. (7)–(8)). pinarm

a) finds the forced equilibria numerically (family parametrized by θ̄) and checks eq. (9):
   τ̄ = −M g0, θ̄ = q̄ − K⁻¹ M g0;
b) simulates the collocated law τ = −M g0 + K_P (θ_d − θ) (eq. (10)) for K_P from 1 to 1000,
   evaluating the exam's V of eq. (15) along each motion (V̇ ≤ 0, the closed form
   −D(θ̇ − q̇)² − F_θ θ̇² − F_q q̇² against finite differences) and LaSalle's conclusion;
c) finds the critical gain of the non-collocated law τ = −M g0 + K_P (q_d − q) (eq. (16)) three
   ways: the closed-loop eigenvalues' crossing, Routh–Hurwitz on s den3(s) + K_P (D s + K)
   (eq. (17)), and bisection on simulations; and shows instability above it;
d) with D = 0, computes τ_d(t) from a smooth q_d(t) (a sinusoid: every derivative exists),
   replays it open loop, and compares the exam's final expression with the derived one.

With an output folder it draws the root loci of both laws over K_P (eqs. (17)–(18)), V(t) and
V̇(t) along the collocated regulations, q(t) of the non-collocated law below and above the
critical gain and q(t) against q_d(t) for the open-loop replays; the collocated regulation
(K_P = 100 N/m) and the unstable non-collocated run are played back.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
from scipy import optimize
from scipy.integrate import cumulative_trapezoid

import pinarm
from pinarm.analysis import (
    LyapunovTrace,
    classify,
    forced_equilibria,
    forced_equilibrium,
    lasalle_check,
    linearize,
    lyapunov_trace,
    with_force_elements,
)
from pinarm.examples.report import Motion, Report, Row, compare, computed
from pinarm.sim import Trajectory, simulate

__all__ = [
    "BISECTIONS",
    "GAINS",
    "KEY",
    "KP_BRACKET",
    "LOCUS_GAINS",
    "NC_PERTURBATION",
    "PLAYED_BOUND",
    "PLAYED_GAIN",
    "Q_D",
    "ROBOT",
    "T_UNSTABLE",
    "Collocated",
    "Feedforward",
    "NonCollocated",
    "desired",
    "exam_V",
    "exam_Vdot",
    "growth_rate",
    "loop_polynomials",
    "routh_critical_gain",
    "run",
    "tau_derived",
    "tau_printed",
    "theta_reference",
    "until_bound",
]

KEY = "elastic_two_mass"
ROBOT = "two_mass_elastic"
Q_D = 0.3  # desired height of mass M [m] (q positive downward)
GAINS = (1.0, 10.0, 100.0, 1000.0)  # K_P of the collocated law [N/m]
T_REG, DT_REG = 120.0, 1e-2  # [s]
KP_BRACKET = (50.0, 200.0)  # bisection bracket for the non-collocated critical gain [N/m]
BISECTIONS = 8
T_NC, DT_NC = 40.0, 1e-2  # [s]
T_UNSTABLE = 15.0  # [s]
NC_PERTURBATION = 0.01  # initial q − q_d of the non-collocated simulations [m]
QD_MEAN, QD_AMPLITUDE, QD_OMEGA = 0.3, 0.1, 2.0  # q_d(t) = mean + A sin(ω t) [m, m, rad/s]
T_ID, DT_ID = 10.0, 1e-3  # [s]
LOCUS_GAINS = np.logspace(-2.0, 5.0, 700)  # K_P of the root loci [N/m]
PLAYED_GAIN = 100.0  # K_P of the collocated regulation played back [N/m]
PLAYED_BOUND = 0.5  # the unstable run is played until |q − q_d| or |θ − θ_d| exceeds it [m]


class Collocated:
    """τ = −M g0 + K_P (θ_d − θ) (eq. (10)–(11)); picklable."""

    def __init__(self, kp: float, theta_d: float, tau_d: float) -> None:
        self.kp, self.theta_d, self.tau_d = kp, theta_d, tau_d

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.array([self.tau_d + self.kp * (self.theta_d - q[0])])


class NonCollocated:
    """τ = −M g0 + K_P (q_d − q) (eq. (16)); picklable."""

    def __init__(self, kp: float, q_d: float, tau_d: float) -> None:
        self.kp, self.q_d, self.tau_d = kp, q_d, tau_d

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.array([self.tau_d + self.kp * (self.q_d - q[1])])


def desired(t: float) -> np.ndarray:
    """q_d and its first four derivatives at t, shape (5,) [m, m/s, …, m/s⁴]."""
    a, w = QD_AMPLITUDE, QD_OMEGA
    s, c = np.sin(w * t), np.cos(w * t)
    return np.array([QD_MEAN + a * s, a * w * c, -a * w**2 * s, -a * w**3 * c, a * w**4 * s])


def tau_derived(p: dict[str, float], d: np.ndarray) -> float:
    """τ_d = BM/K q⁗ + (F_θ M + F_q B)/K q⃛ + (B + M + F_θ F_q / K) q̈ + (F_θ + F_q) q̇ − M g0."""
    B, M, K, Ft, Fq, g0 = p["B"], p["M"], p["K"], p["F_theta"], p["F_q"], p["g0"]
    return (
        B * M / K * d[4]
        + (Ft * M + Fq * B) / K * d[3]
        + (B + M + Ft * Fq / K) * d[2]
        + (Ft + Fq) * d[1]
        - M * g0
    )


def tau_printed(p: dict[str, float], d: np.ndarray) -> float:
    """The exam's last line read literally: its q̈_d coefficient ((B + M) + F_θ F_q) K⁻¹."""
    B, M, K, Ft, Fq, g0 = p["B"], p["M"], p["K"], p["F_theta"], p["F_q"], p["g0"]
    return (
        B * M / K * d[4]
        + (Ft * M + Fq * B) / K * d[3]
        + ((B + M) + Ft * Fq) / K * d[2]
        + (Ft + Fq) * d[1]
        - M * g0
    )


def theta_reference(p: dict[str, float], d: np.ndarray) -> np.ndarray:
    """θ_d, θ̇_d, θ̈_d from q_d (D = 0): θ_d = q_d + K⁻¹(M q̈_d + F_q q̇_d − M g0), shape (3,)."""
    M, K, Fq, g0 = p["M"], p["K"], p["F_q"], p["g0"]
    return np.array(
        [
            d[0] + (M * d[2] + Fq * d[1] - M * g0) / K,
            d[1] + (M * d[3] + Fq * d[2]) / K,
            d[2] + (M * d[4] + Fq * d[3]) / K,
        ]
    )


class Feedforward:
    """Open-loop τ_d(t) (the state is ignored); picklable."""

    def __init__(self, p: dict[str, float], printed: bool = False) -> None:
        self.p, self.printed = p, printed

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        d = desired(t)
        return np.array([tau_printed(self.p, d) if self.printed else tau_derived(self.p, d)])


def exam_V(p: dict[str, float], kp: float, theta_d: float, q: np.ndarray, v: np.ndarray) -> float:
    """Eq. (15): ½Bθ̇² + ½Mq̇² + ½K(θ − q)² − M g0 q + ½K_P(θ_d − θ)² − M g0 (θ_d − θ) [J]."""
    B, M, K, g0 = p["B"], p["M"], p["K"], p["g0"]
    th, x = q
    return (
        0.5 * B * v[0] ** 2
        + 0.5 * M * v[1] ** 2
        + 0.5 * K * (th - x) ** 2
        - M * g0 * x
        + 0.5 * kp * (theta_d - th) ** 2
        - M * g0 * (theta_d - th)
    )


def exam_Vdot(p: dict[str, float], v: np.ndarray) -> float:
    """The exam's V̇ = −D(θ̇ − q̇)² − F_θ θ̇² − F_q q̇² [W]."""
    return -p["D"] * (v[0] - v[1]) ** 2 - p["F_theta"] * v[0] ** 2 - p["F_q"] * v[1] ** 2


def routh_critical_gain(p: dict[str, float]) -> float:
    """K_P where s den3(s) + K_P (D s + K) has a pair on the imaginary axis (Routh–Hurwitz).

    For a4 s⁴ + a3 s³ + a2 s² + a1 s + a0 the Hurwitz boundary is a3 a2 a1 = a4 a1² + a3² a0,
    with a1 = c + D K_P and a0 = K K_P: a quadratic in K_P.
    """
    B, M, K, D, Ft, Fq = p["B"], p["M"], p["K"], p["D"], p["F_theta"], p["F_q"]
    a4 = B * M
    a3 = (D + Ft) * M + (D + Fq) * B
    a2 = (B + M) * K + (Ft + Fq) * D + Ft * Fq
    c = (Ft + Fq) * K
    # a3 a2 (c + D k) − a4 (c + D k)² − a3² K k = 0
    coeffs = [-a4 * D**2, a3 * a2 * D - 2 * a4 * c * D - a3**2 * K, a3 * a2 * c - a4 * c**2]
    roots = np.roots(coeffs)
    return float(min(r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0))


def loop_polynomials(p: dict[str, float]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(numerator, denominator) of K_P P(s), highest power first: closed-loop poles solve
    den(s) + K_P num(s) = 0. Non-collocated (eq. (17)): (D s + K) / s den3(s); collocated
    (eq. (18)): (M s² + (D + F_q) s + K) / s den3(s)."""
    B, M, K, D, Ft, Fq = p["B"], p["M"], p["K"], p["D"], p["F_theta"], p["F_q"]
    den3 = [
        B * M,
        (D + Ft) * M + (D + Fq) * B,
        (B + M) * K + (Ft + Fq) * D + Ft * Fq,
        (Ft + Fq) * K,
    ]
    den = np.polymul([1.0, 0.0], den3)
    return {
        "non-collocated": (np.array([D, K]), den),
        "collocated": (np.array([M, D + Fq, K]), den),
    }


def _figures(
    out: Path,
    robot: pinarm.Robot,
    p: dict[str, float],
    kp_critical: float,
    traces: dict[str, LyapunovTrace],
    v_eq: float,
    nc_runs: dict[str, Trajectory],
    replays: dict[str, Trajectory],
) -> tuple[str, ...]:
    """Root loci, V(t) of the collocated regulations, q(t) of the non-collocated runs and of the
    open-loop replays (PNG files)."""
    from pinarm.viz import plots

    folder = Path(out)
    loops = loop_polynomials(p)
    # (θ_d, q_d) at the replays' times.
    samples = (desired(t) for t in next(iter(replays.values())).t)
    reference = np.array([[theta_reference(p, d)[0], d[0]] for d in samples])
    gains = np.concatenate([[0.0], LOCUS_GAINS])
    made = [
        plots.root_locus(
            *loops["non-collocated"],
            folder / "root_locus_non_collocated.png",
            gains=gains,
            gain="K_P",
            unit="N/m",
            marks={"critical": kp_critical, "1.2 × critical, played": 1.2 * kp_critical},
            xlim=(-3.0, 3.0),
            ylim=(-16.0, 26.0),
            title=f"τ = −M g0 + K_P (q_d − q): unstable above K_P = {kp_critical:.4g} N/m\n"
            f"(the zero at −K/D = −{p['K'] / p['D']:g} 1/s is off the window)",
        ),
        plots.root_locus(
            *loops["collocated"],
            folder / "root_locus_collocated.png",
            gains=gains,
            gain="K_P",
            unit="N/m",
            marks=list(GAINS),
            xlim=(-0.8, 0.3),
            ylim=(-40.0, 40.0),
            title="τ = −M g0 + K_P (θ_d − θ): stable for every K_P > 0",
        ),
        plots.lyapunov(
            {name: (trace.t, trace.V - v_eq, trace.Vdot) for name, trace in traces.items()},
            folder / "lyapunov_collocated.png",
            log=True,
            ylabel="V − V(x_e) [J]",
            title="Collocated regulation: V of eq. (15) decreases, V̇ ≤ 0",
        ),
        plots.joint_positions(
            nc_runs,
            folder / "non_collocated_q.png",
            desired=[Q_D - p["M"] * p["g0"] / p["K"], Q_D],
            robot=robot,
            joints=[1],
            ylim=(Q_D - 0.05, Q_D + 0.05),
            title=f"Non-collocated law from q_d + {NC_PERTURBATION:g} m: decays below, grows "
            "above the critical gain",
        ),
        plots.joint_positions(
            replays,
            folder / "inverse_dynamics_replay_q.png",
            desired=reference,
            robot=robot,
            joints=[1],
            title="D = 0: τ_d(t) replayed open loop, q(t) against q_d(t)",
        ),
    ]
    return tuple(str(saved.path) for saved in made)


def until_bound(traj: Trajectory, x_d: np.ndarray, bound: float) -> Trajectory:
    """The samples of ``traj`` up to the first with max |q_i − x_d,i| > bound [m]."""
    beyond = np.abs(traj.q - x_d).max(axis=1) > bound
    k = int(np.argmax(beyond)) + 1 if beyond.any() else len(traj)
    tip = None if traj.tip is None else traj.tip[:k]
    energy = None if traj.energy is None else traj.energy[:k]
    return Trajectory(traj.t[:k], traj.q[:k], traj.v[:k], traj.a[:k], traj.tau[:k], tip, energy)


def growth_rate(traj: Trajectory, q_d: float) -> float:
    """Envelope growth rate of q − q_d [1/s]: ln(peak over the last quarter / peak over the
    third quarter) / (T/4); > 0 unstable."""
    t = traj.t
    e = np.abs(traj.q[:, 1] - q_d)
    T = t[-1]
    third = e[(t >= 0.5 * T) & (t < 0.75 * T)].max()
    last = e[t >= 0.75 * T].max()
    return float(np.log(last / third) / (0.25 * T))


def run(out: Path | None = None) -> Report:
    """Equilibrium, collocated regulation, non-collocated critical gain, inverse dynamics.

    With ``out``, the figures go there (see the module docstring)."""
    robot = pinarm.load(ROBOT)
    p = robot.parameters
    B, M, K, Ft, Fq, g0 = (p[k] for k in ("B", "M", "K", "F_theta", "F_q", "g0"))
    zero = np.zeros(2)

    # a) Equilibria: a family parametrized by θ̄; eq. (9).
    family = forced_equilibria(robot, np.linspace(-0.5, 0.5, 5))
    offset_error = float(np.abs(family.q[:, 1] - family.q[:, 0] - M * g0 / K).max())
    tau_family_error = float(np.abs(family.tau[:, 0] + M * g0).max())
    theta_d = Q_D - M * g0 / K
    x_d = np.array([theta_d, Q_D, 0.0, 0.0])
    tau_d = float(forced_equilibrium(robot, x_d[:2])[0])

    # b) Collocated regulation for every K_P, from rest with the spring undeformed at 0.
    finals, vdot_max, vdot_fd_error, lasalle_ok, abscissae = [], [], [], [], []
    trajectories, traces = [], {}
    for kp in GAINS:
        ctrl = Collocated(kp, theta_d, tau_d)
        traj = simulate(robot, ctrl, zero, zero, T_REG, DT_REG)
        trajectories.append(traj)
        trace = lyapunov_trace(
            robot,
            traj,
            V=functools.partial(exam_V, p, kp, theta_d),
            Vdot=lambda q, v, u: exam_Vdot(p, v),
        )
        traces[f"K_P = {kp:g} N/m"] = trace
        vdot_max.append(trace.vdot_max)
        # Energy balance: V(t) − V(0) = ∫ V̇ dt (trapezoid rule on the samples).
        balance = cumulative_trapezoid(trace.Vdot, trace.t, initial=0.0)
        change = trace.V - trace.V[0]
        vdot_fd_error.append(float(np.abs(change - balance).max() / np.abs(change).max()))
        lasalle = lasalle_check(
            robot,
            [traj],
            Vdot=lambda q, v, u: exam_Vdot(p, v),
            expected=x_d,
            vdot_tol=1e-6,
            rate_tol=1e-4,
            state_tol=1e-5,
        )
        lasalle_ok.append(lasalle.holds)
        finals.append(float(lasalle.final_distance[0]))
        lin_b = linearize(robot, x_d[:2], zero, [tau_d])
        A_cl = lin_b.A - lin_b.B @ np.array([[kp, 0.0, 0.0, 0.0]])
        abscissae.append(classify(A_cl).spectral_abscissa)
    V_eq = exam_V(p, GAINS[0], theta_d, x_d[:2], zero)
    num_c, den_c = loop_polynomials(p)["collocated"]
    padded = np.concatenate([np.zeros(len(den_c) - len(num_c)), num_c])
    locus_abscissa = max(float(np.roots(den_c + kp * padded).real.max()) for kp in LOCUS_GAINS)

    # c) Non-collocated law: critical gain by eigenvalues, Routh–Hurwitz, simulation.
    lin = linearize(robot, x_d[:2], zero, [tau_d])
    row_q = np.array([[0.0, 1.0, 0.0, 0.0]])

    def abscissa(kp: float) -> float:
        return classify(lin.A - lin.B @ (kp * row_q)).spectral_abscissa

    kp_eig = float(optimize.brentq(abscissa, 1.0, 1000.0, xtol=1e-10))
    kp_routh = routh_critical_gain(p)
    q0_nc = x_d[:2] + np.array([0.0, NC_PERTURBATION])

    def non_collocated(kp: float) -> Trajectory:
        return simulate(robot, NonCollocated(kp, Q_D, tau_d), q0_nc, zero, T_NC, DT_NC)

    def simulated_rate(kp: float) -> float:
        return growth_rate(non_collocated(kp), Q_D)

    lo, hi = KP_BRACKET
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        if simulated_rate(mid) < 0:
            lo = mid
        else:
            hi = mid
    kp_sim = 0.5 * (lo + hi)
    nc_below, nc_above = non_collocated(0.8 * kp_eig), non_collocated(1.2 * kp_eig)
    rate_below = growth_rate(nc_below, Q_D)
    rate_above = growth_rate(nc_above, Q_D)
    unstable_traj = simulate(
        robot, NonCollocated(1.2 * kp_eig, Q_D, tau_d), q0_nc, zero, T_UNSTABLE, DT_NC
    )
    growth = float(np.abs(unstable_traj.q[-1, 1] - Q_D) / NC_PERTURBATION)

    # d) D = 0: inverse dynamics replayed open loop.
    undamped = with_force_elements(
        robot, [s for s in robot.force_elements.specs if s.kind != "damper"]
    )
    d0 = desired(0.0)
    th0 = theta_reference(p, d0)
    q_start, v_start = np.array([th0[0], d0[0]]), np.array([th0[1], d0[1]])
    replay = simulate(undamped, Feedforward(p), q_start, v_start, T_ID, DT_ID)
    q_des = np.array([desired(t)[0] for t in replay.t])
    tracking = float(np.abs(replay.q[:, 1] - q_des).max())
    replay_printed = simulate(undamped, Feedforward(p, printed=True), q_start, v_start, T_ID, DT_ID)
    tracking_printed = float(np.abs(replay_printed.q[:, 1] - q_des).max())
    # Independent route: Pinocchio's inverse dynamics of the D = 0 robot along (θ_d, q_d).
    rnea_error = 0.0
    for t in np.linspace(0.0, T_ID, 21):
        d = desired(t)
        th = theta_reference(p, d)
        tau_rnea = undamped.rnea([th[0], d[0]], [th[1], d[1]], [th[2], d[2]])
        rnea_error = max(rnea_error, abs(tau_rnea[0] - tau_derived(p, d)), abs(tau_rnea[1]))
    coef_derived = B + M + Ft * Fq / K
    coef_printed = ((B + M) + Ft * Fq) / K

    rows = (
        compare(
            "equilibrium family: max |q̄ − θ̄ − M g0/K| [m]",
            offset_error,
            "0.000000",
            "eq. (9): θ̄ = q̄ − K⁻¹ M g0",
        ),
        compare(
            "equilibrium family: τ̄ [N]", family.tau[:, 0].tolist(), [f"{-M * g0:.2f}"] * len(family)
        ),
        computed(f"θ_d = q_d − K⁻¹ M g0 for q_d = {Q_D:g} m [m]", theta_d),
        compare("τ_d = −M g0 [N]", tau_d, f"{-M * g0:.2f}"),
        computed(
            "collocated: K_P [N/m], final ‖x − x_d‖∞, max V̇ [W], max Re λ [1/s]",
            [
                [kp, f, vd, ab]
                for kp, f, vd, ab in zip(GAINS, finals, vdot_max, abscissae, strict=True)
            ],
            f"T = {T_REG:g} s from rest at θ = q = 0",
        ),
        computed(
            "collocated: max |V(t) − V(0) − ∫V̇ dt| / max |V(t) − V(0)|, per K_P",
            vdot_fd_error,
        ),
        computed(
            "collocated root locus: max Re s over K_P = 0.01…1e5 N/m [1/s]",
            locus_abscissa,
            "eq. (18): s den3(s) + K_P (M s² + (D + F_q) s + K) = 0; every pole in the open "
            "left half-plane",
        ),
        Row(
            "eq. (15): V at x_e = (θ_d, q_d, 0, 0) [J]",
            V_eq,
            "0",
            "agrees" if abs(V_eq) < 1e-12 else "erratum",
            "V(x_e) = (M g0)²/(2K) − M g0 q_d, not 0, so the printed 'V ≥ 0, V = 0 iff x = x_e' "
            "holds for V − V(x_e); V̇ is unchanged and the argument goes through",
        ),
        Row(
            "elastic potential U_e (after eq. (8))",
            "½ K (θ − q)²",
            "½ K (θ̇ − q̇)²",
            "erratum",
            "a potential of positions; robot.potential_energy includes ½ K (q − θ)²",
        ),
        Row(
            "LaSalle set S (after eq. (15))",
            "V̇ = 0 ⟺ θ̇ = q̇ = 0",
            "V = 0 ⟺ θ = q̇ = 0",
            "erratum",
            "V̇ = −D(θ̇ − q̇)² − F_θ θ̇² − F_q q̇² vanishes iff θ̇ = q̇ = 0 (F_θ, F_q > 0)",
        ),
        computed(
            "non-collocated critical K_P: eigenvalue crossing, Routh–Hurwitz, simulation [N/m]",
            [kp_eig, kp_routh, kp_sim],
            f"simulation: {BISECTIONS} bisections of the envelope's growth sign in {KP_BRACKET}",
        ),
        computed(
            "non-collocated: simulated growth rate at 0.8 and 1.2 × critical K_P [1/s]",
            [rate_below, rate_above],
        ),
        computed(
            f"non-collocated at 1.2 × critical: |q − q_d| at {T_UNSTABLE:g} s / initial", growth
        ),
        computed("D = 0: max |q − q_d| replaying τ_d(t) open loop [m]", tracking),
        compare(
            "D = 0: coefficient of q̈_d in τ_d [kg]",
            coef_derived,
            f"{coef_printed:.4f}",
            "printed ((B + M) + F_θ F_q) K⁻¹ (unbalanced parentheses) = "
            f"{coef_printed:.4g}; derived (B + M) + F_θ F_q K⁻¹ = {coef_derived:.6g}",
        ),
        computed("D = 0: max |q − q_d| replaying the printed τ_d [m]", tracking_printed),
        Row(
            "τ_d(t), final expression",
            "BM/K q⁗ + (F_θM + F_qB)/K q⃛ + (B + M + F_θF_q/K) q̈ + (F_θ + F_q) q̇ − M g0",
            "BMK⁻¹ q⃛ + (F_θM + F_qB)K⁻¹ q⃛ + ((B + M) + F_θF_q)K⁻¹) q⃛ + (F_θ + F_q) q̇ − M g0",
            "erratum",
            "besides the q̈ coefficient, the printed derivative orders are garbled (q⃛ for q⁗ "
            "and for q̈), and the first line's B θ̇_d is B θ̈_d",
        ),
        computed("D = 0: max |τ_d − rnea| along (θ_d, q_d) [N]", rnea_error),
    )
    checks = {
        "equilibria found numerically satisfy eq. (9)": offset_error < 1e-9
        and tau_family_error < 1e-9,
        "collocated: converges for every K_P (‖x − x_d‖∞ < 1e-5)": max(finals) < 1e-5,
        "collocated: V̇ ≤ 0 along every motion": max(vdot_max) <= 1e-12,
        "collocated: V(t) − V(0) = ∫ V̇ dt with the exam's V̇ (to 1e-3)": max(vdot_fd_error) < 1e-3,
        "collocated: LaSalle (ends at rest at x_d)": all(lasalle_ok),
        "collocated: closed loop stable by eigenvalues for every K_P": max(abscissae) < 0,
        "critical gain: Routh–Hurwitz equals the eigenvalue crossing": abs(kp_routh - kp_eig)
        < 1e-6 * kp_eig,
        "critical gain: simulation bisection within 2 % of the eigenvalue crossing": abs(
            kp_sim - kp_eig
        )
        < 0.02 * kp_eig,
        "non-collocated: decays below, grows above the critical gain": rate_below < 0 < rate_above,
        "inverse dynamics: open-loop replay tracks q_d to 1e-6": tracking < 1e-6,
        "inverse dynamics: τ_d equals Pinocchio's rnea": rnea_error < 1e-9,
    }
    figures: tuple[str, ...] = ()
    if out is not None:
        figures = _figures(
            out,
            robot,
            p,
            kp_eig,
            traces,
            V_eq,
            {"0.8 × critical K_P": nc_below, "1.2 × critical K_P": nc_above},
            {"τ_d derived": replay, "τ_d as printed": replay_printed},
        )
    played = GAINS.index(PLAYED_GAIN)
    diverging = until_bound(unstable_traj, x_d[:2], PLAYED_BOUND)
    motions = (
        Motion(
            "collocated_regulation",
            ROBOT,
            trajectories[played],
            f"collocated τ = −M g0 + K_P (θ_d − θ), K_P = {PLAYED_GAIN:g} N/m: to q_d = {Q_D:g} m",
            desired_q=np.tile(x_d[:2], (len(trajectories[played]), 1)),
        ),
        Motion(
            "non_collocated_unstable",
            ROBOT,
            diverging,
            f"non-collocated τ = −M g0 + K_P (q_d − q), K_P = 1.2 × {kp_eig:.4g} N/m: unstable "
            f"(shown until a mass is {PLAYED_BOUND:g} m off)",
            desired_q=np.tile(x_d[:2], (len(diverging), 1)),
        ),
    )
    return Report(
        key=KEY,
        title="elastic two-mass system: regulation, non-collocation, inverse dynamics",
        source="robotics2-exam-2024-07-08 Ex. 3, eqs. (7)–(19)",
        rows=rows,
        checks={k: bool(v) for k, v in checks.items()},
        figures=figures,
        motions=motions,
    )
