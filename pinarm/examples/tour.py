"""The tour: run every worked example, print a table (or JSON), write results to a folder."""

from __future__ import annotations

import importlib
import inspect
import json
import pkgutil
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

from rich.console import Console
from rich.markup import escape
from rich.table import Table

import pinarm.examples
from pinarm.errors import InputError, UnknownNameError
from pinarm.examples.report import Report

# DESIGN.md's order; examples not listed here follow in alphabetical order.
ORDER = (
    "planar_2r_computed_torque",
    "planar_2r_tracking",
    "hanging_equilibrium",
    "prr_regressor",
    "redundant_task",
    "elastic_two_mass",
    "pendubot",
    "open_chain_models",
    "joint_space_control",
    "workspace_vs_joint",
    "slot",
)


def examples() -> dict[str, ModuleType]:
    """The example modules by tour key, in tour order."""
    found = {}
    for info in pkgutil.iter_modules(pinarm.examples.__path__):
        if info.name in ("report", "tour") or info.name.startswith("_"):
            continue
        module = importlib.import_module(f"pinarm.examples.{info.name}")
        key = getattr(module, "KEY", None)
        if key is not None and callable(getattr(module, "run", None)):
            found[key] = module
    rank = {key: i for i, key in enumerate(ORDER)}
    return {k: found[k] for k in sorted(found, key=lambda k: (rank.get(k, len(ORDER)), k))}


def run_example(key: str, out: Path | None = None) -> Report:
    """Run one example by key; figures (if any) go to ``out / key``."""
    available = examples()
    if key not in available:
        import difflib

        raise UnknownNameError(
            "example", key, list(available), difflib.get_close_matches(key, list(available))
        )
    module = available[key]
    if out is not None and "out" in inspect.signature(module.run).parameters:
        folder = out / key
        folder.mkdir(parents=True, exist_ok=True)
        return module.run(out=folder)
    return module.run()


def _format(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return "[" + ", ".join(_format(v) for v in value) + "]"
    return str(value)


def render(reports: Sequence[Report], console: Console) -> None:
    """Print one table per example: quantity, pinarm, printed, verdict."""
    for report in reports:
        table = Table(title=escape(f"{report.key}: {report.title}"), caption=escape(report.source))
        table.add_column("quantity")
        table.add_column("pinarm")
        table.add_column("printed")
        table.add_column("verdict")
        for row in report.rows:
            style = {"erratum": "bold yellow", "agrees": "green"}.get(row.verdict, "")
            printed = "" if row.printed is None else _format(row.printed)
            verdict = row.verdict + (
                f" — {row.note}" if row.note and row.verdict == "erratum" else ""
            )
            cells = (row.quantity, _format(row.value), printed, verdict)
            table.add_row(*(escape(c) for c in cells), style=style)
        console.print(table)
        failed = [name for name, ok in report.checks.items() if not ok]
        summary = f"checks: {len(report.checks) - len(failed)}/{len(report.checks)} passed"
        if failed:
            summary += " — FAILED: " + ", ".join(failed)
        console.print(escape(summary + f"; errata: {len(report.errata)}"), end="\n\n")


def tour(
    names: Sequence[str] | None = None,
    as_json: bool = False,
    out: str | Path | None = None,
    console: Console | None = None,
) -> int:
    """Run the examples (all, or ``names``); print a table or one JSON object; 0 if all checks pass.

    With ``out``, also write ``out/results.json`` and each example's figures under ``out/KEY``.
    """
    console = console or Console()
    out_dir = None
    if out is not None:
        out_dir = Path(out)
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(
                "out", "a folder that can be created and written", str(out), str(exc)
            ) from None
    keys = list(names) if names else list(examples())
    reports = [run_example(key, out_dir) for key in keys]
    payload = {r.key: r.to_json() for r in reports}
    if out_dir is not None:
        (out_dir / "results.json").write_text(json.dumps(payload, indent=2, ensure_ascii=False))
    if as_json:
        print(json.dumps(payload, ensure_ascii=False))
    else:
        render(reports, console)
    return 0 if all(r.ok for r in reports) else 1
