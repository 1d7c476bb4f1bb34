"""PD (MLS (4.51)) and PD with gravity compensation: Prop. 4.9 from random states and gains."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import fsolve

from pinarm.control import PD, PDGravityCompensation
from pinarm.sim import simulate

SET_POINT = np.array([0.8, -0.6])


def spd(eigenvalues: tuple[float, float], angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag(eigenvalues) @ R.T


@settings(max_examples=6, deadline=None)
@given(
    q0=st.tuples(*[st.floats(-3.0, 3.0)] * 2),
    v0=st.tuples(*[st.floats(-2.0, 2.0)] * 2),
    kp=st.tuples(st.floats(30.0, 150.0), st.floats(30.0, 150.0)),
    kv=st.tuples(st.floats(8.0, 25.0), st.floats(8.0, 25.0)),
    angles=st.tuples(st.floats(0.0, np.pi), st.floats(0.0, np.pi)),
)
def test_pd_set_point_is_reached(q0, v0, kp, kv, angles) -> None:
    """Prop. 4.9 (LaSalle): θ → θ_d from any state for any symmetric Kp, Kv > 0 (no gravity);
    along the way V = ½ vᵀ M v + ½ eᵀ Kp e never increases (V̇ = −vᵀ Kv v)."""
    r = robot("planar_2r")
    Kp, Kv = spd(kp, angles[0]), spd(kv, angles[1])
    trajectory = simulate(r, PD(r, SET_POINT, Kp, Kv), q0, v0, 25.0, 4e-3)
    e = trajectory.q - SET_POINT
    assert np.abs(e[-1]).max() < 1e-3
    assert np.abs(trajectory.v[-1]).max() < 1e-3
    V = np.array(
        [
            0.5 * v @ r.M(q) @ v + 0.5 * ek @ Kp @ ek
            for q, v, ek in zip(trajectory.q[::10], trajectory.v[::10], e[::10], strict=True)
        ]
    )
    assert (np.diff(V) <= 1e-9 * max(1.0, V[0])).all()


def test_plain_pd_under_gravity_settles_off_the_set_point() -> None:
    heavy = robot("planar_2r").with_gravity([0.0, -9.81, 0.0])
    trajectory = simulate(heavy, PD(heavy, SET_POINT, 100.0, 25.0), [0, 0], [0, 0], 15.0, 2e-3)
    offset = fsolve(lambda e: 100.0 * e + heavy.g(SET_POINT + e), np.zeros(2), xtol=1e-13)
    assert np.abs(offset).max() > 0.05
    assert np.allclose(trajectory.q[-1] - SET_POINT, offset, atol=1e-6)


def test_gravity_compensation_reaches_the_set_point() -> None:
    heavy = robot("planar_2r").with_gravity([0.0, -9.81, 0.0])
    controller = PDGravityCompensation(heavy, SET_POINT, 100.0, 25.0)
    q = np.array([0.1, 0.2])
    assert np.allclose(controller(0.0, q, np.zeros(2)), heavy.g(q) - 100.0 * (q - SET_POINT))
    trajectory = simulate(heavy, controller, [0.0, 0.0], [0.0, 0.0], 15.0, 2e-3)
    assert np.abs(trajectory.q[-1] - SET_POINT).max() < 1e-6


@pytest.mark.parametrize("cls", [PD, PDGravityCompensation])
def test_underactuated_pd_returns_the_actuated_efforts(cls) -> None:
    r = robot("pendubot")
    controller = cls(r, r.configuration("upright"), 50.0, 5.0)
    q, v = r.configuration("upright") + 0.1, np.array([0.2, -0.3])
    full = -5.0 * v - 50.0 * (q - r.configuration("upright"))
    if cls is PDGravityCompensation:
        full = full + r.g(q)
    assert np.allclose(controller(0.0, q, v), r.S.T @ full)
    assert controller(0.0, q, v).shape == (1,)
