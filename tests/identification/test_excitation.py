"""The optimized Fourier excitation: its derivatives, rest start, limits, objective gradient,
condition number, and its use as a controller's reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import argument_error, limited, robot

from pinarm.control import ComputedTorque
from pinarm.errors import InputError, UnknownNameError
from pinarm.identification import base_columns, condition_number, excitation
from pinarm.identification.blas import one_blas_thread
from pinarm.identification.excitation import (
    ACCELERATION,
    OMEGA,
    REPORT_SAMPLES,
    Excitation,
    _Objective,
)
from pinarm.sim import simulate

PANDA = "panda_arm"
FEW = {"iterations": 4, "samples": 40, "constraint_samples": 60}


@pytest.fixture(scope="module")
def panda_excitation() -> Excitation:
    return excitation(robot(PANDA), harmonics=4, period=8.0, **FEW)


def test_derivatives_are_those_of_the_position(panda_excitation: Excitation) -> None:
    ex = panda_excitation
    t = np.linspace(0.0, ex.period, 37)
    q, v, a = ex(t)
    h = 1e-5
    assert np.allclose((ex(t + h)[0] - ex(t - h)[0]) / (2 * h), v, atol=1e-8)
    assert np.allclose((ex(t + h)[1] - ex(t - h)[1]) / (2 * h), a, atol=1e-7)
    for k in (0, 5, 36):  # the scalar fast path and the array path agree
        for scalar, row in zip(ex(float(t[k])), (q[k], v[k], a[k]), strict=True):
            assert np.allclose(scalar, row, atol=1e-14)
    one = ex(np.float64(1.5))
    assert [x.shape for x in one] == [(7,), (7,), (7,)]


def test_periodic_and_at_rest_at_the_start(panda_excitation: Excitation) -> None:
    ex = panda_excitation
    _, v0, a0 = ex(0.0)
    assert np.abs(v0).max() < 1e-12 and np.abs(a0).max() < 1e-12
    for x, y in zip(ex(0.0), ex(ex.period), strict=True):
        assert np.allclose(x, y, atol=1e-10)
    assert ex.period == 8.0 and ex.harmonics == 4 and ex.a.shape == ex.b.shape == (7, 4)
    assert math.isclose(ex.omega, 2 * math.pi / 8.0)
    assert np.allclose(ex(np.linspace(0, ex.period, 2001))[0].mean(axis=0), ex.q0, atol=1e-2)


def test_within_the_limits_on_a_fine_grid(panda_excitation: Excitation) -> None:
    ex = panda_excitation
    limits = robot(PANDA).limits
    t, q, v, a = ex.samples(1e-3)
    assert t.shape == (8000,) and q.shape == v.shape == a.shape == (8000, 7)
    span = limits.upper - limits.lower
    assert (q >= limits.lower + 0.05 * span - 1e-6).all()
    assert (q <= limits.upper - 0.05 * span + 1e-6).all()
    assert (np.abs(v) <= 0.95 * limits.velocity + 1e-6).all()
    assert (np.abs(a) <= ACCELERATION + 1e-5).all()


def test_condition_number_is_the_scaled_base_regressor_one(panda_excitation: Excitation) -> None:
    ex = panda_excitation
    r = robot(PANDA)
    t = np.arange(REPORT_SAMPLES) * (ex.period / REPORT_SAMPLES)
    base = base_columns(r)
    expected = condition_number(base.regressor(r, *ex(t)))
    assert math.isclose(ex.condition_number, expected, rel_tol=1e-9)
    assert ex.condition_number < ex.initial_condition_number
    assert ex.iterations == FEW["iterations"] and ex.seconds > 0


def test_objective_gradient_against_finite_differences() -> None:
    r = robot(PANDA)
    T, L = 6.0, 3
    objective = _Objective(r, base_columns(r), np.arange(24) * (T / 24), 2 * math.pi / T, L, 0.3)
    rng = np.random.default_rng(3)
    m = objective.N.shape[1]
    x = np.concatenate([0.3 * rng.standard_normal(7 * m), (r.limits.lower + r.limits.upper) / 2])
    with one_blas_thread():
        f, g = objective(x)
        assert math.isclose(math.exp(f), condition_number(_stack(objective, x)), rel_tol=1e-10)
        h = 1e-6
        for i in rng.choice(x.size, 6, replace=False):
            e = np.zeros_like(x)
            e[i] = h
            fd = (objective(x + e)[0] - objective(x - e)[0]) / (2 * h)
            assert abs(g[i] - fd) <= 1e-6 * max(1.0, abs(fd)), (i, g[i], fd)


def _stack(objective: _Objective, x: np.ndarray) -> np.ndarray:
    """The objective's W_b rebuilt from its parts, Coulomb columns smoothed as it smooths them."""
    r = objective.robot
    Q, V, A = objective.states(x)
    base = base_columns(r)
    W = base.regressor(r, Q, V, A)
    for column, i in enumerate(base.independent):
        if base.names[i].endswith(".f_c"):
            W[:, column] = np.tanh(W[:, column] * np.abs(V).ravel() / objective.smoothing)
    return W


