"""Notes §27–§41: the hanging equilibrium of the point-mass 2R arm, linearized and by Lyapunov.

θ* = (−π/2, 0), θ̇* = 0. pinarm computes τ* = G(θ*) (eq. (13)), the Jacobian linearization
A, B (§31–§32, §40) from Pinocchio's analytic ABA derivatives, its eigenvalues (§33), the
verdict of the indirect method (§34: non-hyperbolic, Hartman–Grobman does not apply), and the
direct method on simulations (§36–§40): the energy of a passive motion is conserved (V̇ = 0,
drift measured), and with viscous joint friction added the equilibrium becomes asymptotically
stable (eigenvalues in the open left half-plane, the simulated motion decays at the rate the
slowest eigenvalue predicts, V̇ ≤ 0 and LaSalle's principle). The notes' ∂G/∂θ at θ* and its
sign claims (§32.3) are checked against finite differences of Pinocchio's g(q).

With an output folder it draws the eigenvalues of both linearizations in the complex plane, the
energy of both simulations against time, and the phase portrait of joint 1 with joint 2 locked
at θ2* = 0 (the arm swinging as one pendulum: closed orbits without friction, a spiral with it,
as MLS Fig. 4.9); the two simulations are played back.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import pinarm
from pinarm.analysis import (
    classify,
    energy_function,
    finite_difference_linearization,
    forced_equilibrium,
    lasalle_check,
    linearize,
    lyapunov_trace,
    skewed_lyapunov,
    viscous_damping,
)
from pinarm.examples.report import Motion, Report, Row, compare, computed
from pinarm.sim import Trajectory, decay_rate, simulate

__all__ = [
    "DAMPING",
    "KEY",
    "PERTURBATION",
    "ROBOT",
    "STEP",
    "T_DAMPED",
    "gravity_jacobian",
    "notes_gravity_jacobian",
    "run",
]

KEY = "hanging_equilibrium"
ROBOT = "planar_2r_point_mass"
PERTURBATION = np.array([0.2, -0.1])  # initial θ − θ* of the simulations [rad]
T_PASSIVE, DT = 20.0, 1e-3  # [s]
DAMPING = 4.0  # viscous friction added on each joint [N m s/rad]
T_DAMPED = 40.0  # [s]
STEP = 1e-6  # finite-difference step [rad]


def gravity_jacobian(robot: pinarm.Robot, q: np.ndarray, step: float = STEP) -> np.ndarray:
    """∂g/∂q by central differences of robot.g, shape (nv, nv) [N m/rad]."""
    eye = np.eye(robot.nv)
    return np.column_stack(
        [(robot.g(q + step * e) - robot.g(q - step * e)) / (2 * step) for e in eye]
    )


def notes_gravity_jacobian(robot: pinarm.Robot) -> np.ndarray:
    """The notes' §32.3 ∂G/∂θ at θ*: [[(m1+m2)gL1 + m2gL2, m2gL2], [m2gL2, m2gL2]]."""
    p = robot.parameters
    m1, m2, L1, L2, g0 = p["m1"], p["m2"], p["L1"], p["L2"], p["g0"]
    return np.array(
        [[(m1 + m2) * g0 * L1 + m2 * g0 * L2, m2 * g0 * L2], [m2 * g0 * L2, m2 * g0 * L2]]
    )


def _locked_joint1(robot: pinarm.Robot, q_star: np.ndarray, damping: float):
    """Joint 1 with joint 2 locked at θ2*: M11 θ̈1 + g1(θ1, θ2*) + d θ̇1 = 0 (the velocity
    terms vanish with θ̇2 = 0 and M11 does not depend on θ1). Returns the flow (θ1, θ̇1) ->
    (θ̇1, θ̈1), its energy E(θ1, θ̇1) = ½ M11 θ̇1² + U(θ1, θ2*) − U(θ*) [J] and M11 [kg m²]."""
    m11 = float(robot.M(q_star)[0, 0])
    u_star = robot.potential_energy(q_star)

    def flow(x: np.ndarray) -> np.ndarray:
        q = np.array([x[0], q_star[1]])
        return np.array([x[1], -(robot.g(q)[0] + damping * x[1]) / m11])

    def energy(x: np.ndarray) -> float:
        q = np.array([x[0], q_star[1]])
        return 0.5 * m11 * x[1] ** 2 + robot.potential_energy(q) - u_star

    return flow, energy, m11


