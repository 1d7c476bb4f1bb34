"""identify: exact data give the base parameters, %σ are honest, consistent models are physical."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.examples.prr_regressor import _coefficient_rows, exam_coefficients
from pinarm.identification import (
    METHODS,
    Identification,
    IdentificationError,
    Measurements,
    base_columns,
    identify,
    pseudo_inertia,
)


def _bodies_physical(result: Identification) -> np.ndarray:
    inertial = result.parameters[:70].reshape(7, 10)
    return np.array([np.linalg.eigvalsh(pseudo_inertia(row))[0] for row in inertial])


@pytest.mark.parametrize("method", ["ols", "wls"])
def test_panda_exact_data_give_its_base_parameters(truth: Any, method: str) -> None:
    data = truth.exact(200, seed=1)
    result = identify(truth.nominal, data, method=method)
    expected = base_columns(truth.nominal).base(truth.parameters)
    assert result.base_parameters.shape == (64,)
    assert np.abs(result.base_parameters - expected).max() <= 1e-8 * np.abs(expected).max()
    assert result.residual_rms.max() < 1e-10
    friction = result.friction["panda_joint4"]
    assert friction["viscous"] == pytest.approx(truth.viscous[3], abs=1e-9)
    assert friction["coulomb"] == pytest.approx(truth.coulomb[3], abs=1e-9)
    assert friction["offset"] == pytest.approx(truth.offset[3], abs=1e-9)
    # predictions on other states: the true plant's torques, friction and offsets included
    Q, V, A = truth.states(truth.robot, 30, seed=2)
    assert np.allclose(result.predict(Q, V, A), truth.torque(Q, V, A), atol=1e-9)
    assert result.rms(truth.exact(30, seed=3)).max() < 1e-9
    assert result.samples == 200 and result.method == method


def test_several_logs_are_stacked(truth: Any) -> None:
    logs = [truth.exact(60, seed) for seed in (4, 5)]
    both = identify(truth.nominal, logs)
    expected = base_columns(truth.nominal).base(truth.parameters)
    assert both.samples == 120
    assert np.allclose(both.base_parameters, expected, atol=1e-8 * np.abs(expected).max())
    with pytest.raises(pinarm.InputError) as error:
        identify(truth.nominal, [])
    assert error.value.argument == "data"


def test_prr_exact_data_give_the_exams_five_coefficients(truth: Any) -> None:
    """Exam Ex. 1: a1…a5 = T β̂, T from the base map (test_columns), to 1e-9."""
    r = robot("prr")
    Q, V, A = truth.states(r, 50, seed=6)
    data = Measurements(np.arange(50) * 1e-2, Q, r.rnea(Q, V, A), V, A, cutoff=None)
    result = identify(r, data)
    base = result.base
    T = _coefficient_rows(base.names) @ np.linalg.pinv(base.combinations)
    a = T @ result.base_parameters
    assert np.abs(a - exam_coefficients(r.parameters)).max() <= 1e-9


@pytest.mark.slow
@pytest.mark.parametrize(
    ("method", "noise"),
    [("ols", [0.05] * 7), ("wls", [0.02, 0.02, 0.05, 0.05, 0.1, 0.1, 0.2])],
    ids=["ols-equal-noise", "wls-noise-per-joint"],
)
def test_relative_standard_deviations_are_honest(
    truth: Any, method: str, noise: list[float]
) -> None:
    """White torque noise: the true base parameters lie within ±3σ in ≥ 99 % of 100 draws
    (pooled over the 64 parameters; ±3σ of a normal holds 99.73 %; measured 99.67 % for ols
    with equal noise, 99.69 % for wls with noise per joint, where ols's pooled σ gives 99.33 %)."""
    Q, V, A = truth.states(truth.robot, 80, seed=7)
    clean = truth.torque(Q, V, A)
    expected = base_columns(truth.nominal).base(truth.parameters)
    inside = []
    rng = np.random.default_rng(8)
    for _ in range(100):
        noisy = clean + np.array(noise) * rng.standard_normal(clean.shape)
        data = Measurements(np.arange(80) * 1e-3, Q, noisy, V, A, cutoff=None)
        result = identify(truth.nominal, data, method=method)
        sigma = result.std_percent / 100 * np.abs(result.base_parameters)
        inside.append(np.abs(result.base_parameters - expected) <= 3 * sigma)
        assert np.allclose(np.sqrt(np.diag(result.covariance)), sigma)
    fraction = float(np.mean(inside))
    print(f"{method}: true base parameters within ±3σ in {100 * fraction:.2f} % of 6400")
    assert fraction >= 0.99, fraction
    assert fraction < 1.0  # σ not inflated either: some of 6400 draws fall outside ±3σ


def test_wls_weighs_the_noisy_joints_down(truth: Any) -> None:
    Q, V, A = truth.states(truth.robot, 150, seed=9)
    clean = truth.torque(Q, V, A)
    noise = np.array([0.01, 0.01, 0.01, 0.01, 0.5, 0.5, 0.5])
    rng = np.random.default_rng(10)
    expected = base_columns(truth.nominal).base(truth.parameters)
    errors = {"ols": [], "wls": []}
    for _ in range(10):
        noisy = clean + noise * rng.standard_normal(clean.shape)
        data = Measurements(np.arange(150) * 1e-3, Q, noisy, V, A, cutoff=None)
        for method in errors:
            beta = identify(truth.nominal, data, method=method).base_parameters
            errors[method].append(np.abs(beta - expected) / np.abs(expected).max())
    assert np.median(errors["wls"]) < 0.7 * np.median(errors["ols"])


@pytest.mark.slow
def test_consistent_estimates_are_physical(truth: Any) -> None:
    """100 noisy draws: every body's pseudo-inertia positive definite and the friction
    coefficients non-negative in every one; for the first five also the base parameters close to
    the truth and to least squares, and the identified robot predicting like the estimate."""
    Q, V, A = truth.states(truth.robot, 150, seed=11)
    clean = truth.torque(Q, V, A)
    rng = np.random.default_rng(12)
    expected = base_columns(truth.nominal).base(truth.parameters)
    for draw in range(100):
        noisy = clean + 0.05 * rng.standard_normal(clean.shape)
        data = Measurements(np.arange(150) * 1e-3, Q, noisy, V, A, cutoff=None)
        result = identify(truth.nominal, data, method="consistent")
        assert (_bodies_physical(result) > 0).all(), draw
        for values in result.friction.values():
            assert values["viscous"] >= -1e-9 and values["coulomb"] >= -1e-9, draw
        if draw >= 5:
            continue
        assert np.allclose(result.base_parameters, result.base.base(result.parameters))
        ols = identify(truth.nominal, data)
        # the constraints are inactive at the truth: consistent ≈ ols, within their noise
        assert np.abs(result.base_parameters - ols.base_parameters).max() < 0.05
        assert np.abs(result.base_parameters - expected).max() < 0.1
        # the identified robot simulates and predicts like the estimate (no offsets in it)
        assert np.allclose(
            result.robot.rnea(Q, V, A) + [v["offset"] for v in result.friction.values()],
            result.predict(Q, V, A),
            atol=1e-8,
        )


@pytest.mark.slow
def test_consistent_holds_what_the_data_cannot_see(truth: Any) -> None:
    """Exact data: base parameters to 1e-7 relative (the prior still pulls: exact data get the
    weight of a noise of 1e-4 of each joint's torque RMS, estimation.SIGMA_FLOOR), the rest
    from the prior; and a static log, which least squares refuses, gives the prior back where
    it sees nothing."""
    data = truth.exact(120, seed=13)
    result = identify(truth.nominal, data, method="consistent")
    expected = base_columns(truth.nominal).base(truth.parameters)
    assert np.abs(result.base_parameters - expected).max() <= 1e-7 * np.abs(expected).max()
    assert (_bodies_physical(result) > 0).all()
    rng = np.random.default_rng(14)
    Q = np.array([truth.robot.random_configuration(rng) for _ in range(50)])
    zero = np.zeros((50, 7))
    static = Measurements(
        np.arange(50) * 1e-2, Q, truth.robot.rnea(Q, zero, zero), zero, zero, cutoff=None
    )
    with pytest.raises(pinarm.InputError) as error:
        identify(truth.nominal, static)
    assert error.value.argument == "data" and "consistent" in str(error.value)
    held = identify(truth.nominal, static, method="consistent", friction=())
    names = held.names
    # link 1's rotational inertia about its axis never acts without motion: the prior's value
    k = names.index("panda_link1.I_zz")
    assert held.parameters[k] == pytest.approx(held.prior[k], rel=1e-3)
    assert (_bodies_physical(held) > 0).all()
    # what a static log does see, gravity's moments, it fits
    assert held.residual_rms.max() < 1e-3


def test_the_robot_of_a_least_squares_estimate(truth: Any) -> None:
    """The reconstruction keeps β̂ and is the full vector closest to the prior: the prior itself
    when the data agree with it; a body that is not physical is refused by name."""
    result = identify(truth.nominal, truth.exact(150, seed=15))
    assert np.allclose(result.base.base(result.parameters), result.base_parameters)
    with pytest.raises(IdentificationError) as error:
        result.robot  # noqa: B018
    assert error.value.status == "not_physical" and error.value.body == "panda_link2"
    assert "method='consistent'" in str(error.value)
    # data of the true plant, the true plant as the prior: the reconstruction is the truth
    exact = identify(truth.nominal, truth.exact(150, seed=15), prior=truth.robot)
    assert np.allclose(exact.parameters[:70], truth.parameters[:70], rtol=1e-8, atol=1e-10)
    Q, V, A = truth.states(truth.robot, 10, seed=16)
    assert np.allclose(exact.robot.rnea(Q, V, A), truth.robot.rnea(Q, V, A), atol=1e-8)
    assert exact.robot is exact.robot  # built once


def test_bad_input_names_the_argument(truth: Any) -> None:
    panda = truth.nominal
    data = truth.exact(20, seed=17)

    def refused(argument: str, error: type = pinarm.InputError, **kwargs: object) -> str:
        with pytest.raises(error) as info:
            identify(**{"robot": panda, "data": data, **kwargs})  # type: ignore[arg-type]
        assert info.value.argument == argument, info.value
        return str(info.value)

    refused("method", method="lsq")
    refused("friction", pinarm.UnknownNameError, friction=("viscous", "stribeck"))
    refused("friction", friction="viscous")
    refused("robot", robot="panda_arm")
    with pytest.raises(pinarm.InputError) as info:
        identify(panda, [data, "log.csv"])  # type: ignore[list-item]
    assert info.value.argument == "data[1]"
    refused("data", data=np.zeros((20, 7)))
    refused("armature", armature=1)
    refused("progress", progress="yes")
    refused("margin", margin=0.0)
    refused("prior_weight", prior_weight=-1.0)
    refused("cutoff", cutoff="none")
    refused("prior", prior=np.zeros(5))
    refused("prior", prior=robot("prr"))
    prr_data = Measurements(np.arange(5) * 1e-3, np.zeros((5, 3)), np.zeros((5, 3)), cutoff=None)
    assert "nq = 7" in refused("data", data=prr_data)
    # too few samples for 64 base parameters: the message says how many
    few = truth.exact(9, seed=18)
    assert "at least 10 samples" in refused("data", data=few)
    # a prior that is no physical body names the body
    bad = truth.parameters.copy()
    bad[20] = -1.0  # panda_link3's mass
    assert "panda_link3" in refused("prior", prior=bad)
    # more rows than the memory budget: refused before they are built
    with pytest.raises(pinarm.ResourceLimitError) as limit:
        identify(panda, data, max_memory=1e5)
    assert "max_memory" in str(limit.value) and limit.value.estimate > 1e5
    refused("max_memory", max_memory=-1.0)
    # predictions on states of another shape or with NaN
    result = identify(panda, truth.exact(20, seed=26))
    with pytest.raises(pinarm.InputError) as info:
        result.predict(np.zeros((3, 6)), np.zeros((3, 7)), np.zeros((3, 7)))
    assert info.value.argument == "q"
    with pytest.raises(pinarm.InputError) as info:
        result.predict(np.zeros((3, 7)), np.full((3, 7), np.nan), np.zeros((3, 7)))
    assert info.value.argument == "v"
    with pytest.raises(pinarm.InputError) as info:
        result.rms([])
    assert info.value.argument == "data"
    # NaN in a log: refused when the log is built
    with pytest.raises(pinarm.InputError):
        Measurements(np.arange(3.0), np.full((3, 7), np.nan), np.zeros((3, 7)), cutoff=None)


def test_a_solver_failure_names_a_body(truth: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    import cvxpy as cp

    def fail(self: cp.Problem, *args: object, **kwargs: object) -> None:
        for variable in self.variables():
            variable.value = -np.ones(variable.shape)
        self._status = "infeasible"

    monkeypatch.setattr(cp.Problem, "solve", fail)
    with pytest.raises(IdentificationError) as error:
        identify(truth.nominal, truth.exact(20, seed=19), method="consistent")
    assert error.value.status == "infeasible"
    assert error.value.body in error.value.args[0] and error.value.body.startswith("panda_link")


def test_methods() -> None:
    assert METHODS == ("ols", "wls", "consistent")


def test_progress_bar_and_cutoff_override(truth: Any, capsys: pytest.CaptureFixture[str]) -> None:
    data = truth.exact(100, seed=23)
    quiet = identify(truth.nominal, data)
    shown = identify(truth.nominal, data, progress=True)
    assert np.array_equal(quiet.base_parameters, shown.base_parameters)
    # cutoff=None on a log prepared without one is the same log
    same = identify(truth.nominal, data, cutoff=None)
    assert np.array_equal(same.base_parameters, quiet.base_parameters)
    capsys.readouterr()


def test_armature_and_known_force_elements(truth: Any) -> None:
    """Armature: joints 3-7's drive inertias are base parameters of their own; two_mass_elastic:
    its spring and damper are known torques, its viscous friction is identified."""
    model = truth.robot.model.copy()
    model.armature[:] = [0.3, 0.3, 0.2, 0.2, 0.1, 0.1, 0.05]
    plant = pinarm.Robot(model, truth.robot.info, truth.robot.force_elements)
    Q, V, A = truth.states(plant, 150, seed=24)
    tau = plant.rnea(Q, V, A) + truth.offset
    data = Measurements(np.arange(150) * 1e-3, Q, tau, V, A, cutoff=None)
    result = identify(truth.nominal, data, armature=True)
    assert result.base.rank == 69 and result.residual_rms.max() < 1e-9
    assert result.friction["panda_joint5"]["armature"] == pytest.approx(0.1, abs=1e-9)
    assert np.allclose(result.predict(Q, V, A), tau, atol=1e-9)

    r = robot("two_mass_elastic")
    rng = np.random.default_rng(25)
    Q = rng.uniform(-1, 1, (80, 2))
    V, A = rng.uniform(-2, 2, (80, 2)), rng.uniform(-2, 2, (80, 2))
    tau = r.rnea(Q, V, A)  # spring K (q - θ) and damper D (q̇ - θ̇) included
    data = Measurements(np.arange(80) * 1e-2, Q, tau, V, A, cutoff=None)
    result = identify(r, data)
    assert result.friction["B_theta"]["viscous"] == pytest.approx(0.5, abs=1e-9)
    assert result.friction["M_q"]["viscous"] == pytest.approx(0.3, abs=1e-9)
    assert np.allclose(result.predict(Q, V, A), tau, atol=1e-9)


def test_consistent_is_the_closed_form_where_no_constraint_acts(truth: Any) -> None:
    """With the inequalities inactive, the SDP's answer is the ridge closed form
    π = π₀ + S (MᵀM + λ 1)⁻¹ Mᵀ c, M = W_w E S, c = y_w − W_w E π₀ (consistent's module
    docstring), computed here from public pieces: a second algorithm for the same problem."""
    from pinarm.identification.physical import body_scales, smallest_eigenvalues

    r = robot("prr")
    Q, V, A = truth.states(r, 200, seed=27)
    rng = np.random.default_rng(28)
    tau = r.rnea(Q, V, A) + 0.002 * rng.standard_normal((200, 3))
    data = Measurements(np.arange(200) * 1e-2, Q, tau, V, A, cutoff=None)
    result = identify(r, data, method="consistent", friction=())
    bodies = body_scales(r, result.prior)
    assert (smallest_eigenvalues(r, result.parameters, bodies) > 1e-3).all()  # inactive
    ols = identify(r, data, friction=())
    base = ols.base
    residual = tau - ols.predict(Q, V, A)
    sigma = np.sqrt((residual**2).sum(axis=0) / (200 - base.rank / 3))
    weights = np.tile(1.0 / sigma, 200)
    W = base.regressor(r, Q, V, A) * weights[:, None]
    y = tau.reshape(-1) * weights
    S = bodies.parameters()
    M = W @ base.combinations * S
    c = y - W @ base.combinations @ result.prior
    x = np.linalg.solve(M.T @ M + np.eye(M.shape[1]), M.T @ c)
    expected = result.prior + S * x
    # to 1e-5 of each parameter's scale (Clarabel's tolerance; measured 2.3e-6), where the
    # prior's pull x itself reaches 1e-3
    assert np.abs(x).max() > 1e-4
    assert np.abs((result.parameters - expected) / S).max() < 1e-5


def test_consistent_bounds_hold_exactly(truth: Any) -> None:
    """Torques with a negative Coulomb term (no physical joint has one): least squares finds
    f_c < 0, the consistent estimate puts it on its bound f_c >= 0, exactly (the solver's
    -1e-10 made exact), so the identified robot can be built."""
    nominal = truth.nominal
    Q, V, A = truth.states(nominal, 100, seed=29)
    tau = nominal.rnea(Q, V, A) - 0.1 * np.sign(V)
    data = Measurements(np.arange(100) * 1e-3, Q, tau, V, A, cutoff=None)
    ols = identify(nominal, data)
    assert all(values["coulomb"] < -0.09 for values in ols.friction.values())
    result = identify(nominal, data, method="consistent")
    coulomb = np.array([values["coulomb"] for values in result.friction.values()])
    assert (coulomb >= 0.0).all() and coulomb.max() < 1e-6
    assert result.robot.force_elements.coulomb.min() >= 0.0
