"""``python -m pinarm.screenshots DIR`` (the README's pictures), run as a user runs it.

A one-example tour is screenshotted in headless Chromium: both pictures exist, have the
viewport's size and show something (the index's tables, the robot in the playback). The
refusals exit with status 2 and a message, without a traceback. Skipped, with the reason,
where playwright or Chromium is missing (`make test` installs Debian's chromium as root).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pinarm.viz import browser

REASON = browser.unavailable()


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pinarm.screenshots", *args],
        capture_output=True,
        text=True,
        timeout=180,
    )


def _share_not_background(path: Path) -> float:
    from PIL import Image

    image = np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)
    background = np.median(image, axis=1, keepdims=True)
    return float((np.abs(image - background).sum(axis=2) > 40).mean())


@pytest.mark.skipif(REASON is not None, reason=str(REASON))
def test_writes_the_two_pictures(tmp_path: Path) -> None:
    from PIL import Image

    docs = tmp_path / "docs"
    done = _run(
        str(docs),
        "--examples",
        "workspace_vs_joint",
        "--playback",
        "workspace_vs_joint/joint_space.html",
    )
    assert done.returncode == 0, done.stderr
    index, playback = docs / "tour-index.png", docs / "playback.png"
    assert done.stdout.split() == [str(index), str(playback)]
    assert Image.open(index).size == (1000, 700)
    assert Image.open(playback).size == (900, 560)
    assert _share_not_background(index) > 0.01  # the tables and figures
    assert _share_not_background(playback) > 0.002  # the arm drawn by WebGL


def test_an_example_without_motion_is_refused(tmp_path: Path) -> None:
    done = _run(str(tmp_path / "docs"), "--examples", "planar_2r_computed_torque")
    assert done.returncode == 2
    assert "has a motion to play" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "docs" / "tour-index.png").exists()


def test_an_unknown_example_is_refused(tmp_path: Path) -> None:
    done = _run(str(tmp_path / "docs"), "--examples", "no_such_example")
    assert done.returncode == 2
    assert "no_such_example" in done.stderr
    assert "Traceback" not in done.stderr
