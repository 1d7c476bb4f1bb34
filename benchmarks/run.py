"""Run pinarm's benchmarks and write their results and RESULTS.md (``pinarm bench``).

    python -m benchmarks.run                    # full settings, into ./pinarm-bench-<time>/
    python -m benchmarks.run --quick --out DIR  # short settings, into DIR
    python -m benchmarks.run --only dynamics --only peer
    python -m benchmarks.run --update-results   # rewrite the tracked benchmarks/results/
                                                # and benchmarks/RESULTS.md (for the record)
    python -m benchmarks.run --report-only --out DIR   # RESULTS.md from DIR/*.json

Each benchmark module writes ``<name>.json`` into the output folder (see
:mod:`benchmarks.harness`) and RESULTS.md is written there from those files only, so it always
shows numbers that are on disk. The tracked results change only with ``--update-results``. A
benchmark whose variants disagree (VerificationError) or that fails stops alone: the others
still run, the report is still written, and the exit status is 1.

A benchmark is a module of ``benchmarks/`` that builds its ``run`` with ``@harness.runner``
(:func:`discover` reads the sources; helper modules such as ``peer_models`` are not run).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # run as a file (python benchmarks/x.py): put the repo on the path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks import harness

#: Benchmark modules in the order they run and appear in RESULTS.md; any other module of
#: benchmarks/ with a ``run`` function (see :func:`discover`) runs after them.
BENCHMARKS = ("dynamics", "closed_form", "batch", "scaling", "peer", "simulation", "qp")
#: Modules of benchmarks/ that are not benchmarks (also recognized by their sources).
INFRASTRUCTURE = ("__init__", "run", "compare", "closed_form_scalar", "peer_models")
_MARK = "@harness.runner("


def discover() -> tuple[str, ...]:
    """The benchmark names: :data:`BENCHMARKS` present on disk, then the other modules whose
    source builds a ``run`` with ``@harness.runner`` (in name order)."""
    present = {
        p.stem
        for p in harness.ROOT.glob("*.py")
        if p.stem not in INFRASTRUCTURE
        and not p.stem.startswith("_")
        and _MARK in p.read_text(encoding="utf-8")
    }
    known = [n for n in BENCHMARKS if n in present]
    return (*known, *sorted(present - set(BENCHMARKS)))


REPORT = harness.ROOT / "RESULTS.md"


def _module(name: str) -> Any | None:
    try:
        return importlib.import_module(f"benchmarks.{name}")
    except ModuleNotFoundError as exc:
        if exc.name == f"benchmarks.{name}":
            return None  # not written yet
        raise


def run_all(
    names: Sequence[str], quick: bool, results_dir: Path, log=print, tiny: bool = False
) -> dict[str, str]:
    """Run the benchmarks; return name -> status ("ok (12.3 s)", "skipped: ...", "FAILED: ...").

    ``tiny``: the smallest settings (:data:`benchmarks.harness.TINY`), to check that every
    benchmark runs and verifies, not to measure.
    """
    status: dict[str, str] = {}
    for name in names:
        try:
            module = _module(name)
        except Exception as exc:
            status[name] = f"FAILED to import: {type(exc).__name__}: {exc}"
            log(f"[{name}] {status[name]}")
            continue
        if module is None:
            status[name] = "skipped: module not present"
            log(f"[{name}] {status[name]}")
            continue
        mode = " (tiny)" if tiny else " (quick)" if quick else ""
        log(f"[{name}] running{mode}...")
        t0 = time.perf_counter()
        try:
            path = module.run(quick=quick, results_dir=results_dir, tiny=tiny)
        except harness.VerificationError as exc:
            status[name] = f"FAILED verification: {exc}"
            log(f"[{name}] {status[name]}")
            continue
        except Exception as exc:
            status[name] = f"FAILED: {type(exc).__name__}: {exc}"
            log(f"[{name}] {status[name]}\n{traceback.format_exc()}")
            continue
        status[name] = f"ok ({time.perf_counter() - t0:.1f} s)"
        log(f"[{name}] wrote {path} in {time.perf_counter() - t0:.1f} s")
    return status


# ------------------------------------------------------------------------------ report
def _results(results_dir: Path) -> list[tuple[str, dict[str, Any]]]:
    found = {}
    for path in sorted(results_dir.glob("*.json")):
        try:
            found[path.stem] = harness.load(path)
        except (ValueError, OSError) as exc:
            print(f"ignoring {path}: {exc}", file=sys.stderr)
    names = discover()
    order = [n for n in names if n in found] + sorted(n for n in found if n not in names)
    return [(n, found[n]) for n in order]


def generic_report(data: dict[str, Any]) -> str:
    """A section for a results file whose module has no ``report``: one table per case."""
    out = [f"## {data['name']}\n"]
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    for case in data["cases"]:
        out.append(f"\n### {case['group']}: {case['subject']}\n")
        out.append(harness.case_table(case))
    if data["targets"]:
        out.append(harness.targets_section(data))
    return "\n".join(out)


def _summary(results: list[tuple[str, dict[str, Any]]]) -> str:
    rows = []
    for name, data in results:
        families: dict[str, list[dict[str, Any]]] = {}
        for t in data.get("targets", []):
            families.setdefault(t.get("family") or t["what"], []).append(t)
        for family, targets in families.items():
            met = sum(t["met"] for t in targets)
            unit = targets[0].get("unit", "×")
            values = [t["measured"] for t in targets if t["measured"] is not None]
            low, high = (
                (harness.fmt_value(min(values), unit), harness.fmt_value(max(values), unit))
                if values
                else ("—", "—")
            )
            measured = low if low == high else f"{low} – {high}"
            verdict = "met" if met == len(targets) else ("**missed**" if met == 0 else "**partly**")
            rows.append([family, name, measured, f"{met} / {len(targets)}", verdict])
    return harness.markdown_table(
        ["target", "benchmark", "measured", "met", "verdict"], rows, "llrrl"
    )


def _machine(results: list[tuple[str, dict[str, Any]]]) -> str:
    first = results[0][1]
    m, v = first["machine"], first["versions"]
    lines = [
        harness.markdown_table(
            ["", ""],
            [
                [
                    "CPU",
                    f"{m['cpu']} ({m.get('cores')} logical cores, "
                    f"{m.get('cores_available')} available)",
                ],
                ["OS", m["os"]],
                ["Python", m["python"]],
                *[[k, str(val)] for k, val in v.items() if k != "python"],
            ],
        )
    ]
    others = {n: d["machine"]["cpu"] for n, d in results if d["machine"]["cpu"] != m["cpu"]}
    if others:
        lines.append(f"\n**Warning**: some results come from another CPU: {others}.\n")
    loads = []
    for n, d in results:
        end, start = d["machine"].get("load_average"), d["machine"].get("load_average_at_start")
        if end:
            loads.append(f"{n}: {start[0]:.2f} → {end[0]:.2f}" if start else f"{n}: {end[0]:.2f}")
    lines.append(
        "\nLoad average (1 min) at the start → end of each benchmark (the machine is shared: "
        "ratios measured side by side are more reliable than absolute times): "
        + ", ".join(loads)
        + ".\n"
    )
    return "\n".join(lines)


def write_report(results_dir: Path, path: Path | None = None) -> Path:
    """``path`` (default ``results_dir/RESULTS.md``) from every results file in ``results_dir``."""
    path = Path(results_dir) / "RESULTS.md" if path is None else Path(path)
    results = _results(results_dir)
    now = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    out = ["# pinarm benchmarks\n"]
    if not results:
        out.append("No results yet: run `python -m benchmarks.run`.\n")
        path.write_text("\n".join(out), encoding="utf-8")
        return path
    modes = {"tiny" if d.get("tiny") else "quick" if d["quick"] else "full" for _, d in results}
    mode = modes.pop() if len(modes) == 1 else f"mixed {'/'.join(sorted(modes))}"
    total = sum(d.get("duration_s", 0.0) for _, d in results)
    out.append(
        f"Generated {now} by `pinarm bench` (`python -m benchmarks.run`) from the results "
        f"files beside it ({mode} settings; the benchmarks took {total:.0f} s together). "
        "`pinarm bench --update-results` regenerates the tracked `benchmarks/results/*.json` "
        "and this file; without it the command writes into `--out DIR` (default a new folder "
        "under the current directory); `--quick` for a short run, `--report-only` to rewrite "
        "the report from the JSON; compare two result files with "
        "`python -m benchmarks.compare A.json B.json`.\n"
    )
    out.append("## Targets\n")
    out.append(_summary(results))
    out.append(
        "\nEach row summarizes one goal over the robots it was measured on "
        "(ratios: time ÷ time, or speed-ups); the details and the reasons are in the sections "
        "below.\n"
    )
    out.append("## How the numbers were measured\n")
    first = results[0][1]
    s = first["settings"]
    out.append(
        "- Before any timing, every variant of a case is run on random states and compared "
        "with the reference (relative error ≤ 1e-10: max|x − ref| ≤ 1e-10 · max(max|ref|, 1)); "
        "a disagreeing variant stops its benchmark with an error.\n"
        "- Each variant is warmed up, then called in batches sized to take about "
        f"{s['batch_ns'] / 1e6:g} ms (single-call benchmarks; a whole batch of states or a "
        "whole simulation is one call per batch), timed with `time.perf_counter_ns`; the "
        "time per call is batch time ÷ batch size and includes one iteration of the timing "
        f"loop (a no-op Python function costs {s['loop_overhead_ns']:.0f} ns in it).\n"
        f"- The variants of a case are timed in {s['repeats']} rounds, each round timing one "
        "batch of every variant in a shuffled order, so that the load of this shared 2-core "
        "machine hits all of them alike; tables give the median over the rounds (the JSON "
        "files also hold the 95th percentile, minimum, mean and every sample), and ratios are "
        "medians ÷ the reference's median from the same run.\n"
    )
    out.append("## Machine and versions\n")
    out.append(_machine(results))
    for name, data in results:
        try:
            module = _module(name) if name in discover() else None
        except Exception:  # a module that no longer imports: show its results plainly
            module = None
        report = getattr(module, "report", None) if module is not None else None
        try:
            section = report(data) if report is not None else generic_report(data)
        except Exception as exc:  # a broken report must not hide the others
            section = f"## {name}\n\nreport failed: {type(exc).__name__}: {exc}\n"
        out.append(section.rstrip() + "\n")
    text = "\n".join(out).replace("\n\n\n", "\n\n")
    path.write_text(text, encoding="utf-8")
    return path


def default_out(cwd: Path | None = None) -> Path:
    """A new folder ``pinarm-bench-<UTC time>`` under ``cwd`` (default the current directory)."""
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%d-%H%M%S")
    base = Path.cwd() if cwd is None else Path(cwd)
    path, k = base / f"pinarm-bench-{stamp}", 1
    while path.exists():
        k += 1
        path = base / f"pinarm-bench-{stamp}-{k}"
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """``pinarm bench [--quick] [--only NAME] [--out DIR | --update-results] [--report-only]``."""
    parser = argparse.ArgumentParser(
        prog="pinarm bench", description="Run pinarm's benchmarks and write RESULTS.md."
    )
    parser.add_argument("--quick", action="store_true", help="short settings (under a minute)")
    parser.add_argument(
        "--only",
        action="append",
        choices=discover(),
        metavar="NAME",
        help=f"run only this benchmark (repeatable): {', '.join(discover())}",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--out",
        type=Path,
        help="folder for the results and RESULTS.md (default: a new pinarm-bench-<time> folder "
        "under the current directory)",
    )
    where.add_argument(
        "--update-results",
        action="store_true",
        help="write the tracked benchmarks/results/*.json and benchmarks/RESULTS.md instead",
    )
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="do not run anything; rewrite RESULTS.md from the results already there",
    )
    parser.add_argument("--tiny", action="store_true", help=argparse.SUPPRESS)  # tests only
    args = parser.parse_args(argv)
    if args.update_results:
        out, report = harness.RESULTS_DIR, REPORT
    else:
        out = args.out if args.out is not None else default_out()
        report = out / "RESULTS.md"
    if args.report_only and not out.is_dir():
        parser.error(f"--report-only: no results folder {out}")
    out.mkdir(parents=True, exist_ok=True)
    status: dict[str, str] = {}
    t0 = time.perf_counter()
    if not args.report_only:
        status = run_all(args.only or discover(), args.quick, out, tiny=args.tiny)
    path = write_report(out, report)
    print(f"wrote {path} ({time.perf_counter() - t0:.1f} s in all)")
    failed = {n: s for n, s in status.items() if s.startswith("FAILED")}
    for name, message in failed.items():
        print(f"{name}: {message}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
