"""Fixtures of the site's tests: a small tour and the site built from it in strict mode.

The site is built once per session by ``mkdocs build --strict`` in a subprocess, as `make docs`
does, from a three-example tour (the notes' computed torque: a results table with errata; the
tracking run: standard figures and a playback; the PRR regressor: a figure of its own), so that
it takes seconds, not the full tour's minute. The tour runs as `make tour` runs it: with a
relative ``--out`` from the folder that holds it.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rich.console import Console

from pinarm.examples import tour

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ("planar_2r_computed_torque", "planar_2r_tracking", "prr_regressor")


@pytest.fixture(scope="session")
def tour_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.mktemp("docs")
    quiet = Console(file=io.StringIO())
    with contextlib.chdir(base):
        assert tour.tour(list(EXAMPLES), out="tour", console=quiet, progress=False) == 0
    return base / "tour"


def build(
    tour_dir: Path, site: Path, config: Path = ROOT / "mkdocs.yml"
) -> subprocess.CompletedProcess:
    """``mkdocs build --strict`` of ``config`` into ``site`` from the tour in ``tour_dir``."""
    env = {**os.environ, "PINARM_DOCS_TOUR": str(tour_dir), "NO_MKDOCS_2_WARNING": "1"}
    command = [
        sys.executable,
        "-m",
        "mkdocs",
        "build",
        "--strict",
        "-f",
        str(config),
        "-d",
        str(site),
    ]
    return subprocess.run(command, env=env, cwd=ROOT, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="session")
def build_site():
    """:func:`build`, for tests that build a site of their own."""
    return build


@pytest.fixture(scope="session")
def site(tour_dir: Path) -> Path:
    """The site built from the small tour (strict: a warning fails the fixture)."""
    folder = tour_dir.parent / "site"
    result = build(tour_dir, folder)
    assert result.returncode == 0, result.stderr[-4000:]
    return folder
