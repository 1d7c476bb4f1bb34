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


def _motion_csv(folder: Path) -> Path:
    import numpy as np

    import pinarm
    from pinarm.sim import Trajectory

    t = np.linspace(0.0, 1.0, 11)
    q = np.column_stack([np.sin(t), 0.5 * t])
    path = folder / "run.csv"
    robot = pinarm.load(MESH_ARM, package_dirs=PACKAGES)
    Trajectory.from_samples(t, q, robot=robot).to_csv(path)
    return path


def test_play_file_takes_package_folders(capsys, tmp_path: Path) -> None:
    run_csv, page = _motion_csv(tmp_path), tmp_path / "x.html"
    argv = ["play", str(MESH_ARM), "--file", str(run_csv), "--html", str(page)]
    status, _, err = run(capsys, *argv)
    assert status == 2 and "--package-dir DIR" in err and "DIR/mesh_arm/meshes/base.stl" in err
    assert len(err) < 800  # one short, actionable line, not a list of every link
    status, out, _ = run(capsys, *argv, "--package-dir", str(PACKAGES))
    assert status == 0 and "wrote" in out
    meta = json.loads(page.read_text(encoding="utf-8").split("window.pinarm = ")[1].split(";")[0])
    assert sorted(Path(p).name for p in meta["embedded"]) == [
        "base.stl",
        "checker.png",
        "link1.dae",
        "link2.obj",
    ]


def test_play_file_without_meshes(capsys, tmp_path: Path) -> None:
    run_csv, page = _motion_csv(tmp_path), tmp_path / "x.html"
    argv = ["play", str(MESH_ARM), "--file", str(run_csv), "--html", str(page), "--no-meshes"]
    status, _, _ = run(capsys, *argv)
    assert status == 0
    meta = json.loads(page.read_text(encoding="utf-8").split("window.pinarm = ")[1].split(";")[0])
    assert meta["embedded"] == [] and meta["meshes"] is False


def test_play_package_dir_needs_a_file(capsys) -> None:
    status, _, err = run(capsys, "play", "slot", "--package-dir", str(PACKAGES), "--html", "x")
    assert status == 2 and "--package-dir" in err and "--file" in err
