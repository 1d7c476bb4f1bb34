"""The task-acceleration QP against eq. (4), its KKT conditions under bounds, warm starts,
the exam's state, singular and infeasible cases, and the controller in simulation."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import pinarm
from pinarm.control.redundancy import (
    RedundancyController,
    TaskAccelerationQP,
    TipTask,
    closed_form_acceleration,
    pd_task_command,
)
from pinarm.control.references import Sinusoid
from pinarm.errors import InputError, QPError, SingularityError
from pinarm.qp import QPData, kkt_residuals
from pinarm.sim import simulate

EXAM_Q = np.array([math.pi / 4, -math.pi / 2])
EXAM_V = np.array([1.0, -1.0])


@functools.cache
def unit_arm() -> pinarm.Robot:
    return pinarm.load("planar_2r_unit")


@functools.cache
def panda() -> pinarm.Robot:
    return pinarm.load("panda")


def states(robot: pinarm.Robot, n: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [(robot.random_configuration(rng), rng.uniform(-1.5, 1.5, robot.nv)) for _ in range(n)]


def test_tip_task_kinematics_match_the_robot() -> None:
    robot = panda()
    task = TipTask(robot, (0, 1, 2))
    for q, v in states(robot, 5, 0):
        kin = task.kinematics(q, v)
        assert np.allclose(kin.r, robot.tip_position(q), atol=1e-12)
        assert np.allclose(kin.J, robot.tip_jacobian(q), atol=1e-12)
        assert np.allclose(kin.Jdot_v, robot.tip_bias_acceleration(q, v), atol=1e-12)
    one = TipTask(robot, (2,)).kinematics(q, v)
    assert one.J.shape == (1, robot.nv) and one.r.shape == (1,)


@pytest.mark.parametrize("weighted", [False, True])
def test_qp_equals_the_closed_form_at_random_states_2r(weighted: bool) -> None:
    robot = unit_arm()
    rng = np.random.default_rng(7)
    weight = np.diag([1.0, 3.0]) if weighted else None
    problem = TaskAccelerationQP(robot, weight=weight)
    for q, v in states(robot, 60, 1):
        rdd = rng.uniform(-3, 3, 1)
        qdd0 = rng.uniform(-3, 3, 2)
        kin = problem.task.kinematics(q, v)
        if abs(kin.J).max() < 0.05:  # near the singularity eq. (4) is ill-conditioned
            continue
        qp = problem.solve(q, v, rdd, qdd0)
        cf = problem.closed_form(q, v, rdd, qdd0)
        assert qp.task_met and qp.method == "qp"
        assert np.max(np.abs(qp.qdd - cf.qdd)) < 1e-9
        assert np.max(np.abs(qp.achieved - rdd)) < 1e-9


def test_qp_equals_the_closed_form_at_random_states_panda_3d() -> None:
    robot = panda()
    rng = np.random.default_rng(8)
    problem = TaskAccelerationQP(robot, TipTask(robot, (0, 1, 2)), weight=rng.uniform(0.5, 2, 9))
    for q, v in states(robot, 15, 2):
        rdd = rng.uniform(-2, 2, 3)
        qdd0 = -2.0 * v
        qp = problem.solve(q, v, rdd, qdd0)
        cf = problem.closed_form(q, v, rdd, qdd0)
        assert np.max(np.abs(qp.qdd - cf.qdd)) < 1e-9
        # eq. (4) itself: J# = W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹ written out with numpy's pseudo-inverse route
        kin = problem.task.kinematics(q, v)
        Wi = np.linalg.inv(problem.W)
        Jw = Wi @ kin.J.T @ np.linalg.inv(kin.J @ Wi @ kin.J.T)
        by_hand = qdd0 + Jw @ (rdd - kin.Jdot_v - kin.J @ qdd0)
        assert np.max(np.abs(cf.qdd - by_hand)) < 1e-9


def test_exam_state_by_both_routes_and_by_hand() -> None:
    robot = unit_arm()
    problem = TaskAccelerationQP(robot)
    qdd0 = -2.0 * EXAM_V
    qp = problem.solve(EXAM_Q, EXAM_V, [1.0], qdd0)
    cf = problem.closed_form(EXAM_Q, EXAM_V, [1.0], qdd0)
    # J_r = (0, 1/√2), h = −1/√2: q̈1 = −2 (no task component), q̈2 = √2 (1 + 1/√2) = 1 + √2
    expected = np.array([-2.0, 1.0 + math.sqrt(2.0)])
    assert np.max(np.abs(qp.qdd - expected)) < 1e-9
    assert np.max(np.abs(cf.qdd - expected)) < 1e-12
    full = TipTask(robot, (0, 1)).kinematics(EXAM_Q, EXAM_V)
    pdd = full.J @ qp.qdd + full.Jdot_v
    assert np.max(np.abs(pdd - [1.0, 1.0 - 2.0 * math.sqrt(2.0)])) < 1e-9


def _bounded_data(problem: TaskAccelerationQP, q, v, rdd, qdd0) -> QPData:
    """The bounded QP's data rebuilt independently with robot.M and robot.nle."""
    robot = problem.robot
    kin = TipTask(robot, problem.task.axes).kinematics(q, v)
    rows, lower, upper = [], [], []
    if problem.acceleration_bounds is not None:
        rows.append(np.eye(robot.nv))
        lower.append(problem.acceleration_bounds[0])
        upper.append(problem.acceleration_bounds[1])
    if problem.torque_bounds is not None:
        n = robot.nle(q, v)
        rows.append(robot.M(q))
        lower.append(problem.torque_bounds[0] - n)
        upper.append(problem.torque_bounds[1] - n)
    return QPData(
        H=np.eye(robot.nv),
        g_vec=-qdd0,
        A=kin.J,
        b=rdd - kin.Jdot_v,
        C=np.vstack(rows),
        l=np.concatenate(lower),
        u=np.concatenate(upper),
    )


