"""Computed torque with a 10 % mass error: the model_error tour entry."""

from __future__ import annotations

from pathlib import Path

from pinarm.examples import model_error as example
from pinarm.sim import Trajectory


def test_report_checks_pass_and_trajectories_are_written(tmp_path: Path) -> None:
    report = example.run(out=tmp_path)
    assert report.key == "model_error"
    assert report.ok, report.checks
    rows = {row.quantity: row.value for row in report.rows}
    perfect = rows["perfect model: max ‖e‖ over t >= 3 s [rad]"]
    heavier = rows["10 % heavier plant: max ‖e‖ over t >= 3 s [rad]"]
    assert perfect < 1e-8 < 1e-3 < heavier < 0.1
    assert len(Trajectory.load(tmp_path / "heavier_plant.npz")) == 10_001
    assert (tmp_path / "perfect_model.npz").exists()
