"""MLS §6.3: the slot tour entry's checks, its errata, and the arrays it writes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pinarm.examples import slot as example


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("slot")
    return example.run(out=folder), folder


def rows(report) -> dict:
    return {row.quantity: row for row in report[0].rows}


def test_checks_pass(report) -> None:
    assert report[0].ok, report[0].checks


def test_errata_carry_both_values(report) -> None:
    found = rows(report)
    jacobian = found["J(0) = ∂f/∂s [rad/m]"]
    assert jacobian.verdict == "erratum"
    assert float(jacobian.printed[0]) == pytest.approx(0.4956, abs=1e-4)  # the printed formula
    assert jacobian.value[0] == pytest.approx(0.43821, abs=1e-5)  # corrected
    assert float(jacobian.printed[1]) == pytest.approx(jacobian.value[1], abs=1e-4)
    direction = found["joint-space direction of the normal force at s = 0"]
    assert direction.verdict == "erratum"
    # ∇h(f(0)) = (−l1 cos(θ1 − α) − l2 cos(θ12 − α), −l2 cos(θ12 − α)); at s = 0 the tip is at
    # (1.2, 0): l1 cos(θ1 − α) + l2 cos(θ12 − α) = p · (cos α, sin α) = 1.2 cos α = 0.6
    assert direction.value[0] == pytest.approx(-0.6, abs=1e-12)
    assert [float(x) for x in direction.printed] == pytest.approx(
        [math.sin(math.pi / 3), -0.5], abs=1e-4
    )
    assert len(report[0].errata) == 2


def test_errors_over_time(report) -> None:
    found = rows(report)
    assert found["perfect model: max |s − s_d| for t >= 0.5 s [m]"].value < 1e-5
    assert found["perfect model: max |λ − λ_d| for t >= 0.5 s [N]"].value < 1e-3
    assert found["perfect model: max |h(θ)| (constraint residual) [m]"].value < 1e-8
    assert found["max |s_full − s_reduced (eq. 4.62)| [m]"].value < 1e-6
    heavy_force = found["10 % heavier plant: max |λ − λ_d| for t >= 0.5 s [N]"].value
    assert heavy_force > 1e-3  # no force feedback
    assert found["10 % heavier plant: max |s − s_d| for t >= 0.5 s [m]"].value < 1e-3
    limit = found[f"HybridQP, |τ| <= {example.TORQUE_LIMIT:g} N m: max |τ| [N m]"].value
    assert limit <= example.TORQUE_LIMIT + 1e-6
    assert found["eq. (4.63): max |τ| over the run [N m]"].value > example.TORQUE_LIMIT


def test_arrays_written(report) -> None:
    folder: Path = report[1]
    for name in ("perfect_model", "mass_error", "torque_limited_qp", "reduced_model"):
        assert (folder / f"{name}.npz").is_file()
    with np.load(folder / "mass_error.npz") as archive:
        t, force = archive["t"], archive["force"][:, 0]
        assert t[-1] == pytest.approx(example.T_FINAL)
        assert np.max(np.abs(force - (10 + 2 * np.sin(2 * t)))) > 1e-3
