"""pinarm.symbolic.derive: the sympy Lagrangian against the sources' formulas and Pinocchio.

Symbolic comparisons are exact: the difference of the derived and the printed expression, after
the symbols of the source are written in pinarm's link parameters (m1, c1x, I1zz, d2x, g0...),
has canonical form 0 (:func:`pinarm.symbolic.is_zero`). Numeric comparisons evaluate the
derived expressions with the robot's numbers and compare them with Pinocchio's algorithms.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import time

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from helpers import BUNDLED, close

import pinarm
from pinarm.symbolic import (
    derive,
    derive_command,
    generate_source,
    is_zero,
    latex,
    nonzero_christoffel,
    poe_model,
    text,
    trig_polynomial,
)


def assert_same(derived, printed, q):
    """Entrywise: the derived and printed expressions are identical functions."""
    derived, printed = sp.Matrix(derived), sp.Matrix(printed)
    assert derived.shape == printed.shape
    for i in range(derived.rows):
        for j in range(derived.cols):
            difference = trig_polynomial(derived[i, j] - printed[i, j], q)
            assert difference == 0, f"entry ({i + 1}, {j + 1}) differs by {difference}"


def christoffel_C(M, q, qd):
    """C of MLS eq. (4.23) from an inertia matrix, written out in the test."""
    n = len(q)
    return sp.Matrix(
        n,
        n,
        lambda i, j: sum(
            sp.Rational(1, 2)
            * (M[i, j].diff(q[k]) + M[i, k].diff(q[j]) - M[k, j].diff(q[i]))
            * qd[k]
            for k in range(n)
        ),
    )


@pytest.fixture(scope="module")
def robots():
    return {name: pinarm.load(name) for name in BUNDLED}


# ------------------------------------------------------------------------ the notes' 2R arm
def test_planar_2r_point_mass_matches_notes_sections_4_to_7_and_22(robots):
    d = derive(robots["planar_2r_point_mass"], numeric=False)
    L1, L2, m1, m2, g = sp.symbols("L1 L2 m1 m2 g")
    # the URDF's numbers: mass 1 at (L1, 0, 0) of link 1, joint 2 at L1, mass 2 at L2 of link 2
    sym = d.symbol
    to_notes = {sym("c1x"): L1, sym("d2x"): L1, sym("c2x"): L2, sym("g0"): g}
    to_notes.update({sym("m1"): m1, sym("m2"): m2})
    assert set(d.parameters) == set(to_notes)  # nothing else survives the structural zeros
    M, C, G = (x.xreplace(to_notes) for x in (d.M, d.C, d.g))
    t1, t2 = d.q
    w1, w2 = d.qd
    a1, a2 = d.qdd
    s2, c2, c1, c12 = sp.sin(t2), sp.cos(t2), sp.cos(t1), sp.cos(t1 + t2)
    qd = sp.Matrix(d.qd)

    # §22.1 (and §7.3): M(θ)
    M_notes = sp.Matrix(
        [
            [
                (m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c2,
                m2 * L2**2 + m2 * L1 * L2 * c2,
            ],
            [m2 * L2**2 + m2 * L1 * L2 * c2, m2 * L2**2],
        ]
    )
    assert_same(M, M_notes, d.q)
    # §22.2 prints a factorization that is not the Christoffel one: same C q̇, other C
    C_notes = sp.Matrix(
        [[-2 * m2 * L1 * L2 * w2 * s2, -m2 * L1 * L2 * w2 * s2], [m2 * L1 * L2 * w1 * s2, 0]]
    )
    assert_same(C * qd, C_notes * qd, d.q)
    assert not is_zero((C - C_notes)[0, 0], d.q)
    assert_same(C, christoffel_C(M_notes, d.q, d.qd), d.q)
    # Ṁ − 2C is skew for the Christoffel C, not for the notes' factorization
    Mdot = sp.Matrix(
        2, 2, lambda i, j: sum(M_notes[i, j].diff(t) * w for t, w in zip(d.q, d.qd, strict=True))
    )
    assert_same((Mdot - 2 * C) + (Mdot - 2 * C).T, sp.zeros(2, 2), d.q)
    assert not is_zero(((Mdot - 2 * C_notes) + (Mdot - 2 * C_notes).T)[0, 1], d.q)
    # §22.3: G(θ)
    G_notes = sp.Matrix([(m1 + m2) * g * L1 * c1 + m2 * g * L2 * c12, m2 * g * L2 * c12])
    assert_same(G, G_notes, d.q)
    # §4.3 and §5.3: T and V
    T_notes = (
        sp.Rational(1, 2) * (m1 + m2) * L1**2 * w1**2
        + sp.Rational(1, 2) * m2 * L2**2 * (w1 + w2) ** 2
        + m2 * L1 * L2 * w1 * (w1 + w2) * c2
    )
    V_notes = (m1 + m2) * g * L1 * sp.sin(t1) + m2 * g * L2 * sp.sin(t1 + t2)
    assert is_zero(d.T.xreplace(to_notes) - T_notes, d.q)
    assert is_zero(d.V.xreplace(to_notes) - V_notes, d.q)
    # §7.3: the final nonlinear ODEs, from the Euler–Lagrange equations
    tau1 = (
        ((m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c2) * a1
        + (m2 * L2**2 + m2 * L1 * L2 * c2) * a2
        - m2 * L1 * L2 * (2 * w1 + w2) * w2 * s2
        + (m1 + m2) * g * L1 * c1
        + m2 * g * L2 * c12
    )
    tau2 = (
        (m2 * L2**2 + m2 * L1 * L2 * c2) * a1
        + m2 * L2**2 * a2
        + m2 * L1 * L2 * w1**2 * s2
        + m2 * g * L2 * c12
    )
    lhs = [eq.lhs.xreplace(to_notes) for eq in d.equations]
    assert is_zero(lhs[0] - tau1, d.q)
    assert is_zero(lhs[1] - tau2, d.q)
    assert [eq.rhs for eq in d.equations] == list(d.tau)


# ------------------------------------------------------------------------ MLS and the exam
def test_planar_2r_matches_mls_eq_4_10_and_4_11(robots):
    d = derive(robots["planar_2r"], numeric=False)
    s = d.symbol
    Iz1, Iz2, m1, m2, r1, r2, l1 = (
        s("I1zz"),
        s("I2zz"),
        s("m1"),
        s("m2"),
        s("c1x"),
        s("c2x"),
        s("d2x"),
    )
    alpha = Iz1 + Iz2 + m1 * r1**2 + m2 * (l1**2 + r2**2)
    beta = m2 * l1 * r2
    delta = Iz2 + m2 * r2**2
    c2, s2 = sp.cos(d.q[1]), sp.sin(d.q[1])
    w1, w2 = d.qd
    assert_same(d.M, [[alpha + 2 * beta * c2, delta + beta * c2], [delta + beta * c2, delta]], d.q)
    # eq. (4.11)'s C is the Christoffel one
    assert_same(d.C, [[-beta * s2 * w2, -beta * s2 * (w1 + w2)], [beta * s2 * w1, 0]], d.q)
    assert_same(d.g, sp.zeros(2, 1), d.q)  # gravity off, as eq. (4.11)


def test_elbow_3r_matches_mls_example_4_3(robots):
    d = derive(robots["elbow_3r"], numeric=False)
    s = d.symbol
    Ix2, Iy2, Iz2 = s("I2xx"), s("I2yy"), s("I2zz")
    Ix3, Iy3, Iz3 = s("I3xx"), s("I3yy"), s("I3zz")
    Iz1, m2, m3, g = s("I1zz"), s("m2"), s("m3"), s("g0")
    r1, r2, l1 = s("c2y"), s("c3y"), s("d3y")  # CoM of links 2, 3; joint 3 at l1 along y
    _, t2, t3 = d.q
    s2, c2, s23, c23, s3, c3 = (
        sp.sin(t2),
        sp.cos(t2),
        sp.sin(t2 + t3),
        sp.cos(t2 + t3),
        sp.sin(t3),
        sp.cos(t3),
    )
    M11 = (
        Iy2 * s2**2
        + Iy3 * s23**2
        + Iz1
        + Iz2 * c2**2
        + Iz3 * c23**2
        + m2 * r1**2 * c2**2
        + m3 * (l1 * c2 + r2 * c23) ** 2
    )
    M22 = Ix2 + Ix3 + m3 * l1**2 + m2 * r1**2 + m3 * r2**2 + 2 * m3 * l1 * r2 * c3
    M23 = Ix3 + m3 * r2**2 + m3 * l1 * r2 * c3
    M33 = Ix3 + m3 * r2**2
    assert_same(d.M, [[M11, 0, 0], [0, M22, M23], [0, M23, M33]], d.q)
    # the printed Christoffel symbols; Γ_312 = l1 m3 r2 s3 is a slip: Γ_312 = 0 (M31 = M12 = 0
    # and M32 does not depend on θ1), and the derivation has no other nonzero symbols
    A = (Iy2 - Iz2 - m2 * r1**2) * c2 * s2 + (Iy3 - Iz3) * c23 * s23
    A -= m3 * (l1 * c2 + r2 * c23) * (l1 * s2 + r2 * s23)
    B = (Iy3 - Iz3) * c23 * s23 - m3 * r2 * s23 * (l1 * c2 + r2 * c23)
    printed = {
        (1, 1, 2): A,
        (1, 1, 3): B,
        (1, 2, 1): A,
        (1, 3, 1): B,
        (2, 1, 1): -A,
        (2, 2, 3): -l1 * m3 * r2 * s3,
        (2, 3, 2): -l1 * m3 * r2 * s3,
        (2, 3, 3): -l1 * m3 * r2 * s3,
        (3, 1, 1): -B,
        (3, 2, 2): l1 * m3 * r2 * s3,
    }
    gamma = nonzero_christoffel(d)
    assert set(gamma) == set(printed)
    for key, value in printed.items():
        assert is_zero(gamma[key] - value, d.q), key
    assert d.christoffel[2, 0, 1] == 0  # Γ_312
    # eq. (4.25) with the g the print drops from its second term
    N = [0, -(m2 * g * r1 + m3 * g * l1) * c2 - m3 * g * r2 * c23, -m3 * g * r2 * c23]
    assert_same(d.g, sp.Matrix(N), d.q)


def test_scara_matches_mls_example_4_4_with_the_third_row_corrected(robots):
    d = derive(robots["scara"], numeric=False)
    s = d.symbol
    m1, m2, m3, m4, g = s("m1"), s("m2"), s("m3"), s("m4"), s("g0")
    Iz1, Iz2, Iz3, Iz4 = s("I1zz"), s("I2zz"), s("I3zz"), s("I4zz")
    r1, l1, r2, l2 = s("c1y"), s("d2y"), s("c2y"), s("d3y")
    alpha = Iz1 + r1**2 * m1 + l1**2 * m2 + l1**2 * m3 + l1**2 * m4
    beta = Iz2 + Iz3 + Iz4 + l2**2 * m3 + l2**2 * m4 + m2 * r2**2
    gamma = l1 * l2 * m3 + l1 * l2 * m4 + l1 * m2 * r2
    delta = Iz3 + Iz4
    c2 = sp.cos(d.q[1])
    M_book = sp.Matrix(
        [
            [alpha + beta + 2 * gamma * c2, beta + gamma * c2, delta, 0],
            [beta + gamma * c2, beta, delta, 0],
            [delta, delta, delta, 0],  # printed "δ δ δ δ 0": one δ too many
            [0, 0, 0, m4],
        ]
    )
    assert_same(d.M, M_book, d.q)
    assert_same(d.g, sp.Matrix([0, 0, 0, m4 * g]), d.q)


def test_prr_matches_exam_exercise_1(robots):
    d = derive(robots["prr"], numeric=False)
    s = d.symbol
    m1, m2, m3, g0, dc3 = s("m1"), s("m2"), s("m3"), s("g0"), s("c3x")
    Ic2yy, Ic3xx, Ic3yy, Ic3zz = s("I2yy"), s("I3xx"), s("I3yy"), s("I3zz")
    _, q2, q3 = d.q
    _, w2, w3 = d.qd
    s2, c2, s3, c3 = sp.sin(q2), sp.cos(q2), sp.sin(q3), sp.cos(q3)
    M_exam = sp.Matrix(
        [
            [m1 + m2 + m3, -m3 * dc3 * c2 * c3, m3 * dc3 * s2 * s3],
            [-m3 * dc3 * c2 * c3, Ic2yy + Ic3xx + (Ic3yy - Ic3xx + m3 * dc3**2) * c3**2, 0],
            [m3 * dc3 * s2 * s3, 0, Ic3zz + m3 * dc3**2],
        ]
    )
    assert_same(d.M, M_exam, d.q)
    a3, a4 = Ic3yy - Ic3xx + m3 * dc3**2, m3 * dc3
    c_exam = sp.Matrix(
        [
            a4 * (s2 * c3 * (w2**2 + w3**2) + 2 * c2 * s3 * w2 * w3),
            -2 * a3 * s3 * c3 * w2 * w3,
            a3 * s3 * c3 * w2**2,
        ]
    )
    assert_same(d.C * sp.Matrix(d.qd), c_exam, d.q)
    g_exam = sp.Matrix([g0 * (m1 + m2 + m3), -m3 * dc3 * g0 * c2 * c3, m3 * dc3 * g0 * s2 * s3])
    assert_same(d.g, g_exam, d.q)
    # Ex. 1 c): of the link parameters that the assumptions leave, 8 enter the dynamics
    used = {x.name for x in d.parameters} - {x.name for x in d.unused_parameters}
    assert used - {"g0", "d3y"} == {"m1", "m2", "m3", "I2yy", "c3x", "I3xx", "I3yy", "I3zz"}


def test_spherical_pendulum_matches_mls_eq_4_7_in_pinocchio_order(robots):
    d = derive(robots["spherical_pendulum"], numeric=False)
    _, theta = d.q  # Pinocchio's order (φ, θ); the book's q is (θ, φ)
    dphi, dtheta = d.qd
    m, g = d.symbol("m2"), d.symbol("g0")
    l = -d.symbol("c2z")  # noqa: E741  the bob hangs at −l along the rod's z axis
    st, ct = sp.sin(theta), sp.cos(theta)
    M_book = sp.Matrix([[m * l**2, 0], [0, m * l**2 * st**2]])  # (θ, φ)
    c_book = sp.Matrix([-m * l**2 * st * ct * dphi**2, 2 * m * l**2 * st * ct * dtheta * dphi])
    g_book = sp.Matrix([m * g * l * st, 0])
    P = [1, 0]  # ours[i] = book[P[i]]
    assert_same(d.M, sp.Matrix(2, 2, lambda i, j: M_book[P[i], P[j]]), d.q)
    assert_same(d.C * sp.Matrix(d.qd), sp.Matrix([c_book[P[i]] for i in range(2)]), d.q)
    assert_same(d.g, sp.Matrix([g_book[P[i]] for i in range(2)]), d.q)
    assert is_zero(d.V - (-m * g * l * ct), d.q)


# ------------------------------------------------------------------------ against Pinocchio
@pytest.mark.parametrize("name", BUNDLED)
@pytest.mark.parametrize("numeric", [True, False], ids=["numeric", "symbolic"])
def test_every_term_equals_pinocchio(robots, name, numeric):
    robot = robots[name]
    d = derive(robot, numeric=numeric)
    model, data = robot.model, robot.model.createData()
    poe = poe_model(robot)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = robot.random_configuration(rng)
        v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        close(d.evaluate(d.M, q), robot.M(q))
        close(d.evaluate(d.C, q, v), robot.C(q, v))
        close(d.evaluate(d.g, q).ravel(), robot.g(q))
        close(d.evaluate(d.T, q, v), pin.computeKineticEnergy(model, data, q, v))
        close(d.evaluate(d.V, q), pin.computePotentialEnergy(model, data, q))
        lhs = [d.evaluate(eq.lhs, q, v, a) for eq in d.equations]
        close(lhs, pin.rnea(model, data, q, v, a))  # rigid body only: no force elements
        # Γ_ijk against the product-of-exponentials derivatives ∂M/∂θ (MLS eq. (4.30))
        dM = poe.dM(q)  # [k, i, j]
        gamma = 0.5 * (
            np.einsum("kij->ijk", dM) + np.einsum("jik->ijk", dM) - np.einsum("ikj->ijk", dM)
        )
        close(d.evaluate(d.christoffel, q), gamma)


@pytest.mark.parametrize("name", BUNDLED)
def test_structure_equations_christoffel_and_skew_symmetry(robots, name):
    d = derive(robots[name], numeric=False)
    n = d.n
    qd = sp.Matrix(d.qd)
    assert d.M == d.M.T
    # Euler–Lagrange equations, differentiated from L on their own, are M q̈ + C q̇ + g
    tau = d.inverse_dynamics()
    for i in range(n):
        assert is_zero(d.equations[i].lhs - tau[i], d.q), i
    for i in range(n):
        for j in range(n):
            assert is_zero(d.C[i, j] - sum(d.christoffel[i, j, k] * d.qd[k] for k in range(n)), d.q)
            for k in range(n):  # Γ_ijk = Γ_ikj
                assert is_zero(d.christoffel[i, j, k] - d.christoffel[i, k, j], d.q)
    Mdot = sp.Matrix(
        n, n, lambda i, j: sum(d.M[i, j].diff(t) * w for t, w in zip(d.q, d.qd, strict=True))
    )
    N = Mdot - 2 * d.C
    assert_same(N + N.T, sp.zeros(n, n), d.q)  # Lemma 4.2
    assert is_zero((qd.T * d.M * qd)[0] / 2 - d.T, d.q)


def test_numeric_derivation_is_exact_rational():
    d = derive(pinarm.load("planar_2r_point_mass"))
    assert d.parameters == {}
    numbers = d.M.atoms(sp.Number) | d.g.atoms(sp.Number)
    assert all(isinstance(x, sp.Rational) for x in numbers)
    # M22 = m2 L2² = 1.5 · 0.8² exactly
    assert d.M[1, 1] == sp.Rational(24, 25)


def test_canonical_form():
    x, y = sp.symbols("x y")
    assert trig_polynomial(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1, [x]) == 0
    assert is_zero(sp.sin(x + y) - sp.sin(x) * sp.cos(y) - sp.cos(x) * sp.sin(y), [x, y])
    assert is_zero(sp.sin(2 * x) - 2 * sp.sin(x) * sp.cos(x), [x])
    assert not is_zero(sp.sin(x) ** 2 - sp.cos(x) ** 2, [x])


# ------------------------------------------------------------------------ refusals and limits
def test_continuous_joints_are_refused_with_the_joint_named():
    robot = pinarm.load("kinova")
    assert robot.nq != robot.nv
    with pytest.raises(pinarm.InputError, match=r"j2s6s200_joint_1.*continuous"):
        derive(robot)
    with pytest.raises(pinarm.InputError, match="continuous"):
        poe_model(robot)


URDF = """<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <joint name="{joint}" type="{kind}">
    <parent link="base"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
