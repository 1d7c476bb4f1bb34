"""Robot: dynamics identities, kinematics against finite differences, force elements, errors."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers import BUNDLED, random_states, robot

import pinarm
from pinarm.errors import InputError, MetadataError, SingularityError, UnknownNameError

PEERS = ("ur5", "panda", "kinova")  # kinova: continuous joints, nq = 9 != nv = 6
ALL = BUNDLED + PEERS
N_STATES = 200


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """Norm-relative difference ‖a − b‖ / (1 + ‖b‖)."""
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)) / (1.0 + np.linalg.norm(b)))


def fd_along(r: pinarm.Robot, f, q: np.ndarray, v: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central difference of f(q) along the velocity v (pinocchio.integrate for nq != nv)."""
    return (f(pin.integrate(r.model, q, h * v)) - f(pin.integrate(r.model, q, -h * v))) / (2 * h)


@pytest.mark.parametrize("name", ALL)
def test_mass_matrix_symmetric_positive_definite(name: str) -> None:
    r = robot(name)
    for q, _, _ in random_states(r, N_STATES, seed=1):
        M = r.M(q)
        assert np.array_equal(M, M.T)
        assert np.linalg.eigvalsh(M)[0] > 0.0


@pytest.mark.parametrize("name", ALL)
def test_rnea_equals_M_a_plus_nle_and_aba_inverts_it(name: str) -> None:
    r = robot(name)
    for q, v, a in random_states(r, N_STATES, seed=2):
        tau = r.rnea(q, v, a)
        assert rel(tau, r.M(q) @ a + r.C(q, v) @ v + r.g(q) + r.force_element_force(q, v)) < 1e-10
        assert rel(r.nle(q, v), r.rnea(q, v, np.zeros(r.nv))) < 1e-12
        if r.nu == r.nv:
            assert rel(r.aba(q, v, tau), a) < 1e-8


@pytest.mark.parametrize("name", ALL)
def test_coriolis_identities(name: str) -> None:
    """Ṁ − 2C skew (MLS Lemma 4.2), Ṁ = C + Cᵀ against finite differences, C v from rnea."""
    r = robot(name)
    for q, v, _ in random_states(r, N_STATES, seed=3):
        C = r.C(q, v)
        Mdot = r.Mdot(q, v)
        N = Mdot - 2 * C
        scale = 1.0 + np.linalg.norm(Mdot)
        assert np.linalg.norm(N + N.T) <= 1e-9 * scale
        assert rel(Mdot, fd_along(r, r.M, q, v)) < 1e-6
        zero = np.zeros(r.nv)
        damping = r.force_elements.dissipative_force(v)  # rnea includes D v
        assert rel(C @ v, r.rnea(q, v, zero) - r.rnea(q, zero, zero) - damping) < 1e-10


@pytest.mark.parametrize("name", ALL)
def test_energy_balance(name: str) -> None:
    """d(T + V)/dt along the passive flow equals minus the dissipated power."""
    r = robot(name)
    for q, v, _ in random_states(r, 50, seed=4, scale=1.0):
        if name == "spherical_pendulum" and abs(math.sin(q[1])) < 1e-3:
            continue
        a = r.aba(q, v, np.zeros(r.nu))
        dE_dq = fd_along(r, lambda qq, v=v: np.array([r.energy(qq, v)]), q, v)[0]
        dE = dE_dq + v @ r.M(q) @ a
        scale = 1.0 + abs(v @ r.M(q) @ a) + abs(dE_dq)
        assert abs(dE + r.dissipated_power(v)) <= 1e-6 * scale


@pytest.mark.parametrize("name", ALL)
def test_tip_kinematics_against_finite_differences(name: str) -> None:
    r = robot(name)
    for q, v, _ in random_states(r, 20, seed=5):
        J = r.tip_jacobian(q)
        assert J.shape == (3, r.nv)
        assert rel(J @ v, fd_along(r, r.tip_position, q, v)) < 1e-6
        assert np.allclose(r.frame_placement(q)[:3, 3], r.tip_position(q), atol=1e-14)
        for reference in ("local", "world", "local_world_aligned"):
            Jv = fd_along(
                r, lambda qq, ref=reference, v=v: r.frame_jacobian(qq, None, ref) @ v, q, v
            )
            assert rel(r.frame_bias_acceleration(q, v, None, reference), Jv) < 1e-6
        assert (
            rel(
                r.tip_bias_acceleration(q, v),
                fd_along(r, lambda qq, v=v: r.tip_jacobian(qq) @ v, q, v),
            )
            < 1e-6
        )


