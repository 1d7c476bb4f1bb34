"""Monte Carlo robustness studies: the perturbed plants against raw Pinocchio, reproducibility,
the summaries, executors and refusals."""

from __future__ import annotations

import concurrent.futures

import numpy as np
import pinocchio as pin
import pytest
from helpers import close, robot

import pinarm
from pinarm.analysis import MonteCarlo, Perturbations, monte_carlo, perturbed_plant
from pinarm.analysis.monte_carlo import METRICS, draw_plants
from pinarm.control import ComputedTorque, Sinusoid


def _ct(name: str = "planar_2r") -> tuple[pinarm.Robot, ComputedTorque]:
    r = robot(name)
    ref = Sinusoid(0.4 * np.ones(r.nq), 2.0, offset=0.3)
    return r, ComputedTorque(r, ref, 100.0, 20.0)


def _random_plant(r: pinarm.Robot, seed: int) -> tuple[pinarm.Robot, tuple]:
    rng = np.random.default_rng(seed)
    n = r.model.njoints - 1
    args = (
        rng.uniform(0.8, 1.2, n),
        rng.uniform(-0.05, 0.05, (n, 3)),
        rng.uniform(0.0, 0.5, r.nv),
        rng.uniform(0.0, 0.3, r.nv),
        0.7,
    )
    return perturbed_plant(r, *args), args


@pytest.mark.parametrize("name", ["elbow_3r", "planar_2r", "ur5"])
def test_perturbed_plant_against_its_parts(name: str) -> None:
    """Potential energy from the nominal kinematics with moved, scaled centres of mass and the
    payload; the payload's mass matrix m Jᵀ J; the friction force b v + f sign(v)."""
    r = robot(name)
    plant, (scale, shift, viscous, coulomb, payload) = _random_plant(r, 5)
    rng = np.random.default_rng(1)
    model, data = r.model, r.model.createData()
    gravity = r.gravity
    for _ in range(3):
        q, v = r.random_configuration(rng), rng.uniform(-1, 1, r.nv)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        potential = 0.0
        for j in range(1, model.njoints):
            inertia = model.inertias[j]
            com = data.oMi[j].act(inertia.lever + shift[j - 1])
            potential -= scale[j - 1] * inertia.mass * gravity @ com
        tip = data.oMf[r.frame_id()].translation
        potential -= payload * gravity @ tip
        close(plant.potential_energy(q), potential)
        J = r.tip_jacobian(q)[:3]
        unloaded = perturbed_plant(r, scale, shift, viscous, coulomb, 0.0)
        close(plant.M(q) - unloaded.M(q), payload * J.T @ J)
        close(
            plant.force_element_force(q, v) - r.force_element_force(q, v),
            viscous * v + coulomb * np.sign(v),
        )


def test_scale_alone_is_with_scaled_inertias() -> None:
    r = robot("elbow_3r")
    scale = np.array([0.9, 1.1, 1.05])
    plant = perturbed_plant(r, scale, np.zeros((3, 3)), np.zeros(3), np.zeros(3), 0.0)
    q = np.array([0.3, -0.5, 0.8])
    np.testing.assert_array_equal(plant.M(q), r.with_scaled_inertias(scale).M(q))
    np.testing.assert_array_equal(plant.masses, scale * r.masses)


