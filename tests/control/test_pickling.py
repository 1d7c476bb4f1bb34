"""Every controller class of pinarm.control and pinarm.analysis pickles (process pools and Dask
workers take them) and its copy, with its own Pinocchio Data, gives the same torques."""

from __future__ import annotations

import copy
import inspect
import pickle
from collections.abc import Callable

import numpy as np
import pytest
from helpers import hybrid_law, robot, slot, slot_arm, slot_force

import pinarm.analysis
import pinarm.control
from pinarm.analysis import StateFeedback, linearize, lqr
from pinarm.control import (
    PD,
    AugmentedPD,
    ComputedTorque,
    HybridForcePosition,
    HybridQP,
    NaiveStateFeedback,
    PDGravityCompensation,
    RedundancyController,
    Sinusoid,
    TaskAccelerationQP,
    TipTask,
    WorkspaceComputedTorque,
    notes_reference,
)
from pinarm.control.base import vectorized


def _state_feedback() -> StateFeedback:
    r = robot("pendubot")
    lin = linearize(r, r.configuration("upright"))
    return StateFeedback.about(lin, lqr(lin.A, lin.B).K, wrap=[True, True], saturation=20.0)


def _damping(t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
    return -3.0 * V - 10.0 * (Q - 0.2)


FACTORIES: dict[type, Callable[[], object]] = {
    ComputedTorque: lambda: ComputedTorque(robot("planar_2r"), notes_reference(), 100.0, 20.0),
    PD: lambda: PD(robot("planar_2r"), [0.3, -0.2], 50.0, [10.0, 5.0]),
    PDGravityCompensation: lambda: PDGravityCompensation(robot("pendubot"), [1.0, 0.2], 30, 5),
    AugmentedPD: lambda: AugmentedPD(robot("elbow_3r"), Sinusoid([0.2, 0.1, 0.3]), 40.0, 9.0),
    NaiveStateFeedback: lambda: NaiveStateFeedback.from_gains(
        robot("planar_2r_point_mass"), notes_reference(), 100.0, 20.0
    ),
    WorkspaceComputedTorque: lambda: WorkspaceComputedTorque(
        robot("planar_2r"), Sinusoid([0.1, 0.1], 1.0, offset=[1.0, 0.6]), 100.0, 20.0
    ),
    RedundancyController: lambda: RedundancyController(
        robot("planar_2r_unit"), [1.2], Kv=2.0, KP=25.0, KD=10.0, acceleration_bounds=50.0
    ),
    HybridForcePosition: hybrid_law,
    HybridQP: lambda: HybridQP(
        slot_arm(), slot(), Sinusoid([0.3], 1.0), slot_force, 625.0, 50.0, torque_bounds=80.0
    ),
    StateFeedback: _state_feedback,
    vectorized: lambda: vectorized(_damping),
}


def _controller_classes() -> set[type]:
    """The public classes of pinarm.control and pinarm.analysis called as (t, q, v), protocols
    aside."""
    found = set()
    for package in (pinarm.control, pinarm.analysis):
        for name in package.__all__:
            obj = getattr(package, name)
            if (
                inspect.isclass(obj)
                and "__call__" in {n for k in obj.__mro__[:-1] for n in vars(k)}
                and list(inspect.signature(obj.__call__).parameters)[1:] == ["t", "q", "v"]
                and not getattr(obj, "_is_protocol", False)
            ):
                found.add(obj)
    return found


def test_every_controller_class_has_a_case() -> None:
    assert _controller_classes() == set(FACTORIES)


def _states(n: int, nq: int, seed: int) -> list[tuple[float, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [(0.37 * k, rng.uniform(-1, 1, nq) + 0.3, rng.uniform(-1, 1, nq)) for k in range(n)]


@pytest.mark.parametrize("cls", list(FACTORIES), ids=lambda c: c.__name__)
def test_pickled_controller_gives_the_same_torques(cls: type) -> None:
    original = FACTORIES[cls]()
    copied = pickle.loads(pickle.dumps(original))
    deep = copy.deepcopy(original)
    assert type(copied) is cls and type(deep) is cls
    robot_of = getattr(original, "robot", None)
    if robot_of is not None:  # its own Robot, hence its own Data
        assert copied.robot is not robot_of and copied.robot.data is not robot_of.data
    nq = 2 if robot_of is None else robot_of.nq
    states = _states(5, nq, seed=len(cls.__name__))
    for t, q, v in states:
        if cls in (HybridForcePosition, HybridQP):
            q = slot().at(0.1 * t).q  # on the slot
        expected = original(t, q, v)
        np.testing.assert_array_equal(copied(t, q, v), expected)
        np.testing.assert_array_equal(deep(t, q, v), expected)
    if hasattr(original, "batch"):  # the batched form of simulate_batch
        Q = np.array([q for _, q, _ in states])
        V = np.array([v for _, _, v in states])
        np.testing.assert_array_equal(copied.batch(0.5, Q, V), original.batch(0.5, Q, V))


def test_tasks_and_problems_pickle() -> None:
    r = robot("planar_2r_unit")
    task = TipTask(r, (0, 1))
    problem = TaskAccelerationQP(r, TipTask(r, (0,)), acceleration_bounds=10.0)
    q, v = np.array([0.4, 1.1]), np.array([0.2, -0.3])
    task2 = pickle.loads(pickle.dumps(task))
    for a, b in zip(task2.kinematics(q, v), task.kinematics(q, v), strict=True):
        np.testing.assert_array_equal(a, b)
    problem2 = pickle.loads(pickle.dumps(problem))
    np.testing.assert_array_equal(problem2.solve(q, v, [0.5]).qdd, problem.solve(q, v, [0.5]).qdd)


def test_unpicklable_argument_is_reported() -> None:
    ctrl = ComputedTorque(robot("planar_2r"), lambda t: (np.zeros(2),) * 3, 10.0, 5.0)
    with pytest.raises((pickle.PicklingError, AttributeError, TypeError)):
        pickle.dumps(ctrl)