def test_planar_point_mass_tip_and_energy_closed_form() -> None:
    """Notes §4–§5: r2 = (L1 c1 + L2 c12, L1 s1 + L2 s12), V = (m1+m2) g L1 s1 + m2 g L2 s12."""
    r = robot("planar_2r_point_mass")
    L1, L2, m1, m2, g0 = 1.0, 0.8, 2.0, 1.5, 9.81
    for q, v, _ in random_states(r, 50, seed=6):
        c1, s1 = math.cos(q[0]), math.sin(q[0])
        c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
        assert np.allclose(r.tip_position(q), [L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0])
        V = (m1 + m2) * g0 * L1 * s1 + m2 * g0 * L2 * s12
        assert math.isclose(r.potential_energy(q), V, rel_tol=1e-12, abs_tol=1e-12)
        T = 0.5 * (m1 + m2) * L1**2 * v[0] ** 2 + 0.5 * m2 * L2**2 * (v[0] + v[1]) ** 2
        T += m2 * L1 * L2 * v[0] * (v[0] + v[1]) * math.cos(q[1])
        assert math.isclose(r.kinetic_energy(q, v), T, rel_tol=1e-12)


def test_two_mass_elastic_is_the_exam_model() -> None:
    """Exam Ex. 3, eqs. (7)–(8), with q positive downward and the spring on q − θ."""
    r = robot("two_mass_elastic")
    B, M, K, D, Ft, Fq, g0 = 1.0, 2.0, 100.0, 0.2, 0.5, 0.3, 9.81
    assert r.joint_names == ("B_theta", "M_q")
    assert np.array_equal(r.S, [[1.0], [0.0]])
    for (th, q), (dth, dq), (ddth, ddq) in random_states(r, 50, seed=7):
        tau = r.rnea([th, q], [dth, dq], [ddth, ddq])
        eq7 = B * ddth + K * (th - q) + D * (dth - dq) + Ft * dth
        eq8 = M * ddq + K * (q - th) - M * g0 + D * (dq - dth) + Fq * dq
        assert np.allclose(tau, [eq7, eq8], rtol=1e-12, atol=1e-12)
        V = 0.5 * K * (q - th) ** 2 - M * g0 * q
        assert math.isclose(r.potential_energy([th, q]), V, rel_tol=1e-12, abs_tol=1e-12)
        assert math.isclose(
            r.dissipated_power([dth, dq]), D * (dth - dq) ** 2 + Ft * dth**2 + Fq * dq**2
        )


def test_underactuated_actuation_matrix() -> None:
    r = robot("pendubot")
    assert r.nu == 1 and r.S.shape == (2, 1)
    q, v = np.array([0.3, -0.2]), np.array([0.1, 0.4])
    a = r.aba(q, v, [2.0])
    assert np.allclose(r.M(q) @ a + r.nle(q, v), [2.0, 0.0], atol=1e-12)
    assert np.array_equal(r.generalized_force([2.0]), [2.0, 0.0])
    with pytest.raises(InputError, match="tau"):
        r.aba(q, v, [1.0, 2.0])
    with pytest.raises(ValueError, match="read-only"):
        r.S[0, 0] = 5.0


def test_spherical_pendulum_singular_at_the_bottom() -> None:
    """MLS eq. (4.7): M = diag(m l² sin²θ, m l²) in Pinocchio's (φ, θ) order: singular at θ = 0."""
    r = robot("spherical_pendulum")
    assert np.allclose(r.M([0.3, 0.5]), np.diag([math.sin(0.5) ** 2, 1.0]))
    with pytest.raises(SingularityError, match=r"M\(q\)") as info:
        r.aba([0.0, 0.0], [0.1, 0.0], [0.0, 0.0])
    assert info.value.quantity == "M(q)"
    assert np.all(np.isfinite(r.aba([0.0, 0.5], [0.1, 0.0], [0.0, 0.0])))


