"""Packaging: the public API resolves, and a built wheel carries the bundled robots and the
PEP 561 marker py.typed."""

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
    assert "pinarm/py.typed" in names  # PEP 561: type checkers use pinarm's annotations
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


def _pinarm_imports(path: Path) -> set[str]:
    """The pinarm modules a source file imports (at any depth of the file)."""
    import ast

    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("pinarm"):
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("pinarm"))
    return found


def test_imports_point_one_way() -> None:
    """viz never imports the examples (the tour sits above it); the modules of symbolic import
    each other without a cycle (the Derivation record has a module of its own)."""
    package = Path(pinarm.__file__).parent
    for path in (package / "viz").glob("*.py"):
        upward = {
            m for m in _pinarm_imports(path) if m.startswith(("pinarm.examples", "pinarm.cli"))
        }
        assert not upward, f"{path.name} imports {upward}"
    graph = {
        f"pinarm.symbolic.{p.stem}": {
            m for m in _pinarm_imports(p) if m.startswith("pinarm.symbolic.")
        }
        for p in (package / "symbolic").glob("*.py")
        if p.stem != "__init__"
    }
    done: set[str] = set()

    def visit(module: str, path: tuple[str, ...]) -> None:
        assert module not in path, f"import cycle: {' -> '.join((*path, module))}"
        if module in done:
            return
        for target in graph.get(module, ()):
            visit(target, (*path, module))
        done.add(module)

    for module in graph:
        visit(module, ())


def test_submodules_are_reachable_after_a_plain_import() -> None:
    """``import pinarm`` then ``pinarm.ik.solve``, ``pinarm.sim.simulate``...: loaded on first
    use, in a fresh interpreter (this one has imported them all already)."""
    names = sorted(pinarm.SUBMODULES)
    code = (
        "import sys, pinarm\n"
        f"names = {names!r}\n"
        "assert not any(f'pinarm.{n}' in sys.modules for n in ('ik', 'viz', 'symbolic'))\n"
        "for n in names: getattr(pinarm, n)\n"
        "assert callable(pinarm.ik.solve) and callable(pinarm.sim.simulate)\n"
        "try:\n    pinarm.no_such_module\nexcept AttributeError as e:\n    print(e)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert "no attribute 'no_such_module'" in out.stdout