def test_bounded_qp_meets_kkt_and_bounds_panda() -> None:
    robot = panda()
    rng = np.random.default_rng(9)
    effort = np.array(robot.model.effortLimit)  # 87 N m (joints 1-4), 12 (5-7), 100 N (fingers)
    problem = TaskAccelerationQP(
        robot, TipTask(robot, (0, 1, 2)), acceleration_bounds=3.0, torque_bounds=effort
    )
    unbounded = TaskAccelerationQP(robot, TipTask(robot, (0, 1, 2)))
    active = 0
    for q, v in states(robot, 25, 3):
        rdd = rng.uniform(-2, 2, 3)
        qdd0 = rng.uniform(-8, 8, robot.nv)
        result = problem.solve(q, v, rdd, qdd0)
        free = unbounded.solve(q, v, rdd, qdd0).qdd
        assert np.all(np.abs(result.qdd) <= 3.0 + 1e-8)
        assert np.all(np.abs(robot.rnea(q, v, result.qdd)) <= effort + 1e-7)
        assert np.allclose(result.torque, robot.rnea(q, v, result.qdd), atol=1e-9)
        if result.task_met:
            data = _bounded_data(problem, q, v, rdd, qdd0)
            res = kkt_residuals(data, result.qp)
            assert res.primal < 1e-8 and res.stationarity < 1e-7 and res.complementarity < 1e-7
        active += int(np.max(np.abs(free)) > 3.0)
    assert active >= 10  # most unbounded answers violated the bounds


def test_infeasible_task_keeps_the_best_achievable_acceleration() -> None:
    robot = unit_arm()
    qdd0 = -2.0 * EXAM_V
    problem = TaskAccelerationQP(robot, acceleration_bounds=([-10.0, -2.2], [10.0, 2.2]))
    result = problem.solve(EXAM_Q, EXAM_V, [1.0], qdd0)
    assert not result.task_met and result.method == "qp+slack"
    assert result.qdd[1] == pytest.approx(2.2, abs=1e-8)  # J_r = (0, 1/√2): q̈2 at its bound
    assert result.qdd[0] == pytest.approx(-2.0, abs=1e-6)  # q̈1 free: the preference
    best = (2.2 - 1.0) / math.sqrt(2.0)  # J_r q̈ + h with q̈2 = 2.2
    assert result.achieved[0] == pytest.approx(best, abs=1e-8)
    assert result.slack[0] == pytest.approx(1.0 - best, abs=1e-8)
    with pytest.raises(QPError) as info:
        TaskAccelerationQP(
            robot, acceleration_bounds=([-10.0, -2.2], [10.0, 2.2]), on_infeasible="raise"
        ).solve(EXAM_Q, EXAM_V, [1.0], qdd0)
    assert info.value.status == "primal_infeasible"


def test_contradictory_bounds_raise_with_the_solver_status() -> None:
    robot = unit_arm()
    problem = TaskAccelerationQP(robot, acceleration_bounds=0.01, torque_bounds=(5.0, 6.0))
    with pytest.raises(QPError) as info:
        problem.solve(EXAM_Q, EXAM_V, [1.0], None)
    assert info.value.status in ("primal_infeasible", "max_iter_reached")
    assert info.value.result is not None and not info.value.result.found
    assert isinstance(info.value, pinarm.PinarmError)


def test_singular_jacobian() -> None:
    """Arm stretched along x: J_r = (0, 0)."""
    robot = unit_arm()
    q, v = np.zeros(2), np.array([0.5, -0.2])
    problem = TaskAccelerationQP(robot)
    assert np.max(np.abs(problem.task.kinematics(q, v).J)) < 1e-15
    with pytest.raises(SingularityError) as info:
        problem.closed_form(q, v, [1.0], np.zeros(2))
    assert info.value.quantity == "J_r(q)"
    qdd0 = np.array([0.3, -0.4])
    damped = problem.solve(q, v, [1.0], qdd0)
    assert not damped.task_met
    assert np.max(np.abs(damped.qdd - qdd0)) < 1e-6  # damped least squares: q̈ = q̈0 at J = 0
    with pytest.raises(QPError) as qp_info:
        TaskAccelerationQP(robot, on_infeasible="raise").solve(q, v, [1.0], qdd0)
    assert qp_info.value.status == "primal_infeasible"
    with pytest.raises(SingularityError):
        closed_form_acceleration(np.zeros((2, 3)), np.ones(2), np.zeros(3))


