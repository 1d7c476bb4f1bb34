"""Playback embeds only the mesh and texture bytes pinarm read and checked (issue 23, item 1).

On main the mesh loader that embeds Collada textures read any tag whose name merely contains
"init_from", took a name with a trailing space as written where pinarm checked it stripped, read
any size, and read again at export a texture changed since the check. Each test plants one of
these in a copy of tests/data/packages (hostile files made in tmp_path) and checks that the
secret never reaches a page.
"""

from __future__ import annotations

import base64
import functools
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from helpers import edit

import pinarm
from pinarm import meshes
from pinarm.check import check_urdf
from pinarm.errors import ResourceLimitError, URDFError
from pinarm.sim import Trajectory
from pinarm.viz import export_html
from pinarm.viz.meshcat import _payloads

DATA = Path(__file__).resolve().parent.parent / "data" / "packages"
SECRET = b"TOP-SECRET-CONTENT"
IMAGE = "<init_from>../textures/checker.png</init_from>"


@pytest.fixture
def package(tmp_path: Path) -> Path:
    shutil.copytree(DATA, tmp_path / "packages")
    (tmp_path / "secret").mkdir()
    (tmp_path / "secret" / "passwd.png").write_bytes(SECRET)
    return tmp_path / "packages"


def _urdf(package: Path) -> Path:
    return package / "mesh_arm" / "urdf" / "mesh_arm.urdf"


def _dae(package: Path) -> Path:
    return package / "mesh_arm" / "meshes" / "link1.dae"


def _texture(package: Path) -> Path:
    return package / "mesh_arm" / "textures" / "checker.png"


def _motion(robot: pinarm.Robot) -> Trajectory:
    t = np.linspace(0.0, 0.2, 3)
    return Trajectory.from_samples(t, np.outer(t, np.ones(robot.nq)))


def _leaks(page: Path) -> bool:
    text = page.read_text()
    secret = base64.b64encode(SECRET)
    return SECRET.decode() in text or any(secret in blob for blob in _payloads(text))


def _export(package: Path, out: Path) -> Path:
    robot = pinarm.load(_urdf(package), package_dirs=package)
    return export_html(robot, _motion(robot), out).path


def test_a_tag_that_only_contains_init_from_is_never_read(package: Path, tmp_path: Path) -> None:
    secret = tmp_path / "secret" / "passwd.png"
    planted = f'{IMAGE}<extra><technique profile="x"><init_from_x>{secret}</init_from_x>'
    edit(_dae(package), IMAGE, planted + "</technique></extra>")
    assert check_urdf(_urdf(package), package_dirs=package).ok
    page = _export(package, tmp_path / "arm.html")
    assert not _leaks(page), "a tag named init_from_x was embedded"
    texture = base64.b64encode(_texture(package).read_bytes())
    assert any(texture in blob for blob in _payloads(page.read_text()))  # the real image is


def test_a_name_with_a_trailing_space_is_judged_as_written(package: Path, tmp_path: Path) -> None:
    (package / "mesh_arm" / "textures" / "checker.png ").symlink_to(
        tmp_path / "secret" / "passwd.png"
    )
    edit(_dae(package), IMAGE, "<init_from>../textures/checker.png </init_from>")
    report = check_urdf(_urdf(package), package_dirs=package)
    (error,) = report.errors
    assert "'../textures/checker.png '" in error.element and "outside" in error.message
    with pytest.raises(URDFError, match="outside"):
        _export(package, tmp_path / "arm.html")
    assert not (tmp_path / "arm.html").exists()


