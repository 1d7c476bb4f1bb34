"""Energy functions, V̇ along simulations, MLS Example 4.5, LaSalle."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from helpers import robot

import pinarm
from pinarm.analysis import (
    energy_function,
    lasalle_check,
    lyapunov_trace,
    power,
    skewed_lyapunov,
    viscous_damping,
)
from pinarm.sim import simulate


def test_skewed_lyapunov_scalar_oscillator() -> None:
    """MLS Example 4.5 with M = 2, B = 0.5, K = 8: ε range, V̇ = −xᵀQx, exponential bound."""
    M, B, K = 2.0, 0.5, 8.0
    s = skewed_lyapunov(M, B, K)
    assert s.epsilon_max == pytest.approx(min(np.sqrt(K / M), 4 * K * B / (4 * K * M + B**2)))
    assert s.epsilon == pytest.approx(0.5 * s.epsilon_max)
    assert np.allclose(
        s.Q, [[s.epsilon * K, 0.5 * s.epsilon * B], [0.5 * s.epsilon * B, B - s.epsilon * M]]
    )
    rng = np.random.default_rng(0)
    for x in rng.normal(size=(5, 2)):
        # V̇ = ∇V · f = 2 xᵀ P A x
        assert 2 * x @ s.P @ s.A @ x == pytest.approx(s.derivative(x), rel=1e-12)
        assert s.value(x) > 0 and s.derivative(x) < 0
    x0 = np.array([1.0, 0.0])
    for t in (1.0, 5.0, 20.0):
        x = scipy.linalg.expm(s.A * t) @ x0
        assert s.value(x) <= s.value(x0) * np.exp(-s.rate * t) * (1 + 1e-12)


def test_skewed_lyapunov_matrices_and_range() -> None:
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    B = np.diag([0.4, 0.2])
    K = np.diag([5.0, 3.0])
    s = skewed_lyapunov(M, B, K)
    for eps in (0.999 * s.epsilon_max, 0.01 * s.epsilon_max):
        t = skewed_lyapunov(M, B, K, eps)
        assert np.linalg.eigvalsh(t.P).min() > 0 and np.linalg.eigvalsh(t.Q).min() > 0
    with pytest.raises(pinarm.InputError) as info:
        skewed_lyapunov(M, B, K, 1.01 * s.epsilon_max)
    assert info.value.argument == "epsilon"
    # at 1.01 ε_max some matrix is indefinite
    eps = 1.01 * s.epsilon_max
    P = 0.5 * np.block([[K, eps * M], [eps * M, M]])
    Q = np.block([[eps * K, 0.5 * eps * B], [0.5 * eps * B, B - eps * M]])
    assert min(np.linalg.eigvalsh(P).min(), np.linalg.eigvalsh(Q).min()) < 0
    with pytest.raises(pinarm.InputError) as info:
        skewed_lyapunov(-1.0, 1.0, 1.0)
    assert info.value.argument == "M"


def test_passive_energy_is_conserved() -> None:
    r = robot("planar_2r_point_mass")
    q_star = r.configuration("hanging")
    traj = simulate(r, None, q_star + np.array([0.3, -0.2]), np.zeros(2), 5.0, 1e-3)
    trace = lyapunov_trace(r, traj, energy_function(r, q_star))
    assert trace.V[0] > 0
    assert trace.relative_drift < 1e-9
    assert np.abs(trace.Vdot).max() == 0.0
    assert np.abs(trace.Vdot_numeric).max() < 1e-6
    assert power(r, q_star, [1.0, 0.0], [0.0, 0.0]) == 0.0


def test_lasalle_on_the_damped_arm() -> None:
    r = viscous_damping(robot("planar_2r_point_mass"), 4.0)
    q_star = r.configuration("hanging")
    traj = simulate(r, None, q_star + np.array([0.3, -0.2]), np.zeros(2), 40.0, 2e-3)
    trace = lyapunov_trace(r, traj, energy_function(r, q_star))
    assert trace.vdot_max <= 0.0
    assert np.all(np.diff(trace.V) <= 1e-12)
    result = lasalle_check(r, [traj], expected=np.concatenate([q_star, [0, 0]]), state_tol=1e-3)
    assert result.holds
    # the undamped arm keeps moving: it does not come to rest
    undamped = robot("planar_2r_point_mass")
    moving = simulate(undamped, None, q_star + np.array([0.3, -0.2]), np.zeros(2), 5.0, 2e-3)
    assert not lasalle_check(undamped, [moving]).converged


def test_lasalle_refuses_nothing() -> None:
    with pytest.raises(pinarm.InputError) as info:
        lasalle_check(robot("planar_2r_point_mass"), [])
    assert info.value.argument == "trajectories"
    with pytest.raises(pinarm.InputError) as info:
        lyapunov_trace(robot("planar_2r_point_mass"), object())
    assert info.value.argument == "trajectory"
