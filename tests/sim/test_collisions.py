"""Contacts in simulation: collisions="warn" | "stop" | "ignore" | None, Trajectory.collisions()
and the batch's, against the closed-form gaps of the sphere arm."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sphere_arm import centres, rigid
from sphere_arm import load as load_arm

import pinarm
from pinarm.geometry import Sphere
from pinarm.sim import Trajectory, simulate, simulate_batch
from pinarm.sim.collisions import Contact

BALL = np.array([0.0, 0.9, 0.0])  # 0.9 m along +y: link 2 sweeps into it as joint 1 turns


def _push(t, q, v):
    """A constant torque on joint 1 (the arm turns about z towards the ball), joints 2 and 3
    held straight by a PD law."""
    return np.array([1.0, -5.0 * q[1] - 0.5 * v[1], -5.0 * q[2] - 0.5 * v[2]])


def _gap(q: np.ndarray) -> float:
    """Closed-form smallest signed distance of the arm's spheres to the ball (r 0.1 + 0.05)."""
    return min(np.linalg.norm(c - BALL) - 0.15 for c in centres(q).values())


@pytest.fixture
def arm(tmp_path):
    robot = load_arm(tmp_path)
    robot.add_obstacle("ball", Sphere(0.1), rigid(*BALL))
    return robot


def _first_contact(trajectory: Trajectory) -> int:
    gaps = np.array([_gap(q) for q in trajectory.q])
    return int(np.argmax(gaps < 0))


def test_default_warns_with_obstacles_and_names_the_first_contact(arm):
    q0 = np.zeros(3)
    with pytest.warns(pinarm.CollisionWarning, match="link2–ball") as record:
        trajectory = simulate(arm, _push, q0, np.zeros(3), 2.0, 0.01)
    found = trajectory.collisions()
    assert record[0].message.contacts == found
    k = _first_contact(trajectory)
    assert k > 0
    first = found[0]
    assert isinstance(first, Contact) and first.links == ("link2", "ball")
    assert first.sample == k and first.time == pytest.approx(trajectory.t[k])
    # the deepest penetration over the samples in contact, in closed form
    in_contact = [q for q in trajectory.q if _gap(q) < 0]
    deepest = max(0.15 - np.linalg.norm(centres(q)["link2"] - BALL) for q in in_contact)
    assert first.depth == pytest.approx(deepest, abs=1e-6)


def test_stop_ends_at_the_first_contact(arm):
    with pytest.raises(pinarm.SimulationError, match=r"collisions='stop'.*link2–ball") as info:
        simulate(arm, _push, np.zeros(3), np.zeros(3), 2.0, 0.01, collisions="stop")
    error = info.value
    assert error.kind == "collision"
    partial = error.trajectory
    assert _gap(partial.q[-1]) < 0 and all(_gap(q) > 0 for q in partial.q[:-1])
    assert error.t == partial.t[-1]
    np.testing.assert_array_equal(error.q, partial.q[-1])


def test_stop_with_limits_stop_too(arm):
    with pytest.raises(pinarm.SimulationError) as info:
        simulate(arm, _push, np.zeros(3), np.zeros(3), 2.0, 0.01, collisions="stop", limits="stop")
    assert info.value.kind == "collision"


def test_ignore_and_no_obstacles_cost_nothing(arm, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate(arm, _push, np.zeros(3), np.zeros(3), 2.0, 0.01, collisions="ignore")
        bare = pinarm.load("planar_2r")
        simulate(bare, None, [0.1, 0.2], [0.0, 0.0], 0.1, 0.01)
        panda = pinarm.load("panda_arm")
        simulate(
            panda, None, panda.configuration("ready"), np.zeros(7), 0.01, 0.001, limits="ignore"
        )
    # neither built a collision model
    assert bare._collision_model is None and panda._collision_model is None


def test_warn_on_self_collision_when_asked(tmp_path):
    robot = load_arm(tmp_path)

    # elbow folded to q2 = 2.3 rad, joint 3 at 0.3 m from link 1's sphere: link 3 (0.3 m out)
    # sweeps over it as joint 3 turns (link1-link3 is a checked pair)
    def fold(t, q, v):
        return np.array([-5.0 * q[0] - 0.5 * v[0], -5.0 * (q[1] - 2.3) - 0.5 * v[1], 0.05])

    with pytest.warns(pinarm.CollisionWarning, match="link1–link3"):
        simulate(
            robot, fold, [0.0, 2.3, 0.0], np.zeros(3), 2.0, 0.01, collisions="warn", limits="ignore"
        )


def test_collision_policies_are_checked(arm):
    with pytest.raises(pinarm.UnknownNameError, match="did you mean 'stop'"):
        simulate(arm, None, np.zeros(3), np.zeros(3), 0.1, 0.01, collisions="stpo")
    with pytest.raises(pinarm.InputError, match="collisions"):
        simulate(arm, None, np.zeros(3), np.zeros(3), 0.1, 0.01, collisions=True)
    bare = pinarm.load("planar_2r")
    with pytest.raises(pinarm.InputError, match="no <collision> elements"):
        simulate(bare, None, [0.0, 0.0], [0.0, 0.0], 0.1, 0.01, collisions="warn")
    lone = Trajectory(np.zeros(1), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)),
                      np.zeros((1, 3)))  # fmt: skip
    with pytest.raises(pinarm.InputError, match="robot"):
        lone.collisions()


def test_batch_alike(arm):
    Q0 = np.array([[0.0, 0.0, 0.0], [-2.0, 0.0, 0.0]])  # the second turns away from the ball
    with pytest.warns(pinarm.CollisionWarning, match="link2–ball in 1 of 2 copies"):
        batch = simulate_batch(arm, _push, Q0, np.zeros((2, 3)), 2.0, 0.01)
    found = batch.collisions()
    single = simulate(arm, _push, Q0[0], np.zeros(3), 2.0, 0.01, collisions="ignore")
    assert found[1] == ()
    assert found[0][0].links == ("link2", "ball")
    assert found[0][0].sample == single.collisions()[0].sample
    with pytest.raises(pinarm.SimulationError, match="copy 0: collisions='stop'") as info:
        simulate_batch(arm, _push, Q0, np.zeros((2, 3)), 2.0, 0.01, collisions="stop")
    assert info.value.kind == "collision"
    kept = simulate_batch(
        arm, _push, Q0, np.zeros((2, 3)), 2.0, 0.01, collisions="stop", failure="continue"
    )
    assert kept.failed.tolist() == [True, False]
    assert "collisions='stop'" in kept.failures[0]
    k = found[0][0].sample
    assert np.isfinite(kept.q[k, 0]).all() and np.isnan(kept.q[k + 1, 0]).all()
