"""Measurements: merged repeats, uniform resampling, zero-phase low-pass, derivatives, edges."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.identification import Measurements
from pinarm.identification.measurements import CUTOFF, EDGE_PERIODS, RATE
from pinarm.sim import Trajectory

W1, W2 = 2 * np.pi * 0.3, 2 * np.pi * 0.5  # [rad/s]: inside the 10 Hz pass band


def _motion(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = np.stack([np.sin(W1 * t), np.cos(W2 * t)], axis=1)
    v = np.stack([W1 * np.cos(W1 * t), -W2 * np.sin(W2 * t)], axis=1)
    a = np.stack([-(W1**2) * np.sin(W1 * t), -(W2**2) * np.cos(W2 * t)], axis=1)
    return q, v, a


def _jittered_log(seed: int = 0, n: int = 5000) -> tuple[np.ndarray, ...]:
    """1.02 ± 0.19 ms sample times, 200 repeated rows, q noise 1e-4 rad, no v, no a."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.normal(1.02e-3, 0.19e-3, n))
    q = _motion(t)[0] + 1e-4 * rng.standard_normal((n, 2))
    rows = np.sort(np.concatenate([np.arange(n), rng.choice(n, 200, replace=False)]))
    return t[rows], q[rows], 3.0 * q[rows]


def test_no_preprocessing_without_a_cutoff() -> None:
    t = np.linspace(0, 1, 101)
    q, v, a = _motion(t)
    m = Measurements(t, q, 2 * q, v, a, cutoff=None)
    for name, given in (("t", t), ("q", q), ("v", v), ("a", a), ("tau", 2 * q)):
        assert np.array_equal(getattr(m, name), given)
    assert (m.cutoff, m.dt, m.decimate, m.edge, len(m)) == (None, None, 1, 0, 101)
    # missing derivatives without a cutoff: numpy.gradient on the given times
    assert np.array_equal(
        Measurements(t, q, q, cutoff=None).v, np.gradient(q, t, axis=0, edge_order=2)
    )


def test_a_jittered_log_with_repeats_and_no_velocity() -> None:
    t, q, tau = _jittered_log()
    m = Measurements(t, q, tau)
    assert m.raw.merged == 200 and m.raw.t.shape == (5000,)
    assert m.cutoff == CUTOFF
    assert m.dt == pytest.approx(1.02e-3, rel=0.02)
    assert m.edge == int(np.ceil(EDGE_PERIODS / (CUTOFF * m.dt)))
    assert m.decimate == int(1 / (RATE * CUTOFF * m.dt))
    assert np.allclose(np.diff(m.t), m.dt * m.decimate)
    assert m.t[0] == pytest.approx(t[0] + m.edge * m.dt)
    q_true, v_true, a_true = _motion(m.t)
    # stated tolerances: q to 2e-4 rad, v to 1 % and a to 5 % of their amplitudes
    assert np.abs(m.q - q_true).max() < 2e-4
    assert np.abs(m.v - v_true).max() < 0.01 * W2
    assert np.abs(m.a - a_true).max() < 0.05 * W2**2
    assert np.allclose(m.tau, 3 * m.q)  # the same filter on tau as on q
    for name in ("t", "q", "v", "a", "tau"):
        assert not getattr(m, name).flags.writeable


def test_exact_signals_come_through_the_filter() -> None:
    """Noise-free and on the grid: the filter and the differences cost < 3e-4 of amplitude."""
    t = np.arange(5000) * 1e-3
    q, v, a = _motion(t)
    m = Measurements(t, q, q, decimate=1)
    q_true, _, a_true = _motion(m.t)
    assert np.abs(m.q - q_true).max() < 1e-6
    assert np.abs(m.a - a_true).max() < 3e-4 * W2**2
    inside = slice(m.edge, -m.edge)  # another edge's length in: the transients are gone
    assert np.abs(m.a - a_true)[inside].max() < 1e-5 * W2**2
    given = Measurements(t, q, q, v, a, cutoff=5.0, decimate=3)
    assert given.decimate == 3 and given.cutoff == 5.0
    assert np.abs(given.v - _motion(given.t)[1]).max() < 1e-5


def test_repeated_rows_are_merged_into_their_mean() -> None:
    t = np.array([0.0, 0.1, 0.1, 0.2])
    q = np.array([[0.0], [1.0], [3.0], [4.0]])
    m = Measurements(t, q, q, cutoff=None)
    assert np.array_equal(m.t, [0.0, 0.1, 0.2])
    assert np.array_equal(m.q[:, 0], [0.0, 2.0, 4.0])
    assert m.raw.merged == 1


