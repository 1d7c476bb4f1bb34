"""The hand-written closed forms of pinarm.closed_form against Pinocchio, and their errata.

Reference values come from Pinocchio (crba, computeCoriolisMatrix, computeGeneralizedGravity,
rnea plus the force elements), never from a printed number of the sources.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from helpers import BUNDLED, random_states, robot

import pinarm
from pinarm import closed_form
from pinarm.closed_form import (
    ALIASES,
    MODULES,
    ClosedForm,
    Erratum,
    elbow_3r,
    for_robot,
    pendubot,
    prr,
    scara,
    spherical_pendulum,
    two_mass_elastic,
)

N_STATES = 200
TOL = 1e-10


def close(a: Any, b: Any, tol: float = TOL) -> bool:
    """‖a − b‖ <= tol (1 + ‖b‖), False for different shapes."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return False
    return bool(np.linalg.norm(a - b) <= tol * (1.0 + np.linalg.norm(b)))


def relative_error(a: Any, b: Any) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.linalg.norm(a - b) / (1.0 + np.linalg.norm(b)))


#: The bundled robots, and the catalog robots that reuse one of their closed forms.
NAMES = BUNDLED + tuple(a for a in ALIASES if a in pinarm.robots())


@pytest.fixture(scope="module", params=NAMES)
def name(request: pytest.FixtureRequest) -> str:
    return request.param


# ------------------------------------------------------------------------------ coverage


def test_every_bundled_robot_has_a_closed_form() -> None:
    assert set(MODULES) == set(BUNDLED)
    assert set(ALIASES.values()) <= set(MODULES)
    assert not set(ALIASES) & set(MODULES)
    for key in NAMES:
        module = MODULES[ALIASES.get(key, key)]
        assert for_robot(robot(key)).module is module
        assert ALIASES.get(key, key) == module.NAME
        assert tuple(robot(key).joint_names) == module.JOINTS
        for function in ("M", "C", "christoffel", "g", "rnea"):
            assert callable(getattr(module, function)), (key, function)
        assert all(isinstance(e, Erratum) for e in module.ERRATA)


# ---------------------------------------------------------------------- against Pinocchio


def test_matches_pinocchio(name: str) -> None:
    r = robot(name)
    cf = for_robot(r)
    worst: dict[str, float] = {}
    for q, v, a in random_states(r, N_STATES, seed=1):
        pairs = {
            "M": (cf.M(q), r.M(q)),
            "C": (cf.C(q, v), r.C(q, v)),
            "g": (cf.g(q), r.g(q)),
            "f_e": (cf.f_e(q, v), r.force_element_force(q, v)),
            "rnea": (cf.rnea(q, v, a), r.rnea(q, v, a)),
        }
        for key, (mine, reference) in pairs.items():
            worst[key] = max(worst.get(key, 0.0), relative_error(mine, reference))
    assert all(e <= TOL for e in worst.values()), worst


