"""References: values, derivatives by finite differences, shapes and their errors."""

from __future__ import annotations

import itertools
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
    Waypoints,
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


TIMES = np.array([0.5, 1.0, 2.5, 3.0, 4.2])
POSITIONS = np.array(
    [[0.0, 1.0, -0.5], [1.0, 0.0, 0.2], [0.5, 2.0, 0.2], [2.0, 2.0, -1.0], [0.3, -0.4, 0.0]]
)


def knots(reference: Waypoints) -> np.ndarray:
    return np.unique(reference.spline.t)


@pytest.mark.parametrize("kind", ["quintic", "cubic"])
def test_waypoints_pass_through_and_rest_at_both_ends(kind: str) -> None:
    reference = Waypoints(TIMES, POSITIONS, kind=kind)
    assert (reference.nq, reference.nv, reference.kind) == (3, 3, kind)
    for t, p in zip(TIMES, POSITIONS, strict=True):
        assert np.allclose(reference(t)[0], p, rtol=0, atol=1e-14)
    for t, p in (
        (TIMES[0], POSITIONS[0]),
        (0.0, POSITIONS[0]),
        (TIMES[-1], POSITIONS[-1]),
        (9.0, POSITIONS[-1]),
    ):
        q, v, a = reference(t)
        assert np.array_equal(q, p) and not v.any() and not a.any()
    # just inside the ends q − p, v and a vanish like h³, h² and h (zero v and a, finite jerk)
    for end, sign, p in ((TIMES[0], 1.0, POSITIONS[0]), (TIMES[-1], -1.0, POSITIONS[-1])):
        near, nearer = reference(end + sign * 1e-3), reference(end + sign * 1e-4)
        for order, (x, y) in enumerate(zip(near, nearer, strict=True)):
            offset = p if order == 0 else 0.0
            ratio = np.abs(x - offset).max() / np.abs(y - offset).max()
            assert ratio == pytest.approx(10.0 ** (3 - order), rel=0.05)


@pytest.mark.parametrize("kind", ["quintic", "cubic"])
def test_waypoints_derivatives_and_continuity(kind: str) -> None:
    reference = Waypoints(TIMES, POSITIONS, kind=kind)
    inside = np.linspace(TIMES[0] + 0.01, TIMES[-1] - 0.01, 37)
    check_derivatives(reference, inside, h=1e-6, tol=1e-5)
    # position, velocity and acceleration are continuous at every knot (C²)
    for knot in knots(reference)[1:-1]:
        left, right = reference(knot - 1e-9), reference(knot + 1e-9)
        for x, y in zip(left, right, strict=True):
            assert np.allclose(x, y, rtol=0, atol=1e-5)
    # the power-basis evaluation against scipy's B-spline
    for t in inside:
        for order, value in enumerate(reference(t)):
            assert np.allclose(value, reference.spline(t, nu=order), rtol=0, atol=1e-11)


@pytest.mark.parametrize(("kind", "degree"), [("quintic", 5), ("cubic", 3)])
def test_waypoints_are_piecewise_polynomials_of_their_degree(kind: str, degree: int) -> None:
    """With the C² joins and the end conditions, this pins the spline down (an independent
    check of the interpolant: a least-squares fit of that degree reproduces each piece)."""
    reference = Waypoints(TIMES, POSITIONS, kind=kind)
    edges = knots(reference)
    assert len(edges) == len(TIMES) + (0 if kind == "quintic" else 2)
    for a, b in itertools.pairwise(edges):
        s = np.linspace(a, b, degree + 4)[1:-1]
        values = np.array([reference(t)[0] for t in s])
        fit = np.polynomial.polynomial.Polynomial.fit(s, values[:, 0], degree)
        assert np.abs(fit(s) - values[:, 0]).max() < 1e-12
        lower = np.polynomial.polynomial.Polynomial.fit(s, values[:, 0], degree - 1)
        assert np.abs(lower(s) - values[:, 0]).max() > 1e-9  # and not of a lower one


def test_two_waypoints_quintic_is_the_minimum_jerk_quintic() -> None:
    start, goal = np.array([0.0, 1.0]), np.array([1.0, -1.0])
    waypoints = Waypoints([0.5, 2.5], [start, goal])
    quintic = Quintic(start, goal, duration=2.0, t0=0.5)
    for t in np.linspace(0.0, 3.0, 31):
        for x, y in zip(waypoints(t), quintic(t), strict=True):
            assert np.allclose(x, y, rtol=0, atol=1e-13)
    cubic = Waypoints([0.5, 2.5], [start, goal], kind="cubic")  # extra knots at 1/3 and 2/3
    assert np.allclose(knots(cubic), [0.5, 0.5 + 2 / 3, 0.5 + 4 / 3, 2.5])
    assert np.allclose(cubic(1.5)[0], (start + goal) / 2)  # symmetric data, symmetric knots
    check_derivatives(cubic, [0.7, 1.2, 1.6, 2.3], tol=1e-5)


def test_waypoints_drive_a_controller() -> None:
    r = robot("planar_2r")
    reference = Waypoints([0.0, 1.0, 2.0], [[0.0, 0.0], [0.5, -0.3], [1.0, 0.2]])
    assert as_reference(reference, 2) is reference
    tau = ComputedTorque(r, reference, 10.0, 5.0)(0.7, np.zeros(2), np.zeros(2))
    assert tau.shape == (2,) and np.isfinite(tau).all()


@pytest.mark.parametrize(
    ("times", "positions", "kind", "argument"),
    [
        ([0.0, 1.0, 1.0], [[0.0], [1.0], [2.0]], "quintic", "times"),  # repeated time
        ([0.0, 2.0, 1.0], [[0.0], [1.0], [2.0]], "quintic", "times"),  # decreasing
        ([0.0], [[0.0]], "quintic", "times"),  # one waypoint
        ([[0.0, 1.0]], [[0.0], [1.0]], "quintic", "times"),  # 2-D times
        ([0.0, np.nan], [[0.0], [1.0]], "quintic", "times"),
        ([0.0, 1.0], [[0.0], [1.0], [2.0]], "quintic", "positions"),  # rows ≠ times
        ([0.0, 1.0], [0.0, 1.0], "quintic", "positions"),  # 1-D positions
        ([0.0, 1.0], np.zeros((2, 0)), "quintic", "positions"),
        ([0.0, 1.0], [[0.0], [np.inf]], "quintic", "positions"),
        ([0.0, 1.0], [["a"], ["b"]], "quintic", "positions"),
        ([0.0, 1.0], [[0.0], [1.0]], "linear", "kind"),
    ],
)
def test_waypoints_refuse_bad_input(times, positions, kind: str, argument: str) -> None:
    with pytest.raises(InputError) as info:
        Waypoints(times, positions, kind=kind)
    assert info.value.argument == argument
