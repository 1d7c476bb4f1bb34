"""The IK benchmark: a short run into tmp_path, its JSON and its RESULTS.md section."""

from __future__ import annotations

import json

import pytest

import pinarm
from benchmarks import harness, ik


def test_short_ik_benchmark_and_its_report(tmp_path):
    path = ik.run(quick=True, results_dir=tmp_path, robots=("ur5",), targets=6)
    data = harness.load(path)
    assert json.loads(path.read_text())["name"] == "ik"
    entry = data["extra"]["ur5"]
    assert entry["targets"] == 6 and entry["nq"] == 6
    variants = entry["variants"]
    assert {"pinarm", "pinarm, one start", "pinarm, 100 ms budget"} <= set(variants)
    for name, summary in variants.items():
        assert summary["solves"] == 6 and len(summary["times_us"]) == 6
        assert 0.0 <= summary["success_percent"] <= 100.0
        assert summary["median_ns"] > 0 and summary["median_cpu_ns"] > 0
        if name == ik.TRACIK:  # TRAC-IK reports no iterations
            assert summary["per_iteration_ns"] is None
            assert entry["tolerance"][name] == ik.TRACIK_TOLERANCE
        else:
            assert summary["per_iteration_ns"] > 0
            assert entry["tolerance"][name] == ik.TOLERANCE
    assert variants["pinarm, one start"]["max_restarts"] == 0
    assert variants["pinarm"]["max_limit_violation"] == 0.0
    tracik = ik.TRACIK in variants
    assert {t["what"] for t in data["targets"]} == {
        "success rate, ur5",
        "median time per solve ÷ TRAC-IK's, ur5" if tracik else "median time per solve, ur5",
        "time per iteration ÷ pink's, ur5",
    }
    section = ik.report(data)
    assert section.startswith("## Inverse kinematics")
    assert "| `ur5` | pinarm |" in section and "the issue's single starts" in section
    assert "the issue's, before this round" in section
    if tracik:
        assert "| `ur5` | TRAC-IK |" in section and "× TRAC-IK's" in section
    assert "### Targets" in section


def test_problems_are_reachable_and_within_the_limits():
    robot = pinarm.load("panda_arm")
    data = robot.model.createData()
    for target, start in ik.problems(robot, 5, seed=1):
        assert ik.limit_violation(robot, start) == 0.0
        assert not ik.reaches(robot, data, start, target, ik.TOLERANCE)  # not an answer
        assert ik.reaches(robot, data, ik.pinarm_solver(robot)(target, start, 0)[0], target, 1e-9)
    bad = robot.limits.upper.copy()
    bad[3] += 0.25
    assert ik.limit_violation(robot, bad) == pytest.approx(0.25, abs=1e-15)
