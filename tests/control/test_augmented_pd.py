"""Augmented PD, MLS (4.53): the torque by a second route and exponential tracking."""

from __future__ import annotations

import numpy as np
from helpers import random_states, robot

from pinarm.control import AugmentedPD, Sinusoid, notes_reference
from pinarm.sim import decay_rate, simulate


def test_torque_is_the_printed_law() -> None:
    r = robot("elbow_3r")
    reference = Sinusoid([0.3, -0.2, 0.4], [1.0, 2.0, 0.5])
    controller = AugmentedPD(r, reference, [40.0, 50.0, 60.0], 8.0)
    for k, (q, v, _) in enumerate(random_states(r, 4, seed=5)):
        t = 0.3 * k
        q_d, v_d, a_d = reference(t)
        expected = (
            r.M(q) @ a_d
            + r.C(q, v) @ v_d
            + r.g(q)
            - 8.0 * (v - v_d)
            - np.diag([40.0, 50.0, 60.0]) @ (q - q_d)
        )
        assert np.allclose(controller(t, q, v), expected, rtol=1e-12, atol=1e-10)


def test_tracks_with_an_exponential_rate() -> None:
    """Prop. 4.10: ‖(e, ė)‖ ≤ c e^{−λ t} with λ > 0, measured on planar_2r."""
    r = robot("planar_2r")
    reference = notes_reference()
    trajectory = simulate(r, AugmentedPD(r, reference, 100.0, 25.0), [0, 0], [0, 0], 8.0, 2e-3)
    desired = [reference(t) for t in trajectory.t]
    e = trajectory.q - np.array([d[0] for d in desired])
    e_dot = trajectory.v - np.array([d[1] for d in desired])
    x = np.hstack([e, e_dot])
    rate = decay_rate(trajectory.t, x, start=1.0, stop=6.0)
    assert rate > 1.0
    norm = np.linalg.norm(x, axis=1)
    # a uniform exponential envelope: every second divides the worst error by more than e
    for t0 in range(1, 6):
        now = norm[(trajectory.t >= t0) & (trajectory.t < t0 + 1)].max()
        later = norm[(trajectory.t >= t0 + 1) & (trajectory.t < t0 + 2)].max()
        assert later < now * np.exp(-1.0)
    assert np.linalg.norm(e[-1]) < 1e-6


def test_underactuated_returns_nu_efforts() -> None:
    r = robot("two_mass_elastic")
    controller = AugmentedPD(r, [0.0, 0.0], 10.0, 2.0)
    assert controller(0.0, np.array([0.1, 0.2]), np.zeros(2)).shape == (1,)
