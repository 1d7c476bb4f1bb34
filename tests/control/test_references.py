"""References: values, derivatives by finite differences, shapes and their errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import robot

from pinarm.control import (
    Analytic,
    ComputedTorque,
    Constant,
    Quintic,
    Sinusoid,
    Step,
    as_reference,
    notes_reference,
)
from pinarm.errors import InputError


def check_derivatives(reference, times, h: float = 1e-6, tol: float = 1e-7) -> None:
    for t in times:
        q_m, v_m, _ = reference(t - h)
        q_p, v_p, _ = reference(t + h)
        _, v, a = reference(t)
        assert np.allclose((q_p - q_m) / (2 * h), v, atol=tol)
        assert np.allclose((v_p - v_m) / (2 * h), a, atol=tol)


def test_notes_reference() -> None:
    reference = notes_reference()
    q, v, a = reference(1.0)
    assert np.allclose(q, [math.sin(1), 0.5 * math.cos(1)], rtol=0, atol=1e-16)
    assert np.allclose(v, [math.cos(1), -0.5 * math.sin(1)], rtol=0, atol=1e-16)
    assert np.allclose(a, [-math.sin(1), -0.5 * math.cos(1)], rtol=0, atol=1e-16)
    # the notes' §20.3 rounding: θ_d(1) = (0.841, 0.270), θ̇_d(1) = (0.540, −0.420)
    assert np.round(q, 3).tolist() == [0.841, 0.270]
    assert np.round(v, 3).tolist() == [0.540, -0.421]  # the notes print −0.420: −0.4207
    check_derivatives(reference, [0.0, 0.7, 2.5])


def test_sinusoid_equals_the_notes_reference() -> None:
    sinusoid = Sinusoid([1.0, 0.5], 1.0, [0.0, math.pi / 2])
    notes = notes_reference()
    for t in (0.0, 0.3, 4.0):
        for x, y in zip(sinusoid(t), notes(t), strict=True):
            assert np.allclose(x, y, rtol=0, atol=1e-15)
    check_derivatives(Sinusoid([0.3, -0.2], [2.0, 0.5], [0.1, 0.0], [1.0, -1.0]), [0.2, 1.9])


def test_quintic_boundary_conditions_and_derivatives() -> None:
    start, goal = np.array([0.0, 1.0]), np.array([1.0, -1.0])
    reference = Quintic(start, goal, duration=2.0, t0=0.5)
    for t, expected in ((0.0, start), (0.5, start), (2.5, goal), (9.0, goal)):
        q, v, a = reference(t)
        assert np.allclose(q, expected) and not v.any() and not a.any()
    q, v, a = reference(1.5)  # midpoint: half way, peak velocity 15/8 Δ/T, zero acceleration
    assert np.allclose(q, (start + goal) / 2)
    assert np.allclose(v, 15 / 8 * (goal - start) / 2.0)
    assert np.allclose(a, 0.0, atol=1e-15)
    check_derivatives(reference, [0.7, 1.2, 2.1], tol=1e-6)
    with pytest.raises(InputError) as info:
        Quintic(start, goal, duration=0.0)
    assert info.value.argument == "duration"
    with pytest.raises(InputError) as info:
        Quintic(start, [1.0, 2.0, 3.0], duration=1.0)
    assert info.value.argument == "goal"


def test_step_and_constant() -> None:
    step = Step([0.0, 0.0], [1.0, 2.0], at=0.5)
    assert step(0.49)[0].tolist() == [0.0, 0.0]
    assert step(0.5)[0].tolist() == [1.0, 2.0]
    assert not step(1.0)[1].any() and not step(1.0)[2].any()
    constant = Constant([0.3, 0.4])
    q, v, a = constant(12.0)
    assert q.tolist() == [0.3, 0.4] and not v.any() and not a.any()
    assert not q.flags.writeable
    assert Constant([1.0, 0.0], nv=1)(0.0)[1].shape == (1,)


def test_analytic_reference_checks_its_functions() -> None:
    bad = Analytic(lambda t: np.zeros(3), lambda t: np.zeros(2), lambda t: np.zeros(2), nq=2)
    with pytest.raises(InputError) as info:
        bad(0.0)
    assert info.value.argument == "reference"
    with pytest.raises(InputError) as info:
        Analytic(lambda t: np.zeros(2), "v", lambda t: np.zeros(2), nq=2)
    assert info.value.argument == "velocity"


def test_as_reference_forms_and_errors() -> None:
    assert isinstance(as_reference([0.1, 0.2], 2), Constant)
    plain = as_reference(lambda t: (np.zeros(2), np.zeros(2), np.zeros(2)), 2)
    assert plain(1.0)[0].shape == (2,)
    with pytest.raises(InputError) as info:
        as_reference(lambda t: (np.zeros(3), np.zeros(2), np.zeros(2)), 2)
    assert info.value.argument == "reference"
    with pytest.raises(InputError) as info:
        as_reference(lambda t: np.zeros(2), 2)
    assert info.value.argument == "reference"
    with pytest.raises(InputError) as info:
        as_reference(Constant([0.0, 0.0, 0.0]), 2)
    assert info.value.argument == "reference"
    with pytest.raises(InputError) as info:
        as_reference([0.0, 0.0, 0.0], 2)
    assert info.value.argument == "reference"
    with pytest.raises(InputError) as info:
        as_reference("sin", 2)
    assert info.value.argument == "reference"


def test_reference_turning_bad_later_is_refused_by_the_controller() -> None:
    r = robot("planar_2r")

    def drifting(t: float):
        n = 2 if t < 1.0 else 3
        return np.zeros(n), np.zeros(2), np.zeros(2)

    controller = ComputedTorque(r, drifting, 10.0, 5.0)
    controller(0.5, np.zeros(2), np.zeros(2))
    with pytest.raises(InputError) as info:
        controller(1.5, np.zeros(2), np.zeros(2))
    assert info.value.argument == "reference"
