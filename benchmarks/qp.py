"""The redundancy QP (proxsuite, warm-started) against the closed form of exam eq. (4).

Two scenarios, each a sequence of consecutive control ticks (1 kHz) recorded from a simulation
under the bounded :class:`~pinarm.control.redundancy.RedundancyController`:

* ``planar_2r_unit``: the exam's 2R arm, 1-D task p_x, r_d(t) = 1.2 + 0.3 sin 3t from a state on
  the trajectory, |q̈| <= 3 rad/s², |τ| <= 1.5 N m (the bounds are active at about half the
  ticks, the task stays feasible);
* ``panda``: 3-D tip task, a 10 cm circle at 2 rad/s through the ready pose, started on it,
  |q̈| <= 0.65 rad/s² (active at about 45 % of the ticks; the task stays feasible), |τ| <=
  the URDF's effort limits.

Every timed call solves the *next* tick of the sequence (the QP is warm-started from the
previous tick, as in a control loop; solving one state over and over would let proxsuite stop at
iteration 0). Cases, all on the same ticks, in the same run:

* ``no bounds``: ``TaskAccelerationQP.closed_form`` (eq. (4)) vs ``TaskAccelerationQP.solve``
  (kinematics, QP update and solve, result), verified against each other on every tick;
* ``bounds``: ``solve`` warm-started vs ``solve`` cold (fresh initial guess every tick), verified
  against each other on every tick (plus the dynamics M, n for the torque bounds);
* ``solver only``: the bounded QP's data precomputed per tick: ``DenseQP.solve`` vs proxsuite's
  own ``update`` + ``solve`` (the wrapper's cost).

Targets: warm-started bounded ``solve`` ≤ 20 µs per tick on the 2R arm, ≤ 40 µs on Panda.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Variant
from pinarm.control.redundancy import (
    RedundancyController,
    TaskAccelerationQP,
    TipTask,
    pd_task_command,
)
from pinarm.control.references import Sinusoid
from pinarm.qp import DenseQP
from pinarm.sim import simulate

NAME = "qp"
TARGETS_NS = {"planar_2r_unit": 20_000.0, "panda": 40_000.0}
DT = 1e-3
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02, 0.02])


def scenario(name: str, ticks: int) -> dict[str, Any]:
    """The robot, its task and bounds, and ``ticks`` recorded (q, v, r̈_c, q̈0)."""
    robot = pinarm.load(name)
    if name == "planar_2r_unit":
        task = TipTask(robot, (0,))
        bounds = {"acceleration_bounds": 3.0, "torque_bounds": 1.5}
        reference = Sinusoid([0.3], 3.0, offset=1.2)
        # on the trajectory at t = 0: p_x(q0) = 1.2 with q2 = −1.5, ṙ(0) = ṙ_d(0) = 0.9
        q2 = -1.5
        a, b = 1.0 + math.cos(q2), math.sin(q2)
        q0 = np.array([math.acos(1.2 / math.hypot(a, b)) - math.atan2(b, a), q2])
        J = task.kinematics(q0, np.zeros(2)).J
        v0 = np.linalg.pinv(J) @ np.array([0.9])
        gains = {"Kv": 2.0, "KP": 25.0, "KD": 10.0}
    else:
        task = TipTask(robot, (0, 1, 2))
        bounds = {
            "acceleration_bounds": 0.65,
            "torque_bounds": np.array(robot.model.effortLimit),
        }
        p0 = robot.tip_position(READY)
        reference = Sinusoid(
            [0.1, 0.1, 0.05], 2.0, phase=[0.0, math.pi / 2, 0.0], offset=p0 - [0.0, 0.1, 0.0]
        )
        q0 = READY
        J = task.kinematics(q0, np.zeros(robot.nv)).J
        v0 = np.linalg.pinv(J) @ reference(0.0)[1]  # on the trajectory at t = 0
        gains = {"Kv": 2.0, "KP": 100.0, "KD": 20.0}
    controller = RedundancyController(robot, reference, task=task, **gains, **bounds)
    trajectory = simulate(robot, controller, q0, v0, ticks * DT, DT, "semi_implicit_euler")
    KP, KD, Kv = controller.KP, controller.KD, controller.Kv
    records = []
    for t, q, v in zip(trajectory.t, trajectory.q, trajectory.v, strict=True):
        r_d, rdot_d, rddot_d = reference(t)
        kin = task.kinematics(q, v)
        command = pd_task_command(kin, v, r_d, rdot_d, rddot_d, KP, KD)
        records.append((np.array(q), np.array(v), command, -(Kv @ v)))
    return {"robot": robot, "task": task, "bounds": bounds, "ticks": records[:ticks]}


def cycling(fn: Callable[..., Any], items: Sequence[tuple]) -> Callable[[], Any]:
    """A no-argument function whose k-th call returns fn(*items[k mod len(items)])."""
    n = len(items)
    cursor = [0]

    def call() -> Any:
        i = cursor[0]
        cursor[0] = i + 1 if i + 1 < n else 0
        return fn(*items[i])

    return call


def ticking(name: str, fn: Callable[..., Any], items: Sequence[tuple], note: str = "") -> Variant:
    """A variant whose k-th call computes fn(*items[k mod len(items)]) (no arguments to bind)."""
    return Variant(name, cycling(fn, items), lambda _: (), note=note)


def qdd_of(method: Callable[..., Any]) -> Callable[..., np.ndarray]:
    """``method(*tick).qdd``: the acceleration of a TaskAccelerationQP result."""

    def qdd(*tick: Any) -> np.ndarray:
        return method(*tick).qdd

    return qdd


def solver_data(problem: TaskAccelerationQP, ticks: Sequence[tuple]) -> list[dict[str, Any]]:
    """The bounded QP's terms at each tick, as TaskAccelerationQP builds them."""
    out = []
    nv = problem.robot.nv
    for q, v, command, qdd0 in ticks:
        kin = problem.task.kinematics(q, v)
        M, n = problem._dynamics(q, v)
        C = np.vstack([np.eye(nv), M])
        lower = np.concatenate([problem.acceleration_bounds[0], problem.torque_bounds[0] - n])
        upper = np.concatenate([problem.acceleration_bounds[1], problem.torque_bounds[1] - n])
        out.append(
            {"g_vec": -qdd0, "A": kin.J, "b": command - kin.Jdot_v, "C": C, "l": lower, "u": upper}
        )
    return out


