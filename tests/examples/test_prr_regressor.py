"""exam Ex. 1: the PRR robot's base parameters and coefficients a1…a5."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import report_fixture, rows

import pinarm
from pinarm.examples import prr_regressor as example
from pinarm.examples.report import Report

report = report_fixture(example)


def test_self_checks_pass(report: Report) -> None:
    assert report.ok, report.checks


def test_counts_match_the_exercise(report: Report) -> None:
    found = rows(report)
    for quantity in (
        "standard parameters 10 n",
        "never appear",
        "appear in combinations",
        "base parameters p (exam's assumptions)",
    ):
        assert found[quantity].verdict == "agrees", quantity


def test_corrected_regressor_reproduces_rnea_and_printed_does_not() -> None:
    robot = pinarm.load("prr")
    a = example.exam_coefficients(robot.parameters)
    rng = np.random.default_rng(11)
    worst_printed = 0.0
    for _ in range(10):
        q = robot.random_configuration(rng)
        v, acc = rng.uniform(-2, 2, 3), rng.uniform(-2, 2, 3)
        tau = robot.rnea(q, v, acc)
        Y = example.exam_regressor(q, v, acc, 9.81, printed=False)
        assert np.abs(Y @ a - tau).max() <= 1e-10 * (1 + np.abs(tau).max())
        Yp = example.exam_regressor(q, v, acc, 9.81, printed=True)
        worst_printed = max(worst_printed, np.abs(Yp @ a - tau).max())
    assert worst_printed > 1e-3
    assert rows(example.run())["eq. (3) Y23"].verdict == "erratum"


def test_coefficients_from_the_parameters() -> None:
    p = pinarm.load("prr").parameters
    a = example.exam_coefficients(p)
    assert a == pytest.approx([7.5, 0.034, 0.21975, 0.525, 0.22375])


def test_rank_by_svd(report: Report) -> None:
    quantity = (
        "rank by SVD of the stacked regressor (σ_i / σ_1 > 1e-08): exam's assumptions, general"
    )
    assert rows(report)[quantity].value == [5, 11]


def test_singular_value_figure(figures, tmp_path) -> None:
    drawn = figures.run(example, tmp_path)
    figures.check(drawn, {"regressor_singular_values.png"})
    ax = drawn.saved["regressor_singular_values.png"].figure.axes[0]
    assert ax.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sum(label.endswith(": 5 above") for label in labels) == 2  # σ and |R_ii|, exam
    assert sum(label.endswith(": 11 above") for label in labels) == 2  # in general
    assert "rank tolerance 1e-08" in labels
    assert [r.value for r in drawn.report.rows] == [r.value for r in example.run().rows]
    assert example.run().figures == ()
