"""The pinarm command: robots, info, check, tour, error reporting and the console script."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import pinarm
from pinarm.cli import main

ARM = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="{lower}" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="arm">{inertial}</link>
</robot>
"""


def inertial(mass=1.0, ixx=0.1, iyy=0.1, izz=0.1, ixy=0.0):
    return (
        f'<inertial><origin xyz="0.5 0 0"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>'
    )


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


# --------------------------------------------------------------------------- robots
def test_robots_table(capsys):
    status, out, err = run(capsys, "robots")
    assert status == 0
    assert err == ""
    for name in ("planar_2r_point_mass", "pendubot", "two_mass_elastic", "spherical_pendulum"):
        assert name in out
    assert "planar-2dof-arm-notes.txt" in out


def test_robots_json(capsys):
    status, out, _ = run(capsys, "robots", "--json")
    assert status == 0
    rows = {row["name"]: row for row in json.loads(out)}
    assert list(rows) == pinarm.robots()
    assert rows["planar_2r_point_mass"]["nq"] == 2
    assert (rows["pendubot"]["nv"], rows["pendubot"]["nu"]) == (2, 1)
    assert rows["two_mass_elastic"]["nu"] == 1
    assert rows["scara"]["nq"] == 4
    assert rows["prr"]["source"] == "robotics2-exam-2024-07-08.txt"


# --------------------------------------------------------------------------- info
def test_info_table(capsys):
    status, out, err = run(capsys, "info", "planar_2r_point_mass")
    assert status == 0
    assert err == ""
    assert "masses [kg]" in out  # square brackets are not taken as rich markup
    assert "2.0, 1.5" in out
    assert "(0.0, -9.81, 0.0)" in out
    assert "joint1" in out
    assert "joint2" in out
    assert "revolute" in out
    assert "§1–§22" in out
    assert "force elements: none" in out


def test_info_json(capsys):
    status, out, _ = run(capsys, "info", "planar_2r_point_mass", "--json")
    assert status == 0
    info = json.loads(out)
    assert info["masses"] == [2.0, 1.5]
    assert info["total_mass"] == 3.5
    assert info["gravity"] == [0.0, -9.81, 0.0]
    assert (info["nq"], info["nv"], info["nu"]) == (2, 2, 2)
    assert info["tip"] == "tip"
    assert info["source"] == "planar-2dof-arm-notes.txt"
    assert [j["name"] for j in info["joints"]] == ["joint1", "joint2"]
    assert [j["type"] for j in info["joints"]] == ["revolute", "revolute"]
    assert info["joints"][0]["effort"] == 200.0
    assert info["parameters"]["L2"] == 0.8


def test_info_force_elements_and_passive_joints(capsys):
    status, out, _ = run(capsys, "info", "two_mass_elastic", "--json")
    assert status == 0
    info = json.loads(out)
    assert info["nu"] == 1
    assert [j["actuated"] for j in info["joints"]] == [True, False]
    spring = info["force_elements"][0]
    assert spring == {"kind": "spring", "joints": ["M_q", "B_theta"], "coefficient": 100.0}
    status, out, _ = run(capsys, "info", "two_mass_elastic")
    assert "spring" in out
    assert "100.0" in out
    assert "M_q, B_theta" in out


# --------------------------------------------------------------------------- check
def test_check_robot_name(capsys):
    status, out, err = run(capsys, "check", "pendubot", "--states", "3")
    assert status == 0, out
    assert err == ""
    assert "URDF check" in out
    assert "Dynamics certificate: pendubot" in out
    assert "Ṁ − 2C skew" in out
    assert "OK" in out


def test_check_robot_name_json(capsys):
    status, out, _ = run(capsys, "check", "spherical_pendulum", "--states", "4", "--json")
    assert status == 0
    payload = json.loads(out)
    assert payload["ok"] is True
    assert payload["urdf"]["fk_max_error"] <= 1e-9
    assert payload["urdf"]["warnings"] == 1  # the massless gimbal link
    assert payload["certificate"]["n_states"] == 4
    assert all(p["passed"] for p in payload["certificate"]["properties"])


