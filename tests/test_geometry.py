"""Collision geometry: pairs, contacts and distances against coal and closed forms, the velocity
damper's Jacobian against finite differences, obstacles, and every error path."""

from __future__ import annotations

import pickle

import coal
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sphere_arm import URDF, centres, rigid
from sphere_arm import load as load_arm

import pinarm
from benchmarks.geometry import raw_coal
from pinarm.geometry import Box, Cylinder, Mesh, Sphere, distance_constraints


@pytest.fixture
def spheres(tmp_path):
    return load_arm(tmp_path)


@pytest.fixture(scope="module")
def panda_arm():
    return pinarm.load("panda_arm")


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


# ---------------------------------------------------------------------------- against coal
@pytest.fixture(scope="module")
def raw_panda(panda_arm):
    """Coal on the Panda's URDF meshes as they are (no hulls), the fingers locked as in
    panda_arm, checking the same geometry pairs: built without pinarm.geometry (the geometry
    benchmark's reference, benchmarks.geometry.raw_coal)."""
    raw = raw_coal(panda_arm)
    return (raw["model"], raw["data"], *raw["meshes"])


def _mesh_contact(raw, q):
    model, data, geometry, geometry_data = raw
    return pin.computeCollisions(model, data, geometry, geometry_data, q, True)


def test_in_collision_never_misses_a_mesh_contact(panda_arm, raw_panda):
    """Random configurations (few contacts, all far from the boundary) and configurations within
    1 cm of it (bisection between a free and a colliding one): in_collision says what coal says
    on the raw meshes, neither missing a contact nor raising a false alarm (the pairs whose hulls
    come within 5 mm are decided on the meshes). At these seeds: 3000 random configurations,
    111 in contact; 1221 near the boundary, 555 in contact."""
    rng = np.random.default_rng(0)
    random = [panda_arm.random_configuration(rng) for _ in range(3000)]
    free = [q for q in random if not _mesh_contact(raw_panda, q)]
    colliding = [q for q in random if _mesh_contact(raw_panda, q)]
    assert len(colliding) > 40
    missed = [q for q in colliding if not panda_arm.in_collision(q)]
    false_random = [q for q in free if panda_arm.in_collision(q)]
    near = []
    for lo, hi in zip(free, colliding, strict=False):
        for _ in range(30):
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if _mesh_contact(raw_panda, mid) else (mid, hi)
        direction = (hi - lo) / np.linalg.norm(hi - lo)
        near += [lo + s * direction for s in np.linspace(-1e-2, 1e-2, 11)]
    truth = [_mesh_contact(raw_panda, q) for q in near]
    ours = [panda_arm.in_collision(q) for q in near]
    missed += [q for q, t, o in zip(near, truth, ours, strict=True) if t and not o]
    false_near = sum(o and not t for t, o in zip(truth, ours, strict=True))
    assert not missed
    assert len(false_random) == 0 and false_near == 0
    assert sum(truth) > 300
    # collisions() names the same contacts as in_collision.
    for q in colliding[:10]:
        assert panda_arm.collisions(q)
    for q in free[:10]:
        assert panda_arm.collisions(q) == ()


def test_distances_equal_coal_on_the_same_hulls(panda_arm, raw_panda):
    """Each link pair's distance is coal's computeDistances on hulls built here, minimised over
    the pair's geometries; every hull distance is at most the mesh distance (a hull contains its
    mesh)."""
    model, data, meshes, _ = raw_panda
    hulls = meshes.copy()
    for g in hulls.geometryObjects:
        if isinstance(g.geometry, coal.BVHModelBase):
            g.geometry.buildConvexRepresentation(False)
            g.geometry = g.geometry.convex
    hull_data, mesh_data = pin.GeometryData(hulls), pin.GeometryData(meshes)
    names = panda_arm.collision_model._links
    rng = np.random.default_rng(5)
    for _ in range(8):
        q = panda_arm.random_configuration(rng)
        pin.computeDistances(model, data, hulls, hull_data, q)
        pin.computeDistances(model, data, meshes, mesh_data, q)
        expected: dict[tuple[str, str], float] = {}
        for k, pair in enumerate(hulls.collisionPairs):
            links = (names[pair.first], names[pair.second])
            d = hull_data.distanceResults[k].min_distance
            expected[links] = min(expected.get(links, np.inf), d)
            mesh_d = mesh_data.distanceResults[k].min_distance
            if mesh_d > 0:
                assert d <= mesh_d + 1e-9
        found = {d.links: d.distance for d in panda_arm.distances(q)}
        assert found.keys() == expected.keys()
        for links, d in expected.items():
            assert found[links] == pytest.approx(d, abs=1e-6)
        assert panda_arm.min_distance(q) == pytest.approx(min(expected.values()), abs=1e-6)


