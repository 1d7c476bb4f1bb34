"""A controller cannot change the simulated state, and its efforts are real numbers (issue 23,
item 8: on main ``q.setflags(write=True)`` let a controller write the simulator's state, and
complex or text efforts were coerced: the imaginary part dropped, '1.5' read as 1.5)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot

from pinarm.errors import InputError
from pinarm.sim import simulate, simulate_batch


def _writer(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Makes its arguments writable and moves the arm far away, then asks for no effort."""
    for x in (q, v):
        try:
            x.setflags(write=True)
        except ValueError:
            continue
        x[:] = 100.0
    return np.zeros(2)


def _base_writer(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The same through the arrays' bases, where they have one."""
    for x in (q, v):
        base = x.base if x.base is not None else x
        try:
            base.setflags(write=True)
            base[...] = 100.0
        except (ValueError, TypeError, AttributeError):
            continue
    return np.zeros(2)


@pytest.mark.parametrize("integrator", ["rk4", "semi_implicit_euler"])
@pytest.mark.parametrize("controller", [_writer, _base_writer], ids=["flags", "base"])
def test_a_controller_cannot_write_the_state(integrator: str, controller) -> None:
    arm = robot("planar_2r")
    passive = simulate(arm, None, np.zeros(2), np.zeros(2), 0.05, 0.01, integrator=integrator)
    written = simulate(arm, controller, np.zeros(2), np.zeros(2), 0.05, 0.01, integrator=integrator)
    np.testing.assert_array_equal(written.q, passive.q)
    np.testing.assert_array_equal(written.v, passive.v)


def test_a_disturbance_cannot_write_the_state() -> None:
    arm = robot("planar_2r")
    passive = simulate(arm, None, np.zeros(2), np.zeros(2), 0.05, 0.01)
    written = simulate(
        arm, None, np.zeros(2), np.zeros(2), 0.05, 0.01, disturbance=_writer, torque_limits=50.0
    )
    np.testing.assert_array_equal(written.q, passive.q)


@pytest.mark.parametrize(
    "effort",
    [
        np.array([1.0 + 2.0j, 0.0]),
        np.array([1.0, 0.0], dtype=complex),
        ["1.5", "0"],
        np.array(["1.5", "0"]),
        np.array([True, False]),
        [1.0, 2.0j],
    ],
    ids=["complex", "complex-real", "text-list", "text-array", "bool", "mixed"],
)
def test_efforts_that_are_not_real_numbers_are_refused(effort) -> None:
    def controller(t: float, q: np.ndarray, v: np.ndarray):
        return effort

    with pytest.raises(InputError) as caught:
        simulate(robot("planar_2r"), controller, np.zeros(2), np.zeros(2), 0.02, 0.01)
    assert caught.value.argument == "controller"
    assert "real efforts tau of shape (2,)" in str(caught.value)
    assert "dtype" in str(caught.value) and "at t = 0 s" in str(caught.value)


@pytest.mark.parametrize(
    "effort", [[1, 0], np.array([1, 0], dtype=np.int32), np.array([1.0, 0.0], dtype=np.float32)]
)
def test_real_efforts_of_other_types_are_accepted(effort) -> None:
    def controller(t: float, q: np.ndarray, v: np.ndarray):
        return effort

    trajectory = simulate(robot("planar_2r"), controller, np.zeros(2), np.zeros(2), 0.02, 0.01)
    np.testing.assert_array_equal(trajectory.tau[0], [1.0, 0.0])


class _BatchWriter:
    """A batched controller that makes its arguments writable and moves every copy."""

    def batch(self, t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        for x in (Q, V, Q.base, V.base):
            try:
                x.setflags(write=True)
                x[...] = 100.0
            except (ValueError, TypeError, AttributeError):
                continue
        return np.zeros((Q.shape[0], 2))

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.zeros(2)


@pytest.mark.parametrize("controller", [_BatchWriter(), _writer], ids=["batched", "looped"])
def test_simulate_batch_controllers_cannot_write_the_state(controller) -> None:
    arm = robot("planar_2r")
    Q0, V0 = np.zeros((3, 2)), np.zeros((3, 2))
    passive = simulate_batch(arm, None, Q0, V0, 0.05, 0.01)
    written = simulate_batch(arm, controller, Q0, V0, 0.05, 0.01)
    np.testing.assert_array_equal(written.q, passive.q)


def test_simulate_batch_refuses_complex_efforts() -> None:
    class Complex:
        def batch(self, t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
            return np.zeros((Q.shape[0], 2), dtype=complex)

    with pytest.raises(InputError, match="real efforts of shape"):
        simulate_batch(
            robot("planar_2r"), Complex(), np.zeros((3, 2)), np.zeros((3, 2)), 0.02, 0.01
        )


def test_a_constrained_simulation_controller_cannot_write_the_state() -> None:
    from helpers import slot, slot_arm

    from pinarm.sim.constrained import simulate_constrained

    q0, v0 = slot().state(0.1, 0.8)
    passive = simulate_constrained(slot_arm(), None, slot(), q0, v0, 0.05, 1e-2)
    written = simulate_constrained(slot_arm(), _writer, slot(), q0, v0, 0.05, 1e-2)
    np.testing.assert_array_equal(written.trajectory.q, passive.trajectory.q)
