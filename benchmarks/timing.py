"""Time-optimal timing: ``pinarm.control.time_optimal`` against toppra alone on Panda paths.

Paths: ``panda_arm`` (the Panda with its fingers locked), the not-a-knot cubic through 4, 5 and
6 waypoints (the ready pose, then configurations 0.6 rad at most from it on each joint, within
the joint limits; seeded), limited by the URDF velocity and effort limits. Variants, interleaved
in a shuffled order in each round:

* ``pinarm``: ``time_optimal(robot, JointPath(waypoints))`` as a user calls it: TOPP-RA on 401
  gridpoints plus the waypoints, the URDF damping in the efforts, re-timed with tightened limits
  until the 1 kHz samples hold the limits;
* ``toppra alone``: ``SplineInterpolator``, ``JointVelocityConstraint`` and
  ``JointTorqueConstraint`` (Pinocchio's RNEA, interpolation discretization), ``TOPPRA`` on the
  same gridpoints and ``compute_trajectory`` with ``ParametrizeConstAccel`` (constant s̈
  between gridpoints, as pinarm; toppra's default ``ParametrizeSpline`` fits a cubic through the
  gridpoints' (t, q) instead, whose peaks go further beyond the limits): one solve, without the
  damping (its inverse-dynamics function is evaluated with the path derivatives in place of
  the velocities) and without a check.

Each result is sampled at 1 kHz, efforts by ``robot.rnea`` (damping included): the largest
|v_i|/v_max,i and |τ_i|/τ_max,i are recorded for both. Wall times of whole calls
(``time.perf_counter``), medians over the rounds.

Targets: pinarm's duration within 1 % of toppra's, its 1 kHz velocity ratios ≤ 1.001 and effort
ratios ≤ 1.01 (the issue's requirement).
"""

from __future__ import annotations

import random
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from pinarm.control import JointPath, time_optimal

NAME = "timing"
WAYPOINTS = (4, 5, 6)
SPREAD = 0.6  # [rad]
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
DURATION_TOLERANCE = 0.01
VELOCITY_TOLERANCE = 1.001
EFFORT_TOLERANCE = 1.01


def waypoints(robot: pinarm.Robot, n: int, seed: int) -> np.ndarray:
    """READY and n − 1 configurations within SPREAD of it and within the joint limits."""
    rng = np.random.default_rng(seed)
    limits = robot.limits
    rows = [READY]
    for _ in range(n - 1):
        q = READY + rng.uniform(-SPREAD, SPREAD, robot.nq)
        rows.append(np.clip(q, limits.lower + 0.05, limits.upper - 0.05))
    return np.array(rows)


def toppra_alone(robot: pinarm.Robot, path: JointPath, gridpoints: np.ndarray) -> Any:
    """toppra's own pipeline on the same path, limits and gridpoints (no damping, no check)."""
    import toppra
    import toppra.constraint as tc

    model, data = robot.model, robot.model.createData()
    effort = robot.limits.effort
    constraints = [
        tc.JointVelocityConstraint(robot.limits.velocity),
        tc.JointTorqueConstraint(
            lambda q, v, a: pin.rnea(model, data, q, v, a),
            np.column_stack([-effort, effort]),
            np.zeros(robot.nv),
            discretization_scheme=tc.DiscretizationType.Interpolation,
        ),
    ]
    spline = toppra.SplineInterpolator(path.s, path.waypoints)
    algorithm = toppra.algorithm.TOPPRA(
        constraints, spline, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel"
    )
    return algorithm.compute_trajectory(0, 0)


def peaks(
    robot: pinarm.Robot, sample: Callable[[np.ndarray], tuple[Any, Any, Any]], duration: float
) -> tuple[float, float]:
    """The largest |v_i|/v_max,i and |τ_i|/τ_max,i at 1 kHz (efforts by robot.rnea)."""
    t = np.append(np.arange(0.0, duration, 1e-3), duration)
    q, v, a = sample(t)
    tau = robot.rnea(q, v, a)
    return (
        float((np.abs(v) / robot.limits.velocity).max()),
        float((np.abs(tau) / robot.limits.effort).max()),
    )