def test_draws_are_reproducible_and_in_range() -> None:
    r = robot("planar_2r")
    p = Perturbations(inertia=0.1, com_shift=0.02, viscous=0.5, coulomb=0.2, payload=(0.5, 1.0))
    a, b = draw_plants(r, p, 50, 7), draw_plants(r, p, 50, 7)
    c = draw_plants(r, p, 50, 8)
    for field in ("scale", "com_shift", "viscous", "coulomb", "payload"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        assert not np.array_equal(getattr(a, field), getattr(c, field))
    assert len(a) == 50 and a.scale.shape == (50, 2) and a.com_shift.shape == (50, 2, 3)
    assert ((a.scale >= 0.9) & (a.scale <= 1.1)).all()
    assert (np.abs(a.com_shift) <= 0.02).all()
    assert ((a.viscous >= 0) & (a.viscous <= 0.5)).all()
    assert ((a.payload >= 0.5) & (a.payload <= 1.0)).all()


@pytest.fixture(scope="module")
def study() -> MonteCarlo:
    r, ctrl = _ct()
    return monte_carlo(
        r,
        ctrl,
        Perturbations(inertia=0.1, payload=(0.0, 0.5)),
        samples=6,
        seed=3,
        t_final=1.0,
        dt=2e-3,
        record_every=10,
        executor="serial",
    )


def test_summary_statistics(study: MonteCarlo) -> None:
    k, r = study.error.shape
    assert (k, r) == (6, 51) and study.times[-1] == 1.0 and study.times[1] == pytest.approx(0.02)
    close(study.rms_error, np.sqrt(np.mean(study.error**2, axis=1)))
    close(study.max_error, study.error.max(axis=1))
    close(study.final_error, study.error[:, -1])
    close(study.max_effort, study.effort.max(axis=1))
    for name in METRICS:
        values = getattr(study, name)
        expected = [np.sort(values)[int(np.ceil(level * k)) - 1] for level in study.levels[1:]]
        close(study.quantiles[name][1:], expected)  # inverted CDF: sample values
        assert study.quantiles[name][0] == values.min()
    assert not study.diverged.any()
    # heavier plants and a payload: the model error leaves a non-zero tracking error
    assert (study.max_error > 1e-3).all()


def test_a_perfect_model_tracks_exactly() -> None:
    r, ctrl = _ct()
    mc = monte_carlo(r, ctrl, Perturbations(), samples=2, t_final=0.5, dt=2e-3, executor="serial")
    assert mc.max_error.max() < 1e-9
    assert (mc.rms_effort > 0).all()


def test_trajectory_of_one_sample_is_a_plain_simulation(study: MonteCarlo) -> None:
    r, ctrl = _ct()
    plant = perturbed_plant(r, *study.parameters.row(4))
    traj = pinarm.sim.simulate(r, ctrl, *ctrl.reference(0.0)[:2], 1.0, 2e-3, plant=plant)
    e = np.linalg.norm(traj.q - np.array([ctrl.reference(t)[0] for t in traj.t]), axis=1)
    close(study.error[4], e[::10])
    close(study.effort[4], np.linalg.norm(traj.tau, axis=1)[::10])


def test_executors_and_chunks_agree(study: MonteCarlo) -> None:
    r, ctrl = _ct()
    kwargs = {"samples": 6, "seed": 3, "t_final": 1.0, "dt": 2e-3, "record_every": 10}
    p = study.perturbations
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        pooled = monte_carlo(r, ctrl, p, executor=pool, **kwargs)
    chunked = monte_carlo(r, ctrl, p, executor="serial", batch_size=4, **kwargs)
    for other in (pooled, chunked):
        np.testing.assert_array_equal(other.error, study.error)
        np.testing.assert_array_equal(other.effort, study.effort)


def test_divergence_is_recorded() -> None:
    """Positive feedback tau = +1e3 Δx blows the state past 1e100 within 10 s."""
    r = robot("pendubot")
    up = r.configuration("upright")
    lin = pinarm.analysis.linearize(r, up)
    unstable = pinarm.analysis.StateFeedback(K=-1e3 * np.ones((1, 4)), x0=lin.x0, u0=lin.u0)
    mc = monte_carlo(
        r,
        unstable,
        Perturbations(inertia=0.1),
        samples=2,
        t_final=10.0,
        dt=5e-3,
        reference=up,
        q0=up + np.array([0.01, 0.0]),
        executor="serial",
    )
    assert mc.diverged.tolist() == [True, True]
    assert np.isinf(mc.max_error).all() and np.isinf(mc.error).all()
    assert np.isinf(mc.quantiles["rms_error"]).all()


def test_figure(study: MonteCarlo, tmp_path) -> None:
    saved = study.figure(tmp_path / "mc.png")
    assert saved.path.stat().st_size > 1000
    labels = [ax.get_ylabel() for ax in saved.figure.axes]
    assert any("[rad]" in label for label in labels) and any("[N m]" in label for label in labels)
    assert all(ax.get_xlabel() == "t [s]" for ax in saved.figure.axes)


@pytest.mark.parametrize(
    ("change", "argument"),
    [
        ({"samples": 0}, "samples"),
        ({"seed": -1}, "seed"),
        ({"t_final": 0.0}, "t_final"),
        ({"levels": [0.5, 1.5]}, "levels"),
        ({"record_every": 0}, "record_every"),
        ({"q0": [0.0]}, "q0"),
        ({"perturbations": {"inertia": 0.1}}, "perturbations"),
        ({"controller": 3}, "controller"),
        ({"reference": lambda t: (np.zeros(2),) * 3, "executor": None}, "reference"),
    ],
)
def test_refusals(change: dict, argument: str) -> None:
    r, ctrl = _ct()
    kwargs = {"controller": ctrl, "perturbations": Perturbations(), "executor": "serial"}
    kwargs.update(change)
    with pytest.raises(pinarm.InputError) as info:
        monte_carlo(r, kwargs.pop("controller"), kwargs.pop("perturbations"), **kwargs)
    assert info.value.argument == argument


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"inertia": 1.0}, "inertia"),
        ({"com_shift": -0.1}, "com_shift"),
        ({"payload": (2.0, 1.0)}, "payload"),
        ({"viscous": float("nan")}, "viscous"),
    ],
)
def test_bad_perturbations(kwargs: dict, argument: str) -> None:
    with pytest.raises(pinarm.InputError) as info:
        Perturbations(**kwargs)
    assert info.value.argument == argument


def test_a_controller_without_reference_needs_one() -> None:
    r = robot("pendubot")
    lin = pinarm.analysis.linearize(r, r.configuration("upright"))
    ctrl = pinarm.analysis.StateFeedback.about(lin, pinarm.analysis.lqr(lin.A, lin.B).K)
    with pytest.raises(pinarm.InputError) as info:
        monte_carlo(r, ctrl, Perturbations(inertia=0.05), samples=1, executor="serial")
    assert info.value.argument == "reference"
    mc = monte_carlo(
        r,
        ctrl,
        Perturbations(inertia=0.05),
        samples=2,
        t_final=8.0,
        dt=5e-3,
        reference=r.configuration("upright"),
        q0=r.configuration("upright") + np.array([0.05, 0.0]),
        executor="serial",
    )
    assert mc.error.shape[0] == 2 and (mc.final_error < 1e-2 * mc.error[:, 0]).all()
