"""Computed torque with a 10 % mass error: the model_error tour entry."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pinarm.examples import model_error as example
from pinarm.examples import tour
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


def test_motions_and_tour_figures(tmp_path: Path, figures) -> None:
    """Both runs are Motions following θ_d(t); the tour draws their joint and tip errors."""
    folder = tmp_path / example.KEY  # as the tour lays it out
    folder.mkdir()
    report = example.run(out=folder)
    motions = figures.motions(report, ["perfect_model", "heavier_plant"])
    for m in motions.values():
        assert m.robot == "planar_2r_point_mass"
        assert np.allclose(motions["perfect_model"].desired_q, m.desired_q)
    settled = motions["perfect_model"].trajectory.t >= example.SETTLED
    error = {
        name: np.abs(m.desired_q - m.trajectory.q)[settled].max() for name, m in motions.items()
    }
    assert error["perfect_model"] < 1e-8 < 1e-3 < error["heavier_plant"]
    media = tour.write_media(report, tmp_path, playbacks=False)
    shown = {Path(p).name for p, _ in media.figures}
    for name in motions:
        assert {f"{name}_joint_error.png", f"{name}_task_error.png"} <= shown
    assert media.notes == []
