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
