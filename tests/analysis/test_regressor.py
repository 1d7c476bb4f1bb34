"""Regressor Y π = τ, base parameters by pivoted QR, structural assumptions."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import BUNDLED, random_states, robot

import pinarm
from pinarm.analysis import (
    PARAMETER_NAMES,
    Assumptions,
    base_parameters,
    base_regressor,
    from_barycentric,
    regressor,
    standard_parameters,
    to_barycentric,
)


@pytest.mark.parametrize("name", [*BUNDLED, "ur5", "panda"])
def test_regressor_reproduces_rnea(name: str) -> None:
    r = robot(name)
    pi = standard_parameters(r)
    base = base_parameters(r, n_samples=15)
    for q, v, a in random_states(r, 5, seed=3):
        tau = r.rnea(q, v, a)
        scale = 1.0 + np.abs(tau).max()
        assert np.abs(regressor(r, q, v, a) @ pi - tau).max() <= 1e-10 * scale
        assert np.abs(base_regressor(r, base, q, v, a) @ base.values - tau).max() <= 1e-10 * scale


def test_parameter_order_is_pinocchios() -> None:
    """m, mc, and the inertia about the joint origin (parallel axis), per toDynamicParameters."""
    r = robot("prr")
    pi = standard_parameters(r, force_elements=False)
    link3 = dict(zip(PARAMETER_NAMES, pi[20:30], strict=True))
    p = r.parameters
    assert link3["m"] == pytest.approx(p["m3"])
    assert link3["mc_x"] == pytest.approx(p["m3"] * p["dc3"])
    assert link3["I_xx"] == pytest.approx(p["Ic3xx"])
    assert link3["I_yy"] == pytest.approx(p["Ic3yy"] + p["m3"] * p["dc3"] ** 2)
    assert link3["I_zz"] == pytest.approx(p["Ic3zz"] + p["m3"] * p["dc3"] ** 2)


def test_barycentric_conversion_round_trip() -> None:
    r = robot("prr")
    p = r.parameters
    pi = standard_parameters(r, force_elements=False)
    bary = to_barycentric(pi[20:30])
    assert bary[:4] == pytest.approx([p["m3"], p["dc3"], 0.0, 0.0])
    assert bary[[4, 6, 9]] == pytest.approx([p["Ic3xx"], p["Ic3yy"], p["Ic3zz"]])
    assert np.allclose(from_barycentric(bary), pi[20:30])
    with pytest.raises(pinarm.InputError) as info:
        to_barycentric(np.zeros(10))
    assert info.value.argument == "pi_body"


def test_prr_under_the_exercise_assumptions() -> None:
    """Exam Ex. 1: 30 parameters, 15 removed, 7 never appear, 8 appear, 5 base parameters."""
    r = robot("prr")
    base = base_parameters(r, assumptions=Assumptions.links_along(["z", "y", "x"]))
    assert len(base.names) == 30
    assert len(base.removed) == 15
    assert set(base.never_appear) == {
        "link1.mc_z",
        "link1.I_xx",
        "link1.I_yy",
        "link1.I_zz",
        "link2.mc_y",
        "link2.I_xx",
        "link2.I_zz",
    }
    assert base.appearing == 8
    assert base.rank == 5
    # the r_ii gap that decides the rank
    assert base.r_diagonal[4] > 1e-3 and base.r_diagonal[5] < 1e-12
    # β = E π: every base parameter is a combination with a unit pivot
    for row, pivot in zip(base.combinations, base.independent, strict=True):
        assert row[base.names.index(pivot)] == 1.0


def test_prr_general_case() -> None:
    r = robot("prr")
    general = base_parameters(r)
    assert general.rank == 11
    assert len(general.never_appear) == 15
    assert not general.removed


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_base_count_is_stable_across_seeds(name: str) -> None:
    r = robot(name)
    ranks = {base_parameters(r, rng=seed, n_samples=30).rank for seed in range(4)}
    assert len(ranks) == 1


def test_diagonal_inertia_needs_a_com_axis() -> None:
    r = robot("prr")
    bad = Assumptions(("z", None, "x"), (True, True, True))
    with pytest.raises(pinarm.InputError, match="nonlinear") as info:
        base_parameters(r, assumptions=bad)
    assert info.value.argument == "assumptions.diagonal_inertia[1]"
    with pytest.raises(pinarm.InputError) as info:
        base_parameters(r, assumptions=Assumptions(("z",), (True,)))
    assert info.value.argument == "assumptions"
    with pytest.raises(pinarm.InputError) as info:
        base_parameters(r, assumptions=Assumptions(("z", "w", "x"), (False, False, False)))
    assert info.value.argument == "assumptions.com_axis[1]"


def test_bad_arguments() -> None:
    r = robot("prr")
    with pytest.raises(pinarm.InputError) as info:
        regressor(r, [0.0, 0.0], [0, 0, 0], [0, 0, 0])
    assert info.value.argument == "q"
    with pytest.raises(pinarm.InputError) as info:
        base_parameters(r, n_samples=0)
    assert info.value.argument == "n_samples"
    with pytest.raises(pinarm.InputError) as info:
        base_parameters(r, rtol=-1.0)
    assert info.value.argument == "rtol"