def test_gravity_from_metadata_and_overrides() -> None:
    assert np.array_equal(robot("planar_2r_point_mass").gravity, [0.0, -9.81, 0.0])
    assert np.array_equal(robot("planar_2r").gravity, [0.0, 0.0, 0.0])
    assert np.array_equal(robot("ur5").gravity, [0.0, 0.0, -9.81])
    loaded = pinarm.load("planar_2r", gravity=(0, -9.81, 0))
    assert np.array_equal(loaded.gravity, [0.0, -9.81, 0.0])
    assert np.linalg.norm(loaded.g([0.1, 0.2])) > 1.0
    assert np.array_equal(robot("planar_2r").g([0.1, 0.2]), [0.0, 0.0])
    moved = robot("planar_2r_point_mass").with_gravity([0.0, -1.62, 0.0])
    assert np.allclose(
        moved.g([0.0, 0.0]), robot("planar_2r_point_mass").g([0.0, 0.0]) * 1.62 / 9.81
    )
    with pytest.raises(InputError, match="gravity"):
        pinarm.load("planar_2r", gravity=(0, 1))


def test_scaled_inertias_scale_M_and_g() -> None:
    r = robot("elbow_3r")
    heavy = r.with_scaled_inertias(1.1)
    q = np.array([0.1, 0.7, -0.4])
    assert np.allclose(heavy.M(q), 1.1 * r.M(q), rtol=1e-12)
    assert np.allclose(heavy.g(q), 1.1 * r.g(q), rtol=1e-12)
    with pytest.raises(InputError, match="scale"):
        r.with_scaled_inertias(-1.0)
    with pytest.raises(InputError, match="scale"):
        r.with_scaled_inertias([1.0, 2.0])


def test_named_configurations() -> None:
    assert np.allclose(robot("planar_2r_point_mass").configuration("hanging"), [-math.pi / 2, 0])
    assert np.allclose(robot("pendubot").configuration("upright"), [math.pi / 2, 0])
    assert np.allclose(
        robot("planar_2r_point_mass").g(robot("planar_2r_point_mass").configuration("hanging")),
        0,
        atol=1e-12,
    )
    with pytest.raises(UnknownNameError, match="hangin"):
        robot("pendubot").configuration("hangin")


def test_urdf_dynamics_damping_and_friction_are_applied(tmp_path) -> None:
    """Pinocchio drops <dynamics damping friction>; pinarm applies them as force elements."""
    source = (pinarm.catalog.robots_dir() / "planar_2r.urdf").read_text()
    marked = source.replace(
        '<child link="link1"/>',
        '<child link="link1"/>\n    <dynamics damping="0.5" friction="0.1"/>',
    )
    path = tmp_path / "damped.urdf"
    path.write_text(marked)
    r = pinarm.load(path)
    q, v = np.array([0.2, 0.3]), np.array([-2.0, 1.0])
    assert np.allclose(r.force_element_force(q, v), [0.5 * -2.0 - 0.1, 0.0])
    assert math.isclose(r.dissipated_power(v), 0.5 * 4.0 + 0.1 * 2.0)
    plain = robot("planar_2r")
    assert np.allclose(r.rnea(q, v, v) - plain.rnea(q, v, v), [-1.1, 0.0])


def test_inputs_are_converted() -> None:
    r = robot("planar_2r_point_mass")
    reference = r.M(np.array([1.0, 0.0]))
    assert np.array_equal(r.M([1, 0]), reference)
    assert np.array_equal(r.M((1.0, 0.0)), reference)
    assert np.array_equal(r.M(np.array([1, 0], dtype=np.int32)), reference)
    assert np.array_equal(r.M(np.array([1.0, 0.0], dtype=np.float32)), reference)
    assert r.rnea([0, 0], [0, 0], [0, 0]).dtype == np.float64


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ([0.0], "q: expected a vector of length 2"),
        ([[[0.0, 0.0]]], "q: expected a 1-D vector of length 2"),
        ([[0.0, 0.0, 0.0]], r"q: expected a 2-D array of shape \(N, 2\)"),
        ([np.nan, 0.0], "q: expected finite values"),
        ([0.0, np.inf], "q: expected finite values"),
        ("ab", "q: expected an array of numbers"),
        (None, "q: expected an array of numbers"),
        (np.array(["a", "b"]), "q: expected a real numeric array"),
        (np.array([1 + 1j, 0]), "q: expected a real numeric array"),
    ],
)
def test_bad_configurations_are_refused(value, match: str) -> None:
    r = robot("planar_2r_point_mass")
    with pytest.raises(InputError, match=match) as info:
        r.M(value)
    assert info.value.argument == "q"


