"""Computed torque on the Panda arm under drawn inertia errors and payloads: the
monte_carlo_computed_torque tour entry."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from helpers import rows

from pinarm.examples import monte_carlo_computed_torque as example


def test_report_and_figure(tmp_path: Path, figures) -> None:
    drawn = figures.run(example, tmp_path)
    report = drawn.report
    assert report.key == "monte_carlo_computed_torque"
    assert report.ok, report.checks
    values = {k: r.value for k, r in rows(report).items()}
    max_error = np.asarray(values["max ‖e‖ over 0–2 s at those levels [rad]"])
    assert (np.diff(max_error) >= 0).all() and 1e-3 < max_error[0] <= max_error[-1] < 0.2
    assert values["nominal plant: max ‖e‖ [rad]"] < 1e-8
    name = "monte_carlo_error_quantiles.png"
    figures.check(drawn, {name}, unrecorded={name})
