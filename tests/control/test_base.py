"""Gains, the Controller protocol and the shared controller plumbing."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot

from pinarm.control import PD, ComputedTorque, Controller, gain_matrix
from pinarm.control.base import apply_gain, force_element_function
from pinarm.errors import InputError


def test_gain_forms() -> None:
    assert np.array_equal(gain_matrix(3, 2, "Kp"), 3.0 * np.eye(2))
    assert np.array_equal(gain_matrix([1.0, 2.0], 2, "Kp"), np.diag([1.0, 2.0]))
    K = np.array([[2.0, 0.5], [0.5, 1.0]])
    out = gain_matrix(K, 2, "Kp")
    assert np.array_equal(out, K) and out.dtype == np.float64
    assert not out.flags.writeable
    assert np.array_equal(gain_matrix(np.float64(4.0), 2, "Kv"), 4.0 * np.eye(2))


@pytest.mark.parametrize(
    "value",
    [0.0, -1.0, [1.0, 0.0], [[1.0, 2.0], [2.0, 1.0]], [[1.0, 0.5], [0.0, 1.0]], float("nan")],
)
def test_non_positive_definite_gains_are_refused(value: object) -> None:
    with pytest.raises(InputError) as info:
        gain_matrix(value, 2, "Kv")
    assert info.value.argument == "Kv"


@pytest.mark.parametrize("value", [[1.0, 2.0, 3.0], np.eye(3), "100", None, True, [[1.0]]])
def test_wrong_gain_shapes_are_refused(value: object) -> None:
    with pytest.raises(InputError) as info:
        gain_matrix(value, 2, "Kp")
    assert info.value.argument == "Kp"


def test_indefinite_gain_allowed_when_not_required() -> None:
    K = gain_matrix([[0.0, 1.0], [-1.0, 0.0]], 2, "K", positive_definite=False)
    assert K[0, 1] == 1.0


def test_controllers_name_their_gains() -> None:
    r = robot("planar_2r")
    with pytest.raises(InputError) as info:
        ComputedTorque(r, [0.0, 0.0], Kp=-1.0, Kv=1.0)
    assert info.value.argument == "Kp"
    with pytest.raises(InputError) as info:
        PD(r, [0.0, 0.0], Kp=1.0, Kv=[1.0, 0.0])
    assert info.value.argument == "Kv"
    with pytest.raises(InputError) as info:
        PD("planar_2r", [0.0, 0.0], 1.0, 1.0)  # type: ignore[arg-type]
    assert info.value.argument == "robot"


def test_apply_gain_matches_the_matrix_product() -> None:
    x = np.array([0.3, -1.2, 2.0])
    for K in (np.diag([1.0, 2.0, 3.0]), np.array([[2.0, 0.1, 0], [0.1, 3, 0], [0, 0, 1.0]])):
        assert np.allclose(apply_gain(K)(x), K @ x, rtol=0, atol=1e-15)


@pytest.mark.parametrize("name", ["two_mass_elastic", "planar_2r", "panda"])
def test_force_element_function_matches_the_robot(name: str) -> None:
    r = robot(name)
    f = force_element_function(r)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, v = r.random_configuration(rng), rng.normal(size=r.nv)
        expected = r.force_element_force(q, v)
        got = np.zeros(r.nv) if f is None else f(q, v)
        assert np.allclose(got, expected, rtol=0, atol=1e-14)


def test_controllers_satisfy_the_protocol_and_check_states() -> None:
    r = robot("planar_2r")
    controller = PD(r, [0.5, 0.5], 10.0, 2.0)
    assert isinstance(controller, Controller)
    assert np.allclose(controller(0.0, [0, 0], [0, 0]), controller(0.0, np.zeros(2), np.zeros(2)))
    with pytest.raises(InputError) as info:
        controller(0.0, [0.0, 0.0, 0.0], [0.0, 0.0])
    assert info.value.argument == "q"
    with pytest.raises(InputError) as info:
        controller(0.0, [0.0, 0.0], [float("inf"), 0.0])
    assert info.value.argument == "v"


@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e101])
def test_controllers_refuse_non_finite_states(bad: float) -> None:
    """A NaN, inf or out-of-range state is an InputError, never a NaN torque."""
    from pinarm.control import AugmentedPD, NaiveStateFeedback, PDGravityCompensation

    r = robot("planar_2r_point_mass")
    laws = [
        ComputedTorque(r, [0.0, 0.0], 100.0, 20.0),
        PD(r, [0.0, 0.0], 100.0, 20.0),
        PDGravityCompensation(r, [0.0, 0.0], 100.0, 20.0),
        AugmentedPD(r, [0.0, 0.0], 100.0, 20.0),
        NaiveStateFeedback(r, [0.0, 0.0], np.hstack([100 * np.eye(2), 20 * np.eye(2)])),
    ]
    for law in laws:
        with pytest.raises(InputError, match=r"^q: "):
            law(0.0, np.array([bad, 0.0]), np.zeros(2))
        with pytest.raises(InputError, match=r"^v: "):
            law(0.0, np.zeros(2), np.array([0.0, bad]))
