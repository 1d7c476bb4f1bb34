"""The tour: discovery in the sources' order, table and JSON output, output folder errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from rich.console import Console

from pinarm.errors import InputError, UnknownNameError
from pinarm.examples import tour

KEY = "planar_2r_computed_torque"


def test_examples_are_discovered_in_source_order() -> None:
    keys = list(tour.examples())
    assert KEY in keys
    known = [k for k in keys if k in tour.ORDER]
    assert known == sorted(known, key=tour.ORDER.index)


def test_json_output_and_results_file(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert tour.tour([KEY], as_json=True, out=tmp_path) == 0
    printed = json.loads(capsys.readouterr().out)
    assert set(printed) == {KEY}
    assert printed[KEY]["ok"] is True
    assert json.loads((tmp_path / "results.json").read_text()) == printed


def test_table_output_names_printed_values_and_errata() -> None:
    console = Console(record=True, width=200)
    assert tour.tour([KEY], console=console) == 0
    text = console.export_text()
    assert "231.96" in text
    assert "erratum" in text
    assert "[kg m²]" in text  # units survive rich's markup


def test_unknown_example_and_unwritable_folder(tmp_path: Path) -> None:
    with pytest.raises(UnknownNameError, match="did you mean"):
        tour.tour(["planar_2r_computed_torqe"])
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InputError, match="out"):
        tour.tour([KEY], out=blocker / "sub")


def test_relative_out_shows_every_figure_it_wrote(tmp_path: Path, monkeypatch) -> None:
    # `make tour` runs `pinarm tour --out tour`: the examples' own figures (prr_regressor) and
    # the standard ones of a motion (planar_2r_tracking) must all reach the page.
    from helpers import assert_every_figure_shown

    from pinarm.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["tour", "--out", "tourrel", "prr_regressor", "planar_2r_tracking"]) == 0
    out = tmp_path / "tourrel"
    assert_every_figure_shown(out, [out / "index.html"])
    results = json.loads((out / "results.json").read_text())
    assert results["prr_regressor"]["shown_figures"] == [
        "prr_regressor/regressor_singular_values.png"
    ]
    assert all(not entry["notes"] for entry in results.values())