def test_warm_started_resolves_equal_cold_solves() -> None:
    """Along a sequence of states with bounds switching on and off, and an infeasible state."""
    robot = unit_arm()
    bounds = {"acceleration_bounds": 2.5, "torque_bounds": 2.0}
    warm = TaskAccelerationQP(robot, **bounds)
    rng = np.random.default_rng(11)
    sequence = states(robot, 30, 4)
    sequence.insert(10, (np.zeros(2), np.array([0.1, 0.1])))  # singular: slack QP
    methods = set()
    for q, v in sequence:
        rdd = rng.uniform(-2, 2, 1)
        qdd0 = -2.0 * v
        w = warm.solve(q, v, rdd, qdd0)
        c = TaskAccelerationQP(robot, warm_start=False, **bounds).solve(q, v, rdd, qdd0)
        assert w.method == c.method
        assert np.max(np.abs(w.qdd - c.qdd)) < (1e-9 if w.task_met else 1e-7)
        methods.add(w.method)
    assert methods == {"qp", "qp+slack"}


def test_pd_task_command_is_eq_6() -> None:
    robot = unit_arm()
    kin = TipTask(robot).kinematics(EXAM_Q, EXAM_V)
    KP, KD = np.array([[4.0]]), np.array([[3.0]])
    r_d, rdot_d, rddot_d = np.array([1.0]), np.array([0.2]), np.array([0.5])
    command = pd_task_command(kin, EXAM_V, r_d, rdot_d, rddot_d, KP, KD)
    r = math.cos(EXAM_Q[0]) + math.cos(EXAM_Q[0] + EXAM_Q[1])
    rdot = float(kin.J[0] @ EXAM_V)
    assert command[0] == pytest.approx(0.5 + 3.0 * (0.2 - rdot) + 4.0 * (1.0 - r), abs=1e-12)
    assert pd_task_command(kin, EXAM_V, r_d, rdot_d, rddot_d)[0] == 0.5


def test_controller_torque_and_tracking() -> None:
    robot = unit_arm()
    reference = Sinusoid([0.2], 2.0, offset=1.2)
    qp = RedundancyController(robot, reference, Kv=2.0, KP=25.0, KD=10.0)
    cf = RedundancyController(robot, reference, Kv=2.0, KP=25.0, KD=10.0, method="closed_form")
    tau = qp(0.3, EXAM_Q, EXAM_V)
    assert np.allclose(tau, robot.rnea(EXAM_Q, EXAM_V, qp.last.qdd), atol=1e-12)
    assert np.allclose(tau, cf(0.3, EXAM_Q, EXAM_V), atol=1e-9)
    traj = simulate(robot, qp, EXAM_Q, EXAM_V, 3.0, 2e-3)
    error = traj.tip[:, 0] - (1.2 + 0.2 * np.sin(2.0 * traj.t))
    assert abs(error[0]) > 0.2
    assert np.max(np.abs(error[traj.t > 2.5])) < 1e-4
    bounded = RedundancyController(robot, reference, Kv=2.0, KP=25.0, KD=10.0, torque_bounds=3.0)
    traj = simulate(robot, bounded, EXAM_Q, EXAM_V, 1.0, 2e-3)
    assert np.max(np.abs(traj.tau)) <= 3.0 + 1e-7


def test_bad_inputs() -> None:
    robot = unit_arm()
    problem = TaskAccelerationQP(robot)
    with pytest.raises(InputError) as info:
        problem.solve(EXAM_Q, EXAM_V, [1.0, 2.0])
    assert info.value.argument == "task_acceleration"
    with pytest.raises(InputError):
        problem.solve(EXAM_Q[:1], EXAM_V, [1.0])
    with pytest.raises(InputError):
        problem.solve(EXAM_Q, [np.nan, 0.0], [1.0])
    with pytest.raises(InputError):
        problem.solve(EXAM_Q, EXAM_V, [1.0], qdd0=np.zeros(3))
    with pytest.raises(InputError):
        TaskAccelerationQP(robot, acceleration_bounds=([1.0, 1.0], [0.0, 0.0]))
    with pytest.raises(InputError):
        TaskAccelerationQP(robot, weight=[[1.0, 2.0], [2.0, 1.0]])  # not positive definite
    with pytest.raises(InputError):
        TaskAccelerationQP(robot, on_infeasible="ignore")
    with pytest.raises(InputError):
        TaskAccelerationQP("planar_2r_unit")
    with pytest.raises(InputError):
        TipTask(robot, (0, 0))
    pendubot = pinarm.load("pendubot")
    with pytest.raises(InputError):
        TaskAccelerationQP(pendubot, torque_bounds=1.0)
    with pytest.raises(InputError):
        RedundancyController(pendubot, [1.0])
    with pytest.raises(InputError):
        RedundancyController(robot, [1.0], method="closed_form", acceleration_bounds=1.0)
    with pytest.raises(InputError):
        RedundancyController(robot, [1.0, 2.0])
