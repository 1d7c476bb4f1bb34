"""Names from a URDF reach generated code only as data (issue 23, item 2: a robot named
``arm`` + three double quotes + `` if __import__("os").system("id") else `` + three double quotes
ran ``id`` in compile_dynamics), and a planted cache module that raises SystemExit does not end
the caller (item 8)."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin
import pytest
from helpers import close

import pinarm
from pinarm.errors import CacheWarning, PinarmError, URDFError
from pinarm.symbolic import compile_dynamics, derive
from pinarm.symbolic.codegen import _entry, generate, generate_source

ROBOTS = Path(__file__).resolve().parents[2] / "robots"
Q, V, A = [0.5, 0.2], [0.8, -0.3], [25.7, 8.3]


def _payload(marker: Path) -> str:
    """Python that leaves ``marker`` when it runs (in place of the issue's ``id``)."""
    return f"__import__('pathlib').Path({str(marker)!r}).write_text('ran')"


def _hostile(marker: Path) -> list[str]:
    run = _payload(marker)
    return [
        f'arm""" if {run} else """',
        f"arm''' if {run} else '''",
        f"arm\n{run}\n",
        f"arm\\\n{run}",
        f'arm"; {run}; "',
        f"arm'; {run}; '",
        f"arm\u2028{run}\u2029",
        "Ärm-é-日本-\\N{BOMB}-\\u0041-{0}-%s",
        "",
    ]


@pytest.fixture(scope="module")
def derivation():
    return derive(pinarm.load("planar_2r"))


def _works(dyn, robot: pinarm.Robot) -> None:
    expected = pin.rnea(robot.model, robot.model.createData(), *map(np.array, (Q, V, A)))
    close(dyn.tau(Q, V, A), expected)
    close(dyn.tau_batch([Q], [V], [A])[0], expected)


def test_hostile_names_are_data_in_the_generated_module(derivation, tmp_path) -> None:
    marker = tmp_path / "marker"
    robot = pinarm.load("planar_2r")
    for name in _hostile(marker):
        hostile = dataclasses.replace(derivation, robot=name, joints=(name, name[::-1]))
        source = generate_source(hostile)
        compile(source, "<test>", "exec")  # a syntax error would say the name became code
        dyn = generate(hostile)
        assert not marker.exists(), f"a name ran as code: {name!r}"
        assert dyn.name == name
        _works(dyn, robot)
        namespace: dict[str, object] = {}
        exec(compile(source, "<test>", "exec"), namespace)
        assert namespace["JOINTS"] == (name, name[::-1])


def test_the_issues_urdf_does_not_run_its_name(tmp_path) -> None:
    """The reproduction end to end: a URDF whose robot and joint names carry code."""
    marker = tmp_path / "marker"
    run = _payload(marker)
    text = (ROBOTS / "planar_2r.urdf").read_text()
    name = quoteattr(f'arm""" if {run} else """')
    text = text.replace('<robot name="planar_2r">', f"<robot name={name}>")
    text = text.replace('joint name="joint1"', f"joint name={quoteattr('j1' + chr(10) + run)}")
    (tmp_path / "evil.urdf").write_text(text)
    try:
        robot = pinarm.load(tmp_path / "evil.urdf")
    except URDFError:  # a loader that refuses such names keeps them from codegen too
        assert not marker.exists()
        return
    assert robot.name.startswith('arm"""')
    dyn = compile_dynamics(robot, cache_dir=tmp_path / "cache")
    again = compile_dynamics(robot, cache_dir=tmp_path / "cache")
    assert not marker.exists(), "the URDF's name ran as code"
    assert again.from_cache and dyn.name == robot.name
    _works(dyn, robot)


def test_a_planted_system_exit_does_not_end_the_caller(tmp_path) -> None:
    """The digest has no secret: a planted file with a matching digest is run, but whatever it
    raises is contained, reported and the file regenerated."""
    robot = pinarm.load("planar_2r_point_mass")
    folder = tmp_path / "cache"
    first = compile_dynamics(robot, cache_dir=folder)
    assert first.path is not None
    for planted in ("raise SystemExit(3)\n", "raise KeyboardInterrupt\n", "import os; os.\n"):
        first.path.write_bytes(_entry(first.key, planted))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            dyn = compile_dynamics(robot, cache_dir=folder)
        assert not dyn.from_cache
        _works(dyn, robot)
        messages = [str(w.message) for w in caught if issubclass(w.category, CacheWarning)]
        assert any("does not run" in m and str(first.path) in m for m in messages), messages
        assert first.path.read_bytes() == _entry(first.key, first.source)


def test_generate_contains_a_module_that_exits() -> None:
    from pinarm.symbolic.codegen import _load

    with pytest.raises(PinarmError, match="raised SystemExit"):
        _load("raise SystemExit(0)\n", "<planted>", "", None, False)
