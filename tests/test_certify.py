"""pinarm.certify: the dynamics certificates of loaded robots, and that they can fail."""

from __future__ import annotations

import importlib.machinery
import io
import json
import sys
import types
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import pytest
from helpers import ALL_BUNDLED
from rich.console import Console

import pinarm
from pinarm.certify import Certificate, certify


@dataclass
class FakeTrajectory:
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    energy: np.ndarray


def _rk4(robot, q0, v0, t_final, dt, leak=0.0):
    """A fixed-step RK4 over Robot.aba with zero torque (the contract of pinarm.sim.simulate)."""
    model, tau = robot.model, np.zeros(robot.nu)
    q, v = np.array(q0), np.array(v0)
    n = round(t_final / dt)
    qs, vs = [q.copy()], [v.copy()]
    for _ in range(n):
        k1q, k1v = v, robot.aba(q, v, tau)
        q2, v2 = pin.integrate(model, q, 0.5 * dt * k1q), v + 0.5 * dt * k1v
        k2q, k2v = v2, robot.aba(q2, v2, tau)
        q3, v3 = pin.integrate(model, q, 0.5 * dt * k2q), v + 0.5 * dt * k2v
        k3q, k3v = v3, robot.aba(q3, v3, tau)
        q4, v4 = pin.integrate(model, q, dt * k3q), v + dt * k3v
        k4q, k4v = v4, robot.aba(q4, v4, tau)
        q = pin.integrate(model, q, dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q))
        v = (1.0 - leak) * (v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))
        qs.append(q.copy())
        vs.append(v.copy())
    energy = np.array([robot.energy(a, b) for a, b in zip(qs, vs, strict=True)])
    return FakeTrajectory(np.linspace(0.0, n * dt, n + 1), np.array(qs), np.array(vs), energy)


@pytest.mark.parametrize("name", ALL_BUNDLED)
def test_bundled_robot_is_certified(name):
    certificate = certify(pinarm.load(name), n_states=6)
    assert certificate.ok, [(p.name, p.residual, p.detail) for p in certificate.failed]
    names = [p.name for p in certificate.properties]
    assert "M positive definite" in names
    assert "Ṁ − 2C skew" in names
    assert "energy balance, passive simulation" in names
    for p in certificate.properties:
        if p.sense == "<=":
            assert 0.0 <= p.residual <= p.tolerance


def test_certificate_detects_a_wrong_coriolis_matrix(monkeypatch):
    robot = pinarm.load("planar_2r")
    original = robot.C
    monkeypatch.setattr(robot, "C", lambda q, v: 1.01 * original(q, v))
    certificate = certify(robot, n_states=4, simulation=False)
    failed = {p.name for p in certificate.failed}
    assert "Ṁ − 2C skew" in failed
    assert "C v = rnea(q, v, 0) − rnea(q, 0, 0)" in failed
    assert "Ṁ = C + Cᵀ vs finite differences" in failed
    assert not certificate.ok


def test_certificate_detects_a_wrong_potential_energy(monkeypatch):
    robot = pinarm.load("pendubot")
    original = robot.potential_energy
    monkeypatch.setattr(robot, "potential_energy", lambda q: 1.001 * original(q))
    certificate = certify(robot, n_states=4, simulation=False)
    assert [p.name for p in certificate.failed] == ["g + K x = ∂V/∂q vs finite differences"]


def test_certificate_with_force_elements_and_nq_ne_nv():
    robot = pinarm.load("two_mass_elastic")
    certificate = certify(robot, n_states=5, seed=7, simulation=False)
    assert certificate.ok
    power = next(p for p in certificate.properties if p.name.startswith("power balance"))
    assert power.residual <= 1e-12
    if "kinova" in pinarm.robots():  # continuous joints: nq = 9, nv = 6
        assert certify(pinarm.load("kinova"), n_states=3, simulation=False).ok


def test_certificate_json_and_table():
    certificate = certify(pinarm.load("spherical_pendulum"), n_states=5, seed=2)
    payload = json.loads(json.dumps(certificate.to_json()))
    assert payload["robot"] == "spherical_pendulum"
    assert payload["n_states"] == 5
    assert payload["ok"] is True
    pd = next(p for p in payload["properties"] if p["name"] == "M positive definite")
    assert pd["sense"] == ">"
    assert pd["residual"] > 0.0
    assert isinstance(certificate, Certificate)
    out = io.StringIO()
    Console(file=out, width=160).print(certificate.table())
    assert "Ṁ − 2C skew" in out.getvalue()
    assert "passed" in out.getvalue()


def test_certify_refuses_zero_states():
    with pytest.raises(pinarm.InputError, match="n_states"):
        certify(pinarm.load("planar_2r"), n_states=0)


# ----------------------------------------------------------- passive simulation balance
def _install_fake_sim(monkeypatch, leak=0.0):
    calls = []

    def simulate(robot, controller, q0, v0, t_final, dt, integrator="rk4", limits="warn"):
        calls.append((controller, t_final, dt))
        return _rk4(robot, q0, v0, t_final, dt, leak)

    module = types.ModuleType("pinarm.sim")
    module.__spec__ = importlib.machinery.ModuleSpec("pinarm.sim", None)
    module.simulate = simulate
    monkeypatch.setitem(sys.modules, "pinarm.sim", module)
    monkeypatch.setattr(pinarm, "sim", module, raising=False)
    return calls


@pytest.mark.parametrize("name", ["two_mass_elastic", "pendubot"])
def test_simulation_energy_balance_with_a_conforming_simulator(monkeypatch, name):
    calls = _install_fake_sim(monkeypatch)
    certificate = certify(pinarm.load(name), n_states=2, sim_time=0.3)
    prop = certificate.properties[-1]
    assert prop.name == "energy balance, passive simulation"
    assert prop.passed, prop.detail
    assert calls == [(None, 0.3, 1e-3)]  # controller None: zero torque


def test_simulation_energy_balance_detects_an_energy_leak(monkeypatch):
    calls = _install_fake_sim(monkeypatch, leak=1e-4)
    certificate = certify(pinarm.load("planar_2r"), n_states=2, sim_time=0.3)
    prop = certificate.properties[-1]
    assert not prop.passed
    assert not certificate.ok
    assert [dt for _, _, dt in calls] == [1e-3, 1e-4]  # retried once at a tenth of the step
    assert "stiff" in prop.detail
