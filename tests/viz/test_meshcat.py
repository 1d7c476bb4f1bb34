"""meshcat playback: the self-contained HTML export, the frame budget, a live server, errors."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import umsgpack
from helpers import robot

import pinarm
from pinarm.errors import InputError
from pinarm.sim import Trajectory
from pinarm.viz import Overlays, export_html, network_references, play
from pinarm.viz.meshcat import _payloads


def _commands(page: str) -> list[dict]:
    return [umsgpack.unpackb(blob) for blob in _payloads(page)]


def _paths(commands: list[dict]) -> set[str]:
    return {c["path"] for c in commands if c.get("path")}


def _still(r: pinarm.Robot, n: int = 2) -> Trajectory:
    t = np.linspace(0.0, 1.0, n)
    q = np.tile(r.neutral(), (n, 1))
    zeros = np.zeros((n, r.nv))
    return Trajectory(t, q, zeros, zeros, np.zeros((n, r.nu)), None, np.zeros(n))


def test_export_embeds_everything(tmp_path: Path, arm: pinarm.Robot, motion) -> None:
    trajectory, _, tip_desired = motion
    force = np.tile([0.0, -5.0, 0.0], (len(trajectory), 1))
    overlays = Overlays(desired_tip=tip_desired, slot=[[1.2, -1, 0], [1.2, 1, 0]], force=force)
    result = export_html(arm, trajectory, tmp_path / "sub" / "p.html", overlays=overlays)
    page = result.path.read_text(encoding="utf-8")
    assert result.bytes == result.path.stat().st_size > 500_000  # the viewer's JS is inlined
    assert network_references(page) == []
    assert "<script src" not in page and "<link" not in page
    assert "MeshCat.Viewer" in page
    commands = _commands(page)
    paths = _paths(commands)
    visuals = {f"/meshcat/pinarm/robot/visuals/{g.name}" for g in arm.visual_model.geometryObjects}
    assert visuals <= paths
    for overlay in ("desired", "slot", "tip", "force/shaft", "force_head/cone", "trace/0"):
        assert f"/meshcat/pinarm/overlays/{overlay}" in paths
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    assert visuals <= set(clips)
    # Every clip lasts as long as the others (meshcat loops each on its own duration).
    ends = {
        max(key["time"] for track in clip["tracks"] for key in track["keys"])
        for clip in clips.values()
    }
    assert len(ends) == 1
    assert animation["options"]["repetitions"] == float("inf")
    assert result.frames == 61 and result.fps == 30.0 and not result.over_budget


def test_frame_budget_subsamples_and_says_so(tmp_path: Path, arm: pinarm.Robot, motion) -> None:
    trajectory, _, _ = motion  # 2 s: 61 frames at 30 fps
    result = export_html(arm, trajectory, tmp_path / "p.html", max_frames=20, hold=0.0)
    assert result.over_budget
    assert result.frames == 20
    assert result.fps == pytest.approx(19 / 2.0)
    assert "budget of 20 frames" in result.message
    page = result.path.read_text(encoding="utf-8")
    assert "Long trajectory, subsampled" in page
    (animation,) = [c for c in _commands(page) if c["type"] == "set_animation"]
    track = animation["animations"][0]["clip"]["tracks"][0]
    assert len(track["keys"]) == 20
    slow = export_html(arm, trajectory, tmp_path / "slow.html", speed=0.5, max_frames=1000)
    assert slow.frames == 121 and not slow.over_budget  # 4 s of playback at 30 fps


def test_example_robot_data_meshes_are_embedded(tmp_path: Path) -> None:
    ur5 = robot("ur5")
    result = export_html(ur5, _still(ur5), tmp_path / "ur5.html")
    page = result.path.read_text(encoding="utf-8")
    assert network_references(page) == []
    meshes = [
        c
        for c in _commands(page)
        if c["type"] == "set_object" and c["object"]["object"].get("type") == "_meshfile_object"
    ]
    assert len(meshes) == len(ur5.visual_model.geometryObjects)
    assert all(m["object"]["object"]["format"] == "dae" for m in meshes)


def test_network_references_are_found() -> None:
    assert network_references('<script src="https://cdn.jsdelivr.net/npm/x.js"></script>')
    assert network_references('<img src="//cdn.example.org/a.png">')
    assert network_references('<html xmlns="http://www.w3.org/1999/xhtml"></html>') == []


def test_errors_name_the_argument(tmp_path: Path, arm: pinarm.Robot, motion) -> None:
    trajectory, _, _ = motion
    with pytest.raises(InputError, match=r"trajectory: .*nq = 3.*nq = 2") as info:
        export_html(robot("elbow_3r"), trajectory, tmp_path / "x.html")
    assert info.value.argument == "trajectory"
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InputError, match="path") as info:
        export_html(arm, trajectory, blocker / "sub" / "x.html")
    assert info.value.argument == "path"
    with pytest.raises(InputError, match=r"overlays\.force"):
        export_html(arm, trajectory, tmp_path / "x.html", overlays={"force": np.zeros((3, 3))})
    with pytest.raises(InputError, match=r"overlays\.desired_tip"):
        Overlays(desired_tip=np.zeros((5, 2)))
    with pytest.raises(InputError, match="speed"):
        export_html(arm, trajectory, tmp_path / "x.html", speed=0.0)
    with pytest.raises(InputError, match="max_frames"):
        export_html(arm, trajectory, tmp_path / "x.html", max_frames=1)
    with pytest.raises(InputError, match="robot"):
        export_html("planar_2r", trajectory, tmp_path / "x.html")
    with pytest.raises(InputError, match="mode"):
        play(arm, trajectory, viewer=object(), mode="fast")


@pytest.fixture(scope="module")
def live_viewer():
    """meshcat's server on 127.0.0.1 (a subprocess of this test), stopped afterwards."""
    from pinarm.viz import server
    from pinarm.viz.meshcat import start_viewer

    viewer = start_viewer()
    yield viewer
    server.stop(viewer.window.server_proc)


def test_play_in_a_live_server(live_viewer, arm: pinarm.Robot, motion) -> None:
    trajectory, _, tip_desired = motion
    assert live_viewer.url().startswith("http://127.0.0.1:")
    start = time.perf_counter()
    streamed = play(
        arm,
        trajectory,
        speed=4.0,
        viewer=live_viewer,
        overlays={"desired_tip": tip_desired},
        mode="stream",
    )
    elapsed = time.perf_counter() - start
    assert streamed.url == live_viewer.url() and streamed.viewer is live_viewer
    assert streamed.frames == 16  # 2 s at speed 4: 0.5 s of playback at 30 fps
    assert 0.5 <= elapsed < 5.0  # real time / speed
    commands = _commands(live_viewer.static_html())
    paths = _paths(commands)
    for g in arm.visual_model.geometryObjects:
        assert f"/meshcat/pinarm/robot/visuals/{g.name}" in paths
    assert "/meshcat/pinarm/overlays/desired" in paths
    # The streamed poses reached the server: the robot stands at the last frame.
    last = [c for c in commands if c["type"] == "set_transform" and c["path"].endswith("link2_0")]
    assert last
    animated = play(arm, trajectory, viewer=live_viewer)
    assert animated.frames == 61
    commands = _commands(live_viewer.static_html())
    assert any(c["type"] == "set_animation" for c in commands)
