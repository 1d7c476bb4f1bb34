"""The controllers' batched forms ``batch(t, Q, V)``: row i equals the per-state call at
(t, Q[i], V[i]) (random states, hypothesis), on robots with force elements, underactuation,
non-diagonal gains and nq != nv, and their input errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import robot
from hypothesis import given, settings
from hypothesis import strategies as st
from sim.conftest import CONTINUOUS_URDF

import pinarm
from pinarm.analysis import StateFeedback, linearize, lqr
from pinarm.control import (
    PD,
    BatchController,
    ComputedTorque,
    Controller,
    PDGravityCompensation,
    Sinusoid,
    vectorized,
)
from pinarm.control.base import apply_gain, apply_gain_rows
from pinarm.errors import InputError

GAIN_3 = [[50.0, 5.0, 0.0], [5.0, 40.0, -2.0], [0.0, -2.0, 30.0]]


def laws(r: pinarm.Robot, q_d: np.ndarray) -> list:
    """The batched joint-space laws of ``r`` about ``q_d``, with a moving reference too."""
    moving = Sinusoid(np.full(r.nq, 0.3), 2.0, offset=q_d)
    kp = GAIN_3 if r.nv == 3 else 25.0
    return [
        PD(r, q_d, kp, 4.0),
        PD(r, moving, 9.0, np.arange(1.0, r.nv + 1.0)),
        PDGravityCompensation(r, q_d, kp, 3.0),
        ComputedTorque(r, q_d, 100.0, 20.0),
        ComputedTorque(r, moving, kp, 10.0),
    ]


def states(r: pinarm.Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    Q = np.array([r.random_configuration(rng) for _ in range(n)]).reshape(n, r.nq)
    return Q, rng.uniform(-2.0, 2.0, (n, r.nv))


def assert_rows_equal_calls(law, t: float, Q: np.ndarray, V: np.ndarray) -> None:
    TAU = law.batch(t, Q, V)
    nu = law.robot.nu if hasattr(law, "robot") else law.u0.shape[0]
    assert TAU.shape == (Q.shape[0], nu) and TAU.dtype == np.float64
    for i in range(Q.shape[0]):
        expected = law(t, Q[i], V[i])
        scale = max(1.0, float(np.abs(expected).max()))
        np.testing.assert_allclose(TAU[i], expected, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("name", ["planar_2r", "elbow_3r", "two_mass_elastic", "pendubot", "panda"])
@settings(max_examples=8, deadline=None)
@given(n=st.integers(1, 12), seed=st.integers(0, 2**32 - 1), t=st.floats(0.0, 10.0))
def test_rows_equal_per_state_calls(name: str, n: int, seed: int, t: float) -> None:
    """Force elements (two_mass_elastic: springs, dampers; panda: URDF damping), nu < nv
    (pendubot, two_mass_elastic), a non-diagonal gain (elbow_3r)."""
    r = robot(name)
    Q, V = states(r, n, seed)
    for law in laws(r, Q[0]):
        assert isinstance(law, BatchController) and isinstance(law, Controller)
        assert_rows_equal_calls(law, t, Q, V)


def test_configurations_on_a_manifold(tmp_path: Path) -> None:
    """nq = 2, nv = 1: the errors are pin.difference row by row."""
    path = tmp_path / "wheel_pendulum.urdf"
    path.write_text(CONTINUOUS_URDF)
    r = pinarm.load(path)
    angles = np.array([0.0, 1.0, -2.5, 3.1])
    Q = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    V = np.array([[3.0], [0.0], [-1.0], [0.5]])
    for law in (PD(r, r.neutral(), 5.0, 1.0), PDGravityCompensation(r, r.neutral(), 5.0, 1.0)):
        assert_rows_equal_calls(law, 0.0, Q, V)
    assert_rows_equal_calls(ComputedTorque(r, r.neutral(), 5.0, 1.0), 0.0, Q, V)
    with pytest.raises(InputError, match="row 1") as info:
        PD(r, r.neutral(), 5.0, 1.0).batch(0.0, Q * [[1.0], [2.0], [1.0], [1.0]], V)
    assert info.value.argument == "Q"


def test_gravity_compensation_adds_g_to_pd() -> None:
    """PD + gravity minus PD is g(q) of every row, from an independent call (robot.g)."""
    r = robot("elbow_3r")
    Q, V = states(r, 6, 3)
    pd, pdg = PD(r, Q[0], 10.0, 2.0), PDGravityCompensation(r, Q[0], 10.0, 2.0)
    G = pdg.batch(0.0, Q, V) - pd.batch(0.0, Q, V)
    np.testing.assert_allclose(G, [r.g(q) for q in Q], rtol=0, atol=1e-12)


def test_computed_torque_is_inverse_dynamics_of_the_command() -> None:
    """τ = robot.rnea(q, v, u) with u = a_d − Kv ė − Kp e (force elements included)."""
    r = robot("two_mass_elastic")
    Q, V = states(r, 5, 4)
    law = ComputedTorque(r, Q[1], 16.0, 8.0)
    TAU = law.batch(0.0, Q, V)
    for i in range(5):
        u = -8.0 * V[i] - 16.0 * (Q[i] - Q[1])
        np.testing.assert_allclose(TAU[i], r.S.T @ r.rnea(Q[i], V[i], u), atol=1e-12)


def test_state_feedback_rows_with_wrapping_and_saturation() -> None:
    r = robot("pendubot")
    lin = linearize(r, r.configuration("upright"))
    K = lqr(lin.A, lin.B, 10.0, 1.0).K
    rng = np.random.default_rng(5)
    Q = lin.x0[:2] + rng.uniform(-4.0, 4.0, (20, 2))
    V = rng.uniform(-1.0, 1.0, (20, 2))
    for law in (
        StateFeedback.about(lin, K),
        StateFeedback.about(lin, K, wrap=[True, True]),
        StateFeedback.about(lin, K, wrap=[True, False], saturation=2.0),
    ):
        assert isinstance(law, BatchController)
        assert_rows_equal_calls(law, 0.0, Q, V)
    assert np.abs(law.batch(0.0, Q, V)).max() == 2.0
    for bad in (np.zeros((3, 3)), np.zeros(2), [[np.nan, 0.0]], "Q"):
        with pytest.raises(InputError) as info:
            law.batch(0.0, bad, np.zeros((1, 2)))
        assert info.value.argument == "Q"
    with pytest.raises(InputError, match="as many as Q") as info:
        law.batch(0.0, Q, V[:3])
    assert info.value.argument == "V"


@pytest.mark.parametrize(
    ("Q", "V", "name"),
    [
        (np.zeros(2), np.zeros((1, 2)), "Q"),
        (np.zeros((2, 3)), np.zeros((2, 2)), "Q"),
        ([["a", "b"]], np.zeros((1, 2)), "Q"),
        (np.array([[1.0, np.inf]]), np.zeros((1, 2)), "Q"),
        (np.full((1, 2), 1e200), np.zeros((1, 2)), "Q"),
        (np.zeros((2, 2)), np.zeros((3, 2)), "V"),
        (np.zeros((1, 2)), np.array([[np.nan, 0.0]]), "V"),
    ],
)
def test_batch_input_errors_name_the_argument(Q, V, name: str) -> None:
    r = robot("planar_2r")
    for law in laws(r, np.zeros(2)):
        with pytest.raises(InputError) as info:
            law.batch(0.0, Q, V)
        assert info.value.argument == name


def test_lists_and_integer_arrays_are_converted() -> None:
    r = robot("planar_2r")
    law = ComputedTorque(r, [0.1, 0.2], 4.0, 4.0)
    expected = law.batch(0.0, np.array([[1.0, 2.0]]), np.array([[0.0, 1.0]]))
    np.testing.assert_array_equal(law.batch(0.0, [[1, 2]], np.array([[0, 1]])), expected)


def test_row_gains_equal_the_per_state_gains() -> None:
    rng = np.random.default_rng(6)
    X = rng.standard_normal((7, 3))
    for K in (np.diag([1.0, 2.0, 3.0]), np.array(GAIN_3)):
        rows_of, each = apply_gain_rows(K), apply_gain(K)
        np.testing.assert_allclose(rows_of(X), [each(x) for x in X], rtol=1e-15, atol=1e-15)


def test_vectorized_wraps_a_batched_function() -> None:
    law = vectorized(lambda t, Q, V: -2.0 * Q - V + t)
    assert isinstance(law, BatchController)
    q, v = np.array([1.0, 2.0]), np.array([0.5, -0.5])
    np.testing.assert_array_equal(law(1.0, q, v), [-1.5, -2.5])
    np.testing.assert_array_equal(law.batch(1.0, q[None], v[None]), [[-1.5, -2.5]])
    with pytest.raises(InputError) as info:
        vectorized(3.0)
    assert info.value.argument == "law"
