"""Workspace computed torque (MLS §5.4): straight tip paths, the effective dynamics, J checks."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot

from pinarm.control import ComputedTorque, Step, WorkspaceComputedTorque
from pinarm.errors import InputError, SingularityError
from pinarm.sim import simulate

THETA0 = np.array([-0.5, 1.8])
THETA1 = np.array([0.6, 1.1])


def line_distance(path: np.ndarray, start: np.ndarray, goal: np.ndarray) -> float:
    d = (goal - start) / np.linalg.norm(goal - start)
    rel = path - start
    return float(np.linalg.norm(rel - np.outer(rel @ d, d), axis=1).max())


def test_tip_path_straight_in_workspace_curved_in_joint_space() -> None:
    """MLS Example 4.8: workspace CT < 1e-6 m from the line, joint-space CT > 1 cm."""
    r = robot("planar_2r")
    x0, x1 = r.tip_position(THETA0)[:2], r.tip_position(THETA1)[:2]
    workspace = WorkspaceComputedTorque(r, Step(x0, x1), 100.0, 10.0)
    joint = ComputedTorque(r, Step(THETA0, THETA1), 100.0, 10.0)
    tw = simulate(r, workspace, THETA0, np.zeros(2), 2.0, 1e-3)
    tj = simulate(r, joint, THETA0, np.zeros(2), 2.0, 1e-3)
    assert line_distance(tw.tip[:, :2], x0, x1) < 1e-6
    assert line_distance(tj.tip[:, :2], x0, x1) > 1e-2
    assert np.linalg.norm(tw.tip[-1, :2] - x1) < 1e-4


def test_workspace_error_obeys_the_linear_equation() -> None:
    """e = x − x_d: ë + Kv ė + Kp e = 0 with Kv² = 4 Kp → e(t) = (e0 + (ė0 + ω e0) t) e^{−ωt}."""
    r = robot("planar_2r")
    x1 = r.tip_position(THETA1)[:2]
    controller = WorkspaceComputedTorque(r, x1, 64.0, 16.0)
    trajectory = simulate(r, controller, THETA0, np.zeros(2), 1.5, 1e-3)
    e = trajectory.tip[:, :2] - x1
    t = trajectory.t[:, None]
    assert np.abs(e - (e[0] + 8.0 * e[0] * t) * np.exp(-8.0 * t)).max() < 1e-7


def test_torque_equals_the_effective_dynamics_form() -> None:
    """τ = Jᵀ (M̃ ẍ* + C̃ ẋ + Ñ) with M̃, C̃, Ñ of eq. (4.55)."""
    r = robot("planar_2r").with_gravity([0.0, -9.81, 0.0])
    x_d = np.array([0.9, 0.8])
    controller = WorkspaceComputedTorque(r, x_d, [50.0, 80.0], 12.0)
    rng = np.random.default_rng(2)
    for _ in range(5):
        q = np.array([rng.uniform(-2, 2), rng.uniform(0.3, 2.5)])
        v = rng.normal(size=2)
        M_t, C_t, N_t = controller.effective_dynamics(q, v)
        x, xdot = controller.workspace_state(q, v)
        J = r.tip_jacobian(q)[:2]
        assert np.allclose(x, r.tip_position(q)[:2]) and np.allclose(xdot, J @ v)
        command = -12.0 * xdot - np.diag([50.0, 80.0]) @ (x - x_d)
        expected = J.T @ (M_t @ command + C_t @ xdot + N_t)
        assert np.allclose(controller(0.0, q, v), expected, rtol=1e-9, atol=1e-9)
        assert np.all(np.linalg.eigvalsh(M_t) > 0)  # Lemma 4.11, property 1


def test_default_axes_and_non_square_jacobians() -> None:
    assert WorkspaceComputedTorque(robot("planar_2r"), [1.0, 0.5], 1.0, 1.0).axes == (0, 1)
    assert WorkspaceComputedTorque(robot("elbow_3r"), [0.3, 0.3, 0.5], 1.0, 1.0).axes == (0, 1, 2)
    with pytest.raises(SingularityError) as info:
        WorkspaceComputedTorque(robot("scara"), [0.5, 0.3, 0.0], 1.0, 1.0)
    assert info.value.quantity == "J(q)"
    with pytest.raises(SingularityError):
        WorkspaceComputedTorque(robot("planar_2r"), [1.0, 0.5, 0.0], 1.0, 1.0, axes=(0, 1, 2))
    with pytest.raises(InputError) as info:
        WorkspaceComputedTorque(robot("planar_2r"), [1.0, 0.5], 1.0, 1.0, axes=(0, 4))
    assert info.value.argument == "axes"


def test_singular_jacobian_is_refused() -> None:
    r = robot("planar_2r")
    controller = WorkspaceComputedTorque(r, [1.0, 0.5], 10.0, 5.0)
    with pytest.raises(SingularityError) as info:
        controller(0.0, np.array([0.3, 0.0]), np.zeros(2))  # arm stretched: θ2 = 0
    assert info.value.quantity == "J(q)"
    assert np.array_equal(info.value.state, [0.3, 0.0])
