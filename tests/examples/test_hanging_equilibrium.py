"""notes §27–§41: the hanging equilibrium's linearization, by a hand-written route too."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import report_fixture, rows

from pinarm.examples import hanging_equilibrium as example
from pinarm.examples.report import Report

report = report_fixture(example)


def test_self_checks_pass(report: Report) -> None:
    assert report.ok, report.checks


def test_linearization_by_hand(report: Report) -> None:
    """M(θ*) and ∂G/∂θ from the notes' §7.3 formulas written out: A_θ = −M⁻¹ ∂G/∂θ."""
    L1, L2, m1, m2, g0 = 1.0, 0.8, 2.0, 1.5, 9.81
    M = np.array(
        [
            [(m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2, m2 * L2**2 + m2 * L1 * L2],
            [m2 * L2**2 + m2 * L1 * L2, m2 * L2**2],
        ]
    )
    s1, s12 = math.sin(-math.pi / 2), math.sin(-math.pi / 2)
    dG = np.array(
        [
            [-(m1 + m2) * g0 * L1 * s1 - m2 * g0 * L2 * s12, -m2 * g0 * L2 * s12],
            [-m2 * g0 * L2 * s12, -m2 * g0 * L2 * s12],
        ]
    )
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, dG), np.zeros((2, 2))]])
    found = rows(report)
    assert np.allclose(found["A = ∂f/∂x at (θ*, 0, τ*) [1/s², 1/s]"].value, A, atol=1e-9)
    B = np.vstack([np.zeros((2, 2)), np.linalg.inv(M)])
    assert np.allclose(found["B = ∂f/∂τ [1/(kg m²)]"].value, B, atol=1e-12)
    freqs = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, dG)).real))
    assert np.allclose(found["eigenvalues λ = ±jp, ±jq, p ≠ q [rad/s]"].value, freqs, atol=1e-6)


def test_verdicts(report: Report) -> None:
    found = rows(report)
    assert found["hyperbolic"].value is False
    assert found["hyperbolic"].verdict == "agrees"
    claim = found["A_θ = [[−A, −B], [−C, −D]] with A, B, C, D > 0"]
    assert claim.verdict == "erratum"
    a, b, c, d = claim.value
    assert a > 0 and d > 0 and b < 0 and c < 0
    assert found["damped arm: indirect method"].value == "stable"
    assert found["energy drift max |V − V(0)| / V(0) of the passive motion"].value < 1e-8
    rate, predicted = found["damped arm: decay rate, simulated vs −max Re λ [1/s]"].value
    assert rate == pytest.approx(predicted, rel=0.05)
