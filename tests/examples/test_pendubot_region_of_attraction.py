"""The Pendubot's LQR region of attraction on a fine grid: the pendubot_region_of_attraction
tour entry."""

from __future__ import annotations

from pathlib import Path

from helpers import rows

from pinarm.examples import pendubot_region_of_attraction as example


def test_report_and_figure(tmp_path: Path, figures) -> None:
    drawn = figures.run(example, tmp_path)
    report = drawn.report
    assert report.key == "pendubot_region_of_attraction"
    assert report.ok, report.checks
    values = {k: r.value for k, r in rows(report).items()}
    fraction = values["share of the fine grid attracted"]
    coarse = values["share of the coarse 9 × 9 grid attracted (pendubot)"]
    assert 0.2 < fraction < 0.8 and abs(fraction - coarse) < 0.1
    figures.check(drawn, {"pendubot_roa_fine.png"}, unrecorded={"pendubot_roa_fine.png"})