def test_bad_velocity_and_acceleration_name_the_argument() -> None:
    r = robot("planar_2r_point_mass")
    with pytest.raises(InputError, match=r"^v: "):
        r.C([0, 0], [0, 0, 0])
    with pytest.raises(InputError, match=r"^a: "):
        r.rnea([0, 0], [0, 0], [0, math.nan])


def test_unnormalized_continuous_joint_is_refused() -> None:
    r = robot("kinova")
    q = r.neutral()
    q[:2] = [2.0, 0.0]  # cos, sin of the first continuous joint, norm 2
    with pytest.raises(InputError, match="norm 1"):
        r.M(q)
    assert np.isclose(np.linalg.norm(r.normalize(q)[:2]), 1.0)


def test_unknown_frames_and_references() -> None:
    r = robot("planar_2r_point_mass")
    with pytest.raises(UnknownNameError, match="did you mean 'tip'"):
        r.frame_position([0, 0], "tips")
    with pytest.raises(UnknownNameError, match="reference"):
        r.frame_jacobian([0, 0], "tip", "global")


def test_frames_shared_by_joint_and_link_prefer_the_link() -> None:
    r = robot("z1")
    q = r.neutral()
    body = r.model.getFrameId("gripperStator", pin.FrameType.BODY)
    pin.framesForwardKinematics(r.model, r.data, q)
    assert np.allclose(r.tip_position(q), r.data.oMf[body].translation)


def test_unknown_robot_lists_close_matches() -> None:
    with pytest.raises(UnknownNameError, match="planar_2r_point_mass") as info:
        pinarm.load("planar_2r_pointmass")
    assert "planar_2r_point_mass" in info.value.close
    with pytest.raises(InputError, match="name"):
        pinarm.load(42)  # type: ignore[arg-type]


def test_urdf_errors(tmp_path) -> None:
    with pytest.raises(pinarm.URDFError, match="no such file"):
        pinarm.load(tmp_path / "missing.urdf")
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(pinarm.URDFError, match="malformed XML"):
        pinarm.load(broken)
    source = (pinarm.catalog.robots_dir() / "planar_2r.urdf").read_text()
    negative = tmp_path / "negative.urdf"
    negative.write_text(source.replace('<mass value="2.0"/>', '<mass value="-2.0"/>'))
    with pytest.raises(pinarm.URDFError, match=r"link 'link1'.*mass must be >= 0"):
        pinarm.load(negative)
    triangle = tmp_path / "triangle.urdf"
    triangle.write_text(source.replace('izz="0.1670833333333333"', 'izz="0.5"'))
    with pytest.raises(pinarm.URDFError, match="triangle inequality"):
        pinarm.load(triangle)


def test_metadata_errors_are_clear() -> None:
    info = pinarm.catalog.info("planar_2r")
    model = pin.buildModelFromUrdf(str(info.urdf))
    from dataclasses import replace

    from pinarm.force_elements import assemble

    elements = assemble((), [], model.nv)
    with pytest.raises(MetadataError, match="actuated joint 'joint9'"):
        pinarm.Robot(model, replace(info, actuated=("joint9",)), elements)
    with pytest.raises(MetadataError, match="tip frame 'nowhere'"):
        pinarm.Robot(model, replace(info, tip="nowhere"), elements)
    bare = pinarm.Robot(model, replace(info, tip=None), elements)
    with pytest.raises(MetadataError, match="no tip frame"):
        bare.tip_position([0.0, 0.0])