def test_with_cutoff_prepares_the_raw_log_again() -> None:
    t, q, tau = _jittered_log(seed=1)
    m = Measurements(t, q, tau, decimate=2)
    other = m.with_cutoff(5.0)
    assert other.cutoff == 5.0 and other.decimate == 2 and other.raw is m.raw
    assert len(m.with_cutoff(None)) == 5000


def test_from_trajectory_and_underactuated_efforts() -> None:
    r = robot("pendubot")  # nu = 1 < nv = 2
    t = np.linspace(0.0, 1.0, 51)
    q, v, a = _motion(t)
    traj = Trajectory.from_samples(t, q, v, a, robot=r)
    m = Measurements.from_trajectory(traj, cutoff=None)
    assert np.array_equal(m.q, q) and np.array_equal(m.a, a)
    assert np.allclose(m.tau, traj.tau @ r.S.T) and np.all(m.tau[:, 1] == 0.0)
    with pytest.raises(pinarm.InputError) as error:
        Measurements.from_trajectory("trajectory.csv")  # type: ignore[arg-type]
    assert error.value.argument == "trajectory"
    bare = Trajectory.from_samples(t, q, v, a, tau=np.ones((51, 1)))
    with pytest.raises(pinarm.InputError) as error:
        Measurements.from_trajectory(bare)
    assert error.value.argument == "trajectory"


def test_read_csv(tmp_path: Path) -> None:
    r = robot("planar_2r")
    t = np.linspace(0.0, 1.0, 101)
    q, v, a = _motion(t)
    traj = Trajectory.from_samples(t, q, v, a, robot=r)
    path = traj.to_csv(tmp_path / "log.csv")
    m = Measurements.read_csv(path, r, cutoff=None)
    assert np.array_equal(m.q, q) and np.array_equal(m.tau, traj.tau)
    # a real log: repeated rows, no v and a columns (Trajectory.read_csv refuses the repeats)
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    keep = [i for i, name in enumerate(header) if not name.startswith(("v_", "a_", "tip", "en"))]
    rows = [lines[0], *lines[1:51], lines[50], *lines[51:]]
    log = tmp_path / "real.csv"
    log.write_text("\n".join(",".join(row.split(",")[i] for i in keep) for row in rows) + "\n")
    with pytest.raises(pinarm.InputError):
        Trajectory.read_csv(log, r)
    m = Measurements.read_csv(log, r, cutoff=None)
    assert m.raw.merged == 1 and np.allclose(m.q, q)
    without_tau = tmp_path / "no_tau.csv"
    without_tau.write_text("t,q_0\n0,1\n1,2\n")
    with pytest.raises(pinarm.InputError) as error:
        Measurements.read_csv(without_tau)
    assert error.value.argument == "path"


def test_bad_input_names_the_argument() -> None:
    t = np.linspace(0.0, 1.0, 2001)
    q = _motion(t)[0]
    good = {"t": t, "q": q, "tau": q}

    def refused(argument: str, **changes: object) -> str:
        with pytest.raises(pinarm.InputError) as error:
            Measurements(**{**good, **changes})  # type: ignore[arg-type]
        assert error.value.argument == argument, error.value
        return str(error.value)

    nan = t.copy()
    nan[7] = np.nan
    assert "index 7" in refused("t", t=nan)
    backwards = t.copy()
    backwards[10] = backwards[8]
    assert "t[10]" in refused("t", t=backwards)
    refused("t", t=t[:1], q=q[:1], tau=q[:1])
    refused("t", t=t.reshape(-1, 1))
    refused("q", q=q[:-1])
    refused("q", q=t)
    bad_q = q.copy()
    bad_q[3, 1] = np.inf
    refused("q", q=bad_q)
    refused("tau", tau=np.full_like(q, np.nan))
    refused("v", v=np.zeros((2001, 3)))
    refused("a", a=np.zeros((5, 2)))
    refused("v", q=np.zeros((2001, 3)))  # q cannot be differentiated into 2 velocities
    assert "Nyquist" in refused("cutoff", cutoff=1500.0)
    refused("cutoff", cutoff=-1.0)
    refused("dt", dt=0.0)
    refused("decimate", decimate=0)
    refused("decimate", decimate=1.5)
    # a log with a long gap would be resampled across it (and the grid could be huge)
    gap = t.copy()
    gap[1000:] += 100.0
    assert "gap" in refused("t", t=gap)
    # a configuration that is not a vector (nq = 3, nv = 2) cannot be filtered
    assert "manifold" in refused("cutoff", q=np.zeros((2001, 3)), v=np.zeros((2001, 2)))
    assert "at least 1201 samples" in refused("t", t=t[:1000], q=q[:1000], tau=q[:1000])
