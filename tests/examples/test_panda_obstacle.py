"""The Panda obstacle tour entry: collision-free IK answers and motion, the direct motion
colliding; contacts checked with coal on the URDF's raw meshes and the boxes, built here."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from benchmarks.geometry import raw_coal
from pinarm.examples import panda_obstacle as example
from pinarm.examples.report import Report

pytestmark = pytest.mark.slow  # the example runs about 7 s on a loaded 2-core machine


@pytest.fixture(scope="module")
def report() -> Report:
    return example.run()


@pytest.fixture(scope="module")
def raw():
    """coal on the raw meshes of panda_arm plus the table and the box as coal boxes; every pair
    of the example's robot (self pairs after the SRDF, obstacle pairs), matched by name."""
    robot = example.scene()
    obstacles = [
        (name, coal.Box(shape.sx, shape.sy, shape.sz), pin.SE3(np.eye(3), centre))
        for name, (shape, centre) in (("table", example.TABLE), ("box", example.WALL))
    ]
    built = raw_coal(robot, obstacles)
    model, data = built["model"], built["data"]
    geometry, geometry_data = built["meshes"]
    names = [g.name for g in geometry.geometryObjects]

    def contacts(q):
        pin.computeCollisions(model, data, geometry, geometry_data, q, False)
        return {
            (names[p.first], names[p.second])
            for p, r in zip(geometry.collisionPairs, geometry_data.collisionResults, strict=True)
            if r.isCollision()
        }

    return contacts


def test_self_checks_and_motions(report: Report, figures) -> None:
    assert report.key == "panda_obstacle"
    assert report.ok, report.checks
    figures.motions(report, ["around", "direct"])


def test_the_motion_around_touches_nothing(report: Report, raw) -> None:
    around = report.motions[0].trajectory
    assert around.t[-1] == pytest.approx(example.DURATION + example.SETTLE)
    for q in around.q[::5]:
        assert raw(q) == set()
    robot = example.scene()
    hand = robot.frame_position(around.q[-1])
    assert np.linalg.norm(hand - example.GOAL) < 1e-3
    # above the box on the way: the hand passes over the box's top (0.28 m)
    tips = np.array([robot.frame_position(q) for q in around.q[::10]])
    over = np.abs(tips[:, 1]) < 0.05
    assert over.any() and (tips[over, 2] > 0.28).all()


def test_the_direct_motion_hits_the_box(report: Report, raw) -> None:
    direct = report.motions[1].trajectory
    assert direct.t[-1] < example.DURATION
    touching = raw(direct.q[-1])
    assert any("box" in pair for pair in touching), touching
    assert all(raw(q) == set() for q in direct.q[:-1:10])
    rows = {r.quantity: r.value for r in report.rows}
    assert rows["without avoidance: simulation stopped at t [s]"] == pytest.approx(direct.t[-1])


def test_ik_answers_by_forward_kinematics(report: Report, raw) -> None:
    robot = example.scene()
    start, _ = example.collision_free_ik(robot, example.START, example.READY)
    goal, _ = example.collision_free_ik(robot, example.GOAL, start.q)
    for answer, position in ((start, example.START), (goal, example.GOAL)):
        placement = robot.frame_placement(answer.q)
        assert np.linalg.norm(placement[:3, 3] - position) < 1e-9
        assert np.abs(placement[:3, :3] - example.DOWN).max() < 1e-9
        assert raw(answer.q) == set()
    np.testing.assert_allclose(report.motions[0].trajectory.q[0], start.q)
