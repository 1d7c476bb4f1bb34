"""pinarm.ik.solve(..., avoid_collisions=True): answers free of contact, starts that slide along
an obstacle; checked by the collision model, raw forward kinematics and the damper rows."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from test_ik import check_reaches

import pinarm
from pinarm import ik
from pinarm.errors import InputError, PinarmError
from pinarm.geometry import Box
from pinarm.geometry.constraints import damper
from pinarm.ik.avoidance import bounded_step

DOWN = np.diag([1.0, -1.0, -1.0])  # the hand pointing down
BUDGET = 5.0


@pytest.fixture
def panda() -> pinarm.Robot:
    """A Panda of its own (obstacles are added to it)."""
    return pinarm.load("panda_arm")


def ready(r: pinarm.Robot) -> np.ndarray:
    return np.array(r.info.configurations["ready"])


def iterates(monkeypatch: pytest.MonkeyPatch, r: pinarm.Robot) -> list[np.ndarray]:
    """Records every configuration the solver measures (its forward kinematics in r.data)."""
    seen: list[np.ndarray] = []
    original = pin.computeJointJacobians

    def spy(model, data, q):
        if data is r.data:
            seen.append(np.array(q))
        return original(model, data, q)

    monkeypatch.setattr(pin, "computeJointJacobians", spy)
    return seen


def test_a_target_behind_a_box_is_reached_without_contact(panda: pinarm.Robot) -> None:
    """A thin box above the elbow of the answer found from READY: that answer is in collision;
    with avoid_collisions the answer reaches the pose to 1e-9 with the arm clear of the box."""
    panda.add_obstacle("box", Box(0.08, 0.4, 0.04), pin.SE3(np.eye(3), np.array([0.15, 0, 0.53])))
    target = pin.SE3(DOWN, np.array([0.6, 0.0, 0.25]))
    assert not panda.in_collision(ready(panda))
    plain = ik.solve(panda, target, q0=ready(panda), max_restarts=0)
    assert plain.success and panda.in_collision(plain.q)
    assert panda.collisions(plain.q) == (("panda_link3", "box"),)  # the elbow
    result = ik.solve(
        panda, target, q0=ready(panda), rng=2, time_budget=BUDGET, avoid_collisions=True
    )
    check_reaches(panda, result, target)
    assert not panda.in_collision(result.q)
    assert panda.min_distance(result.q) > 0.0


def test_a_start_near_a_box_slides_along_it(
    panda: pinarm.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The hand 8 cm above a box, the target beside it and lower: the plain iteration's first
    step goes through the box; with avoid_collisions every iterate keeps the safety distance."""
    panda.add_obstacle("box", Box(0.14, 0.3, 0.2), pin.SE3(np.eye(3), np.array([0.4, 0.0, 0.3])))
    target = pin.SE3(DOWN, np.array([0.55, 0.0, 0.3]))
    start = ready(panda)
    assert 0.05 < panda.min_distance(start) < 0.1
    seen = iterates(monkeypatch, panda)
    plain = ik.solve(panda, target, q0=start, max_restarts=0)
    assert plain.success
    assert min(panda.min_distance(q) for q in seen) < 0.0  # through the box
    seen.clear()
    result = ik.solve(panda, target, q0=start, max_restarts=0, avoid_collisions=True)
    check_reaches(panda, result, target)
    assert len(seen) >= 3
    distances = [panda.min_distance(q) for q in seen]
    assert min(distances) >= ik.avoidance.SAFETY_DISTANCE  # measured 0.023 m


def test_the_step_holds_the_damper_rows_and_the_limits(panda: pinarm.Robot) -> None:
    panda.add_obstacle("box", Box(0.14, 0.3, 0.2), pin.SE3(np.eye(3), np.array([0.4, 0.0, 0.3])))
    q = ready(panda)
    rows = damper(panda.collision_model, q, 0.2, 0.01, 0.5)
    assert rows.pairs  # the hand and the box, within 20 cm
    rng = np.random.default_rng(0)
    A = rng.normal(size=(7, 7))
    H = A.T @ A + 1e-3 * np.eye(7)
    rhs = H @ np.full(7, 3.0)  # the unconstrained step, 3 rad per joint, breaks both
    limits = ik.position_limits(panda)
    lower, upper = limits.lower - q, limits.upper - q
    step = bounded_step(H, rhs, limits.iv, lower, upper, rows)
    assert (rows.G @ step <= rows.h + 1e-8).all()
    assert (step >= lower - 1e-8).all() and (step <= upper + 1e-8).all()


def test_refusals(panda: pinarm.Robot) -> None:
    target = np.eye(4)
    with pytest.raises(PinarmError, match="no collision geometry"):
        ik.solve(pinarm.load("planar_2r"), target, avoid_collisions=True)
    for kwargs, argument in [
        ({"avoid_collisions": "yes"}, "avoid_collisions"),
        ({"safety_distance": -0.01}, "safety_distance"),
        ({"influence_distance": 0.0}, "influence_distance"),
        ({"influence_distance": 0.01, "safety_distance": 0.02}, "influence_distance"),
    ]:
        with pytest.raises(InputError) as info:
            ik.solve(panda, target, **kwargs)
        assert info.value.argument == argument
