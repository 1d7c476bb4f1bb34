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


@pytest.fixture(scope="module")
def drawn(figures, tmp_path_factory: pytest.TempPathFactory):
    return figures.run(example, tmp_path_factory.mktemp("hanging_equilibrium"))


def test_figures(drawn, figures) -> None:
    figures.check(
        drawn,
        {
            "eigenvalues_passive_vs_damped.png",
            "energy_passive.png",
            "energy_damped.png",
            "phase_portrait_joint1_passive.png",
            "phase_portrait_joint1_damped.png",
        },
    )
    legend = drawn.saved["eigenvalues_passive_vs_damped.png"].figure.axes[0].get_legend()
    assert len(legend.get_texts()) == 2
    assert drawn.saved["energy_passive.png"].figure.axes[1].get_ylabel() == "E − E(0) [J]"
    # MLS Fig. 4.9: one panel without friction, (a) energy and (b) skewed energy with it.
    passive = drawn.saved["phase_portrait_joint1_passive.png"].figure.axes
    damped = drawn.saved["phase_portrait_joint1_damped.png"].figure.axes
    assert len(passive) == 1 and len(damped) == 2
    assert damped[0].get_title().startswith("(a)") and damped[1].get_title().startswith("(b)")
    assert passive[0].get_xlabel() == "θ1 [rad]"


def test_figures_do_not_change_the_numbers(drawn, report: Report) -> None:
    assert [r.value for r in drawn.report.rows] == [r.value for r in report.rows]
    assert drawn.report.checks == report.checks
    assert report.figures == ()


def test_motions(report: Report, figures) -> None:
    motions = figures.motions(report, ["passive", "damped"])
    for m in motions.values():
        assert m.robot == "planar_2r_point_mass"
        assert np.allclose(m.trajectory.q[0], np.array([-math.pi / 2, 0.0]) + example.PERTURBATION)
    assert motions["passive"].trajectory.t[-1] == pytest.approx(example.T_PASSIVE)
    damped = motions["damped"].trajectory
    assert damped.t[-1] == pytest.approx(example.T_DAMPED)
    # The damped run comes to rest at θ*; its energy decays, the passive one's does not.
    assert np.abs(damped.q[-1] - np.array([-math.pi / 2, 0.0])).max() < 1e-3
    assert damped.energy[-1] < damped.energy[0] - 0.5
    passive = motions["passive"].trajectory.energy
    assert np.ptp(passive) < 1e-8 * abs(passive[0])
