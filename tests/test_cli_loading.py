"""pinarm info and pinarm check on robots as users bring them: frames, package folders, the
arm-only Panda, and no pointer to files users do not have."""

from __future__ import annotations

import json
from pathlib import Path

from pinarm import catalog
from pinarm.cli import main

PACKAGES = Path(__file__).resolve().parent / "data" / "packages"
MESH_ARM = PACKAGES / "mesh_arm" / "urdf" / "mesh_arm.urdf"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_info_lists_the_frames(capsys) -> None:
    status, out, _ = run(capsys, "info", "panda_arm", "--json")
    assert status == 0
    info = json.loads(out)
    assert (info["nq"], info["nv"]) == (7, 7) and info["tip"] == "panda_hand_tcp"
    assert "panda_hand_tcp" in info["frames"] and "panda_link7" in info["frames"]
    status, out, _ = run(capsys, "info", "panda_arm")
    assert status == 0 and "frames" in out and "panda_hand_tcp" in out


def test_info_and_check_take_package_folders(capsys) -> None:
    status, out, _ = run(capsys, "check", str(MESH_ARM), "--json")
    assert status == 0  # unresolved package:// meshes are warnings
    assert json.loads(out)["urdf"]["warnings"] == 3
    status, out, _ = run(capsys, "check", str(MESH_ARM), "--package-dir", str(PACKAGES), "--json")
    assert status == 0 and json.loads(out)["urdf"]["warnings"] == 0
    status, out, _ = run(capsys, "info", str(MESH_ARM), "--package-dir", str(PACKAGES), "--json")
    assert status == 0 and json.loads(out)["name"] == "mesh_arm"


def test_no_robot_notes_point_to_developer_files(capsys) -> None:
    for name in catalog.robot_names():
        assert "DESIGN" not in catalog.info(name).notes, name
