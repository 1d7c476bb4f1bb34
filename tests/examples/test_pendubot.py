"""exam Ex. 4: Pendubot equilibria, controllability and a stabilizing state feedback."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import rows

import pinarm
from pinarm.analysis import StateFeedback, linearize, lqr
from pinarm.examples import pendubot as example
from pinarm.examples.report import Report
from pinarm.sim import simulate


@pytest.fixture(scope="module")
def drawn(figures, tmp_path_factory: pytest.TempPathFactory):
    """The example run with an output folder, its figures recorded."""
    return figures.run(example, tmp_path_factory.mktemp("pendubot"))


@pytest.fixture(scope="module")
def report(drawn) -> Report:
    return drawn.report


def test_self_checks_pass(report: Report) -> None:
    assert report.ok, report.checks
    assert report.figures and report.figures[0].endswith(".png")


def test_families_by_hand_gravity() -> None:
    """Found equilibria zero the unactuated row of g = (a4 c1 + a5 c12, a5 c12) written by hand."""
    robot = pinarm.load("pendubot")
    a4, a5 = example.exam_a4_a5(robot.parameters)
    from pinarm.analysis import forced_equilibria

    eq = forced_equilibria(robot, np.linspace(-3.0, 3.0, 7))
    for q, tau in zip(eq.q, eq.tau, strict=True):
        assert abs(a5 * np.cos(q[0] + q[1])) < 1e-10
        assert tau[0] == pytest.approx(a4 * np.cos(q[0]) + a5 * np.cos(q[0] + q[1]), abs=1e-10)
        assert example.family_deviation(q) < 1e-10


def test_closed_loop_is_stable_and_converges() -> None:
    robot = pinarm.load("pendubot")
    lin = linearize(robot, robot.configuration("upright"))
    design = lqr(lin.A, lin.B, example.Q_WEIGHT, example.R_WEIGHT)
    assert design.closed_loop_eigenvalues.real.max() < 0
    ctrl = StateFeedback.about(lin, design.K)
    traj = simulate(robot, ctrl, lin.q0 + np.array([0.05, -0.08]), np.zeros(2), 6.0, 2e-3)
    error = np.abs(np.hstack([traj.q - lin.q0, traj.v]))
    assert error[-1].max() < 1e-4
    # open loop, the same perturbation falls
    fall = simulate(robot, None, lin.q0 + np.array([0.05, -0.08]), np.zeros(2), 2.0, 2e-3)
    assert np.abs(fall.q[-1] - lin.q0).max() > 0.5


def test_controllability_rows(report: Report) -> None:
    found = rows(report)
    lost = np.array(found["equilibria with an uncontrollable linearization"].value)
    assert lost.shape == (4, 2)
    assert np.allclose(np.abs(lost[:, 1]), np.pi / 2, atol=1e-6)
    assert np.allclose(np.sin(lost[:, 0]), 0, atol=1e-6)


def test_figures(drawn, figures) -> None:
    figures.check(
        drawn,
        {
            "pendubot_roa.png",
            "eigenvalues_upright_open_vs_closed_loop.png",
            "lqr_joint_error.png",
            "lqr_torque.png",
        },
        unrecorded={"pendubot_roa.png"},  # drawn with pyplot
    )
    ax = drawn.saved["eigenvalues_upright_open_vs_closed_loop.png"].figure.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["open loop", "LQR"] and labels[2].startswith("pole placement")
    # Open loop: a pair of real eigenvalues in the right half-plane; closed loops: none.
    open_loop, lqr_loop, placed = (line.get_xdata() for line in ax.get_lines()[:3])
    assert (np.asarray(open_loop) > 0).sum() == 2
    assert np.asarray(lqr_loop).max() < 0 and np.asarray(placed).max() < 0
    assert drawn.saved["lqr_torque.png"].figure.axes[0].get_ylabel() == "τ [N m]"


def test_motions(report: Report, figures) -> None:
    assert example.run().figures == ()  # no folder, no files
    motions = figures.motions(report, ["lqr", "pole_placement"])
    upright = np.array([np.pi / 2, 0.0])
    for m in motions.values():
        assert m.robot == "pendubot"
        assert np.allclose(m.desired_q, upright)
        assert np.allclose(m.trajectory.q[0], upright + example.PERTURBATION)
        assert np.abs(m.trajectory.q[-1] - upright).max() < 1e-3
