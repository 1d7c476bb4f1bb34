"""A Robot shared by threads gives each caller its own kinematics (issue 23, item 8: on main a
shared Robot's tip_position was wrong in 76 of 2414 calls under 8 threads, silently): the
multi-step calls (forward kinematics, then a frame update, then a read) hold the robot's lock."""

from __future__ import annotations

import threading
import time

import numpy as np
import pinocchio as pin
import pytest

import pinarm

THREADS = 8
CALLS = 25


@pytest.fixture
def switching(monkeypatch: pytest.MonkeyPatch) -> None:
    """Pinocchio's forward kinematics followed by a pause that lets the other threads run: the
    interleaving that was rare (76 of 2414 calls) happens at nearly every call."""
    kinematics = pin.forwardKinematics

    def slow(*args: object) -> None:
        kinematics(*args)
        time.sleep(1e-4)

    monkeypatch.setattr(pin, "forwardKinematics", slow)


@pytest.mark.parametrize(
    "method",
    ["tip_position", "frame_position", "frame_placement", "frame_bias_acceleration"],
)
def test_a_shared_robot_answers_every_thread_right(switching: None, method: str) -> None:
    shared = pinarm.load("panda_arm")
    own = pinarm.load("panda_arm")  # the reference answers, computed alone
    rng = np.random.default_rng(0)
    states = [(own.random_configuration(rng), rng.uniform(-1, 1, own.nv)) for _ in range(64)]

    def call(robot: pinarm.Robot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if method == "frame_bias_acceleration":
            return robot.frame_bias_acceleration(q, v)
        return getattr(robot, method)(q)

    expected = [call(own, q, v) for q, v in states]
    wrong: list[int] = []
    start = threading.Barrier(THREADS)

    def worker(seed: int) -> None:
        order = np.random.default_rng(seed).integers(0, len(states), CALLS)
        start.wait()
        for k in order:
            if not np.array_equal(call(shared, *states[k]), expected[k]):
                wrong.append(int(k))

    threads = [threading.Thread(target=worker, args=(s,)) for s in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert wrong == [], f"{len(wrong)} of {THREADS * CALLS} calls got another thread's answer"


def test_the_lock_does_not_travel() -> None:
    """Copies (pickled for process pools, deep-copied for threads) get their own lock."""
    import copy
    import pickle

    robot = pinarm.load("planar_2r")
    for other in (pickle.loads(pickle.dumps(robot)), copy.deepcopy(robot)):
        assert other._kinematics is not robot._kinematics
        assert np.array_equal(other.tip_position([0.3, 0.2]), robot.tip_position([0.3, 0.2]))