def test_check_bundled_urdf_path(capsys):
    path = pinarm.catalog.info("elbow_3r").urdf
    status, out, _ = run(capsys, "check", str(path), "--json")
    assert status == 0
    payload = json.loads(out)
    assert payload["certificate"] is None  # a path: the URDF check only
    assert payload["urdf"]["findings"] == []


@pytest.mark.parametrize(
    ("name", "text", "status", "expected"),
    [
        ("malformed", ARM.format(lower=-1, inertial=inertial())[:-40], 1, "malformed XML"),
        ("negative_mass", ARM.format(lower=-1, inertial=inertial(mass=-2)), 1, "mass must be"),
        ("triangle", ARM.format(lower=-1, inertial=inertial(izz=0.5)), 1, "triangle"),
        ("non_psd", ARM.format(lower=-1, inertial=inertial(ixy=0.3)), 1, "semi-definite"),
        ("limits", ARM.format(lower=2, inertial=inertial()), 1, "lower limit 2 > upper"),
        ("zero_mass", ARM.format(lower=-1, inertial=""), 0, "without mass"),
        ("good", ARM.format(lower=-1, inertial=inertial()), 0, "no errors, no warnings"),
    ],
)
def test_check_bad_urdfs(capsys, tmp_path, name, text, status, expected):
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    got, out, err = run(capsys, "check", str(path))
    assert got == status, out
    assert expected in out
    assert err == ""
    assert ("FAILED" in out) == (status == 1)
    got, out, _ = run(capsys, "check", str(path), "--json")
    assert got == status
    assert json.loads(out)["ok"] is (status == 0)


def test_check_missing_file(capsys, tmp_path):
    status, out, _ = run(capsys, "check", str(tmp_path / "absent.urdf"))
    assert status == 1
    assert "no such file" in out


# --------------------------------------------------------------------------- errors
@pytest.mark.parametrize("command", ["check", "info"])
def test_unknown_robot_name(capsys, command):
    status, out, err = run(capsys, command, "pandaa")
    assert status == 2
    assert out == ""
    assert err.startswith("pinarm: error: ")
    assert "'panda'" in err  # the close match
    assert "Traceback" not in err


def test_usage_errors(capsys):
    assert run(capsys, "check")[0] == 2
    assert run(capsys, "check", "pendubot", "--states", "0")[0] == 2
    assert run(capsys, "frobnicate")[0] == 2
    assert run(capsys)[0] == 2
    status, out, _ = run(capsys, "--version")
    assert status == 0
    assert pinarm.__version__ in out


# --------------------------------------------------------------------------- tour
def test_tour_passes_its_arguments(capsys, monkeypatch, tmp_path):
    calls = []

    def fake_tour(names=None, as_json=False, out=None, console=None):
        calls.append((names, as_json, out))
        return 1

    monkeypatch.setattr("pinarm.examples.tour.tour", fake_tour)
    assert main(["tour"]) == 1
    assert main(["tour", "--json", "--out", str(tmp_path), "slot", "pendubot"]) == 1
    assert calls == [(None, False, None), (["slot", "pendubot"], True, str(tmp_path))]


def test_tour_unknown_example(capsys):
    status, _, err = run(capsys, "tour", "no_such_example")
    assert status == 2
    assert err.startswith("pinarm: error: example: unknown name 'no_such_example'")


# --------------------------------------------------------------------------- console script
def _command() -> list[str]:
    script = Path(sys.executable).with_name("pinarm")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "pinarm.cli"]


