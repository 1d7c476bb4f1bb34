"""The notes' §19 law u = −K x: its lag on a moving reference, regulation of a set-point."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import robot

from pinarm.control import NaiveStateFeedback, notes_reference
from pinarm.errors import InputError
from pinarm.sim import simulate


def test_lags_the_notes_reference_as_the_linear_analysis_predicts() -> None:
    r = robot("planar_2r_point_mass")
    reference = notes_reference()
    controller = NaiveStateFeedback.from_gains(r, reference, 100.0, 20.0)
    trajectory = simulate(r, controller, [0.0, 0.0], [0.0, 0.0], 10.0 + 2 * math.pi, 2e-3)
    H = 100.0 / (100.0 - 1.0 + 20.0j)  # θ = H θ_d at ω = 1 rad/s
    steady = trajectory.t >= 10.0
    e = trajectory.q[steady] - np.array([reference(t)[0] for t in trajectory.t[steady]])
    amplitude = np.abs(e).max(axis=0)
    assert amplitude == pytest.approx([abs(1 - H), 0.5 * abs(1 - H)], rel=5e-3)


def test_regulates_a_set_point() -> None:
    r = robot("planar_2r_point_mass")
    K = np.hstack([np.diag([40.0, 60.0]), np.diag([12.0, 15.0])])
    controller = NaiveStateFeedback(r, [0.5, -0.5], K)
    trajectory = simulate(r, controller, [0.0, 0.0], [0.0, 0.0], 6.0, 2e-3)
    assert np.abs(trajectory.q[-1] - [0.5, -0.5]).max() < 1e-6
    q, v = np.array([0.1, 0.2]), np.array([0.3, -0.1])
    u = -K @ np.concatenate([q - [0.5, -0.5], v])
    assert np.allclose(controller(0.0, q, v), r.rnea(q, v, u), atol=1e-12)


def test_wrong_gain_shape_is_refused() -> None:
    with pytest.raises(InputError) as info:
        NaiveStateFeedback(robot("planar_2r"), [0.0, 0.0], np.eye(2))
    assert info.value.argument == "K"
