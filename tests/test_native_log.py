"""urdfdom's messages become findings without redirecting file descriptor 2 (issue 11 item 5)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pinocchio as pin
import pytest

from pinarm import native_log, urdf
from pinarm.check import check_urdf

NO_LIMIT = """<?xml version="1.0"?>
<robot name="arm"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
<link name="l1"/></robot>
"""


def test_urdfdom_messages_are_captured_in_this_thread(tmp_path: Path) -> None:
    path = tmp_path / "no_limit.urdf"
    path.write_text(NO_LIMIT)
    with urdf.quiet() as captured, pytest.raises(ValueError, match="valid URDF"):
        pin.buildModelFromUrdf(str(path))
    assert "does not specify limits" in captured.getvalue()
    report = check_urdf(path)
    assert any("does not specify limits" in f.message for f in report.errors)


def test_capture_nests() -> None:
    with native_log.capture() as outer:
        with native_log.capture() as inner:
            inner.write("x\n")
        assert outer.getvalue() == "x\n"


def test_loading_from_8_threads_leaves_stderr_working(tmp_path: Path) -> None:
    bad = tmp_path / "no_limit.urdf"
    bad.write_text(NO_LIMIT)
    script = textwrap.dedent(
        f"""
        import os, sys
        from concurrent.futures import ThreadPoolExecutor
        import pinarm
        from pinarm.check import check_urdf
        before = os.fstat(2)
        def work(k):
            for _ in range(5):
                if k % 2:
                    assert not check_urdf({str(bad)!r}, n_configurations=1).ok
                else:
                    try:
                        pinarm.load({str(bad)!r})
                    except pinarm.URDFError:
                        pass
                    pinarm.load("planar_2r")
        with ThreadPoolExecutor(8) as pool:
            list(pool.map(work, range(8)))
        after = os.fstat(2)
        assert (before.st_dev, before.st_ino) == (after.st_dev, after.st_ino)
        assert sys.stderr is sys.__stderr__
        os.write(2, b"fd 2 still works\\n")
        print("sys.stderr still works", file=sys.stderr)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    assert "fd 2 still works" in done.stderr
    assert "sys.stderr still works" in done.stderr
    assert "does not specify limits" not in done.stderr  # captured into findings and errors
