"""Collision geometry: pairs, contacts and distances against coal and closed forms, the velocity
damper's Jacobian against finite differences, obstacles, and every error path."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pinarm
from pinarm.geometry import Box, Cylinder, Mesh, Sphere, distance_constraints

_INERTIAL = """<inertial><mass value="1"/><origin xyz="0 0 0"/>
  <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>"""


def _link(name: str, collision: str) -> str:
    return f'<link name="{name}">{_INERTIAL}{collision}</link>'


def _sphere(x: float, r: float = 0.05) -> str:
    return (
        f'<collision><origin xyz="{x} 0 0"/><geometry><sphere radius="{r}"/></geometry></collision>'
    )


def _joint(name: str, parent: str, child: str, x: float) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>'
    )


# A 3R planar arm whose links are spheres: closed-form distances. Sphere centres: link1 at 0.25 m
# along link 1's x, link2 at 0.4 m along link 2's (joint 2 at 0.5 m), link3 at 0.3 m along
# link 3's (joint 3 at 0.4 m from joint 2); the base carries a sphere at the origin.
SPHERES_URDF = (
    '<robot name="spheres">'
    + _link("base", _sphere(0.0))
    + _link("link1", _sphere(0.25))
    + _link("link2", _sphere(0.4))
    + _link("link3", _sphere(0.3))
    + _joint("j1", "base", "link1", 0.0)
    + _joint("j2", "link1", "link2", 0.5)
    + _joint("j3", "link2", "link3", 0.4)
    + "</robot>"
)


def _centres(q: np.ndarray) -> dict[str, np.ndarray]:
    a1, a2, a3 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    j2 = 0.5 * np.array([np.cos(a1), np.sin(a1), 0.0])
    j3 = j2 + 0.4 * np.array([np.cos(a2), np.sin(a2), 0.0])
    return {
        "base": np.zeros(3),
        "link1": j2 / 2,
        "link2": j2 + 0.4 * np.array([np.cos(a2), np.sin(a2), 0.0]),
        "link3": j3 + 0.3 * np.array([np.cos(a3), np.sin(a3), 0.0]),
    }


@pytest.fixture
def spheres(tmp_path):
    path = tmp_path / "spheres.urdf"
    path.write_text(SPHERES_URDF)
    return pinarm.load(path)


@pytest.fixture(scope="module")
def panda_arm():
    return pinarm.load("panda_arm")


def _rigid(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = pin.utils.rotate("z", yaw)
    T[:3, 3] = (x, y, z)
    return T


# ---------------------------------------------------------------------------- pairs
def test_spheres_pairs_exclude_adjacent_bodies(spheres):
    # base-link1, link1-link2, link2-link3 are joined by a joint: left out.
    assert set(spheres.collision_pairs) == {
        ("base", "link2"),
        ("base", "link3"),
        ("link1", "link3"),
    }


def test_panda_pairs_follow_the_srdf(panda_arm):
    model = panda_arm.collision_model
    assert len(model.geometry.collisionPairs) == 44
    assert len(model.disabled) == 35
    disabled = {frozenset(p) for p in model.disabled}
    for pair in panda_arm.collision_pairs:
        assert frozenset(pair) not in disabled
    # The locked fingers ride on joint 7 with the hand: no pair between them.
    assert ("panda_hand", "panda_leftfinger") not in panda_arm.collision_pairs
    assert model.model.nq == 7


# ---------------------------------------------------------------------------- closed forms
def test_spheres_distances_closed_form(spheres):
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-3, 3, 3)
        c = _centres(q)
        for d in spheres.distances(q):
            a, b = d.links
            expected = np.linalg.norm(c[b] - c[a]) - 0.1
            assert d.distance == pytest.approx(expected, abs=1e-9)
            np.testing.assert_allclose(d.point_b - d.point_a, d.distance * d.normal, atol=1e-9)
        assert spheres.min_distance(q) == pytest.approx(
            min(x.distance for x in spheres.distances(q))
        )
        assert spheres.in_collision(q) == (spheres.min_distance(q) <= 0)


def test_obstacle_distances_closed_form(spheres):
    q = np.array([0.3, -0.4, 0.2])
    c = _centres(q)
    spheres.add_obstacle("ball", Sphere(0.1), _rigid(0.9, 0.5, 0.0))
    spheres.add_obstacle("crate", Box(0.2, 0.4, 0.6), pin.SE3(np.eye(3), np.array([-0.6, 0, 0])))
    spheres.add_obstacle("post", Cylinder(0.05, 2.0), _rigid(0.0, -0.8, 0.0))
    ball, crate, post = np.array([0.9, 0.5, 0]), np.array([-0.6, 0, 0]), np.array([0, -0.8, 0])
    half = np.array([0.1, 0.2, 0.3])
    found = {d.links: d.distance for d in spheres.distances(q)}
    for link in ("base", "link1", "link2", "link3"):
        assert found[(link, "ball")] == pytest.approx(np.linalg.norm(c[link] - ball) - 0.15)
        outside = np.maximum(np.abs(c[link] - crate) - half, 0.0)
        assert found[(link, "crate")] == pytest.approx(np.linalg.norm(outside) - 0.05)
        radial = np.linalg.norm((c[link] - post)[:2])  # the post's axis is z; the arm is at z = 0
        assert found[(link, "post")] == pytest.approx(radial - 0.1)


@settings(max_examples=30, deadline=None)
@given(
    x=st.floats(-1.5, 1.5),
    y=st.floats(-1.5, 1.5),
    r=st.floats(0.01, 0.5),
)
def test_sphere_obstacle_contact_iff_closer_than_radii(tmp_path_factory, x, y, r):
    path = tmp_path_factory.mktemp("urdf") / "spheres.urdf"
    path.write_text(SPHERES_URDF)
    robot = pinarm.load(path)
    robot.add_obstacle("ball", Sphere(r), _rigid(x, y, 0.0))
    q = np.array([0.4, 0.5, -0.6])
    gaps = [np.linalg.norm(c - [x, y, 0]) - r - 0.05 for c in _centres(q).values()]
    if abs(min(gaps)) > 1e-9:
        assert robot.in_collision(q) == (min(gaps) < 0)
        assert ("link3", "ball") in robot.collision_pairs
    assert robot.min_distance(q) == pytest.approx(min(min(gaps), 0.3), abs=1e-9) or min(gaps) > 0.3


# ---------------------------------------------------------------------------- the damper
def _distance(robot, q, links):
    return {d.links: d.distance for d in robot.distances(q)}[links]


def _fd_distance(robot, q, links, eps=1e-6, side=0):
    """∂d/∂q by central differences (side 0), forward (+1) or backward (−1) ones."""
    grad = np.zeros(robot.nv)
    d0 = _distance(robot, q, links)
    for k in range(robot.nv):
        dq = np.zeros(robot.nv)
        dq[k] = eps
        plus = _distance(robot, q + dq, links) if side >= 0 else d0
        minus = _distance(robot, q - dq, links) if side <= 0 else d0
        grad[k] = (plus - minus) / ((2 if side == 0 else 1) * eps)
    return grad


def test_damper_rows_are_minus_the_distance_gradient_for_both_bodies(spheres):
    spheres.add_obstacle("ball", Sphere(0.1), _rigid(0.9, 0.5, 0.0))
    q = np.array([0.3, 2.2, 1.9])  # link3 folded back towards link1 and the base
    G, h, pairs = distance_constraints(spheres, q, influence=10.0, safety=0.01, gain=0.5)
    assert G.shape == (len(pairs), 3) and h.shape == (len(pairs),)
    rows = {p.links: (G[i], h[i], p) for i, p in enumerate(pairs)}
    assert set(rows) == set(spheres.collision_pairs)
    for links, (row, hi, pair) in rows.items():
        np.testing.assert_allclose(row, -_fd_distance(spheres, q, links), atol=1e-7)
        assert hi == pytest.approx(0.5 * (pair.distance - 0.01))
    # link1-link3: joint 1 moves both points, and the distance not at all: the row's first
    # entry vanishes only because J_a is subtracted from J_b (each is ~0.3 m/rad there).
    row = rows[("link1", "link3")][0]
    assert abs(row[0]) < 1e-9 and abs(row[1]) > 0.05 and abs(row[2]) > 0.05


def test_damper_rows_on_the_panda_match_finite_differences(panda_arm):
    robot = pinarm.load("panda_arm")
    robot.add_obstacle("box", Box(0.3, 0.3, 0.3), _rigid(0.45, 0.1, 0.35, 0.3))
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 8:
        q = robot.random_configuration(rng)
        if robot.in_collision(q):
            continue
        G, _, pairs = distance_constraints(robot, q, influence=0.08, safety=0.0)
        for i, pair in enumerate(pairs):
            # GJK stops at its tolerance: a box-hull distance jitters by ~1e-8 m, so the steps
            # are 1e-4 rad (most pairs agree to 1e-9). Where two geometries of a link (the
            # fingers' boxes) are equally close the distance has a kink and the row is the slope
            # of the closest one: one of the one-sided differences.
            errors = [
                np.abs(G[i] + _fd_distance(robot, q, pair.links, 1e-4, side)).max()
                for side in (0, 1, -1)
            ]
            assert min(errors) < 5e-4, (pair.links, errors)
            checked += 1


def test_normal_points_from_a_to_b(spheres):
    spheres.add_obstacle("ball", Sphere(0.1), _rigid(0.9, 0.5, 0.0))
    for q in (np.array([0.3, -0.4, 0.2]), np.array([0.55, 0.0, 0.0])):
        for d in spheres.distances(q):
            assert np.linalg.norm(d.normal) == pytest.approx(1.0)
            assert np.dot(d.point_b - d.point_a, d.normal) == pytest.approx(d.distance, abs=1e-9)
            if d.distance > 0:  # moving b along the normal moves it away from a
                moved = np.linalg.norm(d.point_b + 1e-3 * d.normal - d.point_a)
                assert moved == pytest.approx(d.distance + 1e-3)
    # The arm stretched towards the ball's centre, 1.03 m away: link 2's sphere (0.9 m out)
    # overlaps it by 0.02 m, and the normal points from link 2's centre to the ball's.
    q = np.array([np.arctan2(0.5, 0.9), 0.0, 0.0])
    contact = {d.links: d for d in spheres.distances(q)}[("link2", "ball")]
    assert contact.distance < 0
    centres = _centres(q)
    expected = (np.array([0.9, 0.5, 0.0]) - centres["link2"]) / np.linalg.norm(
        np.array([0.9, 0.5, 0.0]) - centres["link2"]
    )
    np.testing.assert_allclose(contact.normal, expected, atol=1e-9)


def test_damper_keeps_the_safety_distance(spheres):
    """Steps that satisfy G δq ≤ h never bring a pair below the safety distance (to first
    order): walk link 3 towards a ball along the projected descent direction."""
    spheres.add_obstacle("ball", Sphere(0.1), _rigid(1.25, 0.0, 0.0))
    q = np.array([0.6, -0.3, -0.3])
    for _ in range(200):
        G, h, _ = distance_constraints(spheres, q, influence=0.2, safety=0.02, gain=0.5)
        step = np.array([-0.01, 0.0, 0.0])  # drives link 3 into the ball
        for g_row, h_row in zip(G, h, strict=True):
            if g_row @ step > h_row:
                step = step * (h_row / (g_row @ step))
        q = q + step
    assert spheres.min_distance(q) > 0.02 - 1e-3


# ---------------------------------------------------------------------------- obstacles
def test_obstacles_add_remove_and_pickle(spheres):
    q = np.array([0.3, -0.4, 0.2])
    before = spheres.collision_pairs
    spheres.add_obstacle("ball", Sphere(0.1), _rigid(0.9, 0.5, 0.0))
    assert set(spheres.collision_pairs) - set(before) == {
        (link, "ball") for link in ("base", "link1", "link2", "link3")
    }
    copy = pickle.loads(pickle.dumps(spheres))
    assert list(copy.obstacles) == ["ball"]
    np.testing.assert_array_equal(copy.obstacles["ball"].placement, _rigid(0.9, 0.5, 0.0))
    assert copy.min_distance(q) == spheres.min_distance(q)
    spheres.remove_obstacle("ball")
    assert spheres.collision_pairs == before and not spheres.obstacles


def test_mesh_obstacle_is_its_hull(spheres, tmp_path):
    # A unit cube as an ASCII STL (12 triangles) placed like a Box(1, 1, 1): the same distances.
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
             (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]  # fmt: skip
    lines = ["solid cube"]
    for face in faces:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {' '.join(map(str, corners[i]))}" for i in face]
        lines += ["endloop", "endfacet"]
    (tmp_path / "cube.stl").write_text("\n".join([*lines, "endsolid cube"]) + "\n")
    q = np.array([0.3, -0.4, 0.2])
    spheres.add_obstacle("cube", Mesh(tmp_path / "cube.stl"), _rigid(-1.2, 0.3, 0.0, 0.4))
    meshed = {d.links: d.distance for d in spheres.distances(q)}
    spheres.remove_obstacle("cube")
    spheres.add_obstacle("cube", Box(1, 1, 1), _rigid(-1.2, 0.3, 0.0, 0.4))
    boxed = {d.links: d.distance for d in spheres.distances(q)}
    for key, value in boxed.items():
        assert meshed[key] == pytest.approx(value, abs=1e-6)


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("make", "argument"),
    [
        (lambda: Box(0.1, 0.0, 0.1), "sy"),
        (lambda: Box(0.1, 0.1, -1.0), "sz"),
        (lambda: Sphere(float("nan")), "r"),
        (lambda: Cylinder(0.1, 0), "length"),
        (lambda: Cylinder("wide", 1.0), "r"),
    ],
)
def test_shapes_refuse_non_positive_sizes(make, argument):
    with pytest.raises(pinarm.InputError) as info:
        make()
    assert info.value.argument == argument


def test_mesh_path_is_checked(tmp_path):
    with pytest.raises(pinarm.InputError, match="no such file"):
        Mesh(tmp_path / "missing.stl")
    with pytest.raises(pinarm.InputError, match="a regular file"):
        Mesh(tmp_path)
    (tmp_path / "junk.stl").write_text("not a mesh")
    with pytest.raises(pinarm.InputError, match="path"):
        Mesh(tmp_path / "junk.stl").geometry()


@pytest.mark.parametrize(
    ("placement", "match"),
    [
        (np.diag([2.0, 1.0, 1.0, 1.0]), "rigid transform"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "det R"),
        (np.eye(3), "4×4"),
        (np.full((4, 4), np.nan), "finite"),
        (np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1.0]]), "last row"),
        ("here", "4×4"),
    ],
)
def test_placement_must_be_rigid(spheres, placement, match):
    with pytest.raises(pinarm.InputError, match=match) as info:
        spheres.add_obstacle("ball", Sphere(0.1), placement)
    assert info.value.argument == "placement"
    assert not spheres.obstacles


def test_obstacle_names_and_shapes_are_checked(spheres):
    spheres.add_obstacle("ball", Sphere(0.1), np.eye(4))
    for name in ("ball", "link2", "", 3):
        with pytest.raises(pinarm.InputError, match="name"):
            spheres.add_obstacle(name, Sphere(0.1), np.eye(4))
    with pytest.raises(pinarm.InputError, match="shape"):
        spheres.add_obstacle("cone", object(), np.eye(4))
    with pytest.raises(pinarm.InputError, match="obstacles"):
        spheres.remove_obstacle("nothing")


def test_robot_without_collision_geometry_says_so():
    robot = pinarm.load("planar_2r")
    assert not robot.has_collision_geometry
    for call in (robot.in_collision, robot.collisions, robot.min_distance, robot.distances):
        with pytest.raises(pinarm.PinarmError, match="planar_2r has no collision geometry"):
            call([0.0, 0.0])
    with pytest.raises(pinarm.PinarmError, match="no collision geometry"):
        distance_constraints(robot, [0.0, 0.0])


def test_missing_collision_mesh_is_named(tmp_path):
    text = SPHERES_URDF.replace(
        '<sphere radius="0.05"/></geometry></collision></link><link name="link2">',
        '<mesh filename="gone.stl"/></geometry></collision></link><link name="link2">',
    )
    assert "gone.stl" in text
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    robot = pinarm.load(path)  # the dynamics do not need it
    with pytest.raises(pinarm.URDFError, match=r"link 'link1' mesh 'gone\.stl'"):
        robot.in_collision([0.0, 0.0, 0.0])


def test_srdf_pairs_and_unknown_links(tmp_path):
    path = tmp_path / "spheres.urdf"
    path.write_text(SPHERES_URDF)
    srdf = tmp_path / "spheres.srdf"
    srdf.write_text('<robot name="s"><disable_collisions link1="link3" link2="link1"/></robot>')
    robot = pinarm.load(path, srdf=srdf)
    assert set(robot.collision_pairs) == {("base", "link2"), ("base", "link3")}
    assert pickle.loads(pickle.dumps(robot)).collision_pairs == robot.collision_pairs
    srdf.write_text('<robot name="s"><disable_collisions link1="link3" link2="elbow"/></robot>')
    with pytest.raises(pinarm.URDFError, match="'elbow' is not a link") as info:
        pinarm.load(path, srdf=srdf)
    assert info.value.element == "disable_collisions link1='link3' link2='elbow'"
    with pytest.raises(pinarm.URDFError, match="no such SRDF"):
        pinarm.load(path, srdf=tmp_path / "none.srdf")
    srdf.write_text("<robot")
    with pytest.raises(pinarm.URDFError, match="malformed SRDF"):
        pinarm.load(path, srdf=srdf)
    with pytest.raises(pinarm.InputError, match="srdf"):
        pinarm.load(path, srdf=3)


def test_damper_arguments_are_checked(spheres):
    q = np.zeros(3)
    with pytest.raises(pinarm.InputError, match="influence"):
        distance_constraints(spheres, q, influence=0.01, safety=0.02)
    with pytest.raises(pinarm.InputError, match="gain"):
        distance_constraints(spheres, q, gain=0.0)
    with pytest.raises(pinarm.InputError, match="q"):
        distance_constraints(spheres, [0.0, np.nan, 0.0])
