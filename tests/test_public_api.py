"""Every public module of pinarm says what it exports: an ``__all__`` (sorted as ruff's RUF022
wants it, which `make lint` checks) whose names resolve and hold no import of the module's
(``np``, ``pin``, ``time``...), so that ``from pinarm.x import *`` shows the module's API, not
its imports."""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import types
from pathlib import Path

import pytest

import pinarm

MODULES = sorted(
    info.name
    for info in pkgutil.walk_packages(pinarm.__path__, "pinarm.")
    if not any(part.startswith("_") for part in info.name.split("."))
)


def _defined(module: types.ModuleType) -> set[str]:
    """Public classes, functions and UPPER_CASE constants defined at the module's top level."""
    tree = ast.parse(Path(inspect.getfile(module)).read_text(encoding="utf-8"))
    names = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names |= {t.id for t in targets if isinstance(t, ast.Name) and t.id.isupper()}
    return {n for n in names if not n.startswith("_")}


def test_the_public_modules_are_found() -> None:
    assert {"pinarm.robot", "pinarm.sim.trajectory", "pinarm.viz.meshcat"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_all_resolves_and_holds_no_import(name: str) -> None:
    module = importlib.import_module(name)
    exported = getattr(module, "__all__", None)
    missing = sorted(_defined(module))
    assert exported is not None, f"{name}: add after its imports: __all__ = {missing!r}"
    for export in exported:
        assert hasattr(module, export), f"{name}.__all__ names {export!r}, which it lacks"
        assert not isinstance(getattr(module, export), types.ModuleType) or hasattr(
            module, "__path__"
        ), f"{name}.__all__ exports the module {export!r} it imports"
    if not hasattr(module, "__path__"):  # a package re-exports; a module exports its own
        foreign = [
            e
            for e in exported
            if getattr(getattr(module, e), "__module__", name) not in (name, None)
            and e not in _defined(module)
        ]
        assert foreign == [], f"{name}.__all__ exports names it imports: {foreign}"
