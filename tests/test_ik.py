"""Inverse kinematics: answers checked by raw Pinocchio forward kinematics and the URDF limits."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot

from pinarm import ik
from pinarm.errors import InputError, UnknownNameError

# Generous budgets: the tests check answers, not speed (benchmarks/ik.py times the solver).
BUDGET = 2.0


def reachable(r, n: int, seed: int) -> list[np.ndarray]:
    """n configurations within the limits, angles clipped to ±3 rad (the benchmark's targets;
    a clip leaves the (cos, sin) pairs of unbounded joints as they are)."""
    rng = np.random.default_rng(seed)
    return [np.clip(r.random_configuration(rng), -3.0, 3.0) for _ in range(n)]


def raw_placement(r, q: np.ndarray, frame: str | None = None) -> pin.SE3:
    """The frame's placement by Pinocchio alone, in a Data of its own."""
    data = r.model.createData()
    name = r.tip if frame is None else frame
    pin.framesForwardKinematics(r.model, data, q)
    return data.oMf[r.model.getFrameId(name)]


def check_within_limits(r, q: np.ndarray) -> None:
    limits = r.limits
    declared = limits.position_declared
    assert (q[declared] >= limits.lower[declared]).all()
    assert (q[declared] <= limits.upper[declared]).all()
    assert pin.isNormalized(r.model, q, 1e-12)


def check_reaches(r, result: ik.IKResult, target: pin.SE3, frame: str | None = None) -> None:
    """Success, both errors <= 1e-9 by raw forward kinematics, the reported errors agree."""
    assert result.success
    reached = raw_placement(r, result.q, frame)
    position_error = float(np.linalg.norm(reached.translation - target.translation))
    # ‖R − R_t‖_F = 2√2 sin(θ/2): the angle without a logarithm
    chord = float(np.linalg.norm(reached.rotation - target.rotation))
    angle = 2.0 * math.asin(min(1.0, chord / (2.0 * math.sqrt(2.0))))
    assert position_error <= 1e-9 and angle <= 1e-9
    assert result.position_error == pytest.approx(position_error, abs=1e-12)
    assert result.orientation_error == pytest.approx(angle, abs=1e-12)
    check_within_limits(r, result.q)


@pytest.mark.parametrize(("name", "count"), [("panda_arm", 12), ("ur5", 12), ("kinova", 6)])
def test_reachable_targets_from_random_starts(name: str, count: int) -> None:
    """Panda (7 DoF, redundant), UR5, and the Kinova arm's unbounded revolute joints (nq ≠ nv)."""
    r = robot(name)
    rng = np.random.default_rng(7)
    for q_target in reachable(r, count, seed=1):
        target = raw_placement(r, q_target).copy()
        result = ik.solve(r, target, q0=r.random_configuration(rng), rng=rng, time_budget=BUDGET)
        check_reaches(r, result, target)
        assert result.iterations >= 1 and result.restarts >= 0


def test_homogeneous_matrix_target_and_default_start() -> None:
    r = robot("panda_arm")
    q_target = reachable(r, 1, seed=3)[0]
    target = raw_placement(r, q_target).copy()
    result = ik.solve(r, target.homogeneous, rng=0, time_budget=BUDGET)
    check_reaches(r, result, target)


def test_singular_target() -> None:
    """The UR5 with its elbow straight (rank-deficient Jacobian at the answer)."""
    r = robot("ur5")
    q_target = np.array([-0.358, 2.728, 0.0, -0.449, 0.721, 2.971])
    J = pin.computeFrameJacobian(r.model, r.model.createData(), q_target, r.frame_id())
    assert np.linalg.svd(J, compute_uv=False)[-1] < 1e-12
    target = raw_placement(r, q_target).copy()
    check_reaches(r, ik.solve(r, target, rng=2, time_budget=BUDGET), target)


