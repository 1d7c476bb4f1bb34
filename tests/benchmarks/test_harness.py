"""The benchmark harness: a tiny benchmark into tmp_path, its JSON, and verification."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Settings, Variant, VerificationError

TINY = Settings(repeats=3, batch_ns=20_000, warmup_ns=10_000)


def _robot_case(bench: Benchmark) -> None:
    robot = pinarm.load("planar_2r_point_mass")
    model, data = robot.model, robot.data
    states = harness.robot_states(robot, 3, seed=0)
    bench.case(
        "rnea",
        robot.name,
        [
            Variant("pin.rnea", pin.rnea, lambda s: (model, data, *s)),
            Variant("robot.rnea", robot.rnea),
            Variant(
                "into out",
                lambda q, v, a, out: out.__setitem__(slice(None), robot.rnea(q, v, a)),
                lambda s: (*s, np.empty(2)),
                read=lambda ret, args: args[-1],
            ),
            Variant("check only", robot.rnea, timed=False),
        ],
        states,
        nv=robot.nv,
    )


def test_tiny_benchmark_writes_valid_json(tmp_path):
    bench = Benchmark("tiny", settings=TINY, results_dir=tmp_path)
    _robot_case(bench)
    bench.measure("parts", "noop", [Variant("noop", lambda: None, lambda s: ())])
    ratio = bench.ratio("rnea", "planar_2r_point_mass", "robot.rnea", "pin.rnea")
    bench.target("robot.rnea ÷ pin.rnea", ratio, "<=", 1e9, family="sanity")
    path = bench.write()

    assert path == tmp_path / "tiny.json"
    data = json.loads(
        path.read_text(encoding="utf-8")
    )  # valid JSON (no NaN: allow_nan=False on writing)
    assert data == harness.load(path)
    assert data["schema"] == harness.SCHEMA
    assert data["name"] == "tiny"
    for key in (
        "created",
        "duration_s",
        "quick",
        "settings",
        "machine",
        "versions",
        "notes",
        "targets",
        "cases",
        "extra",
    ):
        assert key in data
    assert {"cpu", "cores", "os", "python"} <= set(data["machine"])
    assert {"python", "numpy", "pin", "numba", "roboticstoolbox-python"} <= set(data["versions"])
    assert data["settings"]["timer"] == "time.perf_counter_ns"

    case = harness.find_case(data, "rnea", "planar_2r_point_mass")
    assert case["reference"] == "pin.rnea"
    assert case["nv"] == 2
    assert case["verified"]["states"] == 3
    assert case["verified"]["checks_only"] == ["check only"]
    names = [v["name"] for v in case["variants"]]
    assert names == ["pin.rnea", "robot.rnea", "into out"]  # the check-only one is not timed
    for v in case["variants"]:
        for key in ("median_ns", "p95_ns", "min_ns", "mean_ns", "ratio", "paired_ratio"):
            assert math.isfinite(v[key]) and v[key] > 0
        assert v["min_ns"] <= v["median_ns"] <= v["p95_ns"]
        assert v["repeats"] == TINY.repeats == len(v["samples_ns"])
        assert v["number"] >= 1
        assert v["max_error"] <= harness.RTOL
    assert harness.find_variant(case, "pin.rnea")["ratio"] == 1.0

    parts = harness.find_case(data, "parts", "noop")
    assert parts["verified"] is None
    (target,) = data["targets"]
    assert target["met"] is True and target["family"] == "sanity"

    rows = harness.compare(path, path)
    assert len(rows) == 4 and all(r["ratio"] == 1.0 for r in rows)
    assert "geometric mean" in harness.format_compare(rows)


def test_a_disagreeing_variant_stops_the_benchmark(tmp_path):
    robot = pinarm.load("planar_2r_point_mass")
    states = harness.robot_states(robot, 2, seed=1)
    bench = Benchmark("bad", settings=TINY, results_dir=tmp_path)

    def slightly_wrong(q, v, a):
        return robot.rnea(q, v, a) * (1.0 + 1e-8)

    with pytest.raises(VerificationError, match="slightly wrong"):
        bench.case(
            "rnea",
            robot.name,
            [Variant("robot.rnea", robot.rnea), Variant("slightly wrong", slightly_wrong)],
            states,
        )
    assert bench.cases == []  # nothing was timed or recorded


@pytest.mark.parametrize(
    ("output", "message"),
    [
        (lambda q, v, a: np.zeros(3), "disagrees"),  # wrong shape
        (lambda q, v, a: np.full(2, np.nan), "disagrees"),  # NaN
        (lambda q, v, a: 1 / 0, "raised ZeroDivisionError"),
    ],
)
def test_verify_refuses_wrong_shapes_nan_and_errors(output, message):
    states = [(np.zeros(2), np.zeros(2), np.ones(2))]
    variants = [Variant("ref", lambda q, v, a: a.copy()), Variant("other", output)]
    with pytest.raises(VerificationError, match=message):
        harness.verify(variants, states)


def test_verify_accepts_agreement_within_the_tolerance():
    states = [(np.array([1.0, 2.0]),)]
    variants = [
        Variant("ref", lambda x: x.copy()),
        Variant("close", lambda x: x * (1 + 1e-12)),
        Variant("zero floor", lambda x: x + 1e-11),
    ]
    errors = harness.verify(variants, states)
    assert errors["ref"] == 0.0
    assert 0 < errors["close"] <= 1e-10 and 0 < errors["zero floor"] <= 1e-10


def test_formatting_helpers():
    assert harness.fmt_ns(340.2) == "340 ns"
    assert harness.fmt_ns(1290.0) == "1.29 µs"
    assert harness.fmt_ns(12_300_000.0) == "12.3 ms"
    assert harness.fmt_ns(None) == "—"
    assert harness.fmt_value(4.5) == "4.50×"
    assert harness.fmt_value(17_720.0, "ns") == "17.7 µs"
    table = harness.markdown_table(["a", "b"], [[1, 2]], "lr")
    assert table.splitlines() == ["| a | b |", "| --- | ---: |", "| 1 | 2 |"]


def test_runner_writes_the_benchmark_and_robots_gives_seeded_states(tmp_path):
    @harness.runner("tiny run", settings=lambda quick: TINY)
    def run(bench: Benchmark, robots=("planar_2r_point_mass",)) -> None:
        """A tiny benchmark."""
        for robot, states in bench.robots(robots, (2, 3), seed=4):
            assert len(states) == (2 if bench.quick else 3)
            expected = harness.robot_states(robot, len(states), seed=4)
            np.testing.assert_array_equal(np.concatenate(states), np.concatenate(expected))
            bench.measure("parts", robot.name, [Variant("noop", lambda: None, lambda s: ())])

    path = run(quick=True, results_dir=tmp_path)
    assert path == tmp_path / "tiny run.json"
    data = harness.load(path)
    assert data["quick"] is True and data["settings"]["repeats"] == TINY.repeats
    assert run.__doc__ == "A tiny benchmark."
    assert harness.find_case(data, "parts", "planar_2r_point_mass")


def test_the_robot_list_is_the_bundled_robots_with_a_closed_form():
    from pinarm.catalog import bundled
    from pinarm.closed_form import MODULES

    names = harness.closed_form_robots()
    assert set(names) == set(MODULES) and set(names) <= set(bundled())
    assert list(names) == [n for n in bundled() if n in MODULES]


def test_target_statements_say_met_or_missed_and_by_how_much():
    bench_targets = []
    for what, measured in (("a, r1", 1.2), ("a, r2", 2.6)):
        bench_targets.append(
            {
                "what": what,
                "measured": measured,
                "op": "<=",
                "threshold": 1.3,
                "met": measured <= 1.3,
                "family": "x ≤ 1.3×",
                "unit": "×",
            }
        )
    bench_targets.append(
        {
            "what": "qp",
            "measured": 17_720.0,
            "op": "<=",
            "threshold": 20_000.0,
            "met": True,
            "family": "QP per tick",
            "unit": "ns",
        }
    )
    first, second = harness.target_statements(bench_targets)
    assert "**partly met**: on 1 of 2 robots" in first
    assert "misses it by a factor 2.00" in first
    assert second == "- Target «QP per tick ≤ 20 µs»: **met**: 17.7 µs, has 11 % to spare."
    section = harness.targets_section({"targets": bench_targets}, ["- why"])
    assert "| qp | 17.7 µs | <= 20 µs | yes |" in section
    assert section.rstrip().endswith("- why")
