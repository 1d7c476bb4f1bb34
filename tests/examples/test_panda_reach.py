"""The Panda reach tour entry: IK poses, waypoints under computed torque, the straight tip line,
saturation at the URDF effort limits; each checked apart from the example's own numbers."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot, rows

from pinarm.control import ComputedTorque
from pinarm.examples import panda_reach as example
from pinarm.examples.report import Report
from pinarm.sim import simulate

FIGURES = {
    "efforts_against_urdf_limits.png",
    "nominal_gains_joint_error.png",
    "high_gains_joint_error.png",
    "line_tip_path.png",
    "line_tip_error.png",
}


@pytest.fixture(scope="module")
def drawn(figures, tmp_path_factory: pytest.TempPathFactory):
    return figures.run(example, tmp_path_factory.mktemp("panda_reach"))


@pytest.fixture(scope="module")
def report(drawn) -> Report:
    return drawn.report


def test_self_checks_figures_and_motions(drawn, figures, report: Report) -> None:
    assert report.key == "panda_reach"
    assert report.ok, report.checks
    figures.check(drawn, FIGURES, unrecorded={"efforts_against_urdf_limits.png"})
    figures.motions(report, ["waypoints", "line", "high_gains"])


def test_ik_answers_by_raw_forward_kinematics(report: Report) -> None:
    r = robot("panda_arm")
    limits = r.limits
    data = r.model.createData()
    fid = r.model.getFrameId(r.tip)
    answers = example.solve_poses(r)
    found = rows(report)
    for name, pose in example.poses(r).items():
        q = answers[name].q
        pin.framesForwardKinematics(r.model, data, q)
        hand = data.oMf[fid]
        assert np.linalg.norm(hand.translation - pose.translation) <= 1e-9
        assert np.linalg.norm(hand.rotation - pose.rotation) <= 1e-9
        assert ((q >= limits.lower) & (q <= limits.upper)).all()
        assert found[f"IK {name}: position error [m]"].value == answers[name].position_error
    assert np.allclose(example.poses(r)["pre-grasp"].translation, example.GRASP + example.ABOVE)
    # the waypoint motion ends on the pre-grasp answer, where the line starts
    assert np.abs(report.motions[0].trajectory.q[-1] - answers["pre-grasp"].q).max() < 1e-6
    assert np.array_equal(report.motions[1].trajectory.q[0], answers["pre-grasp"].q)


def test_nominal_runs_stay_within_every_limit(report: Report) -> None:
    r = robot("panda_arm")
    limits = r.limits
    for motion in report.motions[:2]:
        t = motion.trajectory
        assert not t.limit_violations
        assert (np.abs(t.tau) < limits.effort).all()
        assert (np.abs(t.v) <= limits.velocity).all()
        assert ((t.q >= limits.lower) & (t.q <= limits.upper)).all()
    assert rows(report)["waypoints, nominal gains: limit violations"].value == "none"


def test_the_tip_follows_the_straight_line(report: Report) -> None:
    r = robot("panda_arm")
    line = report.motions[1].trajectory
    start, goal = example.GRASP + example.ABOVE, example.GRASP
    tips = np.array([r.tip_position(q) for q in line.q[:: max(1, len(line) // 50)]])
    assert example.line_distance(tips, start, goal) < 1e-6
    assert np.linalg.norm(r.tip_position(line.q[-1]) - goal) < 1e-6
    assert example.line_distance(np.array([start, goal, (start + goal) / 2]), start, goal) < 1e-15
    aside = start + np.array([0.1, 0.0, 0.0])  # the line is vertical
    assert example.line_distance(aside[None, :], start, goal) == pytest.approx(0.1)


def test_high_gains_saturate_at_the_urdf_efforts(report: Report) -> None:
    """At t = 0 the high-gain law asks for more than τ_max: the recorded effort is the clip."""
    r = robot("panda_arm")
    high = report.motions[2].trajectory
    effort = r.limits.effort
    assert np.allclose(high.q[0], example.READY + example.OFFSET)
    reference = example.waypoint_reference(example.solve_poses(r))
    law = ComputedTorque(r, reference, example.HIGH_KP, example.HIGH_KV)
    asked = law(0.0, high.q[0], high.v[0])
    assert (np.abs(asked) > effort).any()
    assert np.allclose(high.tau[0], np.clip(asked, -effort, effort), rtol=0, atol=1e-9)
    assert (np.abs(high.tau) <= effort * (1 + 1e-12)).all()
    found = rows(report)
    assert found["waypoints, gains × 100: time at the effort limits [s]"].value > 0.0
    assert found["waypoints, gains × 100: peak |τ_i| / τ_max,i"].value.startswith("1.000")
    # what the saturation costs: velocity beyond the URDF limit, reported as such
    kinds = {v.kind for v in high.limit_violations}
    assert kinds <= {"velocity", "position"}
    assert (found["waypoints, gains × 100: limit violations"].value == "none") == (not kinds)


def test_effort_ratio_and_violations_helpers() -> None:
    r = robot("panda_arm")
    still = simulate(r, lambda t, q, v: r.g(q), example.READY, np.zeros(7), 0.01, 1e-3)
    ratio = example.effort_ratio(still, r.limits.effort)
    assert np.allclose(ratio[0], np.abs(r.g(example.READY)) / r.limits.effort)
    assert example.violations(still) == "none"
