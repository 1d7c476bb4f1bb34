"""Pseudo-inertia matrices (Wensing, Kim, Slotine 2018) and the bodies' scales."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot

import pinarm
from pinarm.identification import pseudo_inertia
from pinarm.identification.physical import body_scales, check_physical, smallest_eigenvalues


def _inertial(r: pinarm.Robot) -> np.ndarray:
    return np.concatenate(
        [r.model.inertias[j].toDynamicParameters() for j in range(1, r.model.njoints)]
    )


def test_pseudo_inertia_is_pinocchios() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        # five point masses: J = Σ_i m_i [x_i; 1][x_i; 1]ᵀ by hand (Σ = ∫ x xᵀ dm)
        points, masses = rng.uniform(-0.2, 0.2, (5, 3)), rng.uniform(0.1, 1.0, 5)
        lifted = np.hstack([points, np.ones((5, 1))])
        J = (masses[:, None, None] * lifted[:, :, None] * lifted[:, None, :]).sum(axis=0)
        m, c = masses.sum(), masses @ points / masses.sum()
        I_c = sum(
            mi * ((p - c) @ (p - c) * np.eye(3) - np.outer(p - c, p - c))
            for mi, p in zip(masses, points, strict=True)
        )
        pi = np.array(pin.Inertia(m, c, I_c).toDynamicParameters())
        assert np.allclose(pseudo_inertia(pi), J, atol=1e-14)
        expected = pin.PseudoInertia.FromDynamicParameters(pi).toMatrix()
        assert np.allclose(pseudo_inertia(pi), expected, atol=1e-14)


def test_positive_definite_exactly_for_physical_bodies() -> None:
    """A rod's inertia is physical; break the triangle inequality I_zz <= I_xx + I_yy and J is
    no longer positive definite (a mass distribution cannot have it)."""
    rod = pin.Inertia(2.0, np.array([0.1, 0.0, 0.0]), np.diag([0.001, 0.02, 0.02]))
    pi = np.array(rod.toDynamicParameters())
    assert np.linalg.eigvalsh(pseudo_inertia(pi))[0] > 0
    broken = pin.Inertia(2.0, np.array([0.1, 0.0, 0.0]), np.diag([0.001, 0.002, 0.02]))
    assert np.linalg.eigvalsh(pseudo_inertia(np.array(broken.toDynamicParameters())))[0] < 0
    pi[0] = -1.0
    assert np.linalg.eigvalsh(pseudo_inertia(pi))[0] < 0


def test_scales_and_distance_to_the_boundary() -> None:
    panda = robot("panda_arm")
    inertial = _inertial(panda)
    scales = body_scales(panda, inertial)
    assert scales.names[0] == "panda_link1"
    assert np.allclose(scales.mass, [panda.model.inertias[j].mass for j in range(1, 8)])
    assert (scales.length >= 0.01).all() and (scales.length < 0.5).all()
    assert scales.parameters().shape == (70,)
    smallest = smallest_eigenvalues(panda, inertial, scales)
    # every nominal link is physical; link 2 is the closest to the boundary (2.75e-5 of its
    # scale), far above the consistent method's margin of 1e-6
    assert (smallest > 1e-6).all() and int(np.argmin(smallest)) == 1
    # a massless body gets the mean mass and the smallest length
    massless = inertial.copy()
    massless[10:20] = 0.0
    fallback = body_scales(panda, massless)
    assert fallback.mass[1] == pytest.approx(np.delete(scales.mass, 1).mean())
    assert fallback.length[1] == 0.01


def test_check_physical_names_the_body() -> None:
    panda = robot("panda_arm")
    inertial = _inertial(panda)
    check_physical(panda, inertial, "prior")
    inertial[40 + 4] = 10.0  # panda_link5's I_xx beyond I_yy + I_zz
    with pytest.raises(pinarm.InputError) as error:
        check_physical(panda, inertial, "prior")
    assert error.value.argument == "prior" and "panda_link5" in str(error.value)
    with pytest.raises(pinarm.InputError) as error:
        pseudo_inertia(np.zeros(9))
    assert error.value.argument == "pi_body"
