"""The tour as the main job: per-example playbacks and figures, index.html, `pinarm play`."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from pinarm.errors import InputError, UnknownNameError
from pinarm.viz import network_references


def test_tour_writes_playbacks_figures_and_index(tmp_path: Path, fake_tour) -> None:
    out = tmp_path / "tour"
    assert (
        fake_tour.tour(["planar_2r_computed_torque", "fake_motion"], out=out, progress=False) == 0
    )
    folder = out / "fake_motion"
    assert (folder / "tracking.npz").is_file()  # the Motion's Trajectory, saved by the tour
    assert (folder / "tracking.html").is_file()
    assert (folder / "planar_2r_point_mass_saved.html").is_file()  # an undeclared .npz
    for name in ("joint_error", "task_error", "tip_path", "torques", "energy"):
        assert (folder / f"tracking_{name}.png").is_file()
    results = json.loads((out / "results.json").read_text())
    assert results["fake_motion"]["playbacks"] == [
        "fake_motion/tracking.html",
        "fake_motion/planar_2r_point_mass_saved.html",
    ]
    assert results["fake_motion"]["motions"][0]["robot"] == "planar_2r_point_mass"

    index = (out / "index.html").read_text(encoding="utf-8")
    assert network_references(index) == []
    assert "231.96" in index and 'class="erratum"' in index  # printed numbers and errata
    links = re.findall(r'(?:href|src)="([^"#]+)"', index)
    assert "fake_motion/tracking.html" in links
    assert "fake_motion/tracking_tip_path.png" in links
    for link in links:
        assert not link.startswith(("/", "http")), link
        assert (out / link).is_file(), link
    page = (folder / "tracking.html").read_text(encoding="utf-8")
    assert network_references(page) == []
    assert "fake: computed-torque tracking" in page


def test_tour_notes_what_it_cannot_play(tmp_path: Path, fake_tour, monkeypatch) -> None:
    from pinarm.examples.report import Motion, Report

    module = fake_tour.examples()["fake_motion"]
    original = module.run

    def run(out: Path | None = None) -> Report:
        report = original(out)
        wrong = Motion("wrong", "elbow_3r", report.motions[0].trajectory)
        return Report(
            report.key, report.title, report.source, report.rows, report.checks, motions=(wrong,)
        )

    monkeypatch.setattr(module, "run", run)
    out = tmp_path / "tour"
    fake_tour.tour(["fake_motion"], out=out, progress=False)
    notes = json.loads((out / "results.json").read_text())["fake_motion"]["notes"]
    assert any("'wrong'" in n and "nq = 3" in n for n in notes)
    assert "not shown" in (out / "index.html").read_text(encoding="utf-8")


def test_play_command_writes_html_without_a_server(tmp_path: Path, fake_tour) -> None:
    from rich.console import Console

    console = Console(record=True, width=200)
    target = tmp_path / "play.html"
    assert fake_tour.play_command("fake_motion", html=target, console=console) == 0
    assert target.is_file() and network_references(target.read_text(encoding="utf-8")) == []
    assert "wrote" in console.export_text()
    with pytest.raises(UnknownNameError, match="did you mean"):
        fake_tour.play_command("fake_motion", motion="trackin", html=target)
    with pytest.raises(InputError, match="has none"):
        fake_tour.play_command("planar_2r_computed_torque", html=target)
