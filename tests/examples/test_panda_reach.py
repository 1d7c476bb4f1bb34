"""The Panda reach tour entry: IK poses, waypoints under computed torque, the straight tip line,
saturation at the URDF effort limits; each checked apart from the example's own numbers."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot, rows

from pinarm.control import CartesianLine, ComputedTorque, JointPath, Waypoints, time_optimal
from pinarm.examples import panda_reach as example
from pinarm.examples.report import Report
from pinarm.sim import simulate

FIGURES = {
    "efforts_against_urdf_limits.png",
    "nominal_gains_joint_error.png",
    "high_gains_joint_error.png",
    "line_tip_path.png",
    "line_tip_error.png",
    "timing_limit_ratios.png",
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
    figures.check(
        drawn,
        FIGURES,
        unrecorded={"efforts_against_urdf_limits.png", "timing_limit_ratios.png"},
    )
    figures.motions(report, ["waypoints", "line", "high_gains", "tool_line"])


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


def test_timing_rows_by_an_independent_check(report: Report) -> None:
    """The time-optimal and the fastest-waypoint timings of the reach, sampled at 1 kHz here,
    efforts by Pinocchio's RNEA plus the URDF damping: within the limits, and as the rows say."""
    import toppra

    r = robot("panda_arm")
    found = rows(report)
    reference = example.waypoint_reference(example.solve_poses(r))
    path = JointPath(reference.positions)
    timing = time_optimal(r, path)
    model, data = r.model, r.model.createData()
    damping = np.diag(r.force_elements.damping)
    limits = np.concatenate([r.limits.velocity, r.limits.effort])

    def peak(call, duration: float) -> float:
        out = 0.0
        for k in range(int(duration * 1000) + 1):
            q, v, a = call(k * 1e-3)
            tau = pin.rnea(model, data, q, v, a) + damping * v
            out = max(out, float((np.concatenate([np.abs(v), np.abs(tau)]) / limits).max()))
        return out

    duration = found["timing: time-optimal duration (TOPP-RA, URDF velocity and effort limits) [s]"]
    assert duration.value == timing.duration
    assert peak(timing, timing.duration) <= 1.0 + 1e-9
    saved = found["timing: time-optimal, duration saved [s, %]"].value
    assert saved[0] == pytest.approx(example.WAYPOINT_TIMES[-1] - timing.duration)
    assert saved[1] == pytest.approx(100 * saved[0] / example.WAYPOINT_TIMES[-1])
    # toppra alone (velocity and effort constraints, no damping) on the same gridpoints
    constraints = [
        toppra.constraint.JointVelocityConstraint(r.limits.velocity),
        toppra.constraint.JointTorqueConstraint(
            lambda q, v, a: pin.rnea(model, data, q, v, a),
            np.column_stack([-r.limits.effort, r.limits.effort]),
            np.zeros(7),
            discretization_scheme=toppra.constraint.DiscretizationType.Interpolation,
        ),
    ]
    peer = toppra.algorithm.TOPPRA(
        constraints, toppra.SplineInterpolator(path.s, path.waypoints), gridpoints=timing.gridpoints
    ).compute_trajectory(0, 0)
    assert timing.duration == pytest.approx(peer.duration, rel=0.01)
    # the binding parts name joints and kinds of the Panda, in path order
    binding = found["timing: time-optimal, the limit that binds along s"].value
    assert binding.startswith("s 0.00") and binding.endswith(")")
    assert {"velocity of joint", "effort of joint"} <= {
        part.split(": ")[1].rsplit(" ", 1)[0][:-1] for part in binding.split("; ")
    }
    fastest = Waypoints(found["timing: Waypoints.fastest times [s]"].value, reference.positions)
    assert 0.999 <= peak(fastest, fastest.times[-1]) <= 1.0 + 1e-9
    assert peak(reference, example.WAYPOINT_TIMES[-1]) == pytest.approx(
        max(found["timing: hand-picked, peak |v_d,i| / v_max,i and |τ_d,i| / τ_max,i"].value),
        rel=1e-9,
    )


def test_tool_line_by_track_and_its_timing_by_raw_kinematics(report: Report) -> None:
    """The 200 IK answers by Pinocchio's forward kinematics against the line's poses, and the
    timed motion's tip (every 1 ms) on the straight line, within the URDF velocity limits."""
    from pinarm import ik

    r = robot("panda_arm")
    found = rows(report)
    pre, grasp = example.poses(r)["pre-grasp"], example.poses(r)["grasp"]
    line = CartesianLine(pre, grasp)
    targets = line.poses(example.TOOL_SAMPLES)
    tracked = ik.track(r, targets, example.solve_poses(r)["pre-grasp"].q)
    data = r.model.createData()
    fid = r.model.getFrameId(r.tip)
    for q, target in zip(tracked.q, targets, strict=True):
        pin.framesForwardKinematics(r.model, data, q)
        assert np.linalg.norm(data.oMf[fid].translation - target.translation) <= 1e-9
        assert np.linalg.norm(pin.log3(data.oMf[fid].rotation.T @ target.rotation)) <= 1e-9
    step = float(np.abs(np.diff(tracked.q, axis=0)).max())
    assert found["tool line by ik.track: largest joint step between samples [rad]"].value == (
        pytest.approx(step, rel=1e-12)
    )
    assert found["tool line by ik.track: poses reached of 200"].value == 200
    motion = {m.name: m for m in report.motions}["tool_line"].trajectory
    tips = []
    for q in motion.q:
        pin.framesForwardKinematics(r.model, data, q)
        tips.append(data.oMf[fid].translation.copy())
    tips = np.array(tips)
    assert example.line_distance(tips, pre.translation, grasp.translation) < 1e-6
    assert np.linalg.norm(tips[0] - pre.translation) < 1e-9
    assert np.linalg.norm(tips[-1] - grasp.translation) < 1e-9
    assert (np.abs(motion.v) <= r.limits.velocity * (1 + 1e-9)).all()
    assert np.diff(motion.t).max() == pytest.approx(1e-3)
    duration = found["tool line, time-optimal: duration [s]"].value
    assert motion.t[-1] == pytest.approx(duration, abs=1e-12)
    assert duration < example.LINE_TIME
