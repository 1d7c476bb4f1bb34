"""exam Ex. 3: regulation, the non-collocated critical gain, inverse dynamics (sympy route)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from helpers import report_fixture, rows

import pinarm
from pinarm.examples import elastic_two_mass as example
from pinarm.examples.report import Report

report = report_fixture(example)


def test_self_checks_pass(report: Report) -> None:
    assert report.ok, report.checks


def test_collocated_converges_for_every_gain(report: Report) -> None:
    table = rows(report)["collocated: K_P [N/m], final ‖x − x_d‖∞, max V̇ [W], max Re λ [1/s]"]
    gains = [row[0] for row in table.value]
    assert gains == [1.0, 10.0, 100.0, 1000.0]
    for _kp, final, vdot_max, abscissa in table.value:
        assert final < 1e-5 and vdot_max <= 0.0 and abscissa < 0


def test_critical_gain_simulation_matches_eigenvalues(report: Report) -> None:
    kp_eig, kp_routh, kp_sim = rows(report)[
        "non-collocated critical K_P: eigenvalue crossing, Routh–Hurwitz, simulation [N/m]"
    ].value
    assert kp_routh == pytest.approx(kp_eig, rel=1e-9)
    assert kp_sim == pytest.approx(kp_eig, rel=0.02)


def test_inverse_dynamics_by_sympy() -> None:
    """τ_d from eqs. (7)–(8) with D = 0, eliminating θ symbolically, equals tau_derived."""
    t = sp.symbols("t")
    B, M, K, Ft, Fq, g0 = sp.symbols("B M K F_theta F_q g0", positive=True)
    qd = sp.Function("q_d")(t)
    theta = qd + (M * qd.diff(t, 2) + Fq * qd.diff(t) - M * g0) / K  # from (8)
    assert sp.simplify(M * qd.diff(t, 2) + K * (qd - theta) - M * g0 + Fq * qd.diff(t)) == 0
    tau = B * theta.diff(t, 2) + K * (theta - qd) + Ft * theta.diff(t)  # (7)
    p = pinarm.load("two_mass_elastic").parameters
    values = {B: p["B"], M: p["M"], K: p["K"], Ft: p["F_theta"], Fq: p["F_q"], g0: p["g0"]}
    derivs = [sp.Symbol(f"d{k}") for k in range(5)]
    expr = tau.subs({qd.diff(t, k): derivs[k] for k in range(4, 0, -1)}).subs(qd, derivs[0])
    f = sp.lambdify(derivs, expr.subs(values))
    rng = np.random.default_rng(2)
    for d in rng.normal(size=(5, 5)):
        assert example.tau_derived(p, d) == pytest.approx(float(f(*d)), rel=1e-12)
    coefficient = sp.expand(expr).coeff(derivs[2])
    assert sp.simplify(coefficient - (B + M + Ft * Fq / K)) == 0


def test_open_loop_tracking_and_printed_slip(report: Report) -> None:
    found = rows(report)
    assert found["D = 0: max |q − q_d| replaying τ_d(t) open loop [m]"].value < 1e-6
    assert found["D = 0: max |q − q_d| replaying the printed τ_d [m]"].value > 1e-2
    assert found["D = 0: coefficient of q̈_d in τ_d [kg]"].verdict == "erratum"
    assert found["eq. (15): V at x_e = (θ_d, q_d, 0, 0) [J]"].verdict == "erratum"


@pytest.fixture(scope="module")
def drawn(figures, tmp_path_factory: pytest.TempPathFactory):
    return figures.run(example, tmp_path_factory.mktemp("elastic_two_mass"))


def test_figures(drawn, figures, report: Report) -> None:
    figures.check(
        drawn,
        {
            "root_locus_non_collocated.png",
            "root_locus_collocated.png",
            "lyapunov_collocated.png",
            "non_collocated_q.png",
            "inverse_dynamics_replay_q.png",
        },
    )
    kp_eig = rows(drawn.report)[
        "non-collocated critical K_P: eigenvalue crossing, Routh–Hurwitz, simulation [N/m]"
    ].value[0]
    ax = drawn.saved["root_locus_non_collocated.png"].figure.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert f"K_P = {kp_eig:.4g} N/m (critical)" in labels
    assert ax.get_xlabel() == "Re s [1/s]"
    lyapunov = drawn.saved["lyapunov_collocated.png"].figure.axes
    assert lyapunov[0].get_ylabel() == "V − V(x_e) [J]" and lyapunov[0].get_yscale() == "log"
    assert len(lyapunov[0].get_lines()) == len(example.GAINS)
    replay = drawn.saved["inverse_dynamics_replay_q.png"].figure.axes
    assert replay[0].get_ylabel() == "q [m]" and replay[1].get_ylabel() == "|q_d − q| [m]"
    assert [r.value for r in drawn.report.rows] == [r.value for r in report.rows]
    assert drawn.report.checks == report.checks and report.figures == ()


def test_root_locus_polynomials_are_the_linearization() -> None:
    """den(s) + K_P num(s) of eqs. (17)–(18) has the eigenvalues of A − B K_P c of the linearized
    closed loop (c picks q for the non-collocated law, θ for the collocated one)."""
    from pinarm.analysis import forced_equilibrium, linearize

    robot = pinarm.load("two_mass_elastic")
    p = robot.parameters
    q_e = np.array([example.Q_D - p["M"] * p["g0"] / p["K"], example.Q_D])
    lin = linearize(robot, q_e, np.zeros(2), forced_equilibrium(robot, q_e))
    picks = {"non-collocated": [0.0, 1.0, 0.0, 0.0], "collocated": [1.0, 0.0, 0.0, 0.0]}
    for law, (num, den) in example.loop_polynomials(p).items():
        for kp in (3.0, 80.0, 500.0):
            padded = np.concatenate([np.zeros(len(den) - len(num)), num])
            poles = np.sort_complex(np.roots(den + kp * padded))
            eig = np.sort_complex(np.linalg.eigvals(lin.A - lin.B @ (kp * np.array([picks[law]]))))
            assert np.allclose(poles, eig, atol=1e-8), law


def test_collocated_locus_row(report: Report) -> None:
    value = rows(report)["collocated root locus: max Re s over K_P = 0.01…1e5 N/m [1/s]"].value
    assert value < 0


def test_motions(report: Report, figures) -> None:
    motions = figures.motions(report, ["collocated_regulation", "non_collocated_unstable"])
    assert all(m.robot == "two_mass_elastic" for m in motions.values())
    p = pinarm.load("two_mass_elastic").parameters
    x_d = np.array([example.Q_D - p["M"] * p["g0"] / p["K"], example.Q_D])
    regulation = motions["collocated_regulation"]
    assert np.abs(regulation.trajectory.q[-1] - x_d).max() < 1e-5
    assert np.allclose(regulation.desired_q, x_d)
    # The unstable run is shown until a mass is PLAYED_BOUND off, growing from the perturbation.
    unstable = motions["non_collocated_unstable"].trajectory
    off = np.abs(unstable.q - x_d).max(axis=1)
    assert off[0] == pytest.approx(example.NC_PERTURBATION)
    assert off[-1] > example.PLAYED_BOUND >= off[:-1].max()
