"""The identification regressor (inertial + friction + armature columns) and its base parameters."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot

import pinarm
from pinarm.examples.prr_regressor import _coefficient_rows, exam_coefficients
from pinarm.identification import (
    FRICTION,
    base_columns,
    column_names,
    condition_number,
    friction_kinds,
    identification_regressor,
    known_torque,
    nominal_parameters,
)


def _random(r: pinarm.Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    Q = np.array([r.random_configuration(rng) for _ in range(n)])
    return Q, rng.uniform(-2, 2, (n, r.nv)), rng.uniform(-2, 2, (n, r.nv))


@pytest.mark.parametrize("name", ["panda_arm", "prr", "two_mass_elastic", "scara"])
def test_columns_times_nominal_plus_known_is_rnea(name: str) -> None:
    """Y π₀ + tau_known = robot.rnea, force elements included (the module's contract)."""
    r = robot(name)
    Q, V, A = _random(r, 20, seed=1)
    W = identification_regressor(r, Q, V, A)
    tau = W @ nominal_parameters(r) + known_torque(r, Q, V, A).ravel()
    assert np.abs(tau - r.rnea(Q, V, A).ravel()).max() <= 1e-12 * (1 + np.abs(tau).max())


def test_friction_columns_by_hand() -> None:
    """Joint-major f_v v, f_c sign(v), f_o, I_a a in the rows of their own joint only."""
    r = robot("panda_arm")
    q, v, a = r.neutral(), np.linspace(-1.5, 1.5, 7), np.arange(7.0)
    W = identification_regressor(r, q, v, a, friction=("offset", "viscous"), armature=True)
    names = column_names(r, friction=("offset", "viscous"), armature=True)
    assert W.shape == (7, 70 + 7 * 3) == (7, len(names))
    assert names[70:73] == ("panda_joint1.f_v", "panda_joint1.f_o", "panda_joint1.I_a")
    friction = W[:, 70:].reshape(7, 7, 3)
    for j in range(7):
        expected = np.zeros((7, 3))
        expected[j] = (v[j], 1.0, a[j])
        assert np.array_equal(friction[:, j, :], expected)
    assert np.array_equal(
        W[:, :70], pin.computeJointTorqueRegressor(r.model, r.model.createData(), q, v, a)
    )
    coulomb = identification_regressor(r, q, v, a, friction=("coulomb",))[:, 70:]
    assert np.array_equal(coulomb, np.diag(np.sign(v)))


def test_stacking_is_sample_major() -> None:
    r = robot("prr")
    Q, V, A = _random(r, 4, seed=2)
    W = identification_regressor(r, Q, V, A)
    for k in range(4):
        assert np.array_equal(W[3 * k : 3 * k + 3], identification_regressor(r, Q[k], V[k], A[k]))


def test_panda_has_43_plus_21_base_parameters() -> None:
    """Gaz et al. 2019: 43 inertial + 21 friction (viscous, Coulomb, offset of 7 joints)."""
    base = base_columns(robot("panda_arm"))
    assert base.rank == 64
    friction = [n for n in base.base_names if ".f_" in n]
    assert len(friction) == 21 and base.rank - len(friction) == 43
    # the gap that decides the rank
    assert base.parameters.r_diagonal[63] > 1e-2 > 1e-12 > base.parameters.r_diagonal[64]
    # armatures: joints 3-7 add one base parameter each; joints 1 and 2's enter the base
    # parameters of link 1's and link 2's I_zz (the same column up to the links' combinations)
    armature = base_columns(robot("panda_arm"), armature=True)
    assert armature.rank == 64 + 5
    absorbed = [n for n in armature.names if n.endswith(".I_a") and n not in armature.base_names]
    assert absorbed == ["panda_joint1.I_a", "panda_joint2.I_a"]


def test_base_regressor_reproduces_the_full_one() -> None:
    r = robot("panda_arm")
    base = base_columns(r)
    Q, V, A = _random(r, 30, seed=3)
    W = identification_regressor(r, Q, V, A)
    for pi in (nominal_parameters(r), np.random.default_rng(4).standard_normal(len(base.names))):
        assert np.allclose(base.regressor(r, Q, V, A) @ base.base(pi), W @ pi, atol=1e-10)
    assert np.allclose(base.nominal, base.combinations @ nominal_parameters(r))
    assert np.array_equal(W[:, base.independent], base.regressor(r, Q, V, A))


def test_prr_base_parameters_contain_the_exams_five() -> None:
    """Exam Ex. 1's a1…a5 are linear in the general base parameters, friction columns included."""
    r = robot("prr")
    base = base_columns(r)
    assert base.rank == 11 + 9  # 11 inertial in general (analysis.base_parameters), 3 × 3 friction
    F = _coefficient_rows(base.names)
    T = F @ np.linalg.pinv(base.combinations)
    assert np.allclose(T @ base.combinations, F, atol=1e-12)
    assert np.allclose(T @ base.nominal, exam_coefficients(r.parameters), atol=1e-12)


def test_nominal_parameters_carry_the_force_elements() -> None:
    r = robot("panda_arm")  # URDF damping 0.003 N m s/rad per joint, no Coulomb
    pi = nominal_parameters(r, armature=True)
    named = dict(zip(column_names(r, armature=True), pi, strict=True))
    assert named["panda_joint3.f_v"] == pytest.approx(0.003)
    assert named["panda_joint3.f_c"] == 0.0 and named["panda_joint3.f_o"] == 0.0
    assert named["panda_joint3.I_a"] == 0.0
    assert named["panda_link2.m"] == pytest.approx(r.model.inertias[2].mass)


def test_known_torque_holds_what_columns_lack() -> None:
    r = robot("two_mass_elastic")  # a spring and a damper between its two joints
    Q, V, A = _random(r, 5, seed=5)
    assert np.abs(known_torque(r, Q, V, A)).max() > 0
    panda = robot("panda_arm")
    Qp, Vp, Ap = _random(panda, 5, seed=5)
    assert np.array_equal(known_torque(panda, Qp, Vp, Ap), np.zeros((5, 7)))
    # without viscous columns the URDF's damping is known, not estimated
    assert np.allclose(known_torque(panda, Qp, Vp, Ap, friction=("coulomb",)), 0.003 * Vp)


def test_condition_number_is_scale_free() -> None:
    rng = np.random.default_rng(6)
    W = rng.standard_normal((50, 4))
    assert condition_number(W * [1.0, 1e3, 1e-3, 7.0]) == pytest.approx(condition_number(W))
    W[:, 3] = 0.0
    assert condition_number(W) == np.inf


def test_bad_input_names_the_argument() -> None:
    r = robot("panda_arm")
    q, v, a = r.neutral(), np.zeros(7), np.zeros(7)
    with pytest.raises(pinarm.UnknownNameError) as unknown:
        identification_regressor(r, q, v, a, friction=("viscous", "stribeck"))
    assert unknown.value.argument == "friction" and "stribeck" in str(unknown.value)
    for friction in ("viscous", ("viscous", "viscous"), 3):
        with pytest.raises(pinarm.InputError) as error:
            friction_kinds(friction)  # type: ignore[arg-type]
        assert error.value.argument == "friction"
    assert friction_kinds(["offset", "viscous"]) == ("viscous", "offset")
    assert friction_kinds(()) == () and friction_kinds(FRICTION) == FRICTION
    cases = {
        "q": (np.zeros((2, 6)), np.zeros((2, 7)), np.zeros((2, 7))),
        "v": (np.zeros((2, 7)), np.zeros((3, 7)), np.zeros((2, 7))),
        "a": (np.zeros((2, 7)), np.zeros((2, 7)), np.full((2, 7), np.nan)),
    }
    for argument, (Q, V, A) in cases.items():
        with pytest.raises(pinarm.InputError) as error:
            identification_regressor(r, Q, V, A)
        assert error.value.argument == argument
    with pytest.raises(pinarm.InputError) as error:
        base_columns(r, n_samples=0)
    assert error.value.argument == "n_samples"
    with pytest.raises(pinarm.InputError) as error:
        base_columns(r).base(np.zeros(3))
    assert error.value.argument == "pi"
    with pytest.raises(pinarm.InputError) as error:
        condition_number(np.zeros((2, 5)))
    assert error.value.argument == "W"


def test_factor_stack_refuses_a_mismatched_stack() -> None:
    from pinarm.analysis.regressor import factor_stack

    with pytest.raises(pinarm.InputError) as error:
        factor_stack(np.zeros((10, 3)), ("a", "b"), np.zeros(2))
    assert error.value.argument == "W"
    with pytest.raises(pinarm.InputError) as error:
        factor_stack(np.ones((10, 2)), ("a", "b"), np.zeros(3))
    assert error.value.argument == "values"
