"""Constrained simulation: λ against the KKT system and Pinocchio, Gauss's principle, drift,
the reduced model of MLS eq. (4.62), energy, error paths."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers import hybrid_law as law
from helpers import slot
from helpers import slot_arm as arm

import pinarm
from pinarm.constraints import Slot
from pinarm.errors import InputError, SimulationError, SingularityError, UnknownNameError
from pinarm.sim.constrained import ConstrainedDynamics, simulate_constrained, simulate_reduced


@pytest.mark.parametrize("name", ["planar_2r", "planar_2r_point_mass"])
def test_lambda_equals_the_kkt_system_and_pinocchio(name: str) -> None:
    robot = pinarm.load(name)  # the point-mass arm has gravity: n includes g
    constraint = Slot(robot, (1.0, 0.2), 1.0)
    dynamics = ConstrainedDynamics(robot, constraint)
    rng = np.random.default_rng(0)
    for _ in range(20):
        s = rng.uniform(-0.3, 0.3)
        q, v = constraint.state(s, rng.uniform(-1, 1))
        q = q + rng.normal(0, 1e-4, 2)  # slightly off the slot: Baumgarte terms at work
        tau = rng.uniform(-20, 20, 2)
        a, lam, _ = dynamics(q, v, tau)
        a_kkt, lam_kkt = dynamics.kkt(q, v, tau)
        assert np.max(np.abs(a - a_kkt)) < 1e-8
        assert np.max(np.abs(lam - lam_kkt)) < 1e-8
        h, G, Gdot_v = constraint.evaluate(q, v)
        drift = Gdot_v + 2 * dynamics.omega * (G @ v) + dynamics.omega**2 * h
        a_pin = pin.forwardDynamics(robot.model, robot.data, q, v, tau, G, drift)
        assert np.max(np.abs(a - a_pin)) < 1e-8
        assert np.max(np.abs(lam + robot.data.lambda_c)) < 1e-8  # Pinocchio's is the reaction
        # the equations of motion: M a + n = τ − Gᵀ λ
        residual = robot.M(q) @ a + robot.nle(q, v) - tau + G.T @ lam
        assert np.max(np.abs(residual)) < 1e-8


def test_gauss_principle_minimizes_the_acceleration_energy() -> None:
    robot = arm()
    dynamics = ConstrainedDynamics(robot, slot(), baumgarte=0.0)
    q, v = slot().state(0.1, 0.4)
    tau = np.array([3.0, -1.0])
    a, _, _ = dynamics(q, v, tau)
    M = robot.M(q)
    a_free = robot.aba(q, v, tau)
    G = slot().gradient(q)
    tangent = np.linalg.svd(G)[2][-1]  # null space of G

    def cost(x: np.ndarray) -> float:
        return 0.5 * float((x - a_free) @ M @ (x - a_free))

    for step in (-0.1, -1e-3, 1e-3, 0.1):
        assert cost(a + step * tangent) > cost(a)


def test_full_simulation_equals_the_reduced_model() -> None:
    q0, v0 = slot().state(0.02, 0.3)
    full = simulate_constrained(arm(), law(), slot(), q0, v0, 1.5, 2e-3)
    reduced = simulate_reduced(arm(), law(), slot(), 0.02, 0.3, 1.5, 2e-3)
    s = np.array([slot().coordinate(q) for q in full.trajectory.q])
    assert np.max(np.abs(s - reduced.s)) < 1e-6
    sdot = np.array(
        [
            slot().coordinate_rate(q, v)
            for q, v in zip(full.trajectory.q, full.trajectory.v, strict=True)
        ]
    )
    assert np.max(np.abs(sdot - reduced.sdot)) < 1e-6


def test_reduced_model_with_a_heavier_plant() -> None:
    plant = arm().with_scaled_inertias(1.1)
    q0, v0 = slot().state(0.0, 0.3)
    full = simulate_constrained(arm(), law(), slot(), q0, v0, 1.0, 2e-3, plant=plant)
    reduced = simulate_reduced(arm(), law(), slot(), 0.0, 0.3, 1.0, 2e-3, plant=plant)
    s = np.array([slot().coordinate(q) for q in full.trajectory.q])
    assert np.max(np.abs(s - reduced.s)) < 1e-6
    assert full.max_residual < 1e-8


@pytest.mark.parametrize(("baumgarte", "projection"), [(20.0, True), (20.0, False), (0.0, True)])
def test_drift_stays_below_1e_8(baumgarte: float, projection: bool) -> None:
    q0, v0 = slot().state(0.0, 0.3)
    run = simulate_constrained(
        arm(), law(), slot(), q0, v0, 2.0, 2e-3, baumgarte=baumgarte, projection=projection
    )
    assert run.max_residual < 1e-8
    assert np.max(np.abs(run.velocity_residual)) < 1e-8
    assert np.max(np.abs(run.residual)) == run.max_residual


def test_passive_motion_conserves_energy() -> None:
    """No gravity, zero torque: the constraint force does no work (MLS §6.1)."""
    q0, v0 = slot().state(0.1, 0.8)
    run = simulate_constrained(arm(), None, slot(), q0, v0, 2.0, 1e-3)
    energy = run.trajectory.energy
    assert np.max(np.abs(energy - energy[0])) < 1e-7 * energy[0]  # RK4 + projections
    assert np.max(np.abs(run.force)) > 0.1  # the slot did push


def test_trajectory_fields_and_save(tmp_path: Path) -> None:
    q0, v0 = slot().state(0.0, 0.3)
    run = simulate_constrained(arm(), law(), slot(), q0, v0, 0.1, 0.02)
    n = len(run.t)
    assert run.t[-1] == pytest.approx(0.1)
    assert run.force.shape == (n, 1) and run.residual.shape == (n, 1)
    assert not np.isnan(run.force).any() and not np.isnan(run.trajectory.tau).any()
    path = run.save(tmp_path / "slot")
    assert path.suffix == ".npz"
    with np.load(path) as archive:
        assert {"t", "q", "v", "a", "tau", "force", "residual"} <= set(archive.files)
        assert np.allclose(archive["force"], run.force)


def test_error_paths() -> None:
    q0, v0 = slot().state(0.0, 0.3)
    with pytest.raises(InputError) as info:
        simulate_constrained(arm(), law(), slot(), q0 + 0.01, v0, 0.1, 0.01)
    assert info.value.argument == "q0"
    with pytest.raises(InputError) as info:
        simulate_constrained(arm(), law(), slot(), q0, v0 + 0.1, 0.1, 0.01)
    assert info.value.argument == "v0"
    with pytest.raises(UnknownNameError):
        simulate_constrained(arm(), law(), slot(), q0, v0, 0.1, 0.01, integrator="rk5")
    with pytest.raises(InputError):
        simulate_constrained(arm(), lambda t, q, v: np.zeros(3), slot(), q0, v0, 0.1, 0.01)
    with pytest.raises(InputError):
        simulate_constrained(arm(), law(), "slot", q0, v0, 0.1, 0.01)
    with pytest.raises(InputError):
        simulate_constrained(arm(), law(), slot(), q0, v0, 0.1, 0.01, plant=pinarm.load("scara"))

    def failing(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if t > 0.05:
            raise SingularityError("J", "test", q)
        return np.zeros(2)

    with pytest.raises(SimulationError) as stop:
        simulate_constrained(arm(), failing, slot(), q0, v0, 0.2, 0.01)
    assert stop.value.t > 0.05
    assert len(stop.value.trajectory) >= 5


def test_a_failing_controller_is_chained_and_sees_read_only_states() -> None:
    q0, v0 = slot().state(0.02, 0.3)
    seen = []

    def failing(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        seen.append(q.flags.writeable or v.flags.writeable)
        if t > 0.01:
            raise ArithmeticError("gain schedule")
        return np.zeros(2)

    with pytest.raises(SimulationError) as info:
        simulate_constrained(arm(), failing, slot(), q0, v0, 0.1, 1e-3)
    assert isinstance(info.value.__cause__, ArithmeticError)
    assert "ArithmeticError" in str(info.value) and not any(seen)
