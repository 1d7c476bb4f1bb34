"""How the benchmarks reach the package: public names only, and `pinarm bench` runs the
checkout's benchmarks in a process of its own (no import-path edits in pinarm)."""

from __future__ import annotations

import ast
import importlib
import sys
import types
from pathlib import Path

import pytest

import pinarm
from pinarm import cli

ROOT = Path(__file__).resolve().parents[2]


def _imports(path: Path) -> list[tuple[str, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [
        (node.module, alias.name)
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("pinarm")
        for alias in node.names
    ]


def test_benchmarks_import_only_public_names_of_pinarm() -> None:
    private = [
        f"{path.relative_to(ROOT)}: {module}.{name}"
        for path in sorted((ROOT / "benchmarks").rglob("*.py"))
        for module, name in _imports(path)
        if name.startswith("_") or any(part.startswith("_") for part in module.split("."))
    ]
    assert private == []


def test_the_package_never_edits_the_import_path() -> None:
    edits = []
    for path in sorted((ROOT / "pinarm").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (
                isinstance(node, ast.Attribute)
                and node.attr in ("insert", "append", "extend")
                and isinstance(node.value, ast.Attribute)
                and node.value.attr == "path"
                and isinstance(node.value.value, ast.Name)
                and node.value.value.id == "sys"
            ):
                edits.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert edits == []


def test_help_says_bench_needs_a_checkout(capsys) -> None:
    assert cli.main(["--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "needs a source checkout (not in an installed wheel)" in out


def test_bench_from_a_wheel_says_what_to_do(tmp_path: Path, monkeypatch, capsys) -> None:
    installed = tmp_path / "site-packages" / "pinarm" / "__init__.py"
    installed.parent.mkdir(parents=True)
    installed.write_text("")
    monkeypatch.setattr(pinarm, "__file__", str(installed))
    before = list(sys.path)
    assert cli.main(["bench", "--quick", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "source checkout" in err and "installed wheel" in err and "pip install -e ." in err
    assert sys.path == before and not (tmp_path / "out").exists()


def test_bench_runs_the_checkout_in_a_subprocess(tmp_path: Path, monkeypatch) -> None:
    seen = {}

    def fake_run(command, env, check):
        seen.update(command=command, env=env)
        return types.SimpleNamespace(returncode=0)

    monkeypatch.setattr(cli.subprocess, "run", fake_run)
    before = list(sys.path)
    out = tmp_path / "out"
    assert cli.main(["bench", "--quick", "--only", "qp", "--out", str(out)]) == 0
    assert seen["command"][1:] == [
        "-P", "-m", "benchmarks.run", "--quick", "--only", "qp", "--out", str(out)
    ]  # fmt: skip
    assert seen["env"]["PYTHONPATH"].split(":")[0] == str(ROOT)
    assert sys.path == before


@pytest.mark.parametrize("name", ["AttractionJob", "final_errors"])
def test_what_the_sweep_benchmark_uses_is_documented(name: str) -> None:
    module = importlib.import_module("pinarm.analysis.region_of_attraction")
    assert getattr(module, name).__doc__