def test_position_only_and_another_frame() -> None:
    r = robot("panda_arm")
    q_target = reachable(r, 1, seed=4)[0]
    frame = "panda_link6"
    p = raw_placement(r, q_target, frame).translation.copy()
    result = ik.solve(r, p, frame, position_only=True, rng=1, time_budget=BUDGET)
    assert result.success and math.isnan(result.orientation_error)
    reached = raw_placement(r, result.q, frame).translation
    assert np.linalg.norm(reached - p) <= 1e-9
    check_within_limits(r, result.q)
    # an SE3 target with position_only: its rotation is ignored
    pose = pin.SE3(pin.utils.rpyToMatrix(0.3, -0.2, 1.0), p)
    other = ik.solve(r, pose, frame, position_only=True, rng=1, time_budget=BUDGET)
    assert other.success
    assert np.linalg.norm(raw_placement(r, other.q, frame).translation - p) <= 1e-9


def test_start_outside_the_limits_and_target_from_a_limit() -> None:
    """A target made with joint 4 of the Panda on its upper limit, from a start beyond three."""
    r = robot("panda_arm")
    upper = r.limits.upper
    q_target = np.array([0.2, 0.4, -0.3, upper[3], 0.5, 1.5, 0.3])
    target = raw_placement(r, q_target).copy()
    start = np.array([3.5, 0.0, 0.0, 0.5, 0.0, -1.0, 0.0])  # joints 1, 4, 6 beyond their limits
    result = ik.solve(r, target, q0=start, rng=5, time_budget=BUDGET)
    check_reaches(r, result, target)


def test_unreachable_target_returns_the_closest_found() -> None:
    r = robot("ur5")
    far = pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.5]))  # the UR5 reaches about 1 m
    result = ik.solve(r, far, rng=0, time_budget=0.05)
    assert not result.success
    check_within_limits(r, result.q)
    reached = raw_placement(r, result.q)
    distance = float(np.linalg.norm(reached.translation - far.translation))
    assert result.position_error == pytest.approx(distance, abs=1e-12)
    assert 1.5 < distance < 2.5  # the arm stretched towards it
    assert result.restarts >= 1


def test_max_restarts_and_seed_make_it_reproducible() -> None:
    r = robot("panda_arm")
    target = raw_placement(r, reachable(r, 1, seed=9)[0]).copy()
    a = ik.solve(r, target, rng=11, time_budget=BUDGET, max_restarts=50)
    b = ik.solve(r, target, rng=11, time_budget=BUDGET, max_restarts=50)
    assert np.array_equal(a.q, b.q) and (a.iterations, a.restarts) == (b.iterations, b.restarts)
    far = pin.SE3(np.eye(3), np.array([2.0, 2.0, 2.0]))
    capped = ik.solve(r, far, rng=1, time_budget=BUDGET, max_restarts=2)
    assert not capped.success and capped.restarts == 2


def test_position_limits_follow_the_urdf() -> None:
    panda = robot("panda_arm")
    limits = ik.position_limits(panda)
    assert limits.iq.tolist() == limits.iv.tolist() == list(range(7))
    assert np.array_equal(limits.lower, panda.model.lowerPositionLimit)
    kinova = robot("kinova")  # three unbounded revolute joints (two coordinates each)
    limits = ik.position_limits(kinova)
    bounded = [
        kinova.model.idx_vs[j] for j in range(1, kinova.model.njoints) if kinova.model.nqs[j] == 1
    ]
    assert limits.iv.tolist() == bounded and limits.iv.size == 3


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"target": np.zeros(3)}, "target"),  # a position without position_only
        ({"target": np.zeros((3, 3))}, "target"),
        ({"target": "pose"}, "target"),
        ({"target": np.full((4, 4), np.nan)}, "target"),
        ({"target": np.ones((4, 4))}, "target"),  # last row not (0, 0, 0, 1)
        ({"target": np.diag([1.0, 1.0, 1.1, 1.0])}, "target"),  # not a rotation
        ({"target": np.diag([1.0, 1.0, -1.0, 1.0])}, "target"),  # a reflection
        ({"target": np.array([0.1, np.inf, 0.2]), "position_only": True}, "target"),
        ({"target": np.zeros(4), "position_only": True}, "target"),
        ({"q0": np.zeros(5)}, "q0"),
        ({"q0": np.full(6, np.nan)}, "q0"),
        ({"time_budget": 0.0}, "time_budget"),
        ({"time_budget": math.inf}, "time_budget"),
        ({"tolerance": -1e-9}, "tolerance"),
        ({"max_restarts": -1}, "max_restarts"),
        ({"max_restarts": 2.5}, "max_restarts"),
        ({"rng": "seed"}, "rng"),
        ({"rng": True}, "rng"),
    ],
)
def test_bad_input_raises_input_error(kwargs: dict, argument: str) -> None:
    r = robot("ur5")
    args = {"target": np.eye(4), **kwargs}
    with pytest.raises(InputError) as info:
        ik.solve(r, **args)
    assert info.value.argument == argument


