"""Files written never follow a planted symbolic link, never truncate a file (issue 11, item 7).

An attacker who can write into an output folder plants symbolic links at the names pinarm
writes (the tour's write probe, results.json, index.html, an example's folder, a playback, a
trajectory, a figure) pointing at a victim file; pinarm must leave the victim as it was and
write its own file in the link's place (or refuse a linked folder).
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

import pinarm
from pinarm.errors import InputError
from pinarm.examples.tour import tour
from pinarm.files import make_folder, write_bytes, write_text, writer
from pinarm.sim import Trajectory, simulate
from pinarm.viz import export_html, plots

SECRET = "victim: not pinarm's to write\n"


@pytest.fixture
def victim(tmp_path: Path) -> Path:
    path = tmp_path / "victim.txt"
    path.write_text(SECRET)
    return path


@pytest.fixture(scope="module")
def arm() -> pinarm.Robot:
    return pinarm.load("planar_2r_point_mass")


@pytest.fixture(scope="module")
def motion(arm: pinarm.Robot) -> tuple[Trajectory, np.ndarray]:
    """Half a second of the arm falling from rest, and a desired q for the figure."""

    def passive(t, q, v):
        return np.zeros(2)

    trajectory = simulate(arm, passive, np.zeros(2), np.zeros(2), 0.5, 0.01)
    return trajectory, np.zeros_like(trajectory.q)


def _plant(link: Path, target: Path) -> Path:
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target)
    return link


def _untouched(victim: Path) -> None:
    assert victim.read_text() == SECRET


def test_tour_out_never_writes_through_planted_links(tmp_path, victim) -> None:
    out = tmp_path / "tour"
    for name in (".pinarm-write-test", "results.json", "index.html"):
        _plant(out / name, victim)
    quiet = Console(file=io.StringIO())
    tour(["planar_2r_computed_torque"], out=out, console=quiet, progress=False)
    _untouched(victim)
    for name in ("results.json", "index.html"):
        assert not (out / name).is_symlink() and (out / name).stat().st_size > 100
    assert "planar_2r_computed_torque" in (out / "results.json").read_text()
    # A linked example folder is refused, and nothing is written where it points.
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (out / "planar_2r_computed_torque").rename(tmp_path / "moved")
    _plant(out / "planar_2r_computed_torque", elsewhere)
    with pytest.raises(InputError, match=r"out:.*symbolic link"):
        tour(["planar_2r_computed_torque"], out=out, console=quiet, progress=False)
    assert list(elsewhere.iterdir()) == []
    with pytest.raises(InputError, match="out"):
        tour(["planar_2r_computed_torque"], out=victim, console=quiet, progress=False)
    _untouched(victim)


def test_playback_trajectory_and_figure_replace_the_link(tmp_path, victim, arm, motion) -> None:
    trajectory, q_desired = motion
    page = _plant(tmp_path / "p.html", victim)
    export_html(arm, trajectory, page)
    npz = _plant(tmp_path / "t.npz", victim)
    trajectory.save(npz)
    png = _plant(tmp_path / "f.png", victim)
    plots.joint_tracking(trajectory, q_desired, png, robot=arm)
    table = _plant(tmp_path / "t.csv", victim)
    trajectory.to_csv(table)
    _untouched(victim)
    assert "MeshCat" in page.read_text()
    assert np.array_equal(Trajectory.load(npz).q, trajectory.q)
    assert png.read_bytes().startswith(b"\x89PNG")
    assert np.array_equal(Trajectory.read_csv(table).q, trajectory.q)
    assert not any(p.is_symlink() for p in (page, npz, png, table))


def test_an_existing_file_is_replaced_not_truncated(tmp_path) -> None:
    path = tmp_path / "out.txt"
    path.write_text("old")
    other_name = tmp_path / "hard-link.txt"
    os.link(path, other_name)  # the same file under a second name: truncating would show there
    write_text(path, "new")
    assert path.read_text() == "new" and other_name.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hard-link.txt", "out.txt"]


def test_a_failed_write_leaves_the_file_and_no_temporary(tmp_path) -> None:
    path = write_bytes(tmp_path / "out.bin", b"before")
    def fail() -> None:
        with writer(path) as fh:
            fh.write(b"half")
            raise RuntimeError("the writer failed")

    with pytest.raises(RuntimeError, match="writer failed"):
        fail()
    assert path.read_bytes() == b"before"
    assert [p.name for p in tmp_path.iterdir()] == ["out.bin"]
    folder = make_folder(tmp_path / "folder")
    with pytest.raises(IsADirectoryError):
        write_bytes(folder, b"x")
    assert list(folder.iterdir()) == []


def test_make_folder_refuses_links_and_files(tmp_path, victim) -> None:
    target = tmp_path / "target"
    target.mkdir()
    with pytest.raises(OSError, match="symbolic link"):
        make_folder(_plant(tmp_path / "link", target))
    with pytest.raises(FileExistsError):
        make_folder(victim)
    assert make_folder(tmp_path / "a" / "b").is_dir()
