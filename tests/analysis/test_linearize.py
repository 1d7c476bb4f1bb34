"""linearize: analytic Jacobians against finite differences, the hanging arm, refusals."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from helpers import BUNDLED, robot

import pinarm
from pinarm.analysis import (
    NotAnEquilibriumError,
    NotAnEquilibriumWarning,
    finite_difference_linearization,
    linearize,
    with_force_elements,
)
from pinarm.catalog import ForceElementSpec


def _random_state(r: pinarm.Robot, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = r.random_configuration(rng)
    if r.name == "spherical_pendulum":
        q[1] = rng.uniform(0.3, 2.5)  # away from the singular θ = 0
    return q, rng.uniform(-1.5, 1.5, r.nv), rng.uniform(-2.0, 2.0, r.nu)


@pytest.mark.parametrize("name", [*BUNDLED, "ur5", "panda"])
@pytest.mark.parametrize("seed", [0, 1])
def test_analytic_jacobians_equal_finite_differences(name: str, seed: int) -> None:
    r = robot(name)
    q, v, tau = _random_state(r, seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotAnEquilibriumWarning)
        lin = linearize(r, q, v, tau)
    A_fd, B_fd = finite_difference_linearization(r, q, v, tau)
    scale_a = max(1.0, float(np.abs(A_fd).max()))
    scale_b = max(1.0, float(np.abs(B_fd).max()))
    assert np.abs(lin.A - A_fd).max() <= 1e-6 * scale_a
    assert np.abs(lin.B - B_fd).max() <= 1e-6 * scale_b
    assert lin.A.shape == (2 * r.nv, 2 * r.nv)
    assert lin.B.shape == (2 * r.nv, r.nu)
    assert np.allclose(lin.A[: r.nv], np.hstack([np.zeros((r.nv, r.nv)), np.eye(r.nv)]))


def test_force_elements_enter_the_jacobian() -> None:
    """The two-mass system's spring and dampers give the −M⁻¹K and −M⁻¹D blocks."""
    r = robot("two_mass_elastic")
    q = np.array([0.1, 0.3])
    lin = linearize(r, q, np.zeros(2), on_non_equilibrium="ignore")
    minv = np.linalg.inv(r.M(q))
    fe = r.force_elements
    assert np.allclose(lin.A_q, -minv @ fe.stiffness, atol=1e-12)
    assert np.allclose(lin.A_v, -minv @ fe.damping, atol=1e-12)
    assert np.allclose(lin.B, np.vstack([np.zeros((2, 1)), minv @ r.S]))


def test_hanging_eigenvalues_equal_those_of_minus_minv_dg() -> None:
    """eig(A) = ±j sqrt(eig(M⁻¹ ∂g/∂q)), ∂g/∂q by finite differences of robot.g."""
    r = robot("planar_2r_point_mass")
    q = r.configuration("hanging")
    lin = linearize(r, q)
    assert lin.equilibrium
    h = 1e-6
    dg = np.column_stack([(r.g(q + h * e) - r.g(q - h * e)) / (2 * h) for e in np.eye(2)])
    mu = np.linalg.eigvals(np.linalg.solve(r.M(q), dg))
    assert np.all(mu.real > 0) and np.allclose(mu.imag, 0)
    expected = np.sort(np.concatenate([np.sqrt(mu.real), -np.sqrt(mu.real)]))
    eig = np.linalg.eigvals(lin.A)
    assert np.allclose(eig.real, 0, atol=1e-9)
    assert np.allclose(np.sort(eig.imag), expected, atol=1e-6)


def test_default_tau_is_the_equilibrium_effort() -> None:
    r = robot("planar_2r_point_mass")
    q = np.array([0.3, -0.4])
    lin = linearize(r, q)
    assert lin.equilibrium
    assert np.allclose(lin.u0, r.g(q))
    assert np.allclose(lin.f0, 0, atol=1e-12)


def test_non_equilibrium_warns_by_default_and_says_so() -> None:
    r = robot("planar_2r_point_mass")
    with pytest.warns(NotAnEquilibriumWarning, match="not an equilibrium"):
        lin = linearize(r, [0.3, 0.1], [0.0, 0.0], [0.0, 0.0])
    assert not lin.equilibrium
    assert lin.residual > 1.0
    assert np.allclose(lin.f0[2:], r.aba([0.3, 0.1], [0, 0], [0, 0]))
    x = lin.x0 + 1e-3
    assert np.allclose(lin.f(x, lin.u0), lin.f0 + lin.A @ (x - lin.x0))


def test_non_equilibrium_raise_and_ignore() -> None:
    r = robot("planar_2r_point_mass")
    with pytest.raises(NotAnEquilibriumError) as info:
        linearize(r, [0.3, 0.1], [1.0, 0.0], [0.0, 0.0], on_non_equilibrium="raise")
    assert isinstance(info.value, pinarm.PinarmError)
    assert info.value.argument == "(q, v, tau)"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lin = linearize(r, [0.3, 0.1], [1.0, 0.0], [0.0, 0.0], on_non_equilibrium="ignore")
    assert not lin.equilibrium


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"q": [0.1, 0.2, 0.3]}, "q"),
        ({"q": [0.1, np.nan]}, "q"),
        ({"q": [0.1, 0.2], "v": [0.0]}, "v"),
        ({"q": [0.1, 0.2], "tau": [0.0, 0.0, 0.0]}, "tau"),
        ({"q": [0.1, 0.2], "on_non_equilibrium": "shout"}, "on_non_equilibrium"),
    ],
)
def test_bad_inputs_name_the_argument(kwargs: dict, argument: str) -> None:
    with pytest.raises(pinarm.InputError) as info:
        linearize(robot("planar_2r_point_mass"), **kwargs)
    assert info.value.argument == argument


def test_refuses_nq_ne_nv() -> None:
    r = robot("kinova")
    assert r.nq != r.nv
    with pytest.raises(pinarm.InputError, match="nq = nv") as info:
        linearize(r, r.neutral())
    assert info.value.argument == "robot"


def test_refuses_coulomb_friction() -> None:
    r = robot("planar_2r_point_mass")
    rough = with_force_elements(r, [ForceElementSpec("coulomb", ("joint1",), 0.5)])
    with pytest.raises(pinarm.InputError, match="Coulomb") as info:
        linearize(rough, rough.configuration("hanging"))
    assert info.value.argument == "robot"
