"""MLS §2–§3 tour entry: every closed form matches Pinocchio; errata are listed."""

from __future__ import annotations

from pinarm.closed_form import MODULES
from pinarm.examples import open_chain_models as example


def test_every_closed_form_is_compared_and_agrees() -> None:
    report = example.run()
    assert set(example.ROBOTS) == set(MODULES)
    assert report.ok, [name for name, ok in report.checks.items() if not ok]
    assert len(report.checks) == (6 + 5) * len(MODULES) + 2  # 4 routes, 2 symbolic identities


def test_errata_carry_both_expressions() -> None:
    report = example.run()
    errata = report.errata
    assert len(errata) == sum(len(m.ERRATA) for m in MODULES.values())
    assert all(row.printed and row.value and row.printed != row.value for row in errata)
    assert any("Γ312" in row.quantity for row in errata)  # MLS Example 4.3


def test_comparison_detects_a_wrong_model(monkeypatch) -> None:
    """A closed form off by 1 % in one mass is caught (the comparison can fail)."""
    module = MODULES["planar_2r_point_mass"]
    original = module.M

    def heavier(q, p):
        return original(q, {**p, "m2": p["m2"] * 1.01})

    monkeypatch.setattr(module, "M", heavier)
    assert example.compare_robot("planar_2r_point_mass", states=5)["M"] > 1e-4
