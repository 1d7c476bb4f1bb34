"""Collision avoidance in the acceleration-level controllers (pinarm.control.avoidance).

Checked by simulation against the robot's own distance queries (coal through Pinocchio): with
avoidance no checked pair comes into contact, without it the same motion collides; far from
every obstacle the controllers are the plain ones bit for bit; the rows are the damper of
pinarm.geometry.distance_constraints scaled as the module says.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

import pinarm
from pinarm.control import RedundancyController, TipTask, WorkspaceComputedTorque
from pinarm.control.avoidance import AvoidanceRows, AvoidanceSettings
from pinarm.errors import InputError
from pinarm.geometry import Box, Sphere, distance_constraints
from pinarm.sim import simulate


def _panda_with(box_offset: tuple[float, float, float], size: tuple[float, float, float]):
    robot = pinarm.load("panda_arm")
    q0 = robot.configuration("ready")
    p0 = robot.tip_position(q0)
    robot.add_obstacle("box", Box(*size), pin.SE3(np.eye(3), p0 + np.asarray(box_offset)))
    return robot, q0, p0 + np.array([0.0, 0.4, 0.0])


def _run(robot, controller, q0, t_final=2.0):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the Panda's URDF limits are not the point here
        traj = simulate(
            robot, controller, q0, np.zeros(robot.nv), t_final, 0.001,
            integrator="semi_implicit_euler", limits="ignore",
        )
    distances = [robot.min_distance(q) for q in traj.q[::10]]
    return traj, min(distances)


def _reacher(robot, goal, avoid):
    return RedundancyController(
        robot, goal, Kv=6.0, KP=16.0, KD=8.0, task=TipTask(robot, (0, 1, 2)),
        avoid_collisions=avoid,
    )


@pytest.mark.slow
def test_panda_reaches_past_a_box_without_contact():
    """The straight tip path clips a box: the plain controller drives the hand into it; with
    avoidance the arm goes around it, keeps clear and still reaches the goal."""
    robot, q0, goal = _panda_with((0.06, 0.2, 0.02), (0.1, 0.1, 0.1))
    _, closest = _run(robot, _reacher(robot, goal, False), q0, t_final=1.0)
    assert closest < -0.01  # the plain motion goes 1 cm or more into the box
    controller = _reacher(robot, goal, True)
    traj, closest = _run(robot, controller, q0, t_final=3.0)
    assert closest > 0.0
    assert np.linalg.norm(robot.tip_position(traj.q[-1]) - goal) < 1e-3
    # the box is within the influence distance at the goal: the task is a cost there, and the
    # result says so
    assert not controller.last.task_met
    assert controller.last.method == "qp+slack"


@pytest.mark.slow
def test_panda_blocked_by_a_wall_stops_clear_and_reports_the_task_error():
    """A wall across the tip's path: no way through; the arm stops clear of it and the task
    shortfall is reported (not met, a non-zero slack)."""
    robot, q0, goal = _panda_with((0.0, 0.22, 0.0), (0.3, 0.02, 0.3))
    controller = _reacher(robot, goal, True)
    traj, closest = _run(robot, controller, q0)
    assert closest > 0.0
    assert np.linalg.norm(robot.tip_position(traj.q[-1]) - goal) > 0.1
    assert not controller.last.task_met
    assert np.linalg.norm(controller.last.slack) > 0.1
    assert np.isfinite(traj.v).all()


def test_far_from_obstacles_the_controller_is_the_plain_one():
    robot = pinarm.load("panda_arm")
    q = robot.configuration("ready")
    assert robot.min_distance(q) > AvoidanceSettings.influence_distance
    goal = robot.tip_position(q) + np.array([0.0, 0.1, 0.0])
    rng = np.random.default_rng(0)
    plain, avoiding = _reacher(robot, goal, False), _reacher(robot, goal, True)
    for t in (0.0, 0.1, 0.2):
        v = 0.1 * rng.standard_normal(robot.nv)
        assert np.array_equal(plain(t, q, v), avoiding(t, q, v))
        assert avoiding.last.task_met


def test_rows_are_the_second_order_damper():
    """The block's rows: G from distance_constraints, u = ω²(d − d_s) − 2ω G v."""
    robot, q0, _ = _panda_with((0.06, 0.2, 0.02), (0.1, 0.1, 0.1))
    settings = AvoidanceSettings(0.02, 0.2, 7.0)
    rows = AvoidanceRows(robot, settings)
    n = rows.rows
    assert n == len(robot.collision_pairs)
    C, lower, upper = np.full((n, robot.nv), np.nan), np.zeros(n), np.zeros(n)
    v = np.linspace(-0.3, 0.3, robot.nv)
    near = rows.fill(q0, v, C, lower, upper)
    G, h, pairs = distance_constraints(robot, q0, influence=0.2, safety=0.02, gain=1.0)
    assert near == len(pairs) > 0
    # two separate distance computations: coal's GJK warm-starts, so the witness points of the
    # second may differ by about 1e-8 m from the first's
    np.testing.assert_allclose(C[:near], G, rtol=0, atol=1e-6)
    np.testing.assert_allclose(upper[:near], 49.0 * h - 14.0 * (G @ v), rtol=0, atol=1e-5)
    assert np.all(C[near:] == 0.0) and np.all(np.isinf(upper[near:])) and np.all(lower == -np.inf)