def test_computed_torque_tracks_it(panda_excitation: Excitation) -> None:
    r = robot(PANDA)
    ex = panda_excitation
    controller = ComputedTorque(r, ex, 100.0, 20.0)
    q0, v0, _ = ex(0.0)
    traj = simulate(r, controller, q0, v0, 1.0, 2e-3)
    desired = ex(traj.t)[0]
    assert np.abs(traj.q - desired).max() < 1e-6
    assert np.abs(traj.v).max() > 0.05  # it moves


def test_progress_bar(capsys: pytest.CaptureFixture[str]) -> None:
    r = robot(PANDA)
    quiet = excitation(r, iterations=2, samples=20, constraint_samples=40)
    shown = excitation(r, iterations=2, samples=20, constraint_samples=40, progress=True)
    assert np.array_equal(quiet.a, shown.a) and shown.iterations == 2


def test_zero_iterations_is_the_scaled_random_start() -> None:
    r = robot(PANDA)
    ex = excitation(r, iterations=0, rng=1, samples=20, constraint_samples=40)
    assert ex.iterations == 0
    assert ex.condition_number == pytest.approx(ex.initial_condition_number, rel=0.05)
    assert ex.period == pytest.approx(2 * math.pi / OMEGA)
    other = excitation(r, iterations=0, rng=1, samples=20, constraint_samples=40)
    assert np.array_equal(ex.a, other.a) and np.array_equal(ex.b, other.b)


def test_bad_arguments() -> None:
    arguments = {"robot": robot(PANDA), "iterations": 0}
    for changes, name in (
        ({"harmonics": 1}, "harmonics"),
        ({"harmonics": 2.0}, "harmonics"),
        ({"period": -1.0}, "period"),
        ({"period": float("nan")}, "period"),
        ({"margin": 0.5}, "margin"),
        ({"margin": -0.1}, "margin"),
        ({"samples": 5}, "samples"),
        ({"samples": 0}, "samples"),
        ({"constraint_samples": 3}, "constraint_samples"),
        ({"iterations": -1}, "iterations"),
        ({"acceleration": -1.0}, "acceleration"),
        ({"acceleration": [1.0, 2.0]}, "acceleration"),
        ({"acceleration": [1.0] * 6 + [0.0]}, "acceleration"),
        ({"smoothing": 0.0}, "smoothing"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"progress": 1}, "progress"),
        ({"robot": robot("planar_2r")}, "robot"),
    ):
        assert argument_error(excitation, arguments, changes).argument == name, changes
    with pytest.raises(UnknownNameError, match="friction"):
        excitation(robot(PANDA), friction=("stiction",), iterations=0)
    ex = excitation(limited("planar_2r"), iterations=0, samples=20, constraint_samples=40)
    for bad in (float("nan"), np.zeros((2, 2)), "1"):
        with pytest.raises(InputError, match=r"^t:"):
            ex(bad)
