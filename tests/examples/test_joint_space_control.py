"""MLS §5.2–§5.3: the joint-space control tour entry."""

from __future__ import annotations

import numpy as np
import pytest

import pinarm
from pinarm.control import notes_reference
from pinarm.examples import joint_space_control as example
from pinarm.sim import Trajectory


@pytest.fixture(scope="module")
def result(tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("joint_space_control")
    return example.run(out=folder), folder


def test_report_checks_pass_and_trajectories_are_written(result) -> None:
    report, tmp_path = result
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


def test_motions_declare_the_desired_paths(result, figures) -> None:
    """Every run is a Motion with what it should follow: θ_d(t) of the notes for the tracking
    laws, the set-point for the PD laws (the tour draws the tracking-error figures)."""
    report = result[0]
    names = [
        "computed_torque",
        "pd",
        "pd_gravity_uncompensated",
        "pd_gravity_compensation",
        "augmented_pd",
        "naive",
    ]
    motions = figures.motions(report, names)
    arm = pinarm.load("planar_2r")
    reference = notes_reference()
    for name, m in motions.items():
        assert m.robot == "planar_2r"
        assert m.desired_q is not None and m.desired_tip is not None
        if name in ("computed_torque", "augmented_pd", "naive"):
            k = len(m.trajectory) // 3
            assert np.allclose(m.desired_q[k], reference(m.trajectory.t[k])[0])
        else:
            assert np.allclose(m.desired_q, example.SET_POINT)
        assert np.allclose(m.desired_tip[-1], arm.tip_position(m.desired_q[-1]))
    # The laws that converge end on their desired path; the plain PD under gravity does not.
    for name in ("computed_torque", "pd", "pd_gravity_compensation", "augmented_pd"):
        m = motions[name]
        assert np.abs(m.desired_q[-1] - m.trajectory.q[-1]).max() < 1e-6, name
    m = motions["pd_gravity_uncompensated"]
    assert np.abs(m.desired_q[-1] - m.trajectory.q[-1]).max() > 1e-3
