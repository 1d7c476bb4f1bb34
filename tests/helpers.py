"""Helpers shared by the tests (tests/ is on sys.path): robot names, cached robots, seeded random
states, a relative-error check, report rows, MLS §6.3's slot with its hybrid law, and the `pinarm`
command in a subprocess, the images a page shows."""

from __future__ import annotations

import functools
import math
import re
import subprocess
import sys
import time
from collections.abc import Callable
from html.parser import HTMLParser
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING
from urllib.parse import unquote

import numpy as np
import pinocchio as pin
import pytest

import pinarm
from pinarm import catalog
from pinarm.constraints import Slot
from pinarm.control.hybrid import HybridForcePosition
from pinarm.control.references import Sinusoid
from pinarm.errors import InputError

if TYPE_CHECKING:
    from pinarm.examples.report import Report, Row

#: The eight bundled robots of the sources, in the order of the robot table (README).
BUNDLED = (
    "planar_2r_point_mass",
    "planar_2r",
    "pendubot",
    "elbow_3r",
    "scara",
    "prr",
    "two_mass_elastic",
    "spherical_pendulum",
)
#: Every robot with a URDF in robots/: BUNDLED and the later ones (planar_2r_unit, exam Ex. 2).
ALL_BUNDLED = tuple(catalog.bundled())


# A one-link arm: the limit and the inertial of its moving link are filled in per test.
ARM = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    {limit}
  </joint>
  <link name="arm">
    {inertial}
  </link>
</robot>
"""
LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'


def inertial(mass=1.0, ixx=0.1, iyy=0.1, izz=0.1, ixy=0.0):
    return (
        f'<inertial><origin xyz="0.5 0 0"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>'
    )


@functools.cache
def edit(path: Path, old: str, new: str) -> None:
    """Replace ``old`` (which must be there) by ``new`` in the text file ``path``."""
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


def robot(name: str) -> pinarm.Robot:
    """A robot loaded once per session (do not mutate it)."""
    return pinarm.load(name)


@functools.cache
def limited(name: str) -> pinarm.Robot:
    """A bundled robot's URDF loaded as a user's file, so that its <limit> values count (the
    bundled robot itself declares none: robots.toml urdf_limits = false)."""
    info = catalog.info(name)
    return pinarm.load(info.urdf, gravity=info.gravity, tip=info.tip)


def random_states(
    r: pinarm.Robot, n: int, seed: int = 0, scale: float = 2.0
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """n states (q, v, a): q within the joint limits, v and a uniform in [-scale, scale]."""
    rng = np.random.default_rng(seed)
    return [
        (
            r.random_configuration(rng),
            rng.uniform(-scale, scale, r.nv),
            rng.uniform(-scale, scale, r.nv),
        )
        for _ in range(n)
    ]


def argument_error(fn: Callable[..., object], arguments: dict, changes: dict) -> InputError:
    """The InputError of ``fn(**arguments)`` with ``changes`` applied (the test fails when
    there is none): check its ``argument``."""
    with pytest.raises(InputError) as info:
        fn(**{**arguments, **changes})
    return info.value


def close(actual, expected, rtol: float = 1e-12) -> None:
    """|actual − expected| <= rtol · max(1, |expected|) entrywise-max (relative 1e-12)."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape
    scale = max(1.0, float(np.abs(expected).max(initial=0.0)))
    err = float(np.abs(actual - expected).max(initial=0.0))
    assert err <= rtol * scale, f"error {err:.3g} > {rtol:g} × {scale:.3g}"


def report_fixture(example: ModuleType) -> Callable[[], Report]:
    """A module-scoped ``report`` fixture: ``report = report_fixture(example)`` in a test module
    runs the tour entry ``example`` once for that module's tests."""

    @pytest.fixture(scope="module", name="report")
    def fixture() -> Report:
        return example.run()

    return fixture


def rows(report: Report) -> dict[str, Row]:
    """A tour report's rows by quantity."""
    return {row.quantity: row for row in report.rows}


# ------------------------------------------------------------ MLS §6.3: the 2R arm in a slot
#: Position gains of the hybrid law [1/s², 1/s].
SLOT_KP, SLOT_KV = 625.0, 50.0


def slot_arm() -> pinarm.Robot:
    """The arm of MLS §6.3: planar_2r (cached, do not mutate it)."""
    return robot("planar_2r")


@functools.cache
def slot() -> Slot:
    """The slot through (1.2, 0) at π/3 on slot_arm()."""
    return Slot(slot_arm(), (1.2, 0.0), math.pi / 3)


def slot_force(t: float) -> float:
    """The desired normal force λ_d(t) = 10 + 2 sin 2t [N]."""
    return 10.0 + 2.0 * math.sin(2.0 * t)


def hybrid_law() -> HybridForcePosition:
    """A fresh eq. (4.63) law on slot(): s_d = 0.3 sin t, λ_d = slot_force, SLOT_KP, SLOT_KV."""
    return HybridForcePosition(
        slot_arm(), slot(), Sinusoid([0.3], 1.0), slot_force, SLOT_KP, SLOT_KV
    )