def _figures(
    out: Path,
    robot: pinarm.Robot,
    q_star: np.ndarray,
    eigenvalues: dict[str, np.ndarray],
    passive: Trajectory,
    damped: Trajectory,
    drift: float,
) -> tuple[str, ...]:
    """Eigenvalues, energies and the phase portraits of the locked-joint pendulum (PNG files)."""
    from pinarm.viz import plots

    folder = Path(out)
    made = [
        plots.eigenvalues(
            None,
            folder / "eigenvalues_passive_vs_damped.png",
            labels=eigenvalues,
            title="Linearization at θ* = (−π/2, 0): eigenvalues of A",
        ),
        plots.energy(
            passive,
            folder / "energy_passive.png",
            title=f"Passive motion from θ* + {PERTURBATION.tolist()} rad: E conserved, "
            f"max |ΔE|/V(0) = {drift:.1e}",
        ),
        plots.energy(
            damped,
            folder / "energy_damped.png",
            title=f"With viscous friction {DAMPING:g} N m s/rad: E decays (V̇ = −θ̇ᵀDθ̇ ≤ 0)",
        ),
    ]
    # Joint 1 alone (joint 2 locked at θ2* = 0): a planar flow, MLS Fig. 4.9 for the arm.
    x0 = np.array([q_star[0] + PERTURBATION[0], 0.0])
    span, rate_span = 0.5, 1.4  # window half-widths [rad, rad/s]
    window = {
        "xlim": (q_star[0] - span, q_star[0] + span),
        "ylim": (-rate_span, rate_span),
        "labels": ("θ1 [rad]", "θ̇1 [rad/s]"),
    }
    for damping, name, t_end in ((0.0, "passive", T_PASSIVE), (DAMPING, "damped", 15.0)):
        flow, energy, m11 = _locked_joint1(robot, q_star, damping)
        solution = solve_ivp(
            lambda t, x, f=flow: f(x),
            (0.0, t_end),
            x0,
            t_eval=np.linspace(0.0, t_end, 1500),
            rtol=1e-9,
            atol=1e-11,
        )
        levels = {"energy E = T + U − U(θ*)": energy}
        if damping > 0:
            stiffness = float(gravity_jacobian(robot, q_star)[0, 0])
            eps = skewed_lyapunov(m11, damping, stiffness).epsilon

            def skewed(x: np.ndarray, e=energy, eps=eps, m=m11) -> float:
                return e(x) + eps * m * (x[0] - q_star[0]) * x[1]

            levels = {"(a) energy": energy, f"(b) skewed energy, ε = {eps:.3g} 1/s": skewed}
        title = (
            "Joint 1, joint 2 locked at 0, no friction: closed orbits"
            if damping == 0
            else f"Joint 1, joint 2 locked at 0, friction {DAMPING:g} N m s/rad: a spiral"
        )
        made.append(
            plots.phase_portrait(
                flow,
                folder / f"phase_portrait_joint1_{name}.png",
                levels=levels,
                trajectories=[solution.y.T],
                density=0.8,
                title=title,
                **window,
            )
        )
    return tuple(str(saved.path) for saved in made)


def _claim(quantity: str, value: object, printed: str, holds: bool, note: str) -> Row:
    return Row(quantity, value, printed, "agrees" if holds else "erratum", note)


