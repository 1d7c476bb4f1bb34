"""Hybrid force/position control (MLS eq. (4.63)): the torque by hand, the QP version, and the
perfect-model convergence in a constrained simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import SLOT_KP as KP
from helpers import SLOT_KV as KV
from helpers import hybrid_law as law
from helpers import slot
from helpers import slot_arm as arm
from helpers import slot_force as force

import pinarm
from pinarm.constraints import printed_gradient
from pinarm.control.hybrid import HybridForcePosition, HybridQP
from pinarm.control.references import Sinusoid
from pinarm.errors import InputError, QPError
from pinarm.sim.constrained import ConstrainedDynamics, simulate_constrained


def mls_matrices(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M and C exactly as MLS §6.3 prints them (α + β c2, β = m2 l1 l2; valid for r2 = l2/2)."""
    p = arm().parameters
    iz1 = p["m1"] * (p["l1"] ** 2 + p["w"] ** 2) / 12
    iz2 = p["m2"] * (p["l2"] ** 2 + p["w"] ** 2) / 12
    alpha = iz1 + iz2 + p["m1"] * p["r1"] ** 2 + p["m2"] * (p["l1"] ** 2 + p["r2"] ** 2)
    beta = p["m2"] * p["l1"] * p["l2"]
    delta = iz2 + p["m2"] * p["r2"] ** 2
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    M = np.array([[alpha + beta * c2, delta + 0.5 * beta * c2], [delta + 0.5 * beta * c2, delta]])
    C = 0.5 * beta * s2 * np.array([[-v[1], -(v[0] + v[1])], [v[0], 0.0]])
    return M, C


def slot_states(n: int, seed: int) -> list[tuple[float, float, float]]:
    rng = np.random.default_rng(seed)
    return [(rng.uniform(0, 6), rng.uniform(-0.4, 0.4), rng.uniform(-1, 1)) for _ in range(n)]


def test_torque_equals_the_printed_law_by_hand() -> None:
    controller = law()
    for t, s, sdot in slot_states(20, 0):
        q, v = slot().state(s, sdot)
        tau = controller(t, q, v)
        point = slot().at(s)
        M, C = mls_matrices(q, v)
        e = s - 0.3 * math.sin(t)
        edot = sdot - 0.3 * math.cos(t)
        a = -0.3 * math.sin(t) - KV * edot - KP * e
        Jdot = point.d2f * sdot
        expected = (
            M @ point.J * a
            + (C @ point.J + M @ Jdot) * sdot
            + force(t) * printed_gradient(slot(), q)
        )
        assert np.max(np.abs(tau - expected)) < 1e-10
        assert controller.last.error == pytest.approx(e, abs=1e-12)
        assert controller.last.force == force(t)


def test_normal_torque_moves_nothing_and_is_the_constraint_force() -> None:
    """τ = λ ∇h at rest (no gravity): no acceleration, and the slot feels λ."""
    dynamics = ConstrainedDynamics(arm(), slot())
    for s in (-0.2, 0.0, 0.25):
        q = slot().f(s)
        tau = 7.5 * slot().gradient(q)[0]
        a, lam, _ = dynamics(q, np.zeros(2), tau)
        assert np.max(np.abs(a)) < 1e-9
        assert lam[0] == pytest.approx(7.5, abs=1e-9)


def test_qp_without_active_limits_is_eq_4_63() -> None:
    controller = law()
    qp = HybridQP(arm(), slot(), Sinusoid([0.3], 1.0), force, KP, KV, torque_bounds=1e6)
    for t, s, sdot in slot_states(20, 1):
        q, v = slot().state(s, sdot)
        assert np.max(np.abs(qp(t, q, v) - controller(t, q, v))) < 1e-9
        assert qp.last.qp.found


def test_qp_meets_the_torque_limits() -> None:
    limit = 4.0
    qp = HybridQP(
        arm(), slot(), Sinusoid([0.3], 1.0), force, KP, KV, torque_bounds=limit, min_force=1.0
    )
    controller = law()
    limited = 0
    for t, s, sdot in slot_states(30, 2):
        q, v = slot().state(s, sdot)
        tau = qp(t, q, v)
        assert np.max(np.abs(tau)) <= limit + 1e-8
        assert qp.last.force >= 1.0 - 1e-9
        limited += int(np.max(np.abs(controller(t, q, v))) > limit)
    assert limited >= 10


def test_infeasible_limits_raise_with_status() -> None:
    qp = HybridQP(
        arm(), slot(), Sinusoid([0.3], 1.0), force, KP, KV, torque_bounds=0.1, min_force=50.0
    )
    q, v = slot().state(0.0, 0.3)
    with pytest.raises(QPError) as info:
        qp(0.0, q, v)
    assert info.value.status in ("primal_infeasible", "max_iter_reached")


def test_perfect_model_converges_in_position_and_force() -> None:
    q0, v0 = slot().state(0.02, 0.3)
    run = simulate_constrained(arm(), law(), slot(), q0, v0, 1.0, 2e-3)
    t = run.t
    s = np.array([slot().coordinate(q) for q in run.trajectory.q])
    settled = t >= 0.5
    position = np.abs(s - 0.3 * np.sin(t))[settled]
    force_error = np.abs(run.force[:, 0] - (10 + 2 * np.sin(2 * t)))[settled]
    assert position.max() < 1e-5
    assert force_error.max() < 1e-3
    assert abs(s[0] - 0.02) < 1e-12


def test_bad_arguments() -> None:
    with pytest.raises(InputError):
        HybridForcePosition(arm(), "slot", [0.0], 10.0, KP, KV)
    with pytest.raises(InputError):
        HybridForcePosition(arm(), slot(), [0.0], 10.0, -1.0, KV)
    with pytest.raises(InputError):
        HybridForcePosition(arm(), slot(), [0.0, 1.0], 10.0, KP, KV)
    with pytest.raises(InputError):
        HybridForcePosition(arm(), slot(), [0.0], "ten", KP, KV)
    with pytest.raises(InputError):
        HybridQP(arm(), slot(), [0.0], 10.0, KP, KV, torque_bounds=None)
    with pytest.raises(InputError):
        HybridForcePosition(pinarm.load("pendubot"), slot(), [0.0], 10.0, KP, KV)
    controller = HybridForcePosition(arm(), slot(), [0.0], 10.0, KP, KV)
    with pytest.raises(InputError):
        controller(0.0, np.zeros(3), np.zeros(2))
