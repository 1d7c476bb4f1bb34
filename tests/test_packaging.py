"""Packaging: the public API resolves, and a built wheel carries the bundled robots."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pinarm

ROOT = Path(__file__).resolve().parent.parent


def test_all_names_resolve_and_are_sorted() -> None:
    assert pinarm.__all__ == sorted(pinarm.__all__)
    for name in pinarm.__all__:
        assert getattr(pinarm, name) is not None
    assert pinarm.__version__


def test_every_error_is_a_pinarm_error() -> None:
    for name in pinarm.__all__:
        obj = getattr(pinarm, name)
        if isinstance(obj, type) and issubclass(obj, Warning):
            assert issubclass(obj, UserWarning), name  # shown by default, filterable
        elif isinstance(obj, type) and issubclass(obj, Exception):
            assert issubclass(obj, pinarm.PinarmError), name


def test_wheel_carries_the_robots_and_loads_them(tmp_path: Path) -> None:
    """Build the wheel, install it (no deps) into a folder, load a bundled robot from there."""
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path / "dist"),
            str(ROOT),
        ],
        check=True,
    )
    (wheel,) = (tmp_path / "dist").glob("pinarm-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "pinarm/robots/robots.toml" in names
    assert "pinarm/robots/planar_2r_point_mass.urdf" in names
    site = tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(site),
            str(wheel),
        ],
        check=True,
    )
    script = (
        "import pinarm, pathlib;"
        "r = pinarm.load('planar_2r_point_mass');"
        "print(pathlib.Path(pinarm.__file__).parent);"
        "print(pinarm.catalog.robots_dir());"
        "print(r.M([0.5, 0.2])[0, 0])"
    )
    env = dict(os.environ, PYTHONPATH=str(site))
    out = subprocess.run(
        [sys.executable, "-c", script],
        cwd=tmp_path,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    package, robots_dir, m11 = out
    assert Path(package).is_relative_to(site)
    assert Path(robots_dir) == Path(package) / "robots"
    assert abs(float(m11) - (3.5 + 0.96 + 2.4 * 0.9800665778412416)) < 1e-12