def pinarm_process(*args: str) -> subprocess.Popen:
    """``pinarm ARGS`` in a subprocess and a session of its own (the tests' Ctrl-C does not reach
    it; ``os.killpg(process.pid, ...)`` reaches it and its children), stdout and stderr as text."""
    return subprocess.Popen(
        [str(Path(sys.executable).with_name("pinarm")), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )


def read_until(process: subprocess.Popen, pattern: str, timeout: float = 90.0) -> re.Match:
    """The first match of ``pattern`` in the lines ``process`` prints (AssertionError with its
    output when it ends or ``timeout`` seconds pass first)."""
    lines, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        lines.append(line)
        match = re.search(pattern, line)
        if match:
            return match
    raise AssertionError("".join(lines))


def model_difference(a: pin.Model, b: pin.Model, tol: float = 0.0) -> str | None:
    """The first difference between two Pinocchio models (sizes, names, joint types and parents,
    placements, inertias, limits, damping and friction, frames), or None when they are the same
    model: bit for bit when ``tol`` is 0, else to ``tol`` (absolute and relative)."""

    def same(x: object, y: object) -> bool:
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if tol == 0.0:
            return bool(np.array_equal(x, y))
        return x.shape == y.shape and bool(np.allclose(x, y, rtol=tol, atol=tol))

    def same_inertia(x: pin.Inertia, y: pin.Inertia) -> bool:
        return same(x.mass, y.mass) and same(x.lever, y.lever) and same(x.inertia, y.inertia)

    sizes = ("nq", "nv", "njoints", "nbodies", "nframes")
    if [getattr(a, s) for s in sizes] != [getattr(b, s) for s in sizes]:
        return f"sizes {[getattr(a, s) for s in sizes]} != {[getattr(b, s) for s in sizes]}"
    if list(a.names) != list(b.names):
        return f"joint names {list(a.names)} != {list(b.names)}"
    for i in range(a.njoints):
        name = a.names[i]
        if a.joints[i].shortname() != b.joints[i].shortname() or a.parents[i] != b.parents[i]:
            return f"joint {name!r}: type or parent"
        if (a.idx_qs[i], a.idx_vs[i]) != (b.idx_qs[i], b.idx_vs[i]):
            return f"joint {name!r}: indices"
        if not same(a.jointPlacements[i].homogeneous, b.jointPlacements[i].homogeneous):
            return f"joint {name!r}: placement"
        if not same_inertia(a.inertias[i], b.inertias[i]):
            return f"joint {name!r}: inertia"
    for field in (
        "lowerPositionLimit",
        "upperPositionLimit",
        "velocityLimit",
        "lowerVelocityLimit",
        "upperVelocityLimit",
        "effortLimit",
        "lowerEffortLimit",
        "upperEffortLimit",
        "damping",
        "friction",
        "lowerDryFrictionLimit",
        "upperDryFrictionLimit",
        "rotorInertia",
        "rotorGearRatio",
    ):
        if not same(getattr(a, field), getattr(b, field)):
            return f"{field} {getattr(a, field)} != {getattr(b, field)}"
    for fa, fb in zip(a.frames, b.frames, strict=True):
        if (fa.name, fa.parentJoint, fa.parentFrame, fa.type) != (
            fb.name,
            fb.parentJoint,
            fb.parentFrame,
            fb.type,
        ):
            return f"frame {fa.name!r}"
        if not same(fa.placement.homogeneous, fb.placement.homogeneous):
            return f"frame {fa.name!r}: placement"
        if not same_inertia(fa.inertia, fb.inertia):
            return f"frame {fa.name!r}: inertia"
    return None
class _Images(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.sources: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "img":
            self.sources += [value for name, value in attrs if name == "src" and value]


def shown_images(pages: list[Path]) -> set[Path]:
    """The files the ``<img>`` elements of ``pages`` show, each ``src`` resolved against its
    page's folder (AssertionError on a ``src`` that leaves the machine)."""
    shown = set()
    for page in pages:
        parser = _Images()
        parser.feed(page.read_text(encoding="utf-8"))
        for source in parser.sources:
            assert "://" not in source and not source.startswith("data:"), (page, source)
            shown.add((page.parent / unquote(source.split("#")[0])).resolve())
    return shown


def assert_every_figure_shown(written: Path, pages: list[Path], shown: Path | None = None) -> None:
    """Every PNG under ``written`` is an ``<img>`` of ``pages`` and every ``<img>`` of theirs is
    one of those PNGs (compared by their paths relative to ``written``, and for the images to
    ``shown``, default ``written``: where a site copied them), and no page says "not found"."""
    shown = written if shown is None else shown
    wrote = {path.relative_to(written).as_posix() for path in written.rglob("*.png")}
    images = {
        path.relative_to(shown.resolve()).as_posix()
        for path in shown_images(pages)
        if shown.resolve() in path.parents
    }
    assert wrote, f"no figure under {written}"
    assert sorted(wrote - images) == [], "written but not shown"
    assert sorted(images - wrote) == [], "shown but not written"
    for page in pages:
        assert "not found" not in page.read_text(encoding="utf-8"), page
