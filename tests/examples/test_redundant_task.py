"""Exam Ex. 2: the tour entry's routes agree, the printed answer is right, files are written."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pinarm.examples import redundant_task as example
from pinarm.examples import tour
from pinarm.sim import Trajectory


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("redundant_task")
    return example.run(out=folder), folder


def rows(report) -> dict:
    return {row.quantity: row for row in report[0].rows}


def test_checks_pass(report) -> None:
    assert report[0].ok, report[0].checks
    assert report[0].key == "redundant_task"


def test_printed_answer_agrees_and_is_right_by_hand(report) -> None:
    found = rows(report)
    # J_r = (0, 1/√2), h = −1/√2 at the exam's state: q̈ = (−2, 1 + √2), p̈ = (1, 1 − 2√2)
    expected_qdd = [-2.0, 1.0 + math.sqrt(2.0)]
    for key in (
        "q̈, QP (proxsuite) [rad/s²]",
        "q̈, eq. (4) on Pinocchio's J_r [rad/s²]",
        "q̈, eq. (4) by hand [rad/s²]",
    ):
        assert found[key].verdict == "agrees"
        assert np.allclose(found[key].value, expected_qdd, atol=1e-9)
    pdd = found["p̈ = J q̈ + J̇ q̇ [m/s²]"]
    assert pdd.verdict == "agrees"
    assert np.allclose(pdd.value, [1.0, 1.0 - 2.0 * math.sqrt(2.0)], atol=1e-9)
    assert report[0].errata == ()


def test_bounded_variants(report) -> None:
    found = rows(report)
    feasible = found["q̈ with |q̈1| <= 1.5 (task feasible) [rad/s²]"].value
    assert np.allclose(feasible, [-1.5, 1.0 + math.sqrt(2.0)], atol=1e-8)
    infeasible = found["q̈ with |q̈2| <= 2.2 (task infeasible: slack QP) [rad/s²]"].value
    assert np.allclose(infeasible, [-2.0, 2.2], atol=1e-6)
    best = found["p̈_x with |q̈2| <= 2.2 (best achievable) [m/s²]"].value
    assert best == pytest.approx((2.2 - 1.0) / math.sqrt(2.0), abs=1e-8)


def test_tracking_files(report) -> None:
    folder: Path = report[1]
    qp = Trajectory.load(folder / "tracking_qp.npz")
    cf = Trajectory.load(folder / "tracking_closed_form.npz")
    assert qp.t[-1] == pytest.approx(example.T_FINAL)
    assert np.max(np.abs(qp.q - cf.q)) < 1e-8
    error = qp.tip[:, 0] - (example.OFFSET + example.AMPLITUDE * np.sin(example.OMEGA * qp.t))
    assert abs(error[0]) == pytest.approx(math.sqrt(2.0) - 1.2, abs=1e-12)
    assert abs(error[-1]) < 1e-6


def test_motions_declare_the_task(report, tmp_path: Path) -> None:
    """Both routes are Motions whose desired tip is (r_d(t), y(t), z(t)): the task fixes p_x
    only, so the tip error is e_x alone; the tour draws it."""
    motions = {m.name: m for m in report[0].motions}
    assert list(motions) == ["tracking_qp", "tracking_closed_form"]
    for m in motions.values():
        assert m.robot == example.ROBOT
        traj = m.trajectory
        r_d = example.OFFSET + example.AMPLITUDE * np.sin(example.OMEGA * traj.t)
        assert np.allclose(m.desired_tip[:, 0], r_d)
        assert np.array_equal(m.desired_tip[:, 1:], traj.tip[:, 1:])
        assert m.desired_q is None  # a redundant task: no joint reference
    media = tour.write_media(report[0], tmp_path, playbacks=False)
    shown = {Path(p).name for p, _ in media.figures}
    assert {"tracking_qp_task_error.png", "tracking_closed_form_task_error.png"} <= shown