PLANAR_2R = """<?xml version="1.0"?>
<robot name="capsule_2r">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="0.5 0 0"/><mass value="2.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.17" iyz="0" izz="0.17"/></inertial>
    <collision><origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.9"/></geometry></collision>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.4 0 0"/><mass value="1.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial>
    <collision><origin xyz="0.45 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.7"/></geometry></collision>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute"><parent link="base"/><child link="link1"/>
    <limit lower="-3.1" upper="3.1" effort="1000" velocity="100"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/>
    <limit lower="-3.1" upper="3.1" effort="1000" velocity="100"/>
    <origin xyz="1.0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="link2"/><child link="tip"/>
    <origin xyz="0.8 0 0"/></joint>
</robot>
"""


@pytest.fixture
def capsule_arm(tmp_path):
    path = tmp_path / "capsule_2r.urdf"
    path.write_text(PLANAR_2R)
    robot = pinarm.load(path, tip="tip", gravity=(0.0, 0.0, 0.0))
    # a ball in the plane of the arm, on the tip's straight path from (1.8, 0) to (0.2, 1.2)
    robot.add_obstacle("ball", Sphere(0.12), pin.SE3(np.eye(3), np.array([1.0, 0.75, 0.0])))
    return robot


def _workspace(robot, avoid):
    return WorkspaceComputedTorque(
        robot, np.array([0.2, 1.2]), Kp=9.0, Kv=6.0, axes=(0, 1), avoid_collisions=avoid
    )


def test_workspace_control_keeps_the_arm_off_a_ball(capsule_arm):
    robot = capsule_arm
    q0 = np.array([-0.2, 0.9])
    _, closest = _run(robot, _workspace(robot, False), q0, t_final=1.5)
    assert closest < 0.0
    controller = _workspace(robot, True)
    shortfalls = []

    def law(t, q, v):
        tau = controller(t, q, v)
        shortfalls.append(np.linalg.norm(controller.last_shortfall))
        return tau

    _, closest = _run(robot, law, q0, t_final=1.5)
    assert closest > 0.0
    assert max(shortfalls) > 0.1  # the rows took workspace acceleration away, and say how much


def test_workspace_far_from_obstacles_is_the_plain_law(capsule_arm):
    robot = capsule_arm
    q, v = np.array([-1.0, 0.3]), np.array([0.1, -0.2])
    assert robot.min_distance(q) > AvoidanceSettings.influence_distance
    plain, avoiding = _workspace(robot, False), _workspace(robot, True)
    assert np.array_equal(plain(0.0, q, v), avoiding(0.0, q, v))
    assert np.array_equal(avoiding.last_shortfall, np.zeros(2))


def test_refusals():
    planar = pinarm.load("planar_2r")
    with pytest.raises(InputError, match=r"avoid_collisions.*collision geometry"):
        RedundancyController(planar, [1.0], avoid_collisions=True)
    with pytest.raises(InputError, match=r"avoid_collisions.*collision geometry"):
        WorkspaceComputedTorque(planar, [1.0, 0.5], 1.0, 1.0, avoid_collisions=True)
    panda = pinarm.load("panda_arm")
    goal = panda.tip_position(panda.neutral())
    with pytest.raises(InputError, match="influence_distance"):
        _reacher(panda, goal, True).__class__(
            panda, goal, task=TipTask(panda, (0, 1, 2)), avoid_collisions=True,
            safety_distance=0.1, influence_distance=0.05,
        )
    with pytest.raises(InputError, match="safety_distance"):
        RedundancyController(
            panda, goal, task=TipTask(panda, (0, 1, 2)), avoid_collisions=True,
            safety_distance=-0.01,
        )
    with pytest.raises(InputError, match="avoid_collisions"):
        RedundancyController(panda, goal, task=TipTask(panda, (0, 1, 2)), avoid_collisions=1)
    with pytest.raises(InputError, match="method"):
        RedundancyController(
            panda, goal, task=TipTask(panda, (0, 1, 2)), avoid_collisions=True,
            method="closed_form",
        )
