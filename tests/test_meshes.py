"""Unresolved meshes: a warning at load naming the first URI and the layout package_dirs needs,
a short export error saying the fix, and playback without meshes when asked."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import umsgpack

import pinarm
from pinarm.errors import MeshWarning, URDFError
from pinarm.sim import Trajectory
from pinarm.viz import export_html
from pinarm.viz.meshcat import _payloads

PACKAGES = Path(__file__).resolve().parent / "data" / "packages"
MESH_ARM = PACKAGES / "mesh_arm" / "urdf" / "mesh_arm.urdf"


def _trajectory(robot: pinarm.Robot) -> Trajectory:
    t = np.linspace(0.0, 1.0, 6)
    return Trajectory.from_samples(t, np.column_stack([t, -t]), robot=robot)


def test_a_folder_that_resolves_nothing_warns_at_load(tmp_path: Path) -> None:
    with pytest.warns(MeshWarning) as record:
        robot = pinarm.load(MESH_ARM, package_dirs=tmp_path)
    (warning,) = [w.message for w in record if isinstance(w.message, MeshWarning)]
    assert warning.uri == "package://mesh_arm/meshes/base.stl" and warning.count == 3
    assert "DIR/mesh_arm/meshes/base.stl" in str(warning)
    assert robot.nq == 2  # the dynamics do not need the meshes
    with pytest.raises(URDFError) as info:
        export_html(robot, _trajectory(robot), tmp_path / "x.html")
    message = str(info.value)
    assert "'package://mesh_arm/meshes/base.stl'" in message and "3 files in all" in message
    assert "package_dirs=DIR" in message and "meshes=False" in message
    assert "link1.dae" not in message and len(message) < 800  # the first, not every link
    assert not (tmp_path / "x.html").exists()


def test_resolved_meshes_do_not_warn() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", MeshWarning)
        pinarm.load(MESH_ARM, package_dirs=PACKAGES)
        pinarm.load("panda_arm")


def _objects(page: str) -> dict[str, dict]:
    """The set_object commands of an exported page, by meshcat path."""
    commands = [umsgpack.unpackb(blob) for blob in _payloads(page)]
    return {c["path"]: c["object"] for c in commands if c["type"] == "set_object"}


def test_playback_without_meshes_draws_joints_and_links(tmp_path: Path) -> None:
    with pytest.warns(MeshWarning):
        robot = pinarm.load(MESH_ARM, package_dirs=tmp_path)
    playback = export_html(robot, _trajectory(robot), tmp_path / "x.html", meshes=False)
    assert playback.embedded == ()
    objects = _objects(playback.path.read_text(encoding="utf-8"))
    robot_nodes = {p.rsplit("/", 1)[-1]: o for p, o in objects.items() if "/robot/" in p}
    assert set(robot_nodes) == {
        "joint_shoulder",
        "joint_elbow",
        "link_elbow",  # shoulder -> elbow, 0.3 m
    }
    types = {name: o["geometries"][0]["type"] for name, o in robot_nodes.items()}
    assert types["joint_shoulder"] == "SphereGeometry"
    link = robot_nodes["link_elbow"]["geometries"][0]
    assert link["type"] == "CylinderGeometry" and link["height"] == pytest.approx(0.3)
    assert not any("_meshfile" in str(o) for o in objects.values())
    with pytest.raises(pinarm.errors.InputError, match="meshes"):
        export_html(robot, _trajectory(robot), tmp_path / "y.html", meshes="no")
