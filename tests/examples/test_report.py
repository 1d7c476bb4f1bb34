"""Report rows: agreement within the printed precision, errata otherwise, JSON round trip."""

from __future__ import annotations

import json

import numpy as np

from pinarm.examples.report import Report, compare, computed, matches_printed


def test_printed_precision_decides() -> None:
    assert matches_printed(39.1355, "39.14")
    assert matches_printed(0.96, "0.96")
    assert not matches_printed(-0.42074, "-0.420")
    assert matches_printed([[6.81216, 2.13608]], [["6.81", "2.14"]])
    assert not matches_printed([1.0, 2.0], ["1.0"])  # sizes differ
    assert matches_printed(0.0, "0")


def test_rows_and_json() -> None:
    rows = (
        compare("x [m]", np.array([1.004]), ["1.00"]),
        compare("y", 2.5, "2.4"),
        computed("z", 3),
    )
    report = Report("k", "title", "source", rows, {"ok": True})
    assert [r.verdict for r in rows] == ["agrees", "erratum", "computed"]
    assert report.errata == (rows[1],)
    payload = json.loads(json.dumps(report.to_json()))
    assert payload["errata"] == 1
    assert payload["rows"][0]["value"] == [1.004]
    assert payload["ok"] is True
