"""Meshes read only what the robot's package holds (issue 11 item 1; issue 12 item 3's missing
meshes): visual meshes and every file they reference come from below the URDF's folder or the
package folders given; everything else is refused, naming the link, the mesh and the path, and
never embedded; the export states what it embedded."""

from __future__ import annotations

import base64
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from helpers import edit

import pinarm
from pinarm.check import check_urdf
from pinarm.errors import URDFError
from pinarm.sim import Trajectory
from pinarm.viz import export_html, network_references
from pinarm.viz.meshcat import _payloads

DATA = Path(__file__).resolve().parent.parent / "data" / "packages"
SECRET = b"TOP-SECRET-CONTENT"


@pytest.fixture
def package(tmp_path: Path) -> Path:
    """A copy of tests/data/packages (the mesh_arm package) and a secret file beside it."""
    shutil.copytree(DATA, tmp_path / "packages")
    (tmp_path / "secret").mkdir()
    (tmp_path / "secret" / "passwd.png").write_bytes(SECRET)
    return tmp_path / "packages"


def urdf_of(package: Path) -> Path:
    return package / "mesh_arm" / "urdf" / "mesh_arm.urdf"


def motion(robot: pinarm.Robot) -> Trajectory:
    t = np.linspace(0.0, 0.2, 5)
    v = np.ones((len(t), robot.nv))
    zeros = np.zeros((len(t), robot.nv))
    return Trajectory(t, np.outer(t, np.ones(robot.nq)), v, zeros, zeros, None, np.zeros(len(t)))


def test_the_mesh_package_loads_checks_and_exports(package: Path, tmp_path: Path) -> None:
    path = urdf_of(package)
    report = check_urdf(path, package_dirs=package)
    assert report.ok and not report.findings, report.findings
    robot = pinarm.load(path, package_dirs=package, tip="tool")
    assert robot.name == "mesh_arm" and robot.visual_model.ngeoms == 3
    meshes = package / "mesh_arm" / "meshes"
    expected = {
        meshes / "base.stl",
        meshes / "link1.dae",
        meshes / "link2.obj",
        package / "mesh_arm" / "textures" / "checker.png",  # the Collada file's image
    }
    assert set(robot.visual_files) == {p.resolve() for p in expected}
    playback = export_html(robot, motion(robot), tmp_path / "arm.html")
    assert set(playback.embedded) == set(robot.visual_files)
    page = playback.path.read_text()
    meta = json.loads(re.search(r"window\.pinarm = (\{.*?\});", page).group(1))
    assert set(meta["embedded"]) == {str(p) for p in robot.visual_files}
    texture = base64.b64encode((package / "mesh_arm" / "textures" / "checker.png").read_bytes())
    assert any(texture in blob for blob in _payloads(page))  # the texture really is embedded
    assert network_references(page) == []


def _texture_attacks(tmp_path: Path) -> dict[str, str]:
    secret = tmp_path / "secret" / "passwd.png"
    return {
        "absolute": str(secret),
        "dotdot": "../../../secret/passwd.png",
        "file_uri": secret.as_uri(),
        "http": "http://attacker.example/x.png",
    }


@pytest.mark.parametrize("attack", ["absolute", "dotdot", "file_uri", "http"])
def test_a_collada_texture_outside_the_package_is_refused(
    package: Path, tmp_path: Path, attack: str
) -> None:
    reference = _texture_attacks(tmp_path)[attack]
    dae = package / "mesh_arm" / "meshes" / "link1.dae"
    edit(
        dae, "<init_from>../textures/checker.png</init_from>", f"<init_from>{reference}</init_from>"
    )
    _assert_refused(package, "upper", "package://mesh_arm/meshes/link1.dae", reference)


def test_an_obj_material_texture_outside_the_package_is_refused(
    package: Path, tmp_path: Path
) -> None:
    secret = str(tmp_path / "secret" / "passwd.png")
    edit(package / "mesh_arm" / "meshes" / "link2.mtl", "../textures/checker.png", secret)
    _assert_refused(package, "fore", "package://mesh_arm/meshes/link2.obj", secret)


def test_a_symbolic_link_out_of_the_package_is_refused(package: Path, tmp_path: Path) -> None:
    texture = package / "mesh_arm" / "textures" / "checker.png"
    texture.unlink()
    texture.symlink_to(tmp_path / "secret" / "passwd.png")
    _assert_refused(
        package, "upper", "package://mesh_arm/meshes/link1.dae", "../textures/checker.png"
    )


@pytest.mark.parametrize("attack", ["absolute", "package_dotdot", "file_uri", "https"])
def test_a_urdf_mesh_outside_the_package_is_refused(
    package: Path, tmp_path: Path, attack: str
) -> None:
    shutil.copy(package / "mesh_arm" / "meshes" / "base.stl", tmp_path / "secret" / "base.stl")
    outside = tmp_path / "secret" / "base.stl"
    mesh = {
        "absolute": str(outside),
        "package_dotdot": "package://mesh_arm/../../secret/base.stl",
        "file_uri": outside.as_uri(),
        "https": "https://attacker.example/base.stl",
    }[attack]
    edit(urdf_of(package), "package://mesh_arm/meshes/base.stl", mesh)
    _assert_refused(package, "base", mesh, mesh)


def _assert_refused(package: Path, link: str, mesh: str, reference: str) -> None:
    path = urdf_of(package)
    report = check_urdf(path, package_dirs=package)
    errors = [f for f in report.errors if f"link {link!r}" in f.element]
    assert errors, report.findings
    assert mesh in errors[0].element and reference in errors[0].element + errors[0].message
    with pytest.raises(URDFError) as caught:
        pinarm.load(path, package_dirs=package)
    message = str(caught.value)
    assert f"link {link!r}" in message and mesh in message and reference in message


def test_a_missing_mesh_is_a_warning_and_fails_only_playback(package: Path, tmp_path: Path) -> None:
    missing = "package://mesh_arm/meshes/missing.stl"
    edit(urdf_of(package), "package://mesh_arm/meshes/base.stl", missing)
    report = check_urdf(urdf_of(package), package_dirs=package)
    assert report.ok
    (warning,) = report.warnings
    assert "link 'base'" in warning.element and missing in warning.element
    robot = pinarm.load(urdf_of(package), package_dirs=package)
    assert robot.nv == 2  # the dynamics need no mesh
    with pytest.raises(URDFError) as caught:
        export_html(robot, motion(robot), tmp_path / "never.html")
    assert warning.message in str(caught.value) and "link 'base'" in str(caught.value)
    assert not (tmp_path / "never.html").exists()


def test_an_unresolvable_package_is_a_warning(package: Path) -> None:
    edit(urdf_of(package), "package://mesh_arm/meshes/base.stl", "package://other/base.stl")
    report = check_urdf(urdf_of(package), package_dirs=package)
    (warning,) = report.warnings
    assert "package://other/base.stl" in warning.element and "no package folder" in warning.message
    with pytest.raises(URDFError, match="resolves in no package folder"):
        pinarm.load(urdf_of(package), package_dirs=package).visual_model  # noqa: B018