@harness.runner(NAME)
def run(bench: harness.Benchmark) -> None:
    """pinarm's time_optimal vs toppra alone on Panda paths of 4 to 6 waypoints."""
    robot = pinarm.load("panda_arm")
    sizes, rounds = ((4,), 1) if bench.tiny else (WAYPOINTS, 3 if bench.quick else 15)
    order = random.Random(3)
    records: dict[str, Any] = {}
    for n in sizes:
        path = JointPath(waypoints(robot, n, seed=n))
        grid = time_optimal(robot, path).gridpoints  # warm-up, and the common gridpoints
        toppra_alone(robot, path, grid)
        calls: dict[str, Callable[[], Any]] = {
            "pinarm": lambda path=path: time_optimal(robot, path),
            "toppra alone": lambda path=path, grid=grid: toppra_alone(robot, path, grid),
        }
        walls: dict[str, list[float]] = {name: [] for name in calls}
        results: dict[str, Any] = {}
        for _ in range(rounds):
            names = list(calls)
            order.shuffle(names)
            for name in names:
                t0 = time.perf_counter()
                results[name] = calls[name]()
                walls[name].append(time.perf_counter() - t0)
        ours, theirs = results["pinarm"], results["toppra alone"]
        ours_peaks = peaks(robot, ours.sample, ours.duration)
        theirs_peaks = peaks(
            robot, lambda t, r=theirs: (r(t), r(t, 1), r(t, 2)), float(theirs.duration)
        )
        ratio = ours.duration / float(theirs.duration)
        subject = f"{n} waypoints"
        records[subject] = {
            "gridpoints": int(grid.shape[0]),
            "rounds": rounds,
            "pinarm": {
                "duration_s": ours.duration,
                "wall_ms": 1e3 * float(np.median(walls["pinarm"])),
                "samples_s": walls["pinarm"],
                "solves": ours.rounds,
                "velocity_peak": ours_peaks[0],
                "effort_peak": ours_peaks[1],
            },
            "toppra alone": {
                "duration_s": float(theirs.duration),
                "wall_ms": 1e3 * float(np.median(walls["toppra alone"])),
                "samples_s": walls["toppra alone"],
                "velocity_peak": theirs_peaks[0],
                "effort_peak": theirs_peaks[1],
            },
            "duration_ratio": ratio,
        }
        bench.target(
            f"duration beyond toppra's, {subject}",
            100 * abs(ratio - 1.0),
            "<=",
            100 * DURATION_TOLERANCE,
            note="pinarm's ÷ toppra's − 1 in absolute value, same path, limits and gridpoints",
            family="time-optimal duration within 1 % of toppra's",
            unit="%",
        )
        bench.target(
            f"peak velocity ÷ limit at 1 kHz, {subject}",
            ours_peaks[0],
            "<=",
            VELOCITY_TOLERANCE,
            family="velocity limits held at 1 kHz (0.1 %)",
        )
        bench.target(
            f"peak effort ÷ limit at 1 kHz, {subject}",
            ours_peaks[1],
            "<=",
            EFFORT_TOLERANCE,
            family="effort limits held at 1 kHz (1 %)",
        )
    bench.extra.update(robot="panda_arm", spread_rad=SPREAD, paths=records)
    bench.notes.append(
        "pinarm's timing is checked at 1 kHz and re-timed; toppra's is sampled the same way"
    )


def report(data: dict[str, Any]) -> str:
    x = data["extra"]
    out = ["## Time-optimal timing (`benchmarks/timing.py`)\n"]
    out.append(
        "The Panda (`panda_arm`) along the not-a-knot cubic through 4–6 waypoints (the ready "
        f"pose and configurations within {x['spread_rad']:g} rad of it), URDF velocity and "
        "effort limits; `pinarm.control.time_optimal` (TOPP-RA through toppra, the URDF damping "
        "in the efforts, re-timed until the 1 kHz samples hold the limits) against toppra's own "
        "pipeline on the same gridpoints (one solve, no damping, no check); median wall time "
        "of interleaved rounds; peaks sampled at 1 kHz, efforts by `robot.rnea`.\n"
    )
    rows = []
    for subject, r in x["paths"].items():
        for name in ("pinarm", "toppra alone"):
            v = r[name]
            rows.append(
                [
                    subject,
                    name,
                    f"{v['duration_s']:.4f} s",
                    f"{v['wall_ms']:.1f} ms",
                    str(v.get("solves", 1)),
                    f"{v['velocity_peak']:.5f}",
                    f"{v['effort_peak']:.5f}",
                ]
            )
    out.append(
        harness.markdown_table(
            [
                "path",
                "variant",
                "duration",
                "run time",
                "solves",
                "peak v ÷ v_max",
                "peak τ ÷ τ_max",
            ],
            rows,
            "llrrrrr",
        )
    )
    out.append("")
    out.append(harness.targets_section(data, over="paths"))
    return "\n".join(out)


main = harness.entry(run, __doc__)
