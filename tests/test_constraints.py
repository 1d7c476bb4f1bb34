"""The slot of MLS §6.3: h, ∇h, ∇ḣ q̇ against the printed forms and finite differences; the
parameterization f(s), J, J̇; the printed J's slip; unreachable points; the reduced model."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import pinarm
from pinarm.constraints import (
    Slot,
    UnreachableError,
    printed_gradient,
    printed_h,
    printed_jacobian,
    reduced_dynamics,
)
from pinarm.errors import InputError, PinarmError, SingularityError
from pinarm.sim.constrained import ConstrainedDynamics

STEP = 1e-6
S_GRID = np.linspace(-0.4, 0.4, 9)


@functools.cache
def arm() -> pinarm.Robot:
    return pinarm.load("planar_2r")


@functools.cache
def slots() -> tuple[Slot, ...]:
    return (
        Slot(arm(), (1.2, 0.0), math.pi / 3),
        Slot(arm(), (1.2, 0.0), math.pi / 3, elbow="up"),
        Slot(arm(), (0.6, 0.5), -0.4),
        Slot(pinarm.load("planar_2r_point_mass"), (1.0, 0.3), 2.0),
    )


@pytest.mark.parametrize("index", range(4))
def test_f_puts_the_tip_on_the_slot(index: int) -> None:
    slot = slots()[index]
    for s in S_GRID:
        q = slot.f(s)
        assert abs(slot.value(q)[0]) < 1e-12
        assert np.allclose(slot.robot.tip_position(q)[:2], slot.position(s), atol=1e-12)
        assert slot.coordinate(q) == pytest.approx(s, abs=1e-12)


@pytest.mark.parametrize("index", range(4))
def test_jacobian_and_its_derivative_match_finite_differences(index: int) -> None:
    slot = slots()[index]
    for s in S_GRID:
        J = slot.jacobian(s)
        fd = (slot.f(s + STEP) - slot.f(s - STEP)) / (2 * STEP)
        assert np.max(np.abs(J - fd)) < 1e-7
        d2f_fd = (slot.jacobian(s + STEP) - slot.jacobian(s - STEP)) / (2 * STEP)
        assert np.max(np.abs(slot.at(s).d2f - d2f_fd)) < 1e-6
        assert np.allclose(slot.jacobian_dot(s, 0.7), 0.7 * slot.at(s).d2f, atol=1e-14)
        q, v = slot.state(s, 0.7)
        assert slot.coordinate_rate(q, v) == pytest.approx(0.7, abs=1e-12)
        assert abs(float(slot.gradient(q)[0] @ v)) < 1e-12  # tangent to the slot


def test_gradients_against_the_printed_forms_and_finite_differences() -> None:
    slot = slots()[0]
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 2)
        v = rng.uniform(-2, 2, 2)
        assert slot.value(q)[0] == pytest.approx(printed_h(slot, q), abs=1e-12)
        grad = slot.gradient(q)
        assert grad.shape == (1, 2)
        assert np.max(np.abs(grad[0] - printed_gradient(slot, q))) < 1e-12
        fd = np.array(
            [
                (slot.value(q + STEP * e)[0] - slot.value(q - STEP * e)[0]) / (2 * STEP)
                for e in np.eye(2)
            ]
        )
        assert np.max(np.abs(grad[0] - fd)) < 1e-8
        dgrad = (slot.gradient(q + STEP * v) - slot.gradient(q - STEP * v))[0] / (2 * STEP)
        assert slot.gradient_dot_v(q, v)[0] == pytest.approx(float(dgrad @ v), abs=1e-7)
        h, G, Gdot_v = slot.evaluate(q, v)
        assert h[0] == pytest.approx(slot.value(q)[0], abs=1e-15)
        assert np.allclose(G, grad, atol=1e-15)
        assert Gdot_v[0] == pytest.approx(slot.gradient_dot_v(q, v)[0], abs=1e-15)


def test_printed_jacobian_lacks_a_square() -> None:
    slot = slots()[0]
    for s in (-0.3, 0.0, 0.3):
        printed = printed_jacobian(slot, s)
        correct = slot.jacobian(s)
        assert printed[1] == pytest.approx(correct[1], abs=1e-12)  # second entry as printed
        assert abs(printed[0] - correct[0]) > 1e-2
    # at s = 0: R² = 1.44, u = (1.44 + 1 − 0.64)/(2·1.2) = 0.75, dφ/ds = sin α / l and
    # du/ds = (s + l cos α)(R² − l1² + l2²)/(2 l1 R³) = 0.6 · 1.08 / (2 · 1.2³)
    u = 0.75
    du = 0.6 * (1.44 - 1 + 0.64) / (2 * 1.2**3)
    expected = math.sin(math.pi / 3) / 1.2 - du / math.sqrt(1 - u * u)
    assert slot.jacobian(0.0)[0] == pytest.approx(expected, abs=1e-12)


def test_f_as_printed() -> None:
    """θ1 = tan⁻¹(s sin α / (l + s cos α)) + cos⁻¹(...), θ2 = π + cos⁻¹(...), l = 1.2."""
    slot = slots()[0]
    l1, l2, l0, a = 1.0, 0.8, 1.2, math.pi / 3
    for s in S_GRID:
        R2 = s * s + 2 * l0 * s * math.cos(a) + l0 * l0
        theta1 = math.atan(s * math.sin(a) / (l0 + s * math.cos(a))) + math.acos(
            (R2 + l1 * l1 - l2 * l2) / (2 * l1 * math.sqrt(R2))
        )
        theta2 = math.pi + math.acos((l1 * l1 + l2 * l2 - R2) / (2 * l1 * l2))
        assert np.allclose(slot.f(s), [theta1, theta2], atol=1e-12)


def test_unreachable_and_singular_points() -> None:
    slot = slots()[0]
    with pytest.raises(UnreachableError) as info:
        slot.f(2.0)
    error = info.value
    assert isinstance(error, PinarmError)
    assert error.argument == "s" and error.value == 2.0
    assert error.reach == pytest.approx((0.2, 1.8))
    assert error.distance > 1.8
    with pytest.raises(UnreachableError):
        slot.jacobian(-5.0)
    # the slot meets the circle R = l1 + l2 = 1.8: s² + 1.2 s + 1.44 = 3.24
    s_edge = (-1.2 + math.sqrt(1.44 + 4 * 1.8)) / 2
    slot.f(s_edge)  # reachable, arm stretched
    with pytest.raises(SingularityError):
        slot.jacobian(s_edge)


def test_bad_arguments() -> None:
    with pytest.raises(InputError):
        Slot(pinarm.load("elbow_3r"))
    with pytest.raises(InputError):
        Slot(arm(), (1.2,), 0.5)
    with pytest.raises(InputError):
        Slot(arm(), elbow="sideways")
    with pytest.raises(InputError):
        Slot(arm(), angle=float("nan"))
    with pytest.raises(InputError):
        slots()[0].f("0.1")
    with pytest.raises(InputError):
        slots()[0].value(np.zeros(3))
    with pytest.raises(InputError):
        printed_jacobian(slots()[2], 0.0)


def test_reduced_dynamics_agree_with_the_constrained_dynamics() -> None:
    """q̈ = J s̈ + J̇ ṡ with s̈ from eq. (4.62) equals the Gauss/KKT acceleration."""
    robot = arm()
    slot = slots()[0]
    dynamics = ConstrainedDynamics(robot, slot, baumgarte=0.0)
    rng = np.random.default_rng(4)
    for s in S_GRID:
        sdot = rng.uniform(-1, 1)
        tau = rng.uniform(-5, 5, 2)
        reduced = reduced_dynamics(robot, slot, s, sdot)
        point = slot.at(s)
        assert abs(reduced.M - float(point.J @ robot.M(point.q) @ point.J)) < 1e-12
        sddot = reduced.acceleration(sdot, tau)
        a, _, _ = dynamics(reduced.q, reduced.v, tau)
        assert np.max(np.abs(a - (point.J * sddot + point.d2f * sdot * sdot))) < 1e-8