def test_batched_calls_equal_per_state_calls(name: str) -> None:
    r = robot(name)
    cf = for_robot(r)
    states = random_states(r, N_STATES, seed=2)
    Q, V, A = (np.array([s[i] for s in states]) for i in range(3))
    batched = {
        "M": cf.M(Q),
        "C": cf.C(Q, V),
        "g": cf.g(Q),
        "christoffel": cf.christoffel(Q),
        "f_e": cf.f_e(Q, V),
        "rnea": cf.rnea(Q, V, A),
    }
    n = r.nv
    expected_shapes = {
        "M": (N_STATES, n, n),
        "C": (N_STATES, n, n),
        "g": (N_STATES, n),
        "christoffel": (N_STATES, n, n, n),
        "f_e": (N_STATES, n),
        "rnea": (N_STATES, n),
    }
    for key, value in batched.items():
        assert value.shape == expected_shapes[key], key
    for i, (q, v, a) in enumerate(states):
        single = {
            "M": cf.M(q),
            "C": cf.C(q, v),
            "g": cf.g(q),
            "christoffel": cf.christoffel(q),
            "f_e": cf.f_e(q, v),
            "rnea": cf.rnea(q, v, a),
        }
        for key, value in single.items():
            assert value.shape == expected_shapes[key][1:], key
            np.testing.assert_allclose(batched[key][i], value, rtol=0, atol=1e-14, err_msg=key)
    # two leading axes
    Q2, V2, A2 = (X.reshape(2, N_STATES // 2, n) for X in (Q, V, A))
    np.testing.assert_allclose(
        cf.rnea(Q2, V2, A2).reshape(N_STATES, n),
        batched["rnea"],
        rtol=0,
        atol=1e-14,
    )


def test_christoffel_symbols(name: str) -> None:
    """Γ contracted with v is C; Γ_ijk = Γ_ikj; Γ equals eq. (4.22) on finite differences of M."""
    r = robot(name)
    cf = for_robot(r)
    n = r.nv
    eps = 1e-6
    for q, v, _ in random_states(r, N_STATES, seed=3):
        gamma = cf.christoffel(q)
        assert gamma.shape == (n, n, n)
        assert close(np.einsum("ijk,k->ij", gamma, v), cf.C(q, v))
        assert close(gamma, gamma.transpose(0, 2, 1), 0.0)
    for q, _, _ in random_states(r, 20, seed=4):
        # dM[k] = ∂M/∂q_k by central differences of the closed-form M
        dM = np.array([(cf.M(q + eps * e) - cf.M(q - eps * e)) / (2 * eps) for e in np.eye(n)])
        # Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_kj/∂q_i)
        expected = 0.5 * (
            np.einsum("kij->ijk", dM) + np.einsum("jik->ijk", dM) - np.einsum("ikj->ijk", dM)
        )
        assert close(cf.christoffel(q), expected, 1e-7)


def test_mdot_minus_2c_is_skew(name: str) -> None:
    r = robot(name)
    cf = for_robot(r)
    eps = 1e-6
    for q, v, _ in random_states(r, 20, seed=5):
        mdot = (cf.M(q + eps * v) - cf.M(q - eps * v)) / (2 * eps)
        S = mdot - 2.0 * cf.C(q, v)
        assert close(S, -S.T, 1e-7)


def test_planar_2r_gravity_override() -> None:
    r = pinarm.load("planar_2r", gravity=(0.0, -9.81, 0.0))
    cf = for_robot(r)
    assert cf.gravity.tolist() == [0.0, -9.81, 0.0]
    assert np.linalg.norm(cf.g(np.array([0.3, 0.2]))) > 1.0
    for q, v, a in random_states(r, N_STATES, seed=6):
        assert close(cf.g(q), r.g(q))
        assert close(cf.rnea(q, v, a), r.rnea(q, v, a))
    # the default has no gravity (eq. (4.11))
    assert close(for_robot(robot("planar_2r")).g(np.array([0.3, 0.2])), np.zeros(2), 0.0)


def test_gravity_of_any_magnitude_and_ignored_components() -> None:
    """g0 comes from the gravity vector; components that do no work are accepted."""
    for name_, gravity in [
        ("planar_2r_point_mass", (0.0, -3.7, 0.0)),
        ("planar_2r_point_mass", (0.0, -9.81, -5.0)),  # z does no work in the plane
        ("pendubot", (0.0, 1.62, 2.0)),
        ("elbow_3r", (0.0, 0.0, -1.62)),
        ("two_mass_elastic", (0.0, 4.0, -9.81)),  # y acts on neither mass
        ("spherical_pendulum", (0.0, 0.0, 9.81)),
    ]:
        r = pinarm.load(name_, gravity=gravity)
        cf = for_robot(r)
        for q, _, _ in random_states(r, 20, seed=7):
            assert close(cf.g(q), r.g(q)), (name_, gravity)


# ----------------------------------------------------------- robots.toml against the URDF

nan = float("nan")


def _diag(x: float, y: float, z: float) -> np.ndarray:
    return np.diag([x, y, z])


def _unknown() -> np.ndarray:
    return np.full((3, 3), nan)


def _zz(izz: float) -> np.ndarray:
    out = _unknown()
    out[2, 2] = izz
    return out


def _bar(m: float, length: float, w: float, h: float) -> np.ndarray:
    """MLS Example 4.2: a bar along x."""
    return _diag(m * (w**2 + h**2) / 12, m * (length**2 + h**2) / 12, m * (length**2 + w**2) / 12)


def _expected_model(name: str, p: dict[str, float]) -> dict[str, Any]:
    """From robots.toml's parameters: joint placements (in the parent joint's frame), body
    masses, CoM levers (in the joint frame), rotational inertias about the CoM, and the tip
    position at q = 0 (NaN: not determined by the parameters)."""
    z3 = np.zeros(3)
    name = ALIASES.get(name, name)
    if name == "planar_2r_point_mass":
        return {
            "placements": [z3, (p["L1"], 0, 0)],
            "bodies": [
                (p["m1"], (p["L1"], 0, 0), np.zeros((3, 3))),
                (p["m2"], (p["L2"], 0, 0), np.zeros((3, 3))),
            ],
            "tip": (p["L1"] + p["L2"], 0, 0),
        }
    if name == "planar_2r":
        return {
            "placements": [z3, (p["l1"], 0, 0)],
            "bodies": [
                (p["m1"], (p["r1"], 0, 0), _bar(p["m1"], p["l1"], p["w"], p["h"])),
                (p["m2"], (p["r2"], 0, 0), _bar(p["m2"], p["l2"], p["w"], p["h"])),
            ],
            "tip": (p["l1"] + p["l2"], 0, 0),
        }
    if name == "pendubot":
        return {
            "placements": [z3, (p["l1"], 0, 0)],
            "bodies": [
                (p["m1"], (p["dc1"], 0, 0), _zz(p["I1"])),
                (p["m2"], (p["dc2"], 0, 0), _zz(p["I2"])),
            ],
            "tip": (p["l1"] + p["l2"], 0, 0),
        }
    if name == "elbow_3r":
        return {
            "placements": [z3, (0, 0, p["l0"]), (0, p["l1"], 0)],
            "bodies": [
                (p["m1"], (0, 0, p["r0"]), _diag(p["Ix1"], p["Iy1"], p["Iz1"])),
                (p["m2"], (0, p["r1"], 0), _diag(p["Ix2"], p["Iy2"], p["Iz2"])),
                (p["m3"], (0, p["r2"], 0), _diag(p["Ix3"], p["Iy3"], p["Iz3"])),
            ],
            "tip": (0, p["l1"] + p["l2"], p["l0"]),
        }
    if name == "scara":
        return {
            "placements": [z3, (0, p["l1"], 0), (0, p["l2"], 0), z3],
            "bodies": [
                (p["m1"], (0, p["r1"], 0), _zz(p["Iz1"])),
                (p["m2"], (0, p["r2"], 0), _zz(p["Iz2"])),
                (p["m3"], z3, _zz(p["Iz3"])),
                (p["m4"], z3, _zz(p["Iz4"])),
            ],
            "tip": (0, p["l1"] + p["l2"], nan),
        }
    if name == "prr":
        i2 = _unknown()
        i2[1, 1] = p["Ic2yy"]
        return {
            "placements": [z3, z3, (0, p["l2"], 0)],
            "bodies": [
                (p["m1"], (0, 0, -p["dc1"]), _unknown()),
                (p["m2"], z3, i2),
                (p["m3"], (p["dc3"], 0, 0), _diag(p["Ic3xx"], p["Ic3yy"], p["Ic3zz"])),
            ],
            "tip": (2 * p["dc3"], p["l2"], 0),  # robots.toml: tip at 2 dc3 along link 3
        }
    if name == "two_mass_elastic":
        return {
            "placements": [z3, (nan, nan, nan)],
            "bodies": [(p["B"], z3, _unknown()), (p["M"], z3, _unknown())],
            "tip": (nan, nan, nan),
        }
    if name == "spherical_pendulum":
        return {
            "placements": [z3, z3],
            "bodies": [(0.0, z3, np.zeros((3, 3))), (p["m"], (0, 0, -p["l"]), np.zeros((3, 3)))],
            "tip": (0, 0, -p["l"]),
        }
    raise AssertionError(name)


def _agree(expected: Any, actual: Any) -> bool:
    expected = np.asarray(expected, dtype=float)
    known = ~np.isnan(expected)
    return bool(np.allclose(np.asarray(actual)[known], expected[known], rtol=0, atol=1e-12))


def test_parameters_agree_with_urdf(name: str) -> None:
    r = robot(name)
    expected = _expected_model(name, r.parameters)
    model = r.model
    assert model.njoints - 1 == len(expected["bodies"]) == len(expected["placements"])
    for jid in range(1, model.njoints):
        placement = expected["placements"][jid - 1]
        assert _agree(placement, model.jointPlacements[jid].translation), (name, jid)
        mass, lever, inertia = expected["bodies"][jid - 1]
        body = model.inertias[jid]
        assert body.mass == pytest.approx(mass, abs=1e-12), (name, jid, "mass")
        assert _agree(lever, body.lever), (name, jid, "lever")
        assert _agree(inertia, body.inertia), (name, jid, "inertia")
    assert _agree(expected["tip"], r.tip_position(r.neutral()) if r.tip else []), name
    # the gravity constant, where robots.toml gives one, is the metadata's
    if "g0" in r.parameters:
        assert float(np.linalg.norm(r.gravity)) == pytest.approx(r.parameters["g0"])


# ------------------------------------------------------------------------------- errata

State = tuple[np.ndarray, np.ndarray, np.ndarray]
Check = tuple[Callable[..., Any] | None, Callable[..., Any], Callable[..., Any]]


def _pin_com_positions(r: pinarm.Robot, q: np.ndarray) -> np.ndarray:
    pin.forwardKinematics(r.model, r.data, q)
    return np.array(
        [r.data.oMi[j].act(r.model.inertias[j].lever) for j in range(1, r.model.njoints)]
    )


def _pin_body_energy(r: pinarm.Robot, q: np.ndarray, v: np.ndarray, body: int) -> float:
    pin.forwardKinematics(r.model, r.data, q, v)
    return 0.5 * float(r.model.inertias[body].vtiv(r.data.v[body]))


def _pin_com_velocity(r: pinarm.Robot, q: np.ndarray, v: np.ndarray, body: int) -> np.ndarray:
    pin.forwardKinematics(r.model, r.data, q, v)
    twist = r.data.v[body]
    c = r.model.inertias[body].lever
    return r.data.oMi[body].rotation @ (twist.linear + np.cross(twist.angular, c))


def _hat(x: np.ndarray) -> np.ndarray:
    return np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])


