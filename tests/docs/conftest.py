"""Fixtures of the site's tests: a small tour and the site built from it in strict mode.

The site is built once per session by ``mkdocs build --strict`` in a subprocess, as `make docs`
does, from a two-example tour (the notes' computed torque: a results table with errata; the
tracking run: figures and a playback), so that it takes seconds, not the full tour's minute.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rich.console import Console

from pinarm.examples import tour

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ("planar_2r_computed_torque", "planar_2r_tracking")


@pytest.fixture(scope="session")
def tour_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("docs") / "tour"
    quiet = Console(file=io.StringIO())
    assert tour.tour(list(EXAMPLES), out=out, console=quiet, progress=False) == 0
    return out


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
