"""Equilibria: fully actuated, the Pendubot's families, the two-mass system's offset."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.analysis import (
    NotAnEquilibriumError,
    forced_equilibria,
    forced_equilibrium,
    is_equilibrium,
    unactuated_residual,
    unforced_equilibria,
)


def _wrap(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2 * np.pi) - np.pi


def test_fully_actuated_tau_is_gravity() -> None:
    r = robot("elbow_3r")
    q = np.array([0.3, -0.7, 1.1])
    tau = forced_equilibrium(r, q)
    assert np.allclose(tau, r.g(q))
    assert is_equilibrium(r, q, tau)


def test_pendubot_families_by_hand() -> None:
    """q̄2 = −q̄1 ± π/2 and τ̄ = g0 (m1 dc1 + m2 l1) cos q̄1, from the closed form g(q)."""
    r = robot("pendubot")
    p = r.parameters
    a4 = p["g0"] * (p["m1"] * p["dc1"] + p["m2"] * p["l1"])
    q1 = np.linspace(-3.0, 3.0, 13)
    eq = forced_equilibria(r, q1)
    assert len(eq) == 2 * q1.size
    for q, tau in zip(eq.q, eq.tau, strict=True):
        d = _wrap(np.array([q[0] + q[1] - np.pi / 2, q[0] + q[1] + np.pi / 2]))
        assert np.abs(d).min() < 1e-10
        assert tau[0] == pytest.approx(a4 * np.cos(q[0]), abs=1e-10)
        assert is_equilibrium(r, q, tau)
    # both families are found for every q̄1
    for value in q1:
        points = eq.q[eq.parameter[:, 0] == value]
        signs = sorted(np.round(np.sin(points[:, 0] + points[:, 1])).tolist())
        assert signs == [-1.0, 1.0]


def test_two_mass_family() -> None:
    r = robot("two_mass_elastic")
    p = r.parameters
    eq = forced_equilibria(r, [-0.4, 0.0, 0.7])
    assert len(eq) == 3
    assert np.allclose(eq.q[:, 1] - eq.q[:, 0], p["M"] * p["g0"] / p["K"], atol=1e-12)
    assert np.allclose(eq.tau[:, 0], -p["M"] * p["g0"], atol=1e-12)


def test_underactuated_off_family_is_refused() -> None:
    r = robot("pendubot")
    q = np.array([0.3, 0.2])
    assert abs(unactuated_residual(r, q)[0]) > 1.0
    with pytest.raises(NotAnEquilibriumError) as info:
        forced_equilibrium(r, q)
    assert isinstance(info.value, pinarm.PinarmError) and info.value.argument == "q"


def test_unforced_equilibria_of_the_2r_arm() -> None:
    r = robot("planar_2r_point_mass")
    eq = unforced_equilibria(r)
    found = {tuple(np.round(_wrap(q), 6)) for q in eq.q}
    half = round(np.pi / 2, 6)
    pi = round(np.pi, 6)
    expected = {(-half, 0.0), (half, 0.0), (-half, pi), (half, pi)}
    normalized = {(a, abs(b) if abs(abs(b) - pi) < 1e-6 else b) for a, b in found}
    assert normalized == expected
    assert (eq.residual < 1e-9).all()


@pytest.mark.parametrize("free", [[[0.1, 0.2]], [np.nan], "x"])
def test_bad_free_values(free: object) -> None:
    with pytest.raises(pinarm.InputError) as info:
        forced_equilibria(robot("pendubot"), free)
    assert info.value.argument == "free_values"


def test_two_unactuated_coordinates() -> None:
    """elbow_3r with only joint 1 actuated: joints 2 and 3 (about −x) must hang or stand."""
    import dataclasses

    base = robot("elbow_3r")
    info = dataclasses.replace(base.info, actuated=("joint1",))
    r = pinarm.Robot(base.model.copy(), info, base.force_elements)
    eq = forced_equilibria(r, [0.4], n_grid=36)
    assert len(eq) >= 4  # links 2 and 3 each up or down
    for q, tau in zip(eq.q, eq.tau, strict=True):
        assert np.abs(unactuated_residual(r, q)).max() < 1e-9
        assert is_equilibrium(r, q, tau)
        assert tau == pytest.approx(r.g(q)[:1], abs=1e-9)