def _checks_planar_2r_point_mass() -> dict[tuple[str, str], Check]:
    """Checks of the planar_2r_point_mass (notes) errata."""
    checks: dict[tuple[str, str], Check] = {}
    r = robot("planar_2r_point_mass")
    p = r.parameters
    L1, L2, m1, m2 = p["L1"], p["L2"], p["m1"], p["m2"]
    g = -r.gravity[1]

    def h(q: np.ndarray) -> float:
        return m2 * L1 * L2 * np.sin(q[1])

    checks[("planar_2r_point_mass", "§22.2, C(θ, θ̇)")] = (
        lambda q, v, a: np.array([[-2 * h(q) * v[1], -h(q) * v[1]], [h(q) * v[0], 0.0]]),
        lambda q, v, a: np.array([[-h(q) * v[1], -h(q) * (v[0] + v[1])], [h(q) * v[0], 0.0]]),
        lambda q, v, a: robot("planar_2r_point_mass").C(q, v),
    )

    def kinetic(q: np.ndarray, v: np.ndarray) -> float:  # notes §4.3
        return (
            0.5 * (m1 + m2) * L1**2 * v[0] ** 2
            + 0.5 * m2 * L2**2 * (v[0] + v[1]) ** 2
            + m2 * L1 * L2 * v[0] * (v[0] + v[1]) * np.cos(q[1])
        )

    def lagrangian_printed(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
        s1, c1, c2 = np.sin(q[0]), np.cos(q[0]), np.cos(q[1])
        s12 = np.sin(q[0] + q[1])
        return kinetic(q, v) - (
            3 * (m1 + m2) * g * L1 * s1
            + 2 * m2 * g * L2 * s12 * c2
            + m2 * g * L2 * s1
            - m2 * g * L2 * s1
            + m2 * g * L2 * c1
            + m2 * g * L2 * c2
        )

    checks[("planar_2r_point_mass", "§6, Lagrangian")] = (
        lagrangian_printed,
        lambda q, v, a: (
            kinetic(q, v) - (m1 + m2) * g * L1 * np.sin(q[0]) - m2 * g * L2 * np.sin(q[0] + q[1])
        ),
        lambda q, v, a: (
            robot("planar_2r_point_mass").kinetic_energy(q, v)
            - robot("planar_2r_point_mass").potential_energy(q)
        ),
    )
    return checks


def _checks_pendubot() -> dict[tuple[str, str], Check]:
    """Checks of the pendubot (exam Ex. 4) errata."""
    checks: dict[tuple[str, str], Check] = {}
    _, a2, _, _, _ = pendubot.coefficients(robot("pendubot").parameters)

    def coriolis_pendubot(q: np.ndarray, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        # x: the quantity squared (printed: accelerations), v: the velocities
        s2 = np.sin(q[1])
        return np.array([-a2 * s2 * (x[1] ** 2 + 2 * v[0] * v[1]), a2 * s2 * x[0] ** 2])

    checks[("pendubot", "Ex. 4, eq. (20), Coriolis and centrifugal vector")] = (
        lambda q, v, a: coriolis_pendubot(q, a, v),
        lambda q, v, a: coriolis_pendubot(q, v, v),
        lambda q, v, a: robot("pendubot").nle(q, v) - robot("pendubot").g(q),
    )
    return checks


def _checks_elbow_3r() -> dict[tuple[str, str], Check]:
    """Checks of the elbow_3r (MLS Example 4.3) errata."""
    checks: dict[tuple[str, str], Check] = {}
    r = robot("elbow_3r")
    p = r.parameters
    g = -r.gravity[2]
    checks[("elbow_3r", "Example 4.3, Christoffel symbols, Γ312")] = (
        lambda q, v, a: p["l1"] * p["m3"] * p["r2"] * np.sin(q[2]),
        lambda q, v, a: elbow_3r.christoffel(q, p)[2, 0, 1],
        # C is linear in v: Γ_ijk = C(q, e_k)_ij
        lambda q, v, a: robot("elbow_3r").C(q, np.eye(3)[1])[2, 0],
    )

    def n2(q: np.ndarray, last: float) -> float:
        return -(p["m2"] * g * p["r1"] + p["m3"] * g * p["l1"]) * np.cos(q[1]) - last * p["m3"] * p[
            "r2"
        ] * np.cos(q[1] + q[2])

    checks[("elbow_3r", "Example 4.3, eq. (4.25), second row of N")] = (
        lambda q, v, a: n2(q, 1.0),
        lambda q, v, a: n2(q, g),
        lambda q, v, a: robot("elbow_3r").g(q)[1],
    )
    checks[("elbow_3r", "Example 4.3, link frames g_sl1(0), g_sl2(0), g_sl3(0)")] = (
        lambda q, v, a: np.array([[0, 0, 0], [0, p["r1"], 0], [0, p["l1"] + p["r2"], p["l0"]]]),
        lambda q, v, a: np.array(
            [[0, 0, p["r0"]], [0, p["r1"], p["l0"]], [0, p["l1"] + p["r2"], p["l0"]]]
        ),
        lambda q, v, a: _pin_com_positions(robot("elbow_3r"), np.zeros(3)),
    )
    return checks


def _checks_scara() -> dict[tuple[str, str], Check]:
    """Checks of the scara (MLS Example 4.4) errata."""
    checks: dict[tuple[str, str], Check] = {}
    r = robot("scara")
    p = r.parameters
    _, _, gamma, delta = scara.coefficients(p)
    checks[("scara", "Example 4.4, M(θ), third row")] = (
        lambda q, v, a: np.array([delta, delta, delta, delta, 0.0]),
        lambda q, v, a: np.array([delta, delta, delta, 0.0]),
        lambda q, v, a: robot("scara").M(q)[2],
    )

    def coriolis_scara(q: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = np.zeros((4, 4))
        hs = gamma * np.sin(q[1])
        out[0, 0], out[0, 1], out[1, 0] = -hs * v[1], -hs * (v[0] + v[1]), hs * v[0]
        return out

    checks[("scara", "Example 4.4, Coriolis matrix")] = (
        None,
        lambda q, v, a: coriolis_scara(q, v),
        lambda q, v, a: robot("scara").C(q, v),
    )
    l1, l2 = p["l1"], p["l2"]
    checks[("scara", "Example 4.4, joint twists ξ1 … ξ4")] = (
        lambda q, v, a: (
            np.array([[0, 0, 0, 0, 1], [l1, 0, 0, 0, 1], [l1 + l2, 0, 0, 0, 1], [0, 0, 1, 0, 0]]).T
        ),
        lambda q, v, a: (
            np.array(
                [
                    [0, 0, 0, 0, 0, 1],
                    [l1, 0, 0, 0, 0, 1],
                    [l1 + l2, 0, 0, 0, 0, 1],
                    [0, 0, 1, 0, 0, 0],
                ]
            ).T
        ),
        # spatial (world) Jacobian at θ = 0: its columns are the joint twists (v, ω)
        lambda q, v, a: pin.computeJointJacobians(
            robot("scara").model, robot("scara").data, np.zeros(4)
        ),
    )
    link_origins = [(0, p["r1"], 0), (0, l1 + p["r2"], 0), (0, l1 + l2, 0), (0, l1 + l2, 0)]
    masses = [p["m1"], p["m2"], p["m3"], p["m4"]]

    def transformed_inertias(printed: bool) -> np.ndarray:
        blocks = []
        for i in range(4):
            m, ph = masses[i], _hat(np.array(link_origins[i], dtype=float))
            inertia = robot("scara").model.inertias[i + 1].inertia  # 𝓘 about the CoM
            if printed:
                blocks.append(np.block([[m * np.eye(3), m * ph], [-m * ph, inertia]]))
            else:
                blocks.append(np.block([[m * np.eye(3), -m * ph], [m * ph, inertia - m * ph @ ph]]))
        return np.array(blocks)

    def pin_world_inertias() -> np.ndarray:
        rs = robot("scara")
        pin.forwardKinematics(rs.model, rs.data, np.zeros(4))
        return np.array([rs.data.oMi[j].act(rs.model.inertias[j]).matrix() for j in range(1, 5)])

    checks[("scara", "Example 4.4, transformed link inertia M'_i")] = (
        lambda q, v, a: transformed_inertias(printed=True),
        lambda q, v, a: transformed_inertias(printed=False),
        lambda q, v, a: pin_world_inertias(),
    )
    return checks


def _checks_prr() -> dict[tuple[str, str], Check]:
    """Checks of the prr (exam Ex. 1) errata."""
    checks: dict[tuple[str, str], Check] = {}
    r = robot("prr")
    p = r.parameters
    m2, m3, dc3 = p["m2"], p["m3"], p["dc3"]
    checks[("prr", "Ex. 1, kinetic energy T2")] = (
        lambda q, v, a: 0.5 * m2 * v[0] ** 2 + 0.5 * p["Ic2yy"] * v[0] ** 2,
        lambda q, v, a: 0.5 * m2 * v[0] ** 2 + 0.5 * p["Ic2yy"] * v[1] ** 2,
        lambda q, v, a: _pin_body_energy(robot("prr"), q, v, 2),
    )

    def v_c3(q: np.ndarray, v: np.ndarray, first: float) -> np.ndarray:
        s2, c2, s3, c3 = np.sin(q[1]), np.cos(q[1]), np.sin(q[2]), np.cos(q[2])
        return np.array(
            [
                -dc3 * (s2 * c3 * v[1] + first * s3 * v[2]),
                dc3 * c3 * v[2],
                v[0] + dc3 * (s2 * s3 * v[2] - c2 * c3 * v[1]),
            ]
        )

    checks[("prr", "Ex. 1, v_c3 = ṗ_c3, first component")] = (
        lambda q, v, a: v_c3(q, v, np.cos(q[2])),
        lambda q, v, a: v_c3(q, v, np.cos(q[1])),
        lambda q, v, a: _pin_com_velocity(robot("prr"), q, v, 3),
    )

    def t3(q: np.ndarray, v: np.ndarray, sign: float) -> float:
        s2, c2, s3, c3 = np.sin(q[1]), np.cos(q[1]), np.sin(q[2]), np.cos(q[2])
        translation = (
            0.5
            * m3
            * (
                (c2 * v[0] - dc3 * c3 * v[1]) ** 2
                + (s2 * s3 * v[0] + sign * dc3 * v[2]) ** 2
                + s2**2 * c3**2 * v[0] ** 2
            )
        )
        rotation = 0.5 * (
            (p["Ic3xx"] * s3**2 + p["Ic3yy"] * c3**2) * v[1] ** 2 + p["Ic3zz"] * v[2] ** 2
        )
        return translation + rotation

    checks[("prr", "Ex. 1, kinetic energy T3, second term")] = (
        lambda q, v, a: t3(q, v, -1.0),
        lambda q, v, a: t3(q, v, +1.0),
        lambda q, v, a: _pin_body_energy(robot("prr"), q, v, 3),
    )

    def y_printed(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        Y = prr.regressor(q, v, a, robot("prr").gravity)
        c3, s3 = np.cos(q[2]), np.sin(q[2])
        Y[1, 2] = c3 * a[1] - 2 * s3 * c3 * v[1] * v[2]
        return Y @ np.array(prr.coefficients(p))

    checks[("prr", "Ex. 1, regressor Y of eq. (3), row 2, column 3")] = (
        y_printed,
        lambda q, v, a: (
            prr.regressor(q, v, a, robot("prr").gravity) @ np.array(prr.coefficients(p))
        ),
        lambda q, v, a: robot("prr").rnea(q, v, a),
    )
    return checks


def _checks_two_mass_elastic() -> dict[tuple[str, str], Check]:
    """Checks of the two_mass_elastic (exam Ex. 3) errata."""
    checks: dict[tuple[str, str], Check] = {}
    r = robot("two_mass_elastic")
    p = r.parameters
    B, M, K, D, Ft, Fq = (p[k] for k in ("B", "M", "K", "D", "F_theta", "F_q"))
    g = -r.gravity[2]
    checks[("two_mass_elastic", "Ex. 3 a), elastic potential energy U_e")] = (
        lambda q, v, a: 0.5 * K * (v[0] - v[1]) ** 2 - M * g * q[1],
        lambda q, v, a: 0.5 * K * (q[0] - q[1]) ** 2 - M * g * q[1],
        lambda q, v, a: robot("two_mass_elastic").potential_energy(q),
    )

    def at_rest(q: np.ndarray) -> np.ndarray:  # eq. (9): θ̄ = q̄ − M g0 / K
        return np.array([q[1] - M * g / K, q[1]])

    checks[("two_mass_elastic", "Ex. 3 b), forced equilibrium conditions before eq. (9)")] = (
        lambda q, v, a: K * (at_rest(q)[0] - at_rest(q)[1]) - M * g,
        lambda q, v, a: K * (at_rest(q)[1] - at_rest(q)[0]) - M * g,
        # eq. (8) at rest: the second row of the dynamics vanishes
        lambda q, v, a: robot("two_mass_elastic").rnea(at_rest(q), np.zeros(2), np.zeros(2))[1],
    )

    def derivatives(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        # q_d and its first four derivatives at one instant (any values are realizable)
        return np.array([q[1], v[1], a[1], 3.0 * a[0], -4.0 * v[0]])

    def tau_reference(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
        x0, x1, x2, x3, x4 = derivatives(q, v, a)
        # θ_d from eq. (8) with D = 0 and its derivatives (calculus, not the printed lines)
        theta = x0 + (M * x2 + Fq * x1 - M * g) / K
        theta_dot = x1 + (M * x3 + Fq * x2) / K
        theta_ddot = x2 + (M * x4 + Fq * x3) / K
        rt = robot("two_mass_elastic")
        x, xd = np.array([theta, x0]), np.array([theta_dot, x1])
        lhs = rt.rnea(x, xd, np.array([theta_ddot, x2]))
        damper = D * (xd[0] - xd[1])  # the robot has D > 0; part c) sets D = 0
        assert abs(lhs[1] + damper) <= 1e-9 * (1 + abs(lhs[1]))  # eq. (8) holds
        return float(lhs[0] - damper)

    def tau_printed(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
        _, x1, x2, x3, _ = derivatives(q, v, a)
        return (
            B * M / K * x3
            + (Ft * M + Fq * B) / K * x3
            + ((B + M) + Ft * Fq) / K * x2
            + (Ft + Fq) * x1
            - M * g
        )

    def tau_corrected(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
        _, x1, x2, x3, x4 = derivatives(q, v, a)
        return (
            B * M / K * x4
            + (Ft * M + Fq * B) / K * x3
            + (B + M + Ft * Fq / K) * x2
            + (Ft + Fq) * x1
            - M * g
        )

    checks[("two_mass_elastic", "Ex. 3 c), inverse dynamics τ_d(t), last expression")] = (
        tau_printed,
        tau_corrected,
        tau_reference,
    )
    return checks


def _checks_spherical_pendulum() -> dict[tuple[str, str], Check]:
    """Checks of the spherical_pendulum errata (the printed T has l⁴, visible for l ≠ 1)."""
    checks: dict[tuple[str, str], Check] = {}
    rs = robot("spherical_pendulum")
    m, length = rs.parameters["m"], 2.0
    model = rs.model.copy()
    model.inertias[2] = pin.Inertia(m, np.array([0.0, 0.0, -length]), np.zeros((3, 3)))
    data = model.createData()

    def speed2(q: np.ndarray, v: np.ndarray) -> float:  # ‖ṙ‖² of eq. (4.6), q = (φ, θ)
        return length**2 * (v[1] ** 2 + np.sin(q[1]) ** 2 * v[0] ** 2)

    checks[("spherical_pendulum", "Example 4.1, kinetic energy T")] = (
        lambda q, v, a: 0.5 * m * length**2 * speed2(q, v),
        lambda q, v, a: 0.5 * m * speed2(q, v),
        lambda q, v, a: pin.computeKineticEnergy(model, data, q, v),
    )
    return checks


def _checks() -> dict[tuple[str, str], Check]:
    """(robot, erratum location) -> (printed, corrected, reference), each f(q, v, a)."""
    checks: dict[tuple[str, str], Check] = {}
    checks.update(_checks_planar_2r_point_mass())
    checks.update(_checks_pendubot())
    checks.update(_checks_elbow_3r())
    checks.update(_checks_scara())
    checks.update(_checks_prr())
    checks.update(_checks_two_mass_elastic())
    checks.update(_checks_spherical_pendulum())
    return checks


CHECKS = _checks()
ALL_ERRATA = [(key, e) for key, module in MODULES.items() for e in module.ERRATA]


def test_every_erratum_has_a_check() -> None:
    listed = {(key, e.location) for key, e in ALL_ERRATA}
    assert listed == set(CHECKS)


@pytest.mark.parametrize(
    ("robot_name", "erratum"), ALL_ERRATA, ids=[f"{k}: {e.location}" for k, e in ALL_ERRATA]
)
def test_erratum(robot_name: str, erratum: Erratum) -> None:
    """The printed expression differs from the reference at some state; the corrected one
    matches it at every state."""
    assert erratum.printed and erratum.corrected and erratum.source
    printed, corrected, reference = CHECKS[(robot_name, erratum.location)]
    states = random_states(robot(robot_name), 50, seed=8)
    differs = False
    for q, v, a in states:
        expected = reference(q, v, a)
        assert close(corrected(q, v, a), expected), (erratum.location, q, v, a)
        if printed is not None and relative_error_or_inf(printed(q, v, a), expected) > 1e-6:
            differs = True
    assert differs or printed is None, f"the printed {erratum.location} matches Pinocchio"


def relative_error_or_inf(a: Any, b: Any) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return relative_error(a, b) if a.shape == b.shape else float("inf")


def test_notes_printed_coriolis_gives_the_same_force() -> None:
    """§22.2's matrix is not the Christoffel one but gives the same C θ̇."""
    printed, _, _ = CHECKS[("planar_2r_point_mass", "§22.2, C(θ, θ̇)")]
    r = robot("planar_2r_point_mass")
    for q, v, a in random_states(r, 50, seed=9):
        assert close(printed(q, v, a) @ v, r.C(q, v) @ v)


def test_prr_vector_c_and_regressor() -> None:
    """The exam's vector c(q, q̇) is C q̇; the corrected regressor reproduces the dynamics."""
    r = robot("prr")
    p = r.parameters
    for q, v, a in random_states(r, 50, seed=10):
        assert close(prr.c(q, v, p), r.C(q, v) @ v)
        assert close(
            prr.regressor(q, v, a, r.gravity) @ np.array(prr.coefficients(p)), r.rnea(q, v, a)
        )


def test_two_mass_inverse_dynamics() -> None:
    """inverse_dynamics (D = 0) reproduces τ_d and θ_d against Pinocchio's dynamics."""
    r = robot("two_mass_elastic")
    p = dict(r.parameters)
    with pytest.raises(pinarm.InputError, match="D = 0"):
        two_mass_elastic.inverse_dynamics(np.zeros(5), p, r.gravity)
    p["D"] = 0.0
    _, corrected, reference = CHECKS[
        ("two_mass_elastic", "Ex. 3 c), inverse dynamics τ_d(t), last expression")
    ]
    states = random_states(r, 30, seed=11)
    qd = np.array([[q[1], v[1], a[1], 3.0 * a[0], -4.0 * v[0]] for q, v, a in states])
    theta, theta_dot, theta_ddot, tau = two_mass_elastic.inverse_dynamics(qd, p, r.gravity)
    assert tau.shape == (30,)
    for i, (q, v, a) in enumerate(states):
        assert tau[i] == pytest.approx(reference(q, v, a), rel=1e-12, abs=1e-9)
        assert tau[i] == pytest.approx(corrected(q, v, a), rel=1e-12, abs=1e-9)
    # θ_d, θ̇_d, θ̈_d satisfy eq. (8) with D = 0
    x = np.stack([theta, qd[:, 0]], axis=-1)
    xd = np.stack([theta_dot, qd[:, 1]], axis=-1)
    xdd = np.stack([theta_ddot, qd[:, 2]], axis=-1)
    lhs = two_mass_elastic.rnea(x, xd, xdd, p, r.gravity)
    np.testing.assert_allclose(lhs[:, 1], 0.0, atol=1e-9)
    np.testing.assert_allclose(lhs[:, 0], tau, rtol=1e-12, atol=1e-9)


# ------------------------------------------------------------------- the spherical pendulum


def test_spherical_pendulum_book_order() -> None:
    """In the book's order (θ, φ) the module's quantities are those printed in eq. (4.7)."""
    r = robot("spherical_pendulum")
    p = r.parameters
    m, length, g0 = p["m"], p["l"], -r.gravity[2]
    perm = list(spherical_pendulum.PERMUTATION)
    for q, v, _ in random_states(r, 50, seed=12):
        theta, _ = spherical_pendulum.to_book(q)
        theta_dot, phi_dot = spherical_pendulum.to_book(v)
        s, c = np.sin(theta), np.cos(theta)
        book_M = np.diag([m * length**2, m * length**2 * s**2])
        book_c = np.array(
            [-m * length**2 * s * c * phi_dot**2, 2 * m * length**2 * s * c * theta_dot * phi_dot]
        )
        book_N = np.array([m * g0 * length * s, 0.0])
        Mq = spherical_pendulum.M(q, p)
        assert close(Mq[np.ix_(perm, perm)], book_M)
        assert close(spherical_pendulum.to_book(spherical_pendulum.C(q, v, p) @ v), book_c)
        assert close(spherical_pendulum.to_book(spherical_pendulum.g(q, p, r.gravity)), book_N)
        assert close(spherical_pendulum.to_book(spherical_pendulum.to_book(q)), q, 0.0)
    # M is singular at θ = 0
    M0 = for_robot(r).M(np.array([0.7, 0.0]))
    assert np.linalg.matrix_rank(M0) == 1


# ------------------------------------------------------------------------ errors and API


def test_for_robot_without_closed_form() -> None:
    for other in ("ur5", "double_pendulum"):
        if other not in pinarm.robots():
            continue
        with pytest.raises(pinarm.UnknownNameError) as info:
            for_robot(pinarm.load(other))
        assert info.value.argument == "robot"
    # a bundled URDF loaded by path is not the catalog robot (no parameters)
    path = robot("planar_2r").info.urdf
    with pytest.raises(pinarm.UnknownNameError):
        for_robot(pinarm.load(path))


def test_for_robot_refuses_a_model_that_differs_from_the_parameters() -> None:
    heavier = robot("elbow_3r").with_scaled_inertias(1.1)
    with pytest.raises(pinarm.MetadataError, match="differs"):
        for_robot(heavier)
    assert isinstance(for_robot(heavier, check=False), ClosedForm)


@pytest.mark.parametrize(
    ("robot_name", "gravity"),
    [
        ("planar_2r_point_mass", (1.0, -9.81, 0.0)),
        ("planar_2r", (-9.81, 0.0, 0.0)),
        ("pendubot", (0.5, -9.81, 0.0)),
        ("elbow_3r", (0.0, 1.0, -9.81)),
        ("scara", (1.0, 0.0, -9.81)),
        ("prr", (0.0, -9.81, 0.0)),
        ("two_mass_elastic", (2.0, 0.0, -9.81)),
        ("spherical_pendulum", (0.0, -9.81, 0.0)),
    ],
)
def test_unsupported_gravity_raises(robot_name: str, gravity: tuple[float, float, float]) -> None:
    module = MODULES[robot_name]
    r = robot(robot_name)
    q = r.neutral()
    with pytest.raises(pinarm.InputError) as info:
        module.g(q, r.parameters, np.array(gravity))
    assert info.value.argument == "gravity"
    # bound to a robot with that gravity: M still works, g and rnea raise
    cf = for_robot(pinarm.load(robot_name, gravity=gravity))
    assert cf.M(q).shape == (r.nv, r.nv)
    with pytest.raises(pinarm.InputError, match="gravity"):
        cf.g(q)
    with pytest.raises(pinarm.InputError, match="gravity"):
        cf.rnea(q, q * 0, q * 0)


def test_bad_inputs_raise_input_errors() -> None:
    cf = for_robot(robot("elbow_3r"))
    for bad in (np.zeros(2), np.zeros((4, 2)), [0.0, np.nan, 0.0], "abc", None, 1.0):
        with pytest.raises(pinarm.InputError) as info:
            cf.M(bad)
        assert info.value.argument == "q"
    with pytest.raises(pinarm.InputError) as info:
        cf.C(np.zeros(3), np.zeros(4))
    assert info.value.argument == "v"
    with pytest.raises(pinarm.InputError) as info:
        cf.rnea(np.zeros(3), np.zeros(3), [1.0, np.inf, 0.0])
    assert info.value.argument == "a"
    with pytest.raises(pinarm.InputError) as info:
        elbow_3r.M(np.zeros(3), {"l1": 1.0})
    assert info.value.argument == "p"
    with pytest.raises(pinarm.InputError) as info:
        elbow_3r.g(np.zeros(3), robot("elbow_3r").parameters, (0.0, -9.81))
    assert info.value.argument == "gravity"
    # lists are accepted
    assert cf.M([0.1, 0.2, 0.3]).shape == (3, 3)


def test_closed_form_object() -> None:
    r = robot("two_mass_elastic")
    cf = for_robot(r)
    assert cf.name == "two_mass_elastic"
    assert cf.module is two_mass_elastic
    assert cf.errata == two_mass_elastic.ERRATA
    assert cf.gravity.tolist() == r.gravity.tolist()
    with pytest.raises(ValueError, match="read-only"):
        cf.gravity[0] = 1.0
    with pytest.raises(TypeError):
        cf.parameters["K"] = 1.0  # type: ignore[index]
    assert "two_mass_elastic" in repr(cf)
    # robots without force elements: zeros of the right shape
    other = for_robot(robot("scara"))
    assert other.f_e(np.zeros((5, 4)), np.ones((5, 4))).shape == (5, 4)
    assert not other.f_e(np.zeros(4), np.ones(4)).any()
    # binding by hand
    manual = ClosedForm(scara, robot("scara").parameters, (0.0, 0.0, -9.81))
    assert manual.name == "scara"
    assert closed_form.MODULES["scara"] is scara
    with pytest.raises(pinarm.InputError):
        ClosedForm(scara, {"l1": 1.0}, (0.0, 0.0, -9.81))
    with pytest.raises(pinarm.InputError):
        ClosedForm(scara, [1.0, 2.0], (0.0, 0.0, -9.81))  # type: ignore[arg-type]
