"""pinarm.ik.track: IK along sampled poses, checked by raw Pinocchio forward kinematics."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot
from test_ik import check_within_limits, raw_placement

from pinarm import ik
from pinarm.errors import InputError

READY = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])


def line(start: pin.SE3, goal: pin.SE3, n: int) -> list[pin.SE3]:
    """n poses start · exp6(t log6(start⁻¹ goal)), t = 0 … 1 (with one orientation: a line)."""
    twist = pin.log6(start.actInv(goal))
    return [start * pin.exp6(t * twist) for t in np.linspace(0.0, 1.0, n)]


def test_straight_line_of_200_samples_on_panda_arm() -> None:
    r = robot("panda_arm")
    start = raw_placement(r, READY).copy()
    goal = pin.SE3(start.rotation, start.translation + np.array([0.25, -0.2, -0.15]))
    poses = line(start, goal, 200)
    # the samples are on the segment, evenly spaced: a straight line
    points = np.array([p.translation for p in poses])
    along = (points - start.translation) @ (goal.translation - start.translation)
    spacing = np.diff(along / np.linalg.norm(goal.translation - start.translation))
    assert np.allclose(spacing, spacing[0], atol=1e-12)
    result = ik.track(r, poses, READY)
    assert result.success and result.message == "" and result.reached.all()
    assert result.q.shape == (200, 7)
    for q, target, position, orientation in zip(
        result.q, poses, result.position_error, result.orientation_error, strict=True
    ):
        reached = raw_placement(r, q)
        assert np.linalg.norm(reached.translation - target.translation) <= 1e-9
        assert np.linalg.norm(pin.log3(reached.rotation.T @ target.rotation)) <= 1e-9
        assert position <= 1e-9 and orientation <= 1e-9
        check_within_limits(r, q)
    steps = np.abs(np.diff(result.q, axis=0)).max(axis=1)
    assert np.allclose(result.joint_step[1:], steps, atol=1e-15) and result.joint_step[0] == 0
    # this 0.354 m line in 199 intervals of 1.78 mm: the largest joint step is 5.3e-3 rad
    assert result.max_joint_step == pytest.approx(steps.max())
    assert 4e-3 < result.max_joint_step < 7e-3


def test_positions_only_along_a_screw_path() -> None:
    """A path with its orientation changing too (exp6: a screw), tracked by positions."""
    r = robot("panda_arm")
    start = raw_placement(r, READY).copy()
    goal = pin.SE3(pin.utils.rpyToMatrix(0.3, 0.0, 0.4) @ start.rotation, start.translation)
    goal.translation += np.array([0.0, 0.2, 0.1])
    poses = line(start, goal, 50)
    positions = np.array([p.translation for p in poses])
    result = ik.track(r, positions, READY, position_only=True)
    assert result.success and np.isnan(result.orientation_error).all()
    for q, p in zip(result.q, positions, strict=True):
        assert np.linalg.norm(raw_placement(r, q).translation - p) <= 1e-9


def test_a_jump_is_a_failure_at_that_sample() -> None:
    """Two poses 0.4 m apart: the second answer is reached, but its joint step is a jump."""
    r = robot("panda_arm")
    start = raw_placement(r, READY).copy()
    far = pin.SE3(start.rotation, start.translation + np.array([0.0, 0.4, 0.0]))
    result = ik.track(r, [start, far, far], READY, max_step=0.1)
    assert not result.success
    assert result.reached.tolist() == [True, False, True]
    assert result.joint_step[1] > 0.1
    assert result.message.startswith("sample 1: a joint step of")
    assert "max_step = 0.1" in result.message
    assert result.position_error[1] <= 1e-9  # reached, but not continuously


def test_an_unreachable_sample_fails_and_the_track_goes_on() -> None:
    r = robot("panda_arm")
    start = raw_placement(r, READY).copy()
    out = pin.SE3(start.rotation, np.array([2.0, 0.0, 0.5]))  # beyond the Panda's reach
    result = ik.track(r, [start, out, start], READY)
    assert result.reached.tolist() == [True, False, False]  # the way back from afar jumps
    assert result.message.startswith("sample 1: the pose was not reached")
    assert result.position_error[0] <= 1e-9 and result.position_error[1] > 1.0
    for q in result.q:
        check_within_limits(r, q)


@pytest.mark.parametrize(
    ("poses", "received"),
    [
        ([np.eye(4), np.diag([1.0, 1.0, 2.0, 1.0])], "poses[1]: |RᵀR − I| = 3"),
        ([np.eye(4), np.full((4, 4), np.nan)], "poses[1]: NaN or inf"),
        ([np.eye(4), np.zeros((3, 3))], "poses[1]: array of shape (3, 3)"),
        ([np.ones((4, 4))], "poses[0]: [1.0, 1.0, 1.0, 1.0]"),
        ([], "an empty sequence"),
        (np.eye(4)[None][:0], "an empty sequence"),
        (pin.SE3.Identity(), "SE3"),
        (3.0, "3.0"),
    ],
)
def test_poses_that_are_not_rigid_transforms(poses, received: str) -> None:
    r = robot("panda_arm")
    with pytest.raises(InputError) as info:
        ik.track(r, poses, READY)
    assert info.value.argument == "poses"
    assert str(info.value.received).startswith(received)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"q0": np.zeros(3)}, "q0"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"max_step": -1.0}, "max_step"),
        ({"max_step": math.nan}, "max_step"),
        ({"time_budget": 0.0}, "time_budget"),
    ],
)
def test_other_bad_input(kwargs: dict, argument: str) -> None:
    r = robot("panda_arm")
    args = {"q0": READY, **kwargs}
    with pytest.raises(InputError) as info:
        ik.track(r, [np.eye(4)], **args)
    assert info.value.argument == argument
    with pytest.raises(InputError) as info:
        ik.track("panda_arm", [np.eye(4)], READY)
    assert info.value.argument == "robot"
