"""classify: hyperbolicity, the indirect method's verdicts and the tolerances."""

from __future__ import annotations

import numpy as np
import pytest

import pinarm
from pinarm.analysis import classify


def test_center_of_an_undamped_oscillator() -> None:
    s = classify([[0.0, 1.0], [-4.0, 0.0]])
    assert not s.hyperbolic and not s.hartman_grobman
    assert s.classification == "center"
    assert not s.indirect_method_conclusive
    assert s.linear_classification == "marginally stable"
    assert np.allclose(np.sort(s.eigenvalues.imag), [-2, 2])


def test_damped_oscillator_is_stable() -> None:
    s = classify([[0.0, 1.0], [-4.0, -0.5]])
    assert s.hyperbolic and s.hartman_grobman and s.indirect_method_conclusive
    assert s.classification == "stable"
    assert s.linear_classification == "asymptotically stable"
    assert s.spectral_abscissa == pytest.approx(-0.25)


def test_saddle_is_unstable() -> None:
    s = classify(np.diag([-1.0, 2.0]))
    assert s.classification == "unstable" and s.hyperbolic


def test_unstable_with_a_center_part_is_still_decided() -> None:
    A = np.zeros((4, 4))
    A[:2, :2] = [[0, 1], [-1, 0]]
    A[2:, 2:] = np.diag([1.0, -1.0])
    s = classify(A)
    assert not s.hyperbolic and not s.hartman_grobman
    assert s.classification == "unstable" and s.indirect_method_conclusive


def test_zero_eigenvalue_and_jordan_block() -> None:
    s = classify([[0.0, 1.0], [0.0, 0.0]])  # double integrator
    assert s.classification == "inconclusive"
    assert s.linear_classification == "unstable"  # t growth of the Jordan block
    s = classify(np.diag([0.0, -1.0]))
    assert s.classification == "inconclusive"
    assert s.linear_classification == "marginally stable"


def test_tolerance_is_relative_to_the_spectral_radius() -> None:
    big = 1e6
    s = classify([[0.0, 1.0], [-(big**2), -1e-4]])  # Re λ = −5e-5, ρ = 1e6: on the axis
    assert not s.hyperbolic
    assert classify([[0.0, 1.0], [-(big**2), -1e-4]], rtol=1e-12).hyperbolic


@pytest.mark.parametrize("A", [[[1.0, 2.0]], [[np.nan]], "A", np.zeros((0, 0))])
def test_bad_matrix(A: object) -> None:
    with pytest.raises(pinarm.InputError) as info:
        classify(A)
    assert info.value.argument == "A"
