"""CartesianLine: closed forms (midpoint, straightness, geodesic angle linear in s), the rotations
of Pinocchio's screw interpolation with a straight position instead, derivatives by finite
differences, the workspace controllers following it, and every refusal."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot

from pinarm.control import CartesianLine, RedundancyController, TipTask, WorkspaceComputedTorque
from pinarm.errors import InputError, LimitWarning
from pinarm.sim import simulate

START = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.5), np.array([0.4, -0.1, 0.6]))
GOAL = pin.SE3(pin.rpy.rpyToMatrix(-0.4, 0.6, 2.0), np.array([0.1, 0.3, 0.2]))


def distance_from_line(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    u = (b - a) / np.linalg.norm(b - a)
    rel = points - a
    return float(np.linalg.norm(rel - np.outer(rel @ u, u), axis=1).max())


def test_midpoint_and_ends() -> None:
    line = CartesianLine(START, GOAL)
    middle = line.pose(0.5)
    assert np.allclose(middle.translation, (START.translation + GOAL.translation) / 2, atol=1e-15)
    half = pin.exp3(0.5 * pin.log3(START.rotation.T @ GOAL.rotation))
    assert np.allclose(middle.rotation, START.rotation @ half, atol=1e-15)
    # the half rotation applied twice is the whole one
    assert np.allclose(START.rotation @ half @ half, GOAL.rotation, atol=1e-12)
    assert line.pose(0.0).isApprox(START, 1e-15) and line.pose(1.0).isApprox(GOAL, 1e-12)
    assert line.length == pytest.approx(np.linalg.norm(GOAL.translation - START.translation))


def test_straight_and_the_geodesic_angle_is_linear_in_s() -> None:
    line = CartesianLine(START, GOAL)
    s = np.linspace(0, 1, 41)
    poses = [line.pose(float(x)) for x in s]
    points = np.array([p.translation for p in poses])
    assert distance_from_line(points, START.translation, GOAL.translation) < 1e-15
    assert np.allclose(np.linalg.norm(points - START.translation, axis=1), s * line.length)
    from_start = [np.linalg.norm(pin.log3(START.rotation.T @ p.rotation)) for p in poses]
    to_goal = [np.linalg.norm(pin.log3(p.rotation.T @ GOAL.rotation)) for p in poses]
    assert np.allclose(from_start, s * line.angle, atol=1e-12)
    assert np.allclose(to_goal, (1 - s) * line.angle, atol=1e-12)
    assert np.allclose(line.positions(s), points, atol=1e-15)


def test_rotations_of_the_screw_interpolation_but_a_straight_position() -> None:
    """pin.SE3.Interpolate is exp6(s log6(T0⁻¹T1)): the same rotations, a curved position."""
    line = CartesianLine(START, GOAL)
    screw = [pin.SE3.Interpolate(START, GOAL, float(x)) for x in np.linspace(0, 1, 21)]
    for x, pose in zip(np.linspace(0, 1, 21), screw, strict=True):
        assert np.allclose(line.pose(float(x)).rotation, pose.rotation, atol=1e-12)
    helix = np.array([p.translation for p in screw])
    assert distance_from_line(helix, START.translation, GOAL.translation) > 1e-2


def test_the_line_keeps_its_own_copy_of_the_poses() -> None:
    start = START.copy()
    line = CartesianLine(start, GOAL)
    start.translation = np.zeros(3)
    assert line.start == START and line.pose(0.0).isApprox(START, 1e-15)


def test_poses_samples() -> None:
    line = CartesianLine(START.homogeneous, GOAL.homogeneous)  # 4×4 accepted
    poses = line.poses(200)
    assert len(poses) == 200
    assert poses[0].isApprox(START, 1e-15) and poses[-1] == GOAL
    assert poses[100].isApprox(line.pose(100 / 199), 1e-15)


def test_timed_reference_and_motion_by_finite_differences() -> None:
    line = CartesianLine(START, GOAL, duration=2.0, t0=0.5)
    x, v, a = line(0.0)
    assert np.allclose(x, START.translation) and not v.any() and not a.any()
    x, v, a = line(3.0)
    assert np.allclose(x, GOAL.translation) and not v.any() and not a.any()
    h = 1e-6
    for t in (0.7, 1.5, 2.3):
        (x_m, v_m, _), (x_p, v_p, _) = line(t - h), line(t + h)
        _, v, a = line(t)
        assert np.allclose((x_p - x_m) / (2 * h), v, atol=1e-8)
        assert np.allclose((v_p - v_m) / (2 * h), a, atol=1e-6)
        pose, twist, accel = line.motion(t)
        (pose_m, twist_m, _), (pose_p, twist_p, _) = line.motion(t - h), line.motion(t + h)
        assert np.allclose(twist[:3], v, atol=1e-15)
        omega = pose.rotation @ pin.log3(pose_m.rotation.T @ pose_p.rotation) / (2 * h)
        assert np.allclose(omega, twist[3:], atol=1e-7)
        assert np.allclose((twist_p - twist_m) / (2 * h), accel, atol=1e-6)
    planar = CartesianLine(START, GOAL, duration=1.0, axes=(0, 2))
    assert planar.nq == 2 and np.allclose(planar(1.0)[0], GOAL.translation[[0, 2]])


def test_redundancy_controller_follows_it_on_the_panda() -> None:
    """The tip position task (RedundancyController, TipTask on x, y, z) along a line down and aside
    from READY: the tip stays on the straight line."""
    r = robot("panda_arm")
    q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    start = pin.SE3(r.frame_placement(q0))
    goal = pin.SE3(start.rotation, start.translation + np.array([0.05, 0.1, -0.15]))
    line = CartesianLine(start, goal, duration=1.0)
    controller = RedundancyController(
        r, line, Kv=10.0, KP=100.0, KD=20.0, task=TipTask(r, (0, 1, 2)), method="closed_form"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LimitWarning)
        run = simulate(r, controller, q0, np.zeros(7), 1.2, 2e-3)
    tips = np.array([r.tip_position(q) for q in run.q])
    assert distance_from_line(tips, start.translation, goal.translation) < 1e-6
    assert np.linalg.norm(tips[-1] - goal.translation) < 1e-6


def test_workspace_computed_torque_follows_it_on_the_planar_arm() -> None:
    r = robot("planar_2r")
    q0 = np.array([0.3, 1.2])
    start = pin.SE3(np.eye(3), r.tip_position(q0))
    goal = pin.SE3(np.eye(3), start.translation - np.array([0.2, 0.3, 0.0]))
    line = CartesianLine(start, goal, duration=1.0, axes=(0, 1))
    controller = WorkspaceComputedTorque(r, line, 100.0, 20.0)
    run = simulate(r, controller, q0, np.zeros(2), 1.0, 1e-3)
    tips = np.array([r.tip_position(q) for q in run.q])
    assert distance_from_line(tips, start.translation, goal.translation) < 1e-6


def bad_rotation(scale: float = 1.0, flip: bool = False) -> np.ndarray:
    T = START.homogeneous.copy()
    T[:3, :3] *= scale
    if flip:
        T[:3, 0] *= -1
    return T


@pytest.mark.parametrize(
    ("kwargs", "argument", "words"),
    [
        ({"start": bad_rotation(1.001)}, "start", "|RᵀR − I|"),
        ({"goal": bad_rotation(flip=True)}, "goal", "det R = +1"),
        ({"start": np.eye(4) * 2}, "start", "last row"),
        ({"goal": np.full((4, 4), np.nan)}, "goal", "finite"),
        ({"start": np.eye(3)}, "start", "4×4"),
        ({"start": "pose"}, "start", "SE3"),
        ({"goal": START}, "goal", "other than start"),
        ({"duration": 0.0}, "duration", "> 0"),
        ({"duration": 1.0, "t0": np.nan}, "t0", "finite"),
        ({"axes": (0, 3)}, "axes", "distinct indices"),
        ({"axes": (1, 1)}, "axes", "distinct indices"),
        ({"axes": "xy"}, "axes", "indices"),
    ],
)
def test_refusals_name_the_argument(kwargs, argument: str, words: str) -> None:
    arguments = {"start": START, "goal": GOAL} | kwargs
    with pytest.raises(InputError, match=re.escape(words)) as caught:
        CartesianLine(**arguments)
    assert caught.value.argument == argument


def test_sampling_refusals() -> None:
    line = CartesianLine(START, GOAL)
    for call, argument in (
        (lambda: line.pose(1.5), "s"),
        (lambda: line.pose(np.nan), "s"),
        (lambda: line.positions([0.2, 1.2]), "s"),
        (lambda: line.poses(1), "n"),
        (lambda: line.poses(2.5), "n"),
        (lambda: line(0.3), "duration"),
        (lambda: line.motion(0.3), "duration"),
    ):
        with pytest.raises(InputError) as caught:
            call()
        assert caught.value.argument == argument
