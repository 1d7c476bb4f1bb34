"""Controllability, LQR, pole placement, state feedback; the uncontrollable Pendubot."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from helpers import robot

import pinarm
from pinarm.analysis import (
    StateFeedback,
    UncontrollableError,
    controllability,
    forced_equilibrium,
    linearize,
    lqr,
    place,
)

DOUBLE_INTEGRATOR = (np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]))


def test_controllability_of_a_double_integrator() -> None:
    c = controllability(*DOUBLE_INTEGRATOR)
    assert c.rank == 2 and c.controllable and c.pbh_rank == 2
    assert np.allclose(c.matrix, [[0, 1], [1, 0]])
    assert c.condition == pytest.approx(1.0)


def test_uncontrollable_pair() -> None:
    A = np.diag([-1.0, 2.0])
    B = np.array([[1.0], [0.0]])
    c = controllability(A, B)
    assert c.rank == 1 and not c.controllable and c.condition == np.inf
    with pytest.raises(UncontrollableError) as info:
        place(A, B, [-1.0, -2.0])
    assert isinstance(info.value, pinarm.PinarmError)
    assert info.value.argument == "(A, B)" and info.value.rank == 1 and info.value.n == 2


def test_pendubot_loses_controllability_with_link_1_horizontal() -> None:
    r = robot("pendubot")
    q = np.array([0.0, np.pi / 2])
    lin = linearize(r, q, np.zeros(2), forced_equilibrium(r, q))
    assert controllability(lin.A, lin.B).rank == 2
    with pytest.raises(UncontrollableError):
        place(lin.A, lin.B, [-1.0, -2.0, -3.0, -4.0])
    up = linearize(r, r.configuration("upright"))
    assert controllability(up.A, up.B).controllable


def test_staircase_rank_where_the_kalman_matrix_fails() -> None:
    """The Panda (n = 18) is controllable (fully actuated) but 𝒞's SVD rank says otherwise."""
    r = robot("panda")
    q = r.random_configuration(np.random.default_rng(0))
    lin = linearize(r, q)
    c = controllability(lin.A, lin.B)
    assert c.controllable and c.rank == 18 and c.pbh_rank == 18
    assert c.matrix_rank < 18


def test_place_assigns_the_poles() -> None:
    r = robot("pendubot")
    lin = linearize(r, r.configuration("upright"))
    poles = np.array([-2.0, -3.0, -1.0 + 1.0j, -1.0 - 1.0j])
    K = place(lin.A, lin.B, poles)
    assert K.shape == (1, 4)
    eig = np.linalg.eigvals(lin.A - lin.B @ K)
    assert np.allclose(np.sort_complex(eig), np.sort_complex(poles), atol=1e-8)


def test_lqr_solves_the_riccati_equation() -> None:
    A, B = DOUBLE_INTEGRATOR
    Q, R = np.diag([4.0, 1.0]), np.array([[0.5]])
    d = lqr(A, B, Q, R)
    residual = A.T @ d.P + d.P @ A - d.P @ B @ np.linalg.solve(R, B.T) @ d.P + Q
    assert np.abs(residual).max() < 1e-10
    assert np.allclose(d.P, scipy.linalg.solve_continuous_are(A, B, Q, R))
    assert (d.closed_loop_eigenvalues.real < 0).all()
    assert np.allclose(lqr(A, B, [4.0, 1.0], 0.5).K, d.K)


def test_state_feedback_wraps_angles() -> None:
    r = robot("pendubot")
    lin = linearize(r, r.configuration("upright"))
    K = np.array([[1.0, 2.0, 3.0, 4.0]])
    fb = StateFeedback.about(lin, K, wrap=[True, True])
    q = lin.q0 + np.array([2 * np.pi + 0.1, 0.0])
    assert fb(0.0, q, np.zeros(2)) == pytest.approx(lin.u0 - 0.1)
    sat = StateFeedback.about(lin, 100 * K, saturation=5.0)
    assert np.abs(sat(0.0, lin.q0 + 1.0, np.zeros(2))).max() == pytest.approx(5.0)


@pytest.mark.parametrize(
    ("A", "B", "argument"),
    [
        (np.zeros((2, 3)), np.zeros((2, 1)), "A"),
        (np.eye(2), np.zeros((3, 1)), "B"),
        (np.eye(2), np.full((2, 1), np.inf), "B"),
    ],
)
def test_bad_shapes(A: np.ndarray, B: np.ndarray, argument: str) -> None:
    with pytest.raises(pinarm.InputError) as info:
        controllability(A, B)
    assert info.value.argument == argument


def test_bad_poles_and_weights() -> None:
    A, B = DOUBLE_INTEGRATOR
    with pytest.raises(pinarm.InputError) as info:
        place(A, B, [-1.0])
    assert info.value.argument == "poles"
    with pytest.raises(pinarm.InputError) as info:
        lqr(A, B, Q=np.eye(2), R=-1.0)
    assert info.value.argument == "R"
    with pytest.raises(pinarm.InputError) as info:
        lqr(A, B, Q=np.ones((3, 3)))
    assert info.value.argument == "Q"
