"""MLS Example 4.8: the workspace-versus-joint-space tour entry."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pinarm.examples import workspace_vs_joint as example
from pinarm.sim import Trajectory


def test_report_checks_pass_and_trajectories_are_written(tmp_path: Path) -> None:
    report = example.run(out=tmp_path)
    assert report.key == "workspace_vs_joint"
    assert report.ok, report.checks
    rows = {row.quantity: row.value for row in report.rows}
    assert rows["workspace CT: max distance of the tip path from the line x0 → x1 [m]"] < 1e-6
    assert rows["joint-space CT: max distance of the tip path from the line x0 → x1 [m]"] > 1e-2
    assert rows["workspace CT: largest tip radius reached [m]"] < 1.8  # stayed off the boundary
    joint = Trajectory.load(tmp_path / "joint_space.npz")
    workspace = Trajectory.load(tmp_path / "workspace.npz")
    assert np.allclose(joint.q[0], example.THETA0) and np.allclose(workspace.q[0], example.THETA0)


def test_line_deviation() -> None:
    path = np.array([[0.0, 0.0], [0.5, 0.1], [1.2, 0.0]])
    distance, progress = example.line_deviation(path, np.zeros(2), np.array([1.0, 0.0]))
    assert distance == 0.1
    assert progress == 1.2