def test_console_script():
    done = subprocess.run(
        [*_command(), "info", "planar_2r_point_mass", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["masses"] == [2.0, 1.5]
    done = subprocess.run(
        [*_command(), "check", "no_such_robot"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr.startswith("pinarm: error: ")
    assert "Traceback" not in done.stderr


def test_derive_prints_the_lagrangian(capsys):
    assert main(["derive", "planar_2r_point_mass"]) == 0
    out = capsys.readouterr().out
    assert "M11 = " in out
    assert "Euler-Lagrange" in out
    assert main(["derive", "planar_2r_point_mass", "--latex"]) == 0
    assert "\\begin{align*}" in capsys.readouterr().out


def test_derive_refuses_continuous_joints(capsys):
    assert main(["derive", "kinova"]) == 2
    assert "continuous" in capsys.readouterr().err


def test_play_writes_a_playback_file(tmp_path, capsys):
    target = tmp_path / "workspace.html"
    assert main(["play", "workspace_vs_joint", "--motion", "workspace", "--html", str(target)]) == 0
    assert target.stat().st_size > 100_000
    assert "wrote" in capsys.readouterr().out
    assert main(["play", "planar_2r_computed_torque", "--html", str(target)]) == 2
    assert "has none" in capsys.readouterr().err


def test_play_serves_the_motion_on_localhost():
    """`pinarm play` starts meshcat on 127.0.0.1, prints its URL and serves the viewer there."""
    import os
    import signal
    import urllib.request

    from helpers import pinarm_process, read_until

    process = pinarm_process("play", "workspace_vs_joint")
    try:
        url = read_until(process, r"meshcat viewer: (http://127\.0\.0\.1:\d+/static/)").group(1)
        with urllib.request.urlopen(url, timeout=10) as response:
            assert response.status == 200
            assert b"meshcat" in response.read().lower()
    finally:
        os.killpg(process.pid, signal.SIGTERM)  # pinarm and its meshcat server
        process.wait(timeout=10)


@pytest.fixture(scope="module")
def saved_motion(tmp_path_factory):
    """A short planar_2r motion saved as .npz and as .csv."""
    from pinarm.sim import simulate

    folder = tmp_path_factory.mktemp("motion")
    r = pinarm.load("planar_2r")
    trajectory = simulate(r, None, [0.3, 0.2], [1.0, -1.0], 0.5, 1e-2)
    return trajectory.save(folder / "run.npz"), trajectory.to_csv(folder / "run.csv")


def test_play_file_writes_a_playback_of_a_saved_motion(tmp_path, capsys, saved_motion):
    for source in saved_motion:
        target = tmp_path / f"{source.suffix[1:]}.html"
        assert main(["play", "--file", str(source), "planar_2r", "--html", str(target)]) == 0
        assert target.stat().st_size > 10_000
        assert "wrote" in capsys.readouterr().out
    npz, _ = saved_motion
    assert main(["play", "--file", str(npz), "elbow_3r", "--html", str(tmp_path / "x.html")]) == 2
    assert "nq, nv, nu" in capsys.readouterr().err
    wrong = tmp_path / "run.txt"
    wrong.write_text("t,q_joint1\n0,0\n")
    assert (
        main(["play", "--file", str(wrong), "planar_2r", "--html", str(tmp_path / "y.html")]) == 2
    )
    assert ".npz or .csv" in capsys.readouterr().err
    assert main(["play", "--file", str(npz), "planar_2r", "--motion", "x"]) == 2


def test_play_file_serves_the_motion_and_leaves_no_process(saved_motion):
    """`pinarm play --file FILE ROBOT` serves on 127.0.0.1; after SIGTERM no process remains."""
    import os
    import signal
    import time
    import urllib.request

    from helpers import pinarm_process, read_until

    _, csv_file = saved_motion
    process = pinarm_process("play", "--file", str(csv_file), "planar_2r")
    try:
        url = read_until(process, r"meshcat viewer: (http://127\.0\.0\.1:\d+/static/)").group(1)
        with urllib.request.urlopen(url, timeout=10) as response:
            assert response.status == 200
    finally:
        os.killpg(process.pid, signal.SIGTERM)  # pinarm and its meshcat server
        process.wait(timeout=10)
        process.stdout.close()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.killpg(process.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.killpg(process.pid, signal.SIGKILL)
    pytest.fail("a process of `pinarm play --file` outlived SIGTERM")
