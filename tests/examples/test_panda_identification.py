"""The panda_identification tour entry: excitation, a noisy jittered log of a different
("true") Panda, consistent identification, validation, computed torque identified vs nominal."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import robot, rows

from pinarm.examples import panda_identification as example
from pinarm.sim import Trajectory

FIGURES = {
    "torques.png",
    "residuals.png",
    "parameters.png",
    "validation_torques.png",
    "validation_residuals.png",
    "tracking_identified_vs_nominal.png",
}


@pytest.mark.slow
def test_report_figures_and_motions(tmp_path: Path, figures) -> None:
    drawn = figures.run(example, tmp_path)
    report = drawn.report
    assert report.key == "panda_identification"
    assert report.ok, report.checks
    values = {k: r.value for k, r in rows(report).items()}
    assert values["base parameters (rank of the 64-column regressor)"] == 64
    condition = values["excitation: condition number of the column-scaled base regressor"]
    assert 1.0 < condition < 121.88
    held_out = np.array(values["held-out torque RMS per joint, identified model [N m]"])
    nominal = np.array(values["held-out torque RMS per joint, nominal URDF [N m]"])
    assert held_out.shape == nominal.shape == (7,) and (held_out < 0.25 * nominal).all()
    identified = np.array(values["computed torque, identified model: RMS error per joint [rad]"])
    assert (
        identified < np.array(values["computed torque, nominal model: RMS error per joint [rad]"])
    ).all()
    viscous = np.array(values["identified viscous friction [N m s/rad]"])
    coulomb = np.array(values["identified Coulomb friction [N m]"])
    assert (viscous >= 0).all() and (coulomb >= 0).all()
    assert np.abs(coulomb - example.COULOMB).max() < 0.5  # of the published size
    figures.check(drawn, FIGURES, unrecorded=FIGURES)
    text = (tmp_path / "identification.md").read_text(encoding="utf-8")
    assert "## Base parameters" in text and text.count("| panda_joint") >= 14
    motions = figures.motions(report, ["excitation", "validation_identified"])
    assert motions["excitation"].trajectory.t[-1] == pytest.approx(example.PERIOD)


def test_true_arm_differs_within_physical_bounds() -> None:
    nominal = robot("panda_arm")
    plant = example.true_arm(nominal)
    payload = np.zeros(7)
    payload[-1] = example.PAYLOAD
    ratio = (plant.masses - payload) / nominal.masses
    assert (ratio >= example.SCALE[0]).all() and (ratio <= example.SCALE[1]).all()
    assert not np.allclose(ratio, 1.0)
    for jid in range(1, nominal.model.njoints):
        inertia = plant.model.inertias[jid]
        principal = np.linalg.eigvalsh(inertia.inertia)
        assert inertia.mass > 0 and (principal > 0).all()
        assert principal[2] <= principal[0] + principal[1] + 1e-12  # triangle inequality
    coefficients = {(s.kind, s.joints[0]): s.coefficient for s in plant.force_elements.specs}
    coulomb = [coefficients[("coulomb", j)] for j in nominal.joint_names]
    assert coulomb == pytest.approx(example.COULOMB)
    state = (nominal.neutral(), np.full(7, 0.5), np.zeros(7))
    assert np.abs(plant.rnea(*state) - nominal.rnea(*state)).max() > 0.5


def test_joint_log_is_jittered_and_noisy() -> None:
    nominal = robot("panda_arm")
    t = np.arange(0.0, 4.0, 2e-3)
    Q = nominal.neutral() + 0.3 * np.outer(np.sin(t), np.ones(7))
    V = 0.3 * np.outer(np.cos(t), np.ones(7))
    traj = Trajectory.from_samples(t, Q, V, robot=nominal)
    times, q, tau = example.joint_log(traj, seed=3)
    steps = np.diff(times)
    assert steps.mean() == pytest.approx(example.SAMPLE_TIME, rel=0.02)
    assert steps.std() == pytest.approx(example.JITTER, rel=0.1)
    exact = nominal.neutral() + 0.3 * np.outer(np.sin(times), np.ones(7))
    assert (q - exact).std() == pytest.approx(example.Q_NOISE, rel=0.1)
    exact_tau = nominal.rnea(
        exact, 0.3 * np.outer(np.cos(times), np.ones(7)), -0.3 * np.outer(np.sin(times), np.ones(7))
    )
    assert (tau - exact_tau).std() == pytest.approx(example.TAU_NOISE, rel=0.1)
