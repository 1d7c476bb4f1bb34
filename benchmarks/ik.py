"""Inverse kinematics: ``pinarm.ik.solve`` with restarts, against one start, pink and TRAC-IK.

Targets, per robot (``panda_arm``, the Panda with its fingers locked, and ``ur5``): forward
kinematics of random configurations within the joint limits, angles clipped to ±3 rad (so all
are reachable), each with a random start within the limits (seeded: the same targets and starts
for every variant and every run). Variants, interleaved per target in a shuffled order, from the
same start:

* ``pinarm``: ``pinarm.ik.solve`` as a user calls it (time budget 20 ms, random restarts);
* ``pinarm, one start``: the same with ``max_restarts=0``: the local solver alone;
* ``pinarm, 100 ms budget``: the same with five times the time budget (what the default
  budget cuts off on a loaded machine);
* ``pink, one start`` (when ``pin-pink`` is installed: the ``bench`` extra): pink's
  differential IK, one ``FrameTask`` (position and orientation costs 1), its
  ``ConfigurationLimit`` (the URDF position limits), ``solve_ik`` with proxsuite's proxqp
  (eps_abs 1e-12), dt = 1 (the step is the displacement), at most 100 steps;
* ``TRAC-IK`` (when ``pytracik`` is installed: the ``bench`` extra): TRAC-IK's Speed mode
  (Beeson and Ames 2015: KDL's Newton–Raphson with joint limits and an SQP, run in two threads,
  random restarts), the same 20 ms budget, its chain from the URDF's root link to the tip and
  its joint limits set from Pinocchio's (pytracik reads the Panda's as zeros). Its ``eps`` is
  a tolerance on each component of its own error twist, and its answers are checked here at
  1e-6 (m, rad), not 1e-9: with its default eps 1e-5 only 28–54 % of its answers pass 1e-6,
  with eps 1e-9 only 40 % pass 1e-9 (the rest run out of time); eps = 1e-7 is the largest
  whose answers pass 1e-6 (93–96 % measured here), so TRAC-IK runs with eps 1e-7 and is
  judged at 1e-6, a tolerance a thousand times looser than pinarm's.

A solve succeeds when the frame's position error and orientation error are both <= 1e-9 (m,
rad), decided by forward kinematics of the returned q in a Data of its own; pinarm's own
verdict must agree with it and its q must lie within the limits, or the benchmark stops
(VerificationError); how far pink's answers go beyond the limits is recorded. Times are wall
times of whole solves (``time.perf_counter_ns``); the per-iteration time is a variant's total
time over its total number of steps (QP solves).

Targets: success >= 99.5 % on both arms, median time per solve <= TRAC-IK's (side by side; the
issue's 5 ms when pytracik is not installed), time per iteration below pink's (side by side, or
the issue's 150 µs when pink is not installed).
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark
from pinarm import ik

NAME = "ik"
ROBOTS = ("panda_arm", "ur5")
TOLERANCE = 1e-9
PINK_STEPS = 100
TARGET_SUCCESS = 99.5  # %
TARGET_MEDIAN_NS = 5e6
BUDGET = 0.02  # s, pinarm's default time_budget, also TRAC-IK's timeout
#: TRAC-IK's eps and the tolerance its answers are checked at (module docstring).
TRACIK_EPS = 1e-7
TRACIK_TOLERANCE = 1e-6
TRACIK = "TRAC-IK"
#: The issue's measurements before this round (300 targets per arm, 20 ms budget): median [ns].
ISSUE_MEDIAN_NS = {
    "panda_arm": {"pinarm": 1.63e6, "TRAC-IK": 0.62e6},
    "ur5": {"pinarm": 1.05e6, "TRAC-IK": 0.28e6},
}
#: The issue's measurements on the same kind of targets (single starts): success [%].
ISSUE_SUCCESS = {
    "panda_arm": {"pink": 62, "Pinocchio CLIK": 49, "scipy least_squares": 49},
    "ur5": {"pink": 35, "Pinocchio CLIK": 36, "scipy least_squares": 35},
}
ISSUE_PINK_ITERATION_NS = 150e3
ISSUE_PINK_SUCCESS_NS = 1.7e6

# (q, iterations (None: not reported), restarts, success said (None: not reported))
Outcome = tuple[np.ndarray, int | None, int, bool | None]


def problems(robot: pinarm.Robot, n: int, seed: int) -> list[tuple[pin.SE3, np.ndarray]]:
    """n (target placement, start) pairs: targets by FK of configurations clipped to ±3 rad."""
    rng = np.random.default_rng(seed)
    limits = ik.position_limits(robot)
    out = []
    for _ in range(n):
        q = robot.random_configuration(rng)
        q[limits.iq] = np.clip(q[limits.iq], -3.0, 3.0)
        out.append((pin.SE3(robot.frame_placement(q)), robot.random_configuration(rng)))
    return out


def pinarm_solver(robot: pinarm.Robot, **options: Any) -> Callable[..., Outcome]:
    def run(target: pin.SE3, start: np.ndarray, seed: int) -> Outcome:
        result = ik.solve(robot, target, q0=start, rng=seed, **options)
        return result.q, result.iterations, result.restarts, result.success

    return run


def pink_solver(robot: pinarm.Robot, pink: Any) -> Callable[..., Outcome]:
    from pink.limits import ConfigurationLimit
    from pink.tasks import FrameTask

    model = robot.model
    data = model.createData()
    limit = ConfigurationLimit(model)
    tip = robot.tip

    def run(target: pin.SE3, start: np.ndarray, seed: int) -> Outcome:
        configuration = pink.Configuration(model, data, start.copy())
        task = FrameTask(tip, position_cost=1.0, orientation_cost=1.0)
        task.set_target(target)
        steps = 0
        for _ in range(PINK_STEPS):
            placement = configuration.get_transform_frame_to_world(tip)
            if max(errors(placement, target)) <= TOLERANCE:
                break
            velocity = pink.solve_ik(
                configuration,
                [task],
                1.0,
                solver="proxqp",
                limits=[limit],
                safety_break=False,
                eps_abs=1e-12,
                eps_rel=0.0,
            )
            configuration.integrate_inplace(velocity, 1.0)
            steps += 1
        return np.array(configuration.q), steps, 0, None

    return run


def tracik_solver(robot: pinarm.Robot, pytracik: Any) -> Callable[..., Outcome]:
    model = robot.model
    root = next(f.name for f in model.frames if f.parentJoint == 0 and f.type == pin.BODY)
    solver = pytracik.TRAC_IK(
        root,
        robot.tip,
        robot.info.urdf.read_text(),
        BUDGET,
        TRACIK_EPS,
        pytracik.SolveType.Speed,
    )
    pytracik.set_joint_limits(
        solver, model.lowerPositionLimit.tolist(), model.upperPositionLimit.tolist()
    )
    if not np.allclose(
        pytracik.fk(solver, robot.neutral()), robot.frame_placement(robot.neutral())
    ):
        raise harness.VerificationError(
            f"{robot.name}: TRAC-IK's chain {root} → {robot.tip} "
            "disagrees with Pinocchio's forward kinematics"
        )

    def run(target: pin.SE3, start: np.ndarray, seed: int) -> Outcome:
        x, y, z, w = pin.Quaternion(target.rotation).coeffs().tolist()
        p = target.translation.tolist()
        out = pytracik.ik(solver, start, p[0], p[1], p[2], x, y, z, w)
        return (out[1:] if out[0] >= 0 else start), None, 0, None

    return run


def errors(placement: pin.SE3, target: pin.SE3) -> tuple[float, float]:
    """(position error [m], orientation error [rad]) of a placement against the target."""
    position = float(np.linalg.norm(placement.translation - target.translation))
    orientation = float(np.linalg.norm(pin.log3(placement.rotation.T @ target.rotation)))
    return position, orientation


def limit_violation(robot: pinarm.Robot, q: np.ndarray) -> float:
    """How far q lies beyond the URDF position limits [rad, m] (0 within them)."""
    limits = robot.limits
    declared = limits.position_declared
    below = limits.lower[declared] - q[declared]
    above = q[declared] - limits.upper[declared]
    return float(max(below.max(), above.max(), 0.0))


def reaches(
    robot: pinarm.Robot, data: pin.Data, q: np.ndarray, target: pin.SE3, tolerance: float
) -> bool:
    """Whether q puts the tip at the target, by forward kinematics in a Data of its own."""
    pin.framesForwardKinematics(robot.model, data, q)
    return max(errors(data.oMf[robot.frame_id()], target)) <= tolerance


def summarize(records: list[dict[str, Any]]) -> dict[str, Any]:
    times = np.array([r["time_ns"] for r in records], dtype=float)
    successes = [r for r in records if r["success"]]
    counted = [r["iterations"] for r in records if r["iterations"] is not None]
    iterations = np.array(counted or [math.nan], dtype=float)
    return {
        "solves": len(records),
        "success_percent": 100.0 * len(successes) / len(records),
        "median_ns": float(np.median(times)),
        "median_cpu_ns": float(np.median([r["cpu_ns"] for r in records])),
        "p95_ns": float(np.percentile(times, 95)),
        "median_success_ns": (
            float(np.median([r["time_ns"] for r in successes])) if successes else None
        ),
        "median_iterations": float(np.median(iterations)),
        "mean_iterations": float(iterations.mean()),
        "mean_restarts": float(np.mean([r["restarts"] for r in records])),
        "max_restarts": int(max(r["restarts"] for r in records)),
        "max_limit_violation": max(r["limit_violation"] for r in records),
        "per_iteration_ns": float(times.sum() / iterations.sum()) if counted else None,
        "times_us": [round(t / 1e3, 1) for t in times],
    }


def _robot(bench: Benchmark, name: str, n: int, rounds: int, pink: Any, pytracik: Any) -> None:
    robot = pinarm.load(name)
    solvers: dict[str, Callable[..., Outcome]] = {
        "pinarm": pinarm_solver(robot),
        "pinarm, one start": pinarm_solver(robot, max_restarts=0),
        "pinarm, 100 ms budget": pinarm_solver(robot, time_budget=0.1),
    }
    if pink is not None:
        solvers["pink, one start"] = pink_solver(robot, pink)
    if pytracik is not None:
        solvers[TRACIK] = tracik_solver(robot, pytracik)
    cases = problems(robot, n, seed=2026)
    data = robot.model.createData()
    records: dict[str, list[dict[str, Any]]] = {v: [] for v in solvers}
    order = list(solvers)
    shuffle = random.Random(7)
    for solver in solvers.values():  # warm-up: pinarm's first solve builds its QP
        solver(*cases[0], 0)
    for k, (target, start) in enumerate(cases):
        for _ in range(rounds):
            shuffle.shuffle(order)
            for variant in order:
                t0, c0 = time.perf_counter_ns(), time.process_time_ns()
                q, iterations, restarts, said = solvers[variant](target, start, k)
                elapsed = time.perf_counter_ns() - t0
                cpu = time.process_time_ns() - c0
                violation = limit_violation(robot, q)
                tolerance = TRACIK_TOLERANCE if variant == TRACIK else TOLERANCE
                success = reaches(robot, data, q, target, tolerance)
                if said is not None and (violation > 0.0 or said != success):
                    raise harness.VerificationError(
                        f"{name}, target {k}: pinarm says success={said}, forward kinematics "
                        f"says {success}; q beyond the joint limits by {violation:.3g}"
                    )
                records[variant].append(
                    {
                        "time_ns": elapsed,
                        "cpu_ns": cpu,
                        "success": success,
                        "limit_violation": violation,
                        "iterations": iterations,
                        "restarts": restarts,
                    }
                )
    summary = {variant: summarize(rs) for variant, rs in records.items()}
    bench.extra[name] = {
        "targets": n,
        "rounds": rounds,
        "nq": robot.nq,
        "tip": robot.tip,
        "tolerance": {v: TRACIK_TOLERANCE if v == TRACIK else TOLERANCE for v in summary},
        "variants": summary,
    }
    main = summary["pinarm"]
    bench.target(
        f"success rate, {name}",
        main["success_percent"],
        ">=",
        TARGET_SUCCESS,
        note=f"{main['solves']} solves, both errors <= 1e-9, checked by forward kinematics",
        family=f"IK success ≥ {TARGET_SUCCESS:g} %",
        unit="%",
    )
    tracik = summary.get(TRACIK)
    if tracik is not None:
        bench.target(
            f"median time per solve ÷ TRAC-IK's, {name}",
            main["median_ns"] / tracik["median_ns"],
            "<=",
            1.0,
            note=(
                f"pinarm {harness.fmt_ns(main['median_ns'])} at 1e-9, TRAC-IK "
                f"{harness.fmt_ns(tracik['median_ns'])} at 1e-6, side by side"
            ),
            family="IK median per solve ÷ TRAC-IK's ≤ 1",
        )
    else:
        bench.target(
            f"median time per solve, {name}",
            main["median_ns"],
            "<=",
            TARGET_MEDIAN_NS,
            note="pinarm.ik.solve, default 20 ms budget (pytracik not installed)",
            family=f"IK median ≤ {harness.fmt_ns(TARGET_MEDIAN_NS)} per solve",
            unit="ns",
        )
    pink_iteration = (
        summary["pink, one start"]["per_iteration_ns"]
        if "pink, one start" in summary
        else ISSUE_PINK_ITERATION_NS
    )
    bench.target(
        f"time per iteration ÷ pink's, {name}",
        main["per_iteration_ns"] / pink_iteration,
        "<=",
        1.0,
        note="measured side by side" if pink is not None else "against the issue's 150 µs",
        family="IK time per iteration ÷ pink's ≤ 1",
    )


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = ROBOTS, targets: int | None = None) -> None:
    n, rounds = (20, 1) if bench.quick else (200, 3)
    n = n if targets is None else targets
    pink, missing = harness.optional("pink")
    if pink is None:
        bench.notes.append(f"pink not measured ({missing}): install the bench extra")
    pytracik, missing = harness.optional("pytracik")
    if pytracik is None:
        bench.notes.append(f"TRAC-IK not measured ({missing}): install the bench extra")
    else:
        bench.notes.append(
            f"TRAC-IK runs with eps {TRACIK_EPS:g} and its answers are checked at "
            f"{TRACIK_TOLERANCE:g} (m, rad), pinarm's at {TOLERANCE:g}: with TRAC-IK's default "
            "eps 1e-5 only 28–54 % of its answers pass 1e-6, with eps 1e-9 only about 40 % pass "
            "1e-9 in 20 ms (measured here); eps 1e-7 is the largest whose answers pass 1e-6. "
            "TRAC-IK runs its two solvers in two threads, pinarm in one: on a loaded machine "
            "(see the load average below) TRAC-IK's wall time suffers more."
        )
    for name in robots:
        _robot(bench, name, n, rounds, pink, pytracik)
    bench.notes.append(
        "Each solve is timed whole, from its call to its return (including pinarm's input "
        "checks and result); per-target variants run in a shuffled order."
    )


def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    fmt = harness.fmt_ns
    out = ["## Inverse kinematics (`benchmarks/ik.py`)\n"]
    out.append(
        "Reachable targets (forward kinematics of random configurations within the limits, "
        "angles clipped to ±3 rad), each from a random start within the limits; success when "
        "both the position and the orientation errors are at most 1e-9 (m, rad), checked by "
        "forward kinematics of the returned q (TRAC-IK's at 1e-6: see the notes). `pinarm` is "
        "`pinarm.ik.solve` with its default 20 ms budget and random restarts; `one start` "
        "variants stop at their first local answer; `TRAC-IK` is pytracik with the same budget. "
        "The issue's figures (pink, Pinocchio's CLIK and scipy's least_squares from single "
        "starts, measured before this solver existed; pinarm and TRAC-IK before this round) are "
        "beside them. `median CPU` is the process's CPU time per solve (all its threads: "
        "TRAC-IK's two), which the machine's load changes less than the wall time.\n"
    )
    rows = []
    for name in ROBOTS:
        entry = data["extra"].get(name)
        if entry is None:
            continue
        for variant, s in entry["variants"].items():
            rows.append(
                [
                    f"`{name}`",
                    variant,
                    f"{s['success_percent']:.1f} %",
                    fmt(s["median_ns"]),
                    fmt(s.get("median_cpu_ns")),
                    fmt(s["p95_ns"]),
                    fmt(s["median_success_ns"]),
                    (
                        f"{s['median_iterations']:g} / {s['mean_iterations']:.1f}"
                        if s["per_iteration_ns"] is not None
                        else "—"
                    ),
                    f"{s['mean_restarts']:.2f} (max {s['max_restarts']})",
                    fmt(s["per_iteration_ns"]),
                ]
            )
        issue = ISSUE_SUCCESS[name]
        before = ISSUE_MEDIAN_NS[name]
        rows.append(
            [
                f"`{name}`",
                "the issue's, before this round",
                "",
                ", ".join(f"{k} {fmt(v)}" for k, v in before.items()),
                "",
                "",
                "",
                "",
                "",
                "",
            ]
        )
        rows.append(
            [
                f"`{name}`",
                "the issue's single starts",
                ", ".join(f"{k} {v} %" for k, v in issue.items()),
                "",
                "",
                "",
                f"pink {fmt(ISSUE_PINK_SUCCESS_NS)}",
                "",
                "",
                f"pink {fmt(ISSUE_PINK_ITERATION_NS)}",
            ]
        )
    count = next((e["targets"] for e in data["extra"].values() if isinstance(e, dict)), 0)
    rounds = next((e["rounds"] for e in data["extra"].values() if isinstance(e, dict)), 1)
    out.append(
        f"{count} targets per arm, {rounds} round(s) each.\n\n"
        + harness.markdown_table(
            [
                "robot",
                "solver",
                "success",
                "median",
                "median CPU",
                "p95",
                "median success",
                "iterations (median / mean)",
                "restarts (mean)",
                "per iteration",
            ],
            rows,
            "llrrrrrrrr",
        )
    )
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    out.append(harness.targets_section(data, _statements(data)))
    return "\n".join(out)


def _statements(data: dict[str, Any]) -> list[str]:
    fmt = harness.fmt_ns
    lines = []
    machine = data.get("machine", {})
    start, end = machine.get("load_average_at_start"), machine.get("load_average")
    if start and end:
        lines.append(
            f"- The time budget is wall time: the machine's load average (1 min) went from "
            f"{start[0]:.1f} to {end[0]:.1f} during the run, on "
            f"{machine.get('cores_available', machine.get('cores', '?'))} available cores; "
            "the `100 ms budget` rows show what the default budget cut off."
        )
    for name in ROBOTS:
        entry = data["extra"].get(name)
        if entry is None:
            continue
        v = entry["variants"]
        main, one, longer = v["pinarm"], v["pinarm, one start"], v["pinarm, 100 ms budget"]
        text = (
            f"- `{name}`: from one start the local solver reaches {one['success_percent']:.0f} % "
            f"(the issue's local solvers {min(ISSUE_SUCCESS[name].values())}–"
            f"{max(ISSUE_SUCCESS[name].values())} %); with restarts "
            f"{main['success_percent']:.1f} % in a median {fmt(main['median_ns'])} "
            f"(p95 {fmt(main['p95_ns'])}, {main['mean_restarts']:.2f} restarts on average), "
            f"{fmt(main['per_iteration_ns'])} per iteration; with a 100 ms budget "
            f"{longer['success_percent']:.1f} %"
        )
        tracik = v.get(TRACIK)
        if tracik is not None:
            text += (
                f"; TRAC-IK, on the same targets and starts, {tracik['success_percent']:.1f} % "
                f"(at 1e-6) in a median {fmt(tracik['median_ns'])}: pinarm's median is "
                f"{main['median_ns'] / tracik['median_ns']:.2f}× TRAC-IK's in wall time and "
                f"{main['median_cpu_ns'] / tracik['median_cpu_ns']:.2f}× in CPU time (the issue "
                "measured "
                f"{fmt(ISSUE_MEDIAN_NS[name]['pinarm'])} against "
                f"{fmt(ISSUE_MEDIAN_NS[name]['TRAC-IK'])} before this round)"
            )
        pink = v.get("pink, one start")
        if pink is not None:
            ratio = main["per_iteration_ns"] / pink["per_iteration_ns"]
            text += (
                f"; pink, measured on the same targets and starts, reaches "
                f"{pink['success_percent']:.0f} % from one start at "
                f"{fmt(pink['per_iteration_ns'])} per iteration (pinarm's iteration takes "
                f"{ratio:.2f}× pink's)"
            )
        lines.append(text + ".")
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
