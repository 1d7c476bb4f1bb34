"""Outputs are written only where nothing or a regular file (or a symbolic link) is: a device,
a named pipe, a socket or a folder at the destination is refused and left as it was (issue 23,
item 6: ``pinarm play pendubot --html /dev/full`` replaced the device with a file)."""

from __future__ import annotations

import os
import socket
import stat
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

import pinarm
from pinarm import cli
from pinarm.errors import InputError
from pinarm.files import write_bytes, write_text
from pinarm.sim import simulate
from pinarm.viz import export_html


def _fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


def _socket(path: Path) -> Path:
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(path))
    return path


def _device(path: Path) -> Path:
    """A character device like /dev/full (1, 7), made in the test's own folder."""
    try:
        os.mknod(path, 0o600 | stat.S_IFCHR, os.makedev(1, 7))
    except PermissionError:
        pytest.skip("making a device node needs root")
    return path


def _folder(path: Path) -> Path:
    path.mkdir()
    return path


MAKERS: dict[str, Callable[[Path], Path]] = {
    "fifo": _fifo,
    "socket": _socket,
    "device": _device,
    "folder": _folder,
}


@pytest.fixture(params=sorted(MAKERS))
def special(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Path]:
    path = MAKERS[request.param](tmp_path / "out.html")
    kind = stat.S_IFMT(os.lstat(path).st_mode)
    yield path
    assert stat.S_IFMT(os.lstat(path).st_mode) == kind, "the special file was replaced"
    assert [p.name for p in tmp_path.iterdir()] == ["out.html"], "a temporary file was left"


def test_the_writers_refuse_a_special_file(special: Path) -> None:
    for write in (lambda: write_bytes(special, b"x"), lambda: write_text(special, "x")):
        with pytest.raises(OSError, match="in place of the file to write: refused"):
            write()


def test_export_html_refuses_a_special_file(special: Path) -> None:
    arm = pinarm.load("planar_2r_point_mass")
    motion = simulate(arm, None, np.zeros(2), np.zeros(2), 0.05, 0.01)
    with pytest.raises(InputError, match="path") as caught:
        export_html(arm, motion, special)
    assert "refused" in str(caught.value)


@pytest.mark.slow  # the pendubot example runs first (about 10-20 s here)
def test_play_html_refuses_a_named_pipe(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """The issue's reproduction, with a named pipe in place of /dev/full."""
    pipe = _fifo(tmp_path / "page.html")
    assert cli.main(["play", "pendubot", "--html", str(pipe)]) == 2
    assert "a named pipe is in place of the file to write" in capsys.readouterr().err
    assert stat.S_ISFIFO(os.lstat(pipe).st_mode)


def test_regular_files_and_links_are_still_replaced(tmp_path: Path) -> None:
    old = tmp_path / "old.txt"
    old.write_text("old")
    write_text(old, "new")
    target = tmp_path / "target.txt"
    target.write_text("target")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    write_text(link, "new")
    assert old.read_text() == "new" and target.read_text() == "target"
    assert not link.is_symlink() and link.read_text() == "new"