def run(out: Path | None = None) -> Report:
    """Linearize at the hanging equilibrium, classify it, and simulate with and without damping.

    With ``out``, the figures go there (see the module docstring)."""
    robot = pinarm.load(ROBOT)
    q_star = robot.configuration("hanging")
    zero = np.zeros(robot.nv)
    tau_star = forced_equilibrium(robot, q_star)
    lin = linearize(robot, q_star, zero, tau_star)
    A_fd, B_fd = finite_difference_linearization(robot, q_star, zero, tau_star)
    stability = classify(lin.A)

    # Independent route: A_θ = −M⁻¹ ∂G/∂θ with ∂G/∂θ from finite differences of g(q).
    dG = gravity_jacobian(robot, q_star)
    dG_notes = notes_gravity_jacobian(robot)
    M = robot.M(q_star)
    A_theta = -np.linalg.solve(M, dG)
    a_, b_, c_, d_ = (float(x) for x in -A_theta.ravel())
    omega = np.roots([1.0, a_ + d_, a_ * d_ - b_ * c_])  # ω = λ², §33
    freqs = np.sort(np.sqrt(-omega.real))  # p < q [rad/s]
    eig_independent = np.sort(np.concatenate([1j * freqs, -1j * freqs]).imag)
    sym_part = np.linalg.eigvalsh(0.5 * (A_theta + A_theta.T))

    # Direct method: a passive, frictionless motion conserves V = T + U − U(θ*).
    q0 = q_star + PERTURBATION
    passive = simulate(robot, None, q0, zero, T_PASSIVE, DT)
    V = energy_function(robot, q_star)
    trace = lyapunov_trace(robot, passive, V)

    # With viscous friction on both joints: asymptotically stable.
    damped_robot = viscous_damping(robot, DAMPING)
    lin_d = linearize(damped_robot, q_star, zero, tau_star)
    stability_d = classify(lin_d.A)
    damped = simulate(damped_robot, None, q0, zero, T_DAMPED, DT)
    trace_d = lyapunov_trace(damped_robot, damped, energy_function(damped_robot, q_star))
    error = np.hstack([damped.q - q_star, damped.v])
    rate = decay_rate(damped.t, error, start=0.25 * T_DAMPED)
    predicted_rate = -stability_d.spectral_abscissa
    lasalle = lasalle_check(
        damped_robot,
        [damped],
        expected=np.concatenate([q_star, zero]),
        state_tol=1e-3,
        rate_tol=1e-3,
        vdot_tol=1e-6,
    )
    final_error = float(np.abs(error[-1]).max())
    # MLS Example 4.5 on the damped linearization M δθ̈ + D δθ̇ + ∂G/∂θ δθ = 0: the skewed
    # energy proves exponential stability; V decays at least like e^(−rate t), so ‖x‖ at
    # least like e^(−rate t / 2).
    skewed = skewed_lyapunov(M, damped_robot.force_elements.damping, 0.5 * (dG + dG.T))
    guaranteed = 0.5 * skewed.rate

    rows = (
        compare("τ* = G(θ*) [N m]", tau_star, ["0", "0"]),
        computed("A = ∂f/∂x at (θ*, 0, τ*) [1/s², 1/s]", lin.A),
        computed("B = ∂f/∂τ [1/(kg m²)]", lin.B, "B = [0; M⁻¹(θ*)] (§40.3.2)"),
        compare(
            "∂G/∂θ at θ* (finite differences of g) [N m/rad]",
            dG,
            [[f"{x:.4f}" for x in row] for row in dG_notes],
            "printed formula (§32.3) evaluated with §20.1's parameters",
        ),
        _claim(
            "∂G/∂θ at θ* positive definite (eigenvalues) [N m/rad]",
            np.linalg.eigvalsh(dG).tolist(),
            "positive definite",
            bool(np.linalg.eigvalsh(dG).min() > 0),
            "the sign of sin(−π/2) = −1 turns −(…) sin θ into +(…): the printed entries are right",
        ),
        computed("A_θ = −M⁻¹ ∂G/∂θ [1/s²]", A_theta),
        _claim(
            "A_θ = [[−A, −B], [−C, −D]] with A, B, C, D > 0",
            [a_, b_, c_, d_],
            "A, B, C, D > 0",
            bool(min(a_, b_, c_, d_) > 0),
            "B and C are negative: M⁻¹(θ*) has a negative off-diagonal entry, so −M⁻¹ ∂G/∂θ "
            "has positive off-diagonal entries; the conclusion survives since A + D > 0 and "
            "AD − BC > 0",
        ),
        _claim(
            "A_θ negative definite (eigenvalues of its symmetric part) [1/s²]",
            sym_part.tolist(),
            "negative definite",
            bool(sym_part.max() < 0),
            "holds for these numbers, though a product −M⁻¹G of positive definite matrices "
            "need not be; what holds in general is that its eigenvalues are real and negative",
        ),
        _claim(
            "A + D, AD − BC (§33) [1/s², 1/s⁴]",
            [a_ + d_, a_ * d_ - b_ * c_],
            "both > 0",
            bool(a_ + d_ > 0 and a_ * d_ - b_ * c_ > 0),
            "",
        ),
        computed(
            "eigenvalues of A [1/s]",
            [[float(z.real), float(z.imag)] for z in stability.eigenvalues],
            "(Re, Im) pairs",
        ),
        _claim(
            "eigenvalues λ = ±jp, ±jq, p ≠ q [rad/s]",
            freqs.tolist(),
            "purely imaginary, p ≠ q",
            bool(np.abs(stability.eigenvalues.real).max() <= stability.tol and freqs[1] > freqs[0]),
            "",
        ),
        _claim(
            "hyperbolic",
            stability.hyperbolic,
            "non-hyperbolic",
            not stability.hyperbolic,
            "",
        ),
        _claim(
            "Hartman–Grobman / indirect method",
            f"{stability.classification}; conclusive: {stability.indirect_method_conclusive}",
            "does not apply: inconclusive",
            not stability.hartman_grobman and not stability.indirect_method_conclusive,
            "",
        ),
        computed(
            f"passive simulation {T_PASSIVE:g} s (rk4, dt = {DT:g} s): V(0) [J]",
            float(trace.V[0]),
        ),
        _claim(
            "energy drift max |V − V(0)| / V(0) of the passive motion",
            trace.relative_drift,
            "V̇ = 0 (§38.3)",
            trace.relative_drift < 1e-8,
            "",
        ),
        computed("max |V̇| from the power balance vᵀτ − vᵀDv [W]", float(np.abs(trace.Vdot).max())),
        computed(
            "max |V̇| from finite differences of V along the simulation [W]",
            float(np.abs(trace.Vdot_numeric).max()),
        ),
        computed(
            f"with viscous friction {DAMPING:g} N m s/rad: eigenvalues [1/s]",
            [[float(z.real), float(z.imag)] for z in stability_d.eigenvalues],
        ),
        _claim(
            "damped arm: indirect method",
            stability_d.classification,
            "asymptotically stable (§40, real system with damping)",
            stability_d.classification == "stable",
            "",
        ),
        computed("damped arm: decay rate, simulated vs −max Re λ [1/s]", [rate, predicted_rate]),
        computed("damped arm: max V̇ along the motion [W]", float(trace_d.vdot_max)),
        computed(
            "damped arm: MLS Ex. 4.5 skewed energy, ε [1/s], ε_max, guaranteed ‖x‖ rate [1/s]",
            [skewed.epsilon, skewed.epsilon_max, guaranteed],
            "V = ½ δθ̇ᵀMδθ̇ + ½ δθᵀ(∂G/∂θ)δθ + ε δθ̇ᵀMδθ with ε = ε_max / 2",
        ),
        computed(f"damped arm: ‖x(t) − x*‖∞ at t = {T_DAMPED:g} s", final_error),
    )
    checks = {
        "A, B: analytic equal finite differences": bool(
            np.allclose(lin.A, A_fd, atol=1e-6) and np.allclose(lin.B, B_fd, atol=1e-6)
        ),
        "A = [[0, I], [−M⁻¹ ∂g/∂q, 0]] with ∂g/∂q by finite differences": bool(
            np.allclose(lin.A_q, A_theta, atol=1e-6) and np.allclose(lin.A_v, 0, atol=1e-12)
        ),
        "eig(A) equal ±j sqrt(eig(M⁻¹ ∂g/∂q))": bool(
            np.allclose(np.sort(stability.eigenvalues.imag), eig_independent, atol=1e-6)
        ),
        "notes' ∂G/∂θ formula equals finite differences": bool(
            np.allclose(dG, dG_notes, atol=1e-6)
        ),
        "linearization point is an equilibrium": lin.equilibrium,
        "passive energy conserved to 1e-8": trace.relative_drift < 1e-8,
        "damped: simulated decay rate within 5 % of −max Re λ": bool(
            abs(rate - predicted_rate) <= 0.05 * predicted_rate
        ),
        "damped: V̇ ≤ 0 and LaSalle (ends at rest at θ*)": lasalle.holds,
        "damped: the skewed energy's guaranteed rate is below the simulated one": bool(
            0 < guaranteed <= rate
        ),
    }
    figures: tuple[str, ...] = ()
    if out is not None:
        figures = _figures(
            out,
            robot,
            q_star,
            {
                "no friction: ±jp, ±jq": stability.eigenvalues,
                f"viscous friction {DAMPING:g} N m s/rad": stability_d.eigenvalues,
            },
            passive,
            damped,
            trace.relative_drift,
        )
    # The damped copy has the same kinematics and visuals: played with the robot's name.
    motions = (
        Motion(
            "passive",
            ROBOT,
            passive,
            f"passive motion from θ* + {PERTURBATION.tolist()} rad: energy conserved",
        ),
        Motion(
            "damped",
            ROBOT,
            damped,
            f"with viscous friction {DAMPING:g} N m s/rad: back to rest at θ*",
        ),
    )
    return Report(
        key=KEY,
        title="hanging equilibrium of the point-mass 2R arm: linearization and Lyapunov",
        source="planar-2dof-arm-notes §27–§41",
        rows=rows,
        checks=checks,
        figures=figures,
        motions=motions,
    )