def test_a_texture_over_the_size_limit_is_refused_unread(package: Path, tmp_path: Path) -> None:
    """A sparse file of MAX_FILE_BYTES + 1 bytes (on main: read, encoded and embedded)."""
    with _texture(package).open("r+b") as fh:
        fh.truncate(meshes.MAX_FILE_BYTES + 1)
    report = check_urdf(_urdf(package), package_dirs=package)
    assert len(report.warnings) == 2  # the Collada image and the OBJ material's map
    for warning in report.warnings:
        assert f"{meshes.MAX_FILE_BYTES + 1} bytes" in warning.message
        assert "64 MiB per mesh or texture file" in warning.message
    with pytest.raises(URDFError, match="MAX_FILE_BYTES"):
        _export(package, tmp_path / "arm.html")
    with pytest.raises(ResourceLimitError) as caught:
        meshes.read(_texture(package), [package])
    assert caught.value.estimate == meshes.MAX_FILE_BYTES + 1


def test_the_scene_total_is_capped(
    package: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(meshes, "Budget", functools.partial(meshes.Budget, 1000))
    with pytest.raises(ResourceLimitError) as caught:
        _export(package, tmp_path / "arm.html")
    assert "per scene" in str(caught.value) and caught.value.estimate > 1000
    assert not (tmp_path / "arm.html").exists()


@pytest.mark.parametrize("swap", ["link", "pipe"])
def test_a_texture_changed_after_the_check_is_checked_again(
    package: Path, tmp_path: Path, swap: str
) -> None:
    robot = pinarm.load(_urdf(package), package_dirs=package)
    first = export_html(robot, _motion(robot), tmp_path / "first.html")
    assert _texture(package) in first.embedded and not _leaks(first.path)
    _texture(package).unlink()
    if swap == "link":
        _texture(package).symlink_to(tmp_path / "secret" / "passwd.png")
    else:
        os.mkfifo(_texture(package))  # opening it must not block the export
    with pytest.raises(URDFError, match=r"outside|named pipe"):
        export_html(robot, _motion(robot), tmp_path / "second.html")
    assert not (tmp_path / "second.html").exists()


def test_a_mesh_changed_after_the_check_is_checked_again(package: Path, tmp_path: Path) -> None:
    robot = pinarm.load(_urdf(package), package_dirs=package)
    robot.visual_model  # noqa: B018 - judged and loaded here
    mesh = package / "mesh_arm" / "meshes" / "base.stl"
    mesh.unlink()
    mesh.symlink_to(tmp_path / "secret" / "passwd.png")
    with pytest.raises(URDFError, match="outside"):
        export_html(robot, _motion(robot), tmp_path / "arm.html")


def test_special_files_are_refused_by_check_and_read(package: Path) -> None:
    _texture(package).unlink()
    os.mkfifo(_texture(package))
    report = check_urdf(_urdf(package), package_dirs=package)
    assert len(report.errors) == 2  # the Collada image and the OBJ material's map
    assert all("a named pipe: refused" in error.message for error in report.errors)
    with pytest.raises(URDFError, match="a named pipe: refused"):
        meshes.read(_texture(package), [package])


def test_read_refuses_outside_the_roots_and_counts_the_budget(
    package: Path, tmp_path: Path
) -> None:
    with pytest.raises(URDFError, match="outside"):
        meshes.read(tmp_path / "secret" / "passwd.png", [package])
    budget = meshes.Budget(limit=100)
    assert budget.read(_texture(package), [package]) == _texture(package).read_bytes()
    with pytest.raises(ResourceLimitError, match=r"reach 146 bytes .* is 100 bytes .* per scene"):
        budget.read(_texture(package), [package])  # 2 × 73 bytes


def test_collada_images_are_the_library_images_as_written() -> None:
    dae = b"""<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema">
      <library_images><image id="a"><init_from> a.png </init_from>
        <extra><init_from_x>/etc/shadow</init_from_x></extra></image>
        <image id="b"><init_from><ref>b.png</ref></init_from></image></library_images>
      <library_effects><surface><init_from>a</init_from></surface></library_effects>
    </COLLADA>"""
    assert meshes.collada_images(dae) == (" a.png ", "b.png")
    assert meshes.collada_images(b"<not xml") == ()
