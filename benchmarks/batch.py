"""Batches of states: the vectorized closed form against a Python loop over pin.rnea.

For N = 10⁵ random states (q within the joint limits, v and a uniform in [−2, 2]) of each bundled
robot, τ for every state from

* a Python loop over ``pin.rnea`` (the reference): ``out[i] = pin.rnea(model, data, Q[i], V[i],
  A[i])``, the fastest plain loop found (row views, one assignment per state);
* a Python loop over ``robot.rnea`` (the validated wrapper);
* ``pinarm.closed_form.MODULES[name].rnea(Q, V, A, p, gravity)``: the numpy closed form,
  vectorized over the state axis (the target: ≥ 20× faster per state than the pin.rnea loop);
* the scalar formulas of ``benchmarks/closed_form_scalar.py`` on numpy columns (same source as the
  scalar kernels, ``lib=numpy``): what a vectorized closed form costs with the fewest numpy calls;
* a numba loop of the scalar kernel over the rows (compiled, no Python per state).

Then the C++ batches of :mod:`pinarm.parallel` (issue 13, goal 2): for 10⁴ states of the Panda
and the UR5, ``robot.rnea(Q, V, A)`` (``pinocchio.rneaInParallel`` over a ``ModelPool``, on the
default threads and on one), ``robot.aba`` and ``robot.M`` on (N, ·) arrays against Python loops
of ``pin.rnea``, ``pin.aba`` and ``pin.crba``, verified to 1e-12 on every state. Target: the
Panda's rnea batch ≥ 3× faster per state than the loop. The loop adds the Panda's URDF damping
for the whole batch as ``robot.rnea`` does (``ForceElements.force_rows``, one elementwise
product): with a numpy matrix product there instead, OpenBLAS's threads kept spinning on the
second core after it and the 2-thread batches timed next lost their scaling (measured: the C++
call 1.55 µs per state on one thread, 1.49 µs on two; 1.14 and 0.77 µs once the product was gone).

two_mass_elastic: pin.rnea has no force elements; its loop adds them for the whole batch after
the loop with one vectorized numpy expression (K x + D v), as every other variant includes them.
All variants are verified against the loop on every one of the N states before timing.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import closed_form_scalar as scalar
from benchmarks import harness
from benchmarks.harness import Benchmark, Settings, Variant
from pinarm.closed_form import MODULES

NAME = "batch"
BUNDLED = harness.closed_form_robots()
N = 100_000
TARGET = 20.0
TARGET_ROBOTS = ("planar_2r_point_mass", "planar_2r")
PARALLEL_ROBOTS = ("panda", "ur5")
N_PARALLEL = 10_000
PARALLEL_TARGET = 3.0


def batch_states(robot: pinarm.Robot, n: int, seed: int = 0) -> tuple[np.ndarray, ...]:
    """(Q, V, A) of shape (n, nv): q uniform within the joint limits ([−π, π] where unlimited)."""
    rng = np.random.default_rng(seed)
    model = robot.model
    assert robot.nq == robot.nv, "bundled robots have nq == nv"
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    Q = rng.uniform(lower, upper, (n, robot.nv))
    V = rng.uniform(-2.0, 2.0, (n, robot.nv))
    A = rng.uniform(-2.0, 2.0, (n, robot.nv))
    return Q, V, A


def pin_loop(robot: pinarm.Robot):
    model, data = robot.model, robot.data
    rnea = pin.rnea
    fe = None if robot.force_elements.empty else robot.force_elements

    def loop(Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        out = np.empty_like(Q)
        for i in range(Q.shape[0]):
            out[i] = rnea(model, data, Q[i], V[i], A[i])
        if fe is not None:  # K x + D v (+ F_c sign v) for all states at once, as robot.rnea does
            out += fe.force_rows(Q, V)
        return out

    return loop


def chunked(fn, chunk: int = 4096):
    """fn applied to consecutive blocks of ``chunk`` rows (temporaries stay in the cache)."""

    def blocks(Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        out = np.empty_like(Q)
        for i in range(0, Q.shape[0], chunk):
            j = i + chunk
            out[i:j] = fn(Q[i:j], V[i:j], A[i:j])
        return out

    return blocks


def aba_loop(robot: pinarm.Robot):
    """A Python loop of pin.aba on tau − f_e (the force elements for the batch at once)."""
    model, data, aba, fe = robot.model, robot.data, pin.aba, robot._fe

    def loop(Q: np.ndarray, V: np.ndarray, TAU: np.ndarray) -> np.ndarray:
        F = TAU if fe is None else TAU - fe.force_rows(Q, V)
        out = np.empty_like(V)
        for i in range(Q.shape[0]):
            out[i] = aba(model, data, Q[i], V[i], F[i])
        return out

    return loop


def crba_loop(robot: pinarm.Robot):
    model, data, crba = robot.model, robot.data, pin.crba

    def loop(Q: np.ndarray) -> np.ndarray:
        out = np.empty((Q.shape[0], robot.nv, robot.nv))
        for i in range(Q.shape[0]):
            out[i] = crba(model, data, Q[i])
        return out

    return loop


def parallel_cases(bench: Benchmark, settings: Settings) -> None:
    """robot.rnea/aba/M on (N, ·) arrays against Python loops of the Pinocchio calls."""
    n = 200 if bench.tiny else N_PARALLEL // 5 if bench.quick else N_PARALLEL
    for name in PARALLEL_ROBOTS:
        robot = pinarm.load(name)
        Q, V, A = batch_states(robot, n, seed=8)
        TAU = robot.rnea(Q, V, A)
        pool = robot.parallel()
        threads = pool.threads
        meta = {"nv": robot.nv, "n_states": n, "threads": threads}
        groups = {
            "parallel rnea": (
                [(Q, V, A)],
                [
                    Variant("loop over pin.rnea", pin_loop(robot)),
                    Variant(f"robot.rnea(Q, V, A), {threads} threads", robot.rnea),
                    Variant(
                        "robot.rnea(Q, V, A), 1 thread",
                        functools.partial(robot.rnea, threads=1),
                    ),
                    Variant(
                        "pin.rneaInParallel (+ f_e)",
                        functools.partial(_raw_parallel, robot, pool),
                        note="Pinocchio's call alone, force elements added as the loop does",
                    ),
                    *_cpp_variants(robot, (1, threads)),
                ],
            ),
            "parallel aba": (
                [(Q, V, TAU)],
                [
                    Variant("loop over pin.aba", aba_loop(robot)),
                    Variant(f"robot.aba(Q, V, TAU), {threads} threads", robot.aba),
                ],
            ),
            "parallel M": (
                [(Q,)],
                [
                    Variant("loop over pin.crba", crba_loop(robot)),
                    Variant("robot.M(Q)", robot.M, note="a Python loop of crba into one array"),
                ],
            ),
        }
        for group, (states, variants) in groups.items():
            case = bench.case(group, name, variants, states, rtol=1e-12, settings=settings, **meta)
            for v in case["variants"]:
                v["per_state_ns"] = v["median_ns"] / n
                v["speedup"] = 1.0 / v["ratio"]
        if name == "panda":
            ours = f"robot.rnea(Q, V, A), {threads} threads"
            speedup = bench.ratio("parallel rnea", name, "loop over pin.rnea", ours)
            bench.target(
                f"pin.rnea loop ÷ robot.rnea batch (per state), {name}, {n:,} states",
                speedup,
                ">=",
                PARALLEL_TARGET,
                family="`robot.rnea` on a 10⁴-state Panda batch ≥ 3× faster per state than a "
                "pin.rnea loop",
            )


def cpp_name(threads: int) -> str:
    return f"C++ alone: pin.rneaInParallel, {threads} thread{'s' if threads > 1 else ''}"


def _cpp_variants(robot: pinarm.Robot, threads: Sequence[int]) -> list[Variant]:
    """rneaInParallel with nothing around it (no f_e: added outside the timing to verify it)."""
    fe = robot._fe

    def with_fe(out: np.ndarray, args: tuple) -> np.ndarray:
        return out if fe is None else out + fe.force_rows(args[0], args[1])

    variants = []
    for n in dict.fromkeys(threads):
        pool = robot.parallel(n).pool

        def cpp(Q: np.ndarray, V: np.ndarray, A: np.ndarray, n: int = n, pool: Any = pool):
            out = np.empty_like(V)
            pin.rneaInParallel(n, pool, Q.T, V.T, A.T, out.T)
            return out

        note = "the C++ RNEA per state on one thread" if n == 1 else "its speed-up on threads"
        variants.append(Variant(cpp_name(n), cpp, read=with_fe, note=note))
    return variants


def _raw_parallel(robot: pinarm.Robot, pool: Any, Q, V, A) -> np.ndarray:
    out = np.empty_like(V)
    pin.rneaInParallel(pool.threads, pool.pool, Q.T, V.T, A.T, out.T)
    if robot._fe is not None:
        out += robot._fe.force_rows(Q, V)
    return out


def row_loop(fn: Any):
    """A Python loop of ``fn(q, v, a)`` over the rows of (Q, V, A), into one (N, nv) array."""

    def loop(Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        out = np.empty_like(V)
        for i in range(Q.shape[0]):
            out[i] = fn(Q[i], V[i], A[i])
        return out

    return loop


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = BUNDLED, n: int = N) -> None:
    quick = bench.quick
    settings = Settings(repeats=1 if bench.tiny else 3 if quick else 11, batch_ns=1, warmup_ns=1)
    if bench.tiny:
        n = 1_000
    numba, why = harness.optional("numba")
    if why:
        bench.notes.append(f"numba variant skipped: {why}")
    if quick:
        robots = [r for r in robots if r in TARGET_ROBOTS]
    for name in robots:
        robot = pinarm.load(name)
        states = [batch_states(robot, n, seed=3)]
        module = MODULES[name]
        p, gravity = robot.parameters, robot.gravity
        variants = [
            Variant("loop over pin.rnea", pin_loop(robot)),
            Variant("loop over robot.rnea", row_loop(robot.rnea)),
            Variant(
                "closed form (numpy, vectorized)",
                module.rnea,
                lambda s, p=p, gravity=gravity: (*s, p, gravity),
                note="pinarm.closed_form, one call for the batch",
            ),
            Variant(
                "scalar formulas on numpy columns",
                scalar.vectorized_rnea(scalar.for_robot(robot, np)),
                note="benchmarks/closed_form_scalar.py with lib=numpy",
            ),
            Variant(
                "same, in blocks of 4096 states",
                chunked(scalar.vectorized_rnea(scalar.for_robot(robot, np))),
                note="the temporaries of a block fit in the CPU cache",
            ),
        ]
        if numba is not None:
            fn = scalar.numba_batch(scalar.for_robot(robot), numba)
            fn(*[x[:2] for x in states[0]])  # compile outside timing
            variants.append(Variant("numba loop of the scalar kernel", fn))
        case = bench.case(
            "batch rnea", name, variants, states, settings=settings, nv=robot.nv, n_states=n
        )
        for v in case["variants"]:
            v["per_state_ns"] = v["median_ns"] / n
            v["speedup"] = 1.0 / v["ratio"]
        if name in TARGET_ROBOTS or not quick:
            speedup = harness.find_variant(case, "closed form (numpy, vectorized)")["speedup"]
            bench.target(
                f"pin.rnea loop ÷ vectorized closed form (per state), {name}",
                speedup,
                ">=",
                TARGET,
                family="vectorized closed form ≥ 20× faster per state than a pin.rnea loop",
            )
    x = np.random.default_rng(4).uniform(-np.pi, np.pi, n)
    cost = bench.measure(
        "numpy elementwise",
        f"{n} values",
        [
            Variant("np.cos(x)", np.cos, lambda s: (x,)),
            Variant("np.multiply(x, x)", np.multiply, lambda s: (x, x)),
        ],
        settings=settings,
    )
    for v in cost["variants"]:
        v["per_value_ns"] = v["median_ns"] / n
    bench.extra["n_states"] = n
    parallel_cases(bench, settings)


# ------------------------------------------------------------------------------ report
def report(data: dict[str, Any]) -> str:
    fmt = harness.fmt_ns
    n = data["extra"]["n_states"]
    out = [f"## Batches of {n:,} states (`benchmarks/batch.py`)\n"]
    out.append(
        "Time per state (median batch time ÷ N) and speed-up over the Python loop over "
        "`pin.rnea` (loop time ÷ variant time). Every variant was verified against the loop "
        f"on all {n:,} states (1e-10 relative) before timing; "
        f"{data['cases'][0]['variants'][0]['repeats']} interleaved repetitions of each batch.\n"
    )
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    batches = [c for c in data["cases"] if c["group"] == "batch rnea"]
    names = list(dict.fromkeys(v["name"] for c in batches for v in c["variants"]))
    rows = []
    for c in batches:
        by = {v["name"]: v for v in c["variants"]}
        row = [f"`{c['subject']}`"]
        for name in names:
            v = by.get(name)
            if v is None:
                row.append("—")
            elif name == c["reference"]:
                row.append(fmt(v["per_state_ns"]))
            else:
                row.append(f"{fmt(v['per_state_ns'])} ({v['speedup']:.1f}×)")
        rows.append(row)
    out.append(harness.markdown_table(["robot", *names], rows, "l" + "r" * len(names)))
    out.append(_parallel_report(data))
    out.append(harness.targets_section(data, _statements(data)))
    return "\n".join(out)


def _parallel_report(data: dict[str, Any]) -> str:
    fmt = harness.fmt_ns
    cases = [c for c in data["cases"] if c["group"].startswith("parallel ")]
    if not cases:
        return ""
    out = [
        f"\n### C++ batches: `robot.rnea`, `robot.aba`, `robot.M` on {cases[0]['n_states']:,} "
        f"states ({cases[0]['threads']} threads by default)\n",
        "Time per state and speed-up over the Python loop of the Pinocchio call (verified to "
        "1e-12 on every state first):\n",
    ]
    rows = []
    for c in cases:
        cells = [
            f"`{v['name']}` {fmt(v['per_state_ns'])}"
            + ("" if v is c["variants"][0] else f" ({v['speedup']:.1f}×)")
            for v in c["variants"]
        ]
        rows.append([c["group"].removeprefix("parallel "), f"`{c['subject']}`", "; ".join(cells)])
    out.append(harness.markdown_table(["op", "robot", "per state"], rows, "lll"))
    out += _parallel_bound(cases)
    return "\n".join(out)


def _parallel_bound(cases: list[dict[str, Any]]) -> list[str]:
    """What the 3× target asks of the C++ part: the loop ÷ (C++ per state on 1 thread ÷
    threads), the speed-up of perfect thread scaling with nothing around the C++ calls."""
    fmt = harness.fmt_ns
    lines = []
    for c in (c for c in cases if c["group"] == "parallel rnea"):
        by = {v["name"]: v for v in c["variants"]}
        one = by.get(cpp_name(1))
        if one is None:
            continue
        threads = c["threads"]
        loop = c["variants"][0]["per_state_ns"]
        ours = next(v for v in c["variants"] if v["name"].startswith("robot.rnea(Q, V, A), "))
        all_threads = by.get(cpp_name(threads), one)
        bound = loop / (one["per_state_ns"] / threads)
        added = ours["per_state_ns"] - all_threads["per_state_ns"]
        needed = PARALLEL_TARGET * one["per_state_ns"] / loop
        scaling = one["per_state_ns"] / all_threads["per_state_ns"]
        verdict = (
            f"{PARALLEL_TARGET:g}× is out of reach here"
            if bound < PARALLEL_TARGET
            else f"{PARALLEL_TARGET:g}× needs the C++ part to scale {needed:.2f}× on {threads} "
            f"threads (measured in this run: {scaling:.2f}×)"
        )
        lines.append(
            f"- `{c['subject']}`: the loop costs {fmt(loop)} per state, the C++ RNEA "
            f"{fmt(one['per_state_ns'])} on one thread; with perfect scaling on {threads} "
            f"threads the batch could be at most {bound:.2f}× faster than the loop, so "
            f"{verdict}. The C++ call alone on {threads} threads: "
            f"{fmt(all_threads['per_state_ns'])} ({all_threads['speedup']:.2f}×); `robot.rnea` "
            f"{fmt(ours['per_state_ns'])} ({ours['speedup']:.2f}×): pinarm's own checks and force "
            f"elements add {fmt(added)} per state to the C++ call."
        )
    if not lines:
        return []
    heading = f"The bound on the batch speed-up (target: ≥ {PARALLEL_TARGET:g}× on the Panda):"
    return ["", heading, "", *lines, ""]


def _statements(data: dict[str, Any]) -> list[str]:
    batches = [c for c in data["cases"] if c["group"] == "batch rnea"]
    if not batches:
        return []
    speed = {
        c["subject"]: harness.find_variant(c, "closed form (numpy, vectorized)")["speedup"]
        for c in batches
    }
    columns = {
        c["subject"]: max(
            harness.find_variant(c, "scalar formulas on numpy columns")["speedup"],
            harness.find_variant(c, "same, in blocks of 4096 states")["speedup"],
        )
        for c in batches
    }
    loop = [c["variants"][0]["per_state_ns"] for c in batches]
    loop_2r = [c["variants"][0]["per_state_ns"] for c in batches if c["subject"] in TARGET_ROBOTS]
    met = [
        t["what"].rsplit(", ", 1)[1]
        for t in data["targets"]
        if t["met"] and "closed form" in t["what"]
    ]
    lines = [
        f"- The Python loop costs {harness.fmt_ns(min(loop))} to {harness.fmt_ns(max(loop))} "
        "per state: several times one `pin.rnea` call alone, because every iteration also "
        "makes three row views and one row assignment, each a numpy call of a few hundred ns.",
        f"- The vectorized `pinarm.closed_form` is {min(speed.values()):.1f}× to "
        f"{max(speed.values()):.1f}× faster per state than the loop"
        + (f" (≥ {TARGET:g}× on {', '.join(met)})" if met else "")
        + ".",
        f"- The same formulas written with the fewest numpy calls (scalar formulas on columns) "
        f"are {min(columns.values()):.0f}× to {max(columns.values()):.0f}× faster than the loop: "
        "the vectorized closed form's cost is in how it assembles M and C (stacking entries into "
        "(N, n, n) arrays, then einsum products) rather than in the arithmetic.",
    ]
    cost = [c for c in data["cases"] if c["group"] == "numpy elementwise"]
    if cost:
        cos = harness.find_variant(cost[0], "np.cos(x)")["per_value_ns"]
        mul = harness.find_variant(cost[0], "np.multiply(x, x)")["per_value_ns"]
        lines.append(
            f"- On this CPU numpy's `cos` costs {cos:.1f} ns per value (a multiplication "
            f"{mul:.2f} ns): the 2R arms need four sines and cosines per state, about "
            f"{4 * cos:.0f} ns, which alone bounds any numpy closed form to "
            f"{min(loop_2r or loop) / (4 * cos):.0f}× their loop at best. The compiled loop "
            "(numba) pays the same libm trigonometry and is the only variant at or near 20×."
        )
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