def test_robots_pickle_for_process_pools() -> None:
    import pickle

    for name in ("two_mass_elastic", "kinova"):
        r = robot(name).with_scaled_inertias(1.1)
        copy = pickle.loads(pickle.dumps(r))
        q, v, a = random_states(r, 1, seed=9)[0]
        assert np.array_equal(copy.rnea(q, v, a), r.rnea(q, v, a))
        assert copy.info == r.info
        assert copy.data is not r.data


@pytest.mark.parametrize("name", ALL)
def test_fast_paths_equal_the_raw_pinocchio_calls_bit_for_bit(name: str) -> None:
    """The checked calls return Pinocchio's numbers unchanged (crba's default convention,
    ABA in WORLD, f_e added in numpy), whichever test their fast path makes."""
    r = robot(name)
    m, d, fe = r.model, r.model.createData(), r.force_elements
    for q, v, a in random_states(r, 20, seed=13):
        f = fe.force(q, v)
        tau = r.rnea(q, v, a)
        assert np.array_equal(r.M(q), pin.crba(m, d, q))
        assert np.array_equal(tau, pin.rnea(m, d, q, v, a) + f)
        assert np.array_equal(r.nle(q, v), pin.nonLinearEffects(m, d, q, v) + f)
        assert np.array_equal(r.g(q), pin.computeGeneralizedGravity(m, d, q))
        if r.fully_actuated:
            expected = pin.aba(m, d, q, v, tau - f, pin.Convention.WORLD)
            assert np.array_equal(r.aba(q, v, tau), expected)


@pytest.mark.parametrize("name", ["planar_2r", "ur5", "panda_arm", "panda", "scara", "prr"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("index", [0, -1])
def test_fast_paths_refuse_non_finite_float64_arrays(name: str, bad: float, index: int) -> None:
    """A float64 vector of the right shape takes the fast path: a NaN or inf in any argument,
    the first joint's angle included (crba's local frames never see it), is still refused."""
    r = robot(name)
    q, v, a = random_states(r, 1, seed=3)[0]
    tau = r.rnea(q, v, a)
    for method, args in (("M", (q,)), ("g", (q,)), ("nle", (q, v)), ("rnea", (q, v, a))):
        for k, argument in enumerate("qva"[: len(args)]):
            x = [arg.copy() for arg in args]
            x[k][index] = bad
            with pytest.raises(InputError, match=rf"^{argument}: expected finite values"):
                getattr(r, method)(*x)
    for k, argument in enumerate(("q", "v", "tau")):
        x = [q.copy(), v.copy(), tau.copy()]
        x[k][index] = bad
        with pytest.raises(InputError, match=rf"^{argument}: expected finite values"):
            r.aba(*x)


def test_M_test_of_q_depends_on_the_joints() -> None:
    """With revolute joints only a finite q gives a finite M, so M tests finiteness alone (a
    huge angle is computed, as rnea computes it); a prismatic coordinate enters M squared, so a
    robot with one keeps the magnitude bound, and the overflow it catches is real."""
    planar = robot("planar_2r")
    q = np.array([1e150, 0.3])
    assert np.array_equal(planar.M(q), pin.crba(planar.model, planar.model.createData(), q))
    panda = robot("panda")  # its fingers are prismatic
    q = panda.neutral()
    q[7] = 1e200
    assert not np.isfinite(pin.crba(panda.model, panda.model.createData(), q)).all()
    with pytest.raises(InputError, match=r"^q: expected finite values of norm at most 1e\+100"):
        panda.M(q)
    scara = robot("scara")  # a prismatic joint: even a huge angle is refused
    with pytest.raises(InputError, match=r"^q: .*norm 1e\+150"):
        scara.M(np.array([1e150, 0.0, 0.0, 0.0]))


def test_aba_with_force_elements_refuses_a_tau_that_would_broadcast() -> None:
    r = robot("panda")  # URDF damping: tau − f_e would broadcast a length-1 tau
    q, v, _ = random_states(r, 1, seed=4)[0]
    for tau in (np.array([1.0]), np.ones((r.nv, 1)), 1.0):
        with pytest.raises(InputError, match=r"^tau: "):
            r.aba(q, v, tau)
