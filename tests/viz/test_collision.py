"""Obstacles and contacts in the exported playback: drawn where they are, the contact marker at
the first contact and shown from its frame on, and left out when asked or without obstacles."""

from __future__ import annotations

import numpy as np
import pytest
import umsgpack
from sphere_arm import centres, rigid
from sphere_arm import load as load_arm

import pinarm
from pinarm.geometry import Box, Cylinder, Sphere
from pinarm.sim import simulate
from pinarm.viz import Overlays, export_html
from pinarm.viz.meshcat import _payloads

BALL = np.array([0.0, 0.9, 0.0])


def _commands(page: str) -> list[dict]:
    return [umsgpack.unpackb(blob) for blob in _payloads(page)]


@pytest.fixture
def crash(tmp_path):
    """The sphere arm turning into a ball (link 2 touches it), with a box and a post nearby."""
    robot = load_arm(tmp_path)
    robot.add_obstacle("ball", Sphere(0.1), rigid(*BALL))
    robot.add_obstacle("crate", Box(0.2, 0.2, 0.2), rigid(-0.8, 0.0, 0.0, 0.3))
    robot.add_obstacle("post", Cylinder(0.05, 0.5), rigid(0.0, -1.0, 0.0))

    def push(t, q, v):
        return np.array([1.0, -5.0 * q[1] - 0.5 * v[1], -5.0 * q[2] - 0.5 * v[2]])

    with pytest.warns(pinarm.CollisionWarning):
        trajectory = simulate(robot, push, np.zeros(3), np.zeros(3), 2.0, 0.01)
    return robot, trajectory


def test_obstacles_and_the_first_contact_are_drawn(crash, tmp_path):
    robot, trajectory = crash
    result = export_html(robot, trajectory, tmp_path / "crash.html")
    page = result.path.read_text(encoding="utf-8")
    assert "obstacles" in page and "first contacts" in page  # the legend
    commands = _commands(page)
    objects = {c["path"]: c for c in commands if c["type"] == "set_object"}
    transforms = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands
                  if c["type"] == "set_transform"}  # fmt: skip
    for name in ("ball", "crate", "post"):
        path = f"/meshcat/pinarm/obstacles/{name}"
        assert path in objects
        np.testing.assert_allclose(transforms[path][:3, 3], robot.obstacles[name].placement[:3, 3])
    ball = objects["/meshcat/pinarm/obstacles/ball"]["object"]["geometries"][0]
    assert ball["type"] == "SphereGeometry" and ball["radius"] == pytest.approx(0.1)
    # the contact marker: between link 2's sphere and the ball at the first contact
    (contact,) = trajectory.collisions()
    marker = "/meshcat/pinarm/overlays/contacts/0"
    assert marker in objects
    centre = centres(trajectory.q[contact.sample])["link2"]
    point = transforms[marker][:3, 3]
    assert np.linalg.norm(point - centre) == pytest.approx(0.05, abs=0.01)  # on the surface
    assert np.linalg.norm(point - BALL) == pytest.approx(0.1, abs=0.01)
    # hidden until its frame, then shown to the end
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    (clip,) = [a["clip"] for a in animation["animations"] if a["path"] == marker]
    keys = clip["tracks"][0]["keys"]
    assert keys[0]["value"] is False and keys[-1]["value"] is True
    shown = next(k["time"] for k in keys if k["value"]) / 30.0  # frames at 30 fps
    assert shown == pytest.approx(trajectory.t[contact.sample], abs=0.05)


def test_left_out_when_asked_or_without_obstacles(crash, tmp_path):
    robot, trajectory = crash
    page = export_html(
        robot, trajectory, tmp_path / "plain.html", overlays=Overlays(collisions=False)
    ).path.read_text(encoding="utf-8")
    paths = {c.get("path", "") for c in _commands(page)}
    assert not any("obstacles" in p or "contacts" in p for p in paths)
    (tmp_path / "bare").mkdir()
    bare = load_arm(tmp_path / "bare")
    page = export_html(bare, trajectory, tmp_path / "bare.html").path.read_text(encoding="utf-8")
    assert not any("obstacles" in c.get("path", "") for c in _commands(page))
    assert bare._collision_model is None  # the playback did not build it
    with pytest.raises(pinarm.InputError, match=r"overlays\.collisions"):
        Overlays(collisions="yes")


def test_the_robots_collision_shapes_move_with_it(crash, tmp_path):
    robot, trajectory = crash
    overlays = Overlays(collision_geometry=True)
    page = export_html(robot, trajectory, tmp_path / "shapes.html", overlays=overlays)
    commands = _commands(page.path.read_text(encoding="utf-8"))
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    names = [g.name for g in robot.collision_model.exact.geometryObjects][:4]  # the 4 spheres
    paths = [f"/meshcat/pinarm/collision/{name}" for name in names]
    assert set(paths) <= objects
    assert not any(p.startswith("/meshcat/pinarm/collision/ball") for p in objects)
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    # link 3's sphere at the last frame: where the closed form puts it
    keys = clips[paths[3]]["tracks"][0]["keys"]
    position = np.array(keys[-1]["value"])
    np.testing.assert_allclose(position, centres(trajectory.q[-1])["link3"], atol=1e-6)
    bare = pinarm.load("planar_2r")
    still = simulate(bare, None, [0.1, 0.2], [0.0, 0.0], 0.1, 0.01)
    with pytest.raises(pinarm.PinarmError, match="no collision geometry"):
        export_html(bare, still, tmp_path / "none.html", overlays=overlays)