def _cases(bench: Benchmark, name: str, n_ticks: int) -> None:
    """Verify and time the three cases of one robot."""
    s = scenario(name, n_ticks)
    robot, task, bounds, ticks = s["robot"], s["task"], s["bounds"], s["ticks"]

    # --- full-sequence verification, outside the timing
    free = TaskAccelerationQP(robot, task)
    warm = TaskAccelerationQP(robot, task, **bounds)
    cold = TaskAccelerationQP(robot, task, warm_start=False, **bounds)
    gap_free = gap_bounds = 0.0
    iterations_warm, iterations_cold, active, slack = [], [], 0, 0
    feasible = []
    for k, (q, v, command, qdd0) in enumerate(ticks):
        a = free.closed_form(q, v, command, qdd0).qdd
        b = free.solve(q, v, command, qdd0).qdd
        gap_free = max(gap_free, float(np.max(np.abs(a - b))))
        w = warm.solve(q, v, command, qdd0)
        c = cold.solve(q, v, command, qdd0)
        gap_bounds = max(gap_bounds, float(np.max(np.abs(w.qdd - c.qdd))))
        iterations_warm.append(w.qp.iterations)
        iterations_cold.append(c.qp.iterations)
        active += int(np.any(np.abs(c.qp.z) > 1e-9))
        slack += int(not c.task_met)
        if c.task_met:
            feasible.append(k)
    if gap_free > 1e-8 or gap_bounds > 1e-7:
        raise harness.VerificationError(
            f"{name}: QP vs eq. (4) {gap_free:.3g}, warm vs cold {gap_bounds:.3g}"
        )
    bench.extra[name] = {
        "ticks": len(ticks),
        "max |QP − eq. (4)| without bounds [rad/s²]": gap_free,
        "max |warm − cold| with bounds [rad/s²]": gap_bounds,
        "ticks with an active bound": active,
        "ticks with the task slack": slack,
        "median iterations, warm": float(np.median(iterations_warm)),
        "median iterations, cold": float(np.median(iterations_cold)),
        "nv": robot.nv,
        "task dimension": task.dim,
    }

    # --- timing: every call solves the next tick
    free_cf = TaskAccelerationQP(robot, task)
    free_qp = TaskAccelerationQP(robot, task)
    bounded_cold = TaskAccelerationQP(robot, task, warm_start=False, **bounds)
    bounded_warm = TaskAccelerationQP(robot, task, **bounds)
    data = solver_data(bounded_warm, [ticks[k] for k in feasible])
    wrapped = DenseQP(robot.nv, task.dim, 2 * robot.nv)
    wrapped.solve(H=np.eye(robot.nv), **data[0])
    raw = DenseQP(robot.nv, task.dim, 2 * robot.nv)
    raw.solve(H=np.eye(robot.nv), **data[0])
    proxsuite_qp = raw._qp
    x_view = proxsuite_qp.results.x

    def raw_solve(d: dict[str, Any]) -> np.ndarray:
        proxsuite_qp.update(g=d["g_vec"], A=d["A"], b=d["b"], C=d["C"], l=d["l"], u=d["u"])
        proxsuite_qp.solve()
        return x_view.copy()

    items = [(d,) for d in data]
    cases = (
        (
            "no bounds",
            [
                ticking(
                    "eq. (4)",
                    qdd_of(free_cf.closed_form),
                    ticks,
                    "TaskAccelerationQP.closed_form: kinematics + weighted pseudo-inverse",
                ),
                ticking(
                    "QP, warm-started",
                    qdd_of(free_qp.solve),
                    ticks,
                    "TaskAccelerationQP.solve: kinematics + DenseQP update + solve",
                ),
            ],
            1e-8,
            {"task": task.dim},
        ),
        (
            "bounds",
            [
                ticking(
                    "QP, cold",
                    qdd_of(bounded_cold.solve),
                    ticks,
                    "fresh initial guess at every tick",
                ),
                ticking(
                    "QP, warm-started",
                    qdd_of(bounded_warm.solve),
                    ticks,
                    "kinematics, M and n, DenseQP update + solve (+ slack QP if needed)",
                ),
            ],
            1e-7,
            {"task": task.dim, "bounds": list(bounds)},
        ),
        (
            "solver only",
            [
                ticking("proxsuite update + solve", raw_solve, items),
                ticking("DenseQP.solve", lambda d: wrapped.solve(**d).x, items),
            ],
            1e-7,
            {"note": "bounded QP data precomputed per tick (the ticks where the task is feasible)"},
        ),
    )
    for group, variants, rtol, meta in cases:
        bench.case(group, name, variants, [()], rtol=rtol, nv=robot.nv, **meta)
    measured = bench.median("bounds", name, "QP, warm-started")
    bench.target(
        f"warm-started bounded QP per tick, {name}",
        measured,
        "<=",
        TARGETS_NS[name],
        note="kinematics, dynamics, update and solve; median over interleaved rounds",
        family=f"warm-started bounded QP ≤ {harness.fmt_ns(TARGETS_NS[name])} per tick, {name}",
        unit="ns",
    )


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = ("planar_2r_unit", "panda")) -> None:
    n_ticks = 1000 if bench.quick else 2000
    for name in robots:
        _cases(bench, name, n_ticks)
    bench.notes.append(
        "Every timed call solves the next recorded control tick (1 kHz), cycling through the "
        "sequence; the per-call time includes the closure that picks the tick (about 0.1 µs)."
    )