@pytest.mark.parametrize(("name", "disabled"), [("ur5", 10), ("xarm7", 18), ("talos", 459)])
def test_example_robot_data_srdfs_apply(name, disabled):
    robot = pinarm.load(name)
    model = robot.collision_model
    assert model.has_geometry and len(model.disabled) == disabled
    assert robot.info.srdf is None and pinarm.geometry.default_srdf(robot.info.urdf) is not None
    checked = {frozenset(pair) for pair in robot.collision_pairs}
    assert not checked & {frozenset(pair) for pair in model.disabled}


# ---------------------------------------------------------------------------- closed forms
def test_spheres_distances_closed_form(spheres):
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-3, 3, 3)
        c = centres(q)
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
    c = centres(q)
    spheres.add_obstacle("ball", Sphere(0.1), rigid(0.9, 0.5, 0.0))
    spheres.add_obstacle("crate", Box(0.2, 0.4, 0.6), pin.SE3(np.eye(3), np.array([-0.6, 0, 0])))
    spheres.add_obstacle("post", Cylinder(0.05, 2.0), rigid(0.0, -0.8, 0.0))
    ball, crate, post = np.array([0.9, 0.5, 0]), np.array([-0.6, 0, 0]), np.array([0, -0.8, 0])
    half = np.array([0.1, 0.2, 0.3])
    found = {d.links: d.distance for d in spheres.distances(q)}
    # the base is welded to the world like the obstacles: no motion changes those pairs
    assert not {("base", "ball"), ("base", "crate"), ("base", "post")} & set(found)
    for link in ("link1", "link2", "link3"):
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
    q=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
)
def test_sphere_obstacle_contact_iff_closer_than_radii(tmp_path_factory, x, y, r, q):
    """For any ball and configuration: contact exactly when a closed-form gap is negative, and
    min_distance the smallest closed-form gap (self pairs and ball pairs)."""
    robot = load_arm(tmp_path_factory.mktemp("urdf"))
    robot.add_obstacle("ball", Sphere(r), rigid(x, y, 0.0))
    q = np.array(q)
    c = centres(q)
    gaps = [np.linalg.norm(p - [x, y, 0]) - r - 0.05 for link, p in c.items() if link != "base"]
    gaps += [np.linalg.norm(c[a] - c[b]) - 0.1 for a, b in spheres_pairs()]
    assert robot.min_distance(q) == pytest.approx(min(gaps), abs=1e-9)
    if abs(min(gaps)) > 1e-9:
        assert robot.in_collision(q) == (min(gaps) < 0)


def spheres_pairs() -> list[tuple[str, str]]:
    """The sphere arm's checked self pairs (the bodies joined by a joint left out)."""
    return [("base", "link2"), ("base", "link3"), ("link1", "link3")]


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
    spheres.add_obstacle("ball", Sphere(0.1), rigid(0.9, 0.5, 0.0))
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
    robot.add_obstacle("box", Box(0.3, 0.3, 0.3), rigid(0.45, 0.1, 0.35, 0.3))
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
    spheres.add_obstacle("ball", Sphere(0.1), rigid(0.9, 0.5, 0.0))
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
    offset = np.array([0.9, 0.5, 0.0]) - centres(q)["link2"]
    expected = offset / np.linalg.norm(offset)
    np.testing.assert_allclose(contact.normal, expected, atol=1e-9)


def test_damper_keeps_the_safety_distance(spheres):
    """Steps that satisfy G δq ≤ h never bring a pair below the safety distance (to first
    order): walk link 3 towards a ball along the projected descent direction."""
    spheres.add_obstacle("ball", Sphere(0.1), rigid(1.25, 0.0, 0.0))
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
    spheres.add_obstacle("ball", Sphere(0.1), rigid(0.9, 0.5, 0.0))
    assert set(spheres.collision_pairs) - set(before) == {
        (link, "ball") for link in ("link1", "link2", "link3")  # the base cannot move to it
    }
    copy = pickle.loads(pickle.dumps(spheres))
    assert list(copy.obstacles) == ["ball"]
    np.testing.assert_array_equal(copy.obstacles["ball"].placement, rigid(0.9, 0.5, 0.0))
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
    spheres.add_obstacle("cube", Mesh(tmp_path / "cube.stl"), rigid(-1.2, 0.3, 0.0, 0.4))
    meshed = {d.links: d.distance for d in spheres.distances(q)}
    spheres.remove_obstacle("cube")
    spheres.add_obstacle("cube", Box(1, 1, 1), rigid(-1.2, 0.3, 0.0, 0.4))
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
def test_placement_must_berigid(spheres, placement, match):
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
    text = URDF.replace(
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
    path.write_text(URDF)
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