</robot>
"""


@pytest.mark.parametrize(
    ("kind", "joint", "what"),
    [("floating", "float_joint", "free-flyer"), ("planar", "slide_joint", "planar")],
)
def test_floating_and_planar_joints_are_refused(tmp_path, kind, joint, what):
    path = tmp_path / f"{kind}_box.urdf"
    path.write_text(URDF.format(name=f"{kind}_box", joint=joint, kind=kind))
    robot = pinarm.load(path)
    with pytest.raises(pinarm.InputError, match=rf"{joint}.*{what}") as info:
        derive(robot)
    assert info.value.argument == "robot"


def test_too_many_joints_is_an_error_not_a_run_that_never_ends():
    robot = pinarm.load("talos")
    start = time.perf_counter()
    with pytest.raises(pinarm.InputError, match=r"32 joints.*max_joints") as info:
        derive(robot)
    assert "max_joints=6" in str(info.value)
    assert time.perf_counter() - start < 5.0  # refused before any algebra
    with pytest.raises(pinarm.InputError, match="max_joints=3"):
        derive(pinarm.load("scara"), max_joints=3)
    with pytest.raises(pinarm.InputError, match=r"pinarm\.Robot"):
        derive("scara")  # type: ignore[arg-type]


# ------------------------------------------------------------------------ timing and output
def test_derivation_times_are_recorded(tmp_path):
    times = {}
    for name in BUNDLED:
        robot = pinarm.load(name)
        symbolic = derive(robot, numeric=False, memo=False)
        numeric = derive(robot, numeric=True, memo=False)
        times[name] = {
            "joints": symbolic.n,
            "symbolic_s": round(symbolic.seconds, 4),
            "numeric_s": round(numeric.seconds, 4),
        }
        assert symbolic.seconds > 0 and numeric.seconds > 0
    out = tmp_path / "derivation_times.json"
    out.write_text(json.dumps(times, indent=2))
    # Logged, not printed past pytest's capture: `pytest --log-cli-level=INFO` shows them.
    logging.getLogger("pinarm.tests").info("derivation times [s]: %s", json.dumps(times))
    # the promise: a 4-joint robot derives in under a minute
    assert times["scara"]["joints"] == 4
    assert times["scara"]["symbolic_s"] < 60.0
    assert times["scara"]["numeric_s"] < 60.0


def test_latex_text_and_command_output():
    d = derive(pinarm.load("planar_2r_point_mass"), numeric=False)
    tex = latex(d)
    assert r"\begin{align*}" in tex and r"\ddot{q}_{1}" in tex and r"\Gamma_{112}" in tex
    assert r"c_{2x}" in tex and r"\tau_{2}" in tex
    plain = text(d)
    assert "M11 = " in plain and "Gamma211 = " in plain and "= tau2" in plain
    command = derive_command("planar_2r_point_mass", latex=False)
    assert command.startswith("planar_2r_point_mass: M(q)") and "parameters [SI]" in command
    assert r"\begin{align*}" in derive_command("planar_2r_point_mass", latex=True)
    with pytest.raises(pinarm.UnknownNameError):
        derive_command("no_such_robot", latex=False)
    compile(generate_source(d), "<generated>", "exec")
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.M = None  # type: ignore[misc]