def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    fmt = harness.fmt_ns
    out = ["## Redundancy QP (`benchmarks/qp.py`)\n"]
    out.append(
        "Median time per control tick (each call solves the next tick of a recorded "
        "trajectory), interleaved rounds, same run. `eq. (4)` is the closed form; the QP is "
        "proxsuite through `pinarm.qp.DenseQP`.\n"
    )
    rows = []
    for subject in dict.fromkeys(c["subject"] for c in data["cases"]):
        free = harness.find_case(data, "no bounds", subject)
        bounded = harness.find_case(data, "bounds", subject)
        solver = harness.find_case(data, "solver only", subject)
        extra = data["extra"].get(subject, {})
        rows.append(
            [
                f"`{subject}`",
                f"{extra.get('nv', '')} / {extra.get('task dimension', '')}",
                fmt(harness.find_variant(free, "eq. (4)")["median_ns"]),
                fmt(harness.find_variant(free, "QP, warm-started")["median_ns"]),
                fmt(harness.find_variant(bounded, "QP, warm-started")["median_ns"]),
                fmt(harness.find_variant(bounded, "QP, cold")["median_ns"]),
                fmt(harness.find_variant(solver, "DenseQP.solve")["median_ns"]),
                fmt(harness.find_variant(solver, "proxsuite update + solve")["median_ns"]),
                f"{extra.get('ticks with an active bound', '')}/{extra.get('ticks', '')}",
            ]
        )
    out.append(
        harness.markdown_table(
            [
                "robot",
                "nv / task",
                "eq. (4)",
                "QP (no bounds)",
                "QP (bounds), warm",
                "QP (bounds), cold",
                "DenseQP.solve",
                "proxsuite raw",
                "ticks with active bounds",
            ],
            rows,
            "llrrrrrrr",
        )
    )
    out.append(harness.targets_section(data, _statements(data)))
    return "\n".join(out)


def _statements(data: dict[str, Any]) -> list[str]:
    fmt = harness.fmt_ns
    lines = []
    median = harness.median_of
    for subject in dict.fromkeys(c["subject"] for c in data["cases"]):
        warm = median(data, "bounds", subject, "QP, warm-started")
        cold = median(data, "bounds", subject, "QP, cold")
        dense = median(data, "solver only", subject, "DenseQP.solve")
        raw = median(data, "solver only", subject, "proxsuite update + solve")
        closed = median(data, "no bounds", subject, "eq. (4)")
        extra = data["extra"].get(subject, {})
        lines.append(
            f"- `{subject}`: a warm-started bounded tick takes {fmt(warm)}, of which the solver "
            f"call `DenseQP.solve` is {fmt(dense)} (proxsuite's own update + solve "
            f"{fmt(raw)}, so pinarm's QP wrapper adds {fmt(dense - raw)}); the rest, "
            f"{fmt(warm - dense)}, is the task kinematics, M and n for the torque bounds and "
            f"the QP's terms. "
            + (
                f"Warm starting saves {fmt(cold - warm)} per tick against a cold start "
                f"({cold / warm:.1f}×"
                if cold > warm
                else f"Warm starting does not pay here: a cold start takes {fmt(cold)} "
                f"({cold / warm:.2f}×"
            )
            + f"; median iterations {extra.get('median iterations, warm', float('nan')):g} "
            f"warm, {extra.get('median iterations, cold', float('nan')):g} cold). The closed "
            f"form of eq. (4) without bounds takes {fmt(closed)}."
        )
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