def test_other_refusals() -> None:
    with pytest.raises(InputError) as info:
        ik.solve("ur5", np.eye(4))
    assert info.value.argument == "robot"
    with pytest.raises(UnknownNameError):
        ik.solve(robot("ur5"), np.eye(4), frame="no_such_frame")
    kinova = robot("kinova")
    with pytest.raises(InputError) as info:
        ik.solve(kinova, np.eye(4), q0=np.ones(kinova.nq))  # (cos, sin) pairs of norm √2
    assert info.value.argument == "q0"


def test_reach_bounds_the_frame_and_is_exact_for_the_planar_arm() -> None:
    planar = robot("planar_2r_point_mass")  # L1 = 1.0 m, L2 = 0.8 m: the tip reaches 1.8 m
    origin, radius = ik.reach(planar, planar.frame_id())
    assert radius == pytest.approx(1.8, abs=1e-12)
    assert np.allclose(origin, raw_placement(planar, np.zeros(2)).translation - [1.8, 0, 0])
    for name in ("ur5", "panda_arm"):
        r = robot(name)
        origin, radius = ik.reach(r, r.frame_id())
        distances = [
            np.linalg.norm(raw_placement(r, q).translation - origin)
            for q in reachable(r, 300, seed=8)
        ]
        assert max(distances) <= radius < 1.5 * max(distances)


def test_a_target_far_beyond_reach_gets_a_hint() -> None:
    r = robot("ur5")
    origin, radius = ik.reach(r, r.frame_id())
    millimetres = pin.SE3(np.eye(3), np.array([957.0, 12.0, 30.0]))  # 0.957 m, in mm
    result = ik.solve(r, millimetres, rng=0, time_budget=0.01)
    assert not result.success
    assert "was the target in millimetres?" in result.message
    distance = np.linalg.norm(millimetres.translation - origin)
    assert f"{radius:.3g} m" in result.message and f"{distance:.4g} m" in result.message
    metres = ik.solve(r, pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.5])), rng=0, time_budget=0.01)
    assert "never gets farther" in metres.message and "millimetres" not in metres.message
    within = ik.solve(r, pin.SE3(np.eye(3), np.array([0.3, 0.2, 0.3])), rng=0, time_budget=0.01)
    assert within.success and within.message == ""


def test_a_step_across_a_whole_turn_limit_goes_around() -> None:
    """The UR5's joints span ±2π: from joint 1 at 2π − 0.1, a target 0.3 rad further on is
    reached in one start at 0.2 rad (2π + 0.2 less a turn), not stuck on the +2π limit."""
    r = robot("ur5")
    start = np.array([2 * math.pi - 0.1, -1.2, 1.5, -0.8, 1.2, 0.4])
    q_target = start + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])  # beyond the +2π limit
    target = raw_placement(r, q_target).copy()
    result = ik.solve(r, target, q0=start, max_restarts=0)
    check_reaches(r, result, target)
    assert result.q[0] == pytest.approx(0.2, abs=1e-9)
