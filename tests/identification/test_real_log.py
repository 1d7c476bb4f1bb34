"""A log as a real arm gives it: jittered times, repeated rows, noisy q and tau, no v, no a."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinarm
from pinarm.identification import Measurements, identify, pseudo_inertia
from pinarm.sim import Trajectory


def multisine(robot: pinarm.Robot, t: np.ndarray, seed: int) -> tuple[np.ndarray, ...]:
    """q, v, a of five harmonics of 0.1 Hz per joint within 60 % of its range (random phases)."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    w = 2 * np.pi * 0.1 * np.arange(1, 6)
    amplitude = rng.uniform(0.3, 1.0, (robot.nv, 5))
    amplitude *= (0.3 * (hi - lo) / amplitude.sum(axis=1))[:, None]
    phase = t[:, None, None] * w + rng.uniform(0, 2 * np.pi, (robot.nv, 5))
    q = (lo + hi) / 2 + (amplitude * np.sin(phase)).sum(axis=-1)
    v = (amplitude * w * np.cos(phase)).sum(axis=-1)
    a = -(amplitude * w**2 * np.sin(phase)).sum(axis=-1)
    return q, v, a


@pytest.fixture(scope="module")
def log(truth: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """20 s at 1.02 ± 0.19 ms, 500 repeated rows, q noise 1e-5 rad, tau noise 0.05 N m."""
    rng = np.random.default_rng(0)
    n = 20000
    t = np.cumsum(rng.normal(1.02e-3, 0.19e-3, n))
    q, v, a = multisine(truth.robot, t, seed=1)
    tau = truth.torque(q, v, a) + 0.05 * rng.standard_normal((n, 7))
    q = q + 1e-5 * rng.standard_normal(q.shape)
    rows = np.sort(np.concatenate([np.arange(n), rng.choice(n, 500, replace=False)]))
    return t[rows], q[rows], tau[rows]


@pytest.mark.parametrize("method", ["ols", "consistent"])
def test_a_real_log_is_identified(truth: Any, log: tuple[np.ndarray, ...], method: str) -> None:
    """Stated tolerance: on another motion (other phases), the identified model's torques are
    within 0.04 N m RMS of the true plant's on every joint (measured: 0.007-0.025 N m; the noise
    alone is 0.05 N m per sample), Coulomb and viscous friction within 0.05."""
    data = Measurements(*log)
    assert data.raw.merged == 500
    result = identify(truth.nominal, data, method=method)
    t = np.linspace(0.0, 20.0, 400)
    q, v, a = multisine(truth.robot, t, seed=2)
    error = result.predict(q, v, a) - truth.torque(q, v, a)
    assert np.sqrt(np.mean(error**2, axis=0)).max() < 0.04
    if method == "consistent":
        inertial = result.parameters[:70].reshape(7, 10)
        assert all(np.linalg.eigvalsh(pseudo_inertia(row))[0] > 0 for row in inertial)
        assert result.robot.nv == 7  # a physical Robot, ready for simulate and the controllers
    friction = result.friction["panda_joint4"]
    assert friction["coulomb"] == pytest.approx(truth.coulomb[3], abs=0.05)
    assert friction["viscous"] == pytest.approx(truth.viscous[3], abs=0.05)


@pytest.mark.slow
def test_a_real_log_from_a_csv_file(
    truth: Any, log: tuple[np.ndarray, ...], tmp_path: Path
) -> None:
    """The same log written as a Trajectory CSV without v and a columns, repeats and all."""
    t, q, tau = log
    names = truth.nominal.limits.q_names
    header = ["t", *(f"q_{x}" for x in names), *(f"tau_{x}" for x in names)]
    path = tmp_path / "log.csv"
    np.savetxt(
        path, np.column_stack([t, q, tau]), delimiter=",", header=",".join(header), comments=""
    )
    with pytest.raises(pinarm.InputError):  # the simulator's reader refuses repeated times
        Trajectory.read_csv(path, truth.nominal)
    from_file = Measurements.read_csv(path, truth.nominal)
    direct = Measurements(t, q, tau)
    assert np.allclose(from_file.tau, direct.tau) and np.allclose(from_file.a, direct.a)
    assert identify(truth.nominal, from_file).residual_rms.max() < 0.1
