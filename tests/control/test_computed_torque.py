"""ComputedTorque, MLS (4.49) / notes (2)–(4): the torque by a second route, underactuation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import random_states, robot

from pinarm.control import ComputedTorque, Sinusoid, notes_reference
from pinarm.errors import InputError
from pinarm.sim import simulate


@pytest.mark.parametrize("name", ["planar_2r_point_mass", "planar_2r", "elbow_3r", "scara"])
def test_torque_is_M_u_plus_C_v_plus_g(name: str) -> None:
    r = robot(name)
    Kp = np.diag(np.linspace(50.0, 80.0, r.nv))
    Kv = np.diag(np.linspace(10.0, 15.0, r.nv))
    reference = Sinusoid(np.full(r.nv, 0.3), 1.5, 0.2, 0.1)
    controller = ComputedTorque(r, reference, Kp, Kv)
    for k, (q, v, _) in enumerate(random_states(r, 5, seed=3)):
        t = 0.37 * k
        q_d, v_d, a_d = reference(t)
        u = a_d - Kv @ (v - v_d) - Kp @ (q - q_d)
        expected = r.M(q) @ u + r.C(q, v) @ v + r.g(q)
        assert np.allclose(controller(t, q, v), expected, rtol=1e-12, atol=1e-10)
        assert np.allclose(controller.command(t, q, v), u, rtol=0, atol=1e-12)


def test_notes_law_with_the_notes_sign_convention() -> None:
    """u = θ̈_d + Kv(θ̇_d − θ̇) + Kp(θ_d − θ) (eq. (4), second Kv read as Kp) at §20.3's state."""
    r = robot("planar_2r_point_mass")
    controller = ComputedTorque(r, notes_reference(), 100.0, 20.0)
    theta, theta_dot = np.array([0.5, 0.2]), np.array([0.8, -0.3])
    e = np.array([math.sin(1) - 0.5, 0.5 * math.cos(1) - 0.2])
    e_dot = np.array([math.cos(1) - 0.8, -0.5 * math.sin(1) + 0.3])
    u = np.array([-math.sin(1), -0.5 * math.cos(1)]) + 20 * e_dot + 100 * e
    assert np.allclose(controller.command(1.0, theta, theta_dot), u, rtol=0, atol=1e-12)
    assert np.allclose(controller(1.0, theta, theta_dot), r.rnea(theta, theta_dot, u), atol=1e-12)


def test_force_elements_are_compensated() -> None:
    """two_mass_elastic: τ includes the spring, damper and friction forces (Sᵀ of them)."""
    r = robot("two_mass_elastic")
    controller = ComputedTorque(r, [0.1, 0.1], 20.0, 5.0)
    q, v = np.array([0.05, 0.2]), np.array([0.3, -0.1])
    u = controller.command(0.0, q, v)
    tau = controller(0.0, q, v)
    assert tau.shape == (1,)
    assert np.allclose(tau, r.S.T @ r.rnea(q, v, u), atol=1e-12)


def test_underactuated_robot_gets_nu_efforts_and_simulates() -> None:
    r = robot("pendubot")
    controller = ComputedTorque(r, r.configuration("hanging"), 10.0, 4.0)
    tau = controller(0.0, r.configuration("hanging") + 0.1, np.zeros(2))
    assert tau.shape == (r.nu,)
    trajectory = simulate(r, controller, r.configuration("hanging") + 0.1, np.zeros(2), 0.2, 1e-3)
    assert trajectory.tau.shape[1] == 1


def test_wrong_reference_is_refused() -> None:
    r = robot("planar_2r")
    with pytest.raises(InputError) as info:
        ComputedTorque(r, [0.0, 0.0, 0.0], 1.0, 1.0)
    assert info.value.argument == "reference"
    with pytest.raises(InputError) as info:
        ComputedTorque(r, lambda t: (np.zeros(2), np.zeros(3), np.zeros(2)), 1.0, 1.0)
    assert info.value.argument == "reference"
