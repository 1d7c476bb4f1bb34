"""pinarm.ik.solve(posture=...) and pinarm.ik.solve_all: a preferred configuration in the null
space, several distinct answers; checked by raw forward kinematics and the projector I − J⁺J."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot
from test_ik import check_reaches, raw_placement, reachable

from pinarm import ik
from pinarm.errors import InputError

BUDGET = 2.0


def null_space_residual(r, q: np.ndarray, q_ref: np.ndarray) -> float:
    """‖N (q_ref − q)‖ with N = I − J⁺J of the tip's 6 × 7 Jacobian, by numpy's pinv."""
    J = pin.computeFrameJacobian(r.model, r.model.createData(), q, r.frame_id())
    N = np.eye(r.nv) - np.linalg.pinv(J) @ J
    return float(np.linalg.norm(N @ (q_ref - q)))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_posture_answer_is_nearer_the_preferred_configuration(seed: int) -> None:
    r = robot("panda_arm")
    q_target, q_ref = reachable(r, 2, seed=seed)
    target = raw_placement(r, q_target).copy()
    start = np.array(r.info.configurations["ready"])
    plain = ik.solve(r, target, q0=start, rng=seed, time_budget=BUDGET)
    near = ik.solve(r, target, q0=start, posture=q_ref, rng=seed, time_budget=BUDGET)
    check_reaches(r, plain, target)
    check_reaches(r, near, target)
    assert np.linalg.norm(near.q - q_ref) < np.linalg.norm(plain.q - q_ref)
    limits = r.limits
    margin = np.minimum(near.q - limits.lower, limits.upper - near.q)
    if margin.min() > 1e-6:  # no joint on a limit: a stationary point of ‖q − q_ref‖ there
        assert null_space_residual(r, near.q, q_ref) < 1e-6


def test_posture_is_the_default_start_and_a_weight_below_one_also_converges() -> None:
    r = robot("panda_arm")
    q_target, q_ref = reachable(r, 2, seed=4)
    target = raw_placement(r, q_target).copy()
    for weight in (1.0, 0.3):
        result = ik.solve(
            r, target, posture=q_ref, posture_weight=weight, rng=0, time_budget=BUDGET
        )
        check_reaches(r, result, target)
    # the posture that reaches the target already is the answer
    exact = ik.solve(r, target, posture=q_target, rng=0)
    assert np.abs(exact.q - q_target).max() < 1e-9 and exact.iterations <= 1  # a zero step


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"posture": np.zeros(3)}, "posture"),
        ({"posture": np.full(7, np.nan)}, "posture"),
        ({"posture": np.zeros(7), "posture_weight": 0.0}, "posture_weight"),
        ({"posture": np.zeros(7), "posture_weight": 1.5}, "posture_weight"),
    ],
)
def test_bad_posture(kwargs: dict, argument: str) -> None:
    with pytest.raises(InputError) as info:
        ik.solve(robot("panda_arm"), np.eye(4), **kwargs)
    assert info.value.argument == argument


@pytest.mark.parametrize(("name", "count"), [("ur5", 4), ("panda_arm", 3)])
def test_solve_all_gives_distinct_valid_answers(name: str, count: int) -> None:
    r = robot(name)
    target = raw_placement(r, reachable(r, 1, seed=5)[0]).copy()
    answers = ik.solve_all(r, target, n_solutions=count, rng=0, time_budget=BUDGET)
    assert len(answers) == count
    for answer in answers:
        check_reaches(r, answer, target)
        assert answer.restarts == 0
    for i, a in enumerate(answers):
        for b in answers[:i]:
            assert np.abs(a.q - b.q).max() >= ik.solutions.SEPARATION


def test_solve_all_seeds_first_and_duplicates_merged() -> None:
    r = robot("ur5")
    q_target = reachable(r, 1, seed=6)[0]
    target = raw_placement(r, q_target).copy()
    seeds = [q_target, q_target + 1e-3, q_target]  # the same answer three times
    answers = ik.solve_all(r, target, seeds=seeds, n_solutions=2, rng=1, time_budget=BUDGET)
    assert np.abs(answers[0].q - q_target).max() < 1e-6  # the first seed's
    assert len(answers) == 2 and np.abs(answers[1].q - q_target).max() >= 0.1
    far = ik.solve_all(r, pin.SE3(np.eye(3), np.array([5.0, 0, 0])), time_budget=0.02)
    assert far == ()


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"seeds": np.zeros((2, 3))}, "seeds"),
        ({"seeds": "seed"}, "seeds"),
        ({"seeds": np.zeros((0, 6))}, "seeds"),
        ({"seeds": [np.full(6, np.inf)]}, "seeds[0]"),
        ({"n_solutions": 0}, "n_solutions"),
        ({"n_solutions": 2.0}, "n_solutions"),
        ({"separation": 0.0}, "separation"),
        ({"time_budget": -1.0}, "time_budget"),
        ({"rng": "x"}, "rng"),
    ],
)
def test_solve_all_bad_input(kwargs: dict, argument: str) -> None:
    with pytest.raises(InputError) as info:
        ik.solve_all(robot("ur5"), np.eye(4), **kwargs)
    assert info.value.argument == argument
