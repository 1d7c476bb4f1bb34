"""notes §14–§17: the tracking tour entry."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pinarm.examples import planar_2r_tracking as example
from pinarm.examples import tour
from pinarm.sim import Trajectory


def test_report_checks_pass_and_trajectory_is_written(tmp_path: Path) -> None:
    report = example.run(out=tmp_path)
    assert report.key == example.KEY == "planar_2r_tracking"
    assert report.ok, report.checks
    assert all(row.verdict == "computed" for row in report.rows)
    trajectory = Trajectory.load(tmp_path / "planar_2r_tracking.npz")
    assert trajectory.t[-1] == example.T_FINAL
    rows = {row.quantity: row.value for row in report.rows}
    assert rows["e(0) = θ(0) − θ_d(0) [rad]"] == [0.0, -0.5]
    assert rows["max |e − e_analytic| over 0–5 s [rad]"] < 1e-6
    assert "planar_2r_tracking" in tour.examples()


def test_analytic_error_solves_the_error_equation() -> None:
    """(e0 + (ė0 + 10 e0) t) e^{−10 t} satisfies ë + 20 ė + 100 e = 0 and the initial values."""
    t = np.linspace(0.0, 1.0, 2001)
    e0, e_dot0 = np.array([0.0, -0.5]), np.array([-1.0, 0.0])
    e = example.analytic_error(t, e0, e_dot0)
    h = t[1] - t[0]
    e_dot = np.gradient(e, h, axis=0, edge_order=2)
    e_ddot = np.gradient(e_dot, h, axis=0, edge_order=2)
    assert np.abs(e_ddot + 20 * e_dot + 100 * e)[5:-5].max() < 1e-3
    assert np.array_equal(e[0], e0)
    assert np.allclose(e_dot[0], e_dot0, atol=1e-3)
