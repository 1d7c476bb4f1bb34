"""MLS §5.2–§5.3: the joint-space control tour entry."""

from __future__ import annotations

from pathlib import Path

import pytest

from pinarm.examples import joint_space_control as example
from pinarm.sim import Trajectory


def test_report_checks_pass_and_trajectories_are_written(tmp_path: Path) -> None:
    report = example.run(out=tmp_path)
    assert report.key == "joint_space_control"
    assert report.ok, {k: v for k, v in report.checks.items() if not v}
    rows = {row.quantity: row.value for row in report.rows}
    assert rows["computed torque: measured rate [1/s]"] == pytest.approx(5.0, rel=0.02)
    assert rows["naive u = −K x: predicted |1 − H(j)| [rad]"] == pytest.approx(
        abs(1 - 100 / (99 + 25j))
    )
    assert rows["computed torque: max ‖e‖ over t >= 3 s [rad]"] < 1e-5
    names = {p.stem for p in tmp_path.glob("*.npz")}
    assert names == {
        "computed_torque",
        "pd",
        "pd_gravity_uncompensated",
        "pd_gravity_compensation",
        "augmented_pd",
        "naive",
    }
    assert len(Trajectory.load(tmp_path / "pd.npz")) == 7501
