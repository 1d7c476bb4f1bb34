"""Every benchmark module runs once with tiny settings into a temporary folder (so that a renamed
API breaks a test, not a user), and `pinarm bench` writes where it is told, never into the
tracked results unless asked."""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks import harness, run

TRACKED = [harness.ROOT / "RESULTS.md", *sorted(harness.RESULTS_DIR.glob("*.json"))]


def _fingerprint() -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in TRACKED if p.exists()}


@pytest.mark.parametrize("name", run.discover())
def test_every_benchmark_runs_and_reports_with_tiny_settings(name: str, tmp_path: Path) -> None:
    module = importlib.import_module(f"benchmarks.{name}")
    path = module.run(quick=True, results_dir=tmp_path, tiny=True)
    assert path == tmp_path / f"{name}.json"
    data = harness.load(path)
    assert data["tiny"] and data["quick"] and data["name"] == name
    assert data["cases"] or data["notes"], "a benchmark measured nothing and said nothing"
    section = module.report(data) if hasattr(module, "report") else run.generic_report(data)
    assert section.startswith("## ")
    json.dumps(data, allow_nan=False)


def test_discover_finds_benchmarks_and_skips_helpers() -> None:
    names = run.discover()
    assert names[: len(run.BENCHMARKS)] == tuple(n for n in run.BENCHMARKS if n in names)
    for helper in ("harness", "peer_models", "closed_form_scalar", "run", "compare"):
        assert helper not in names


def test_report_only_rewrites_the_report_in_the_output_folder(tmp_path: Path) -> None:
    before = _fingerprint()
    assert run.main(["--only", "dynamics", "--tiny", "--out", str(tmp_path)]) == 0
    report = tmp_path / "RESULTS.md"
    assert (tmp_path / "dynamics.json").is_file() and "tiny settings" in report.read_text()
    report.unlink()
    assert run.main(["--report-only", "--out", str(tmp_path)]) == 0
    assert "## Robot's checked dynamics" in report.read_text()
    assert _fingerprint() == before
    with pytest.raises(SystemExit):
        run.main(["--out", str(tmp_path), "--update-results"])  # one or the other


def test_pinarm_bench_writes_a_new_folder_under_the_current_directory(tmp_path: Path) -> None:
    """The real command, as a user types it (one quick benchmark), from another folder."""
    before = _fingerprint()
    pinarm = Path(sys.executable).with_name("pinarm")
    env = {**os.environ, "PYTHONPATH": ""}
    done = subprocess.run(
        [str(pinarm), "bench", "--quick", "--only", "qp"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    (folder,) = tmp_path.glob("pinarm-bench-*")
    assert (folder / "qp.json").is_file() and (folder / "RESULTS.md").is_file()
    assert str(folder / "RESULTS.md") in done.stdout
    assert _fingerprint() == before, "pinarm bench touched the tracked results"
