"""Region of attraction on many states: serial, a process pool and a Dask LocalCluster.

The Pendubot's LQR at the upright equilibrium (the ``pendubot`` tour entry's design) is simulated
from 10 000 random initial states (96 in quick mode, 24 in the tiny run) uniform in
|Δq_i| ≤ 0.3 rad, |Δq̇_i| ≤ 0.3 rad/s, for 3 s (0.3 s in quick mode), with
:func:`pinarm.analysis.region_of_attraction`, on three executors started beforehand (their
start-up is timed apart):

* ``serial``: the tasks one after the other in this process;
* ``process pool``: ``concurrent.futures.ProcessPoolExecutor(2)``;
* ``LocalCluster``: ``distributed.LocalCluster(n_workers=2, threads_per_worker=1,
  processes=True)`` on 127.0.0.1, through a ``distributed.Client``.

All three compute the same chunks (the default chunking: at least 8 tasks of at most 256
states, each stepped together by ``simulate_batch`` on one thread), so their final errors must
be equal to the bit: the benchmark checks it before reporting any time. Wall times are medians
over interleaved rounds (the executors' order shuffled per round). Parallel efficiency is
T_serial / (2 · T_parallel). The scheduling overhead is measured directly: the same number of
tasks, each with the same job (robot, controller, settings) and an empty chunk, run on each
executor; their wall time over the real run's is the share of the run spent on anything but
simulating (pickling, scheduling, rebuilding robot and controller, collecting results).

Targets: that share ≤ 10 % on the process pool and on the cluster.
"""

from __future__ import annotations

import concurrent.futures
import random
import time
from typing import Any

import numpy as np

from benchmarks import harness
from pinarm.analysis import (
    StateFeedback,
    forced_equilibrium,
    linearize,
    lqr,
    random_samples,
    region_of_attraction,
)
from pinarm.analysis.region_of_attraction import AttractionJob, final_errors
from pinarm.analysis.sweep import chunk_size

NAME = "sweeps"
OVERHEAD_TARGET = 0.10
WORKERS = 2
Q_WEIGHT = np.diag([10.0, 10.0, 1.0, 1.0])


def _problem(states: int) -> dict[str, Any]:
    import pinarm

    robot = pinarm.load("pendubot")
    q_up = robot.configuration("upright")
    lin = linearize(robot, q_up, np.zeros(2), forced_equilibrium(robot, q_up))
    controller = StateFeedback.about(lin, lqr(lin.A, lin.B, Q_WEIGHT, 1.0).K, wrap=[True, True])
    samples = random_samples(lin.x0, [0.3, 0.3, 0.3, 0.3], states, rng=0)
    return {"robot": robot, "controller": controller, "x_eq": lin.x0, "samples": samples}


def _empty_tasks(executor: Any, job: AttractionJob, tasks: int) -> None:
    futures = [executor.submit(final_errors, job, np.empty((0, 4))) for _ in range(tasks)]
    for future in futures:
        future.result()


@harness.runner(NAME)
def run(bench: harness.Benchmark) -> None:
    """Serial vs process pool vs LocalCluster on one region of attraction."""
    import distributed

    if bench.tiny:
        states, t_final, rounds = 24, 0.1, 1
    else:
        states, t_final, rounds = (96, 0.3, 2) if bench.quick else (10_000, 3.0, 3)
    p = _problem(states)
    settings = {"t_final": t_final, "dt": 5e-3, "wrap": [True, True]}
    tasks = -(-states // chunk_size(None, states))
    job = AttractionJob(
        p["robot"], p["controller"], p["x_eq"], np.ones(2, dtype=bool), t_final, 5e-3, "rk4"
    )
    started = time.perf_counter()
    pool = concurrent.futures.ProcessPoolExecutor(WORKERS)
    _empty_tasks(pool, job, WORKERS)  # start the workers
    pool_start = time.perf_counter() - started
    started = time.perf_counter()
    cluster = distributed.LocalCluster(
        n_workers=WORKERS,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    )
    client = distributed.Client(cluster)
    _empty_tasks(client.get_executor(pure=False), job, WORKERS)
    cluster_start = time.perf_counter() - started
    executors = {"serial": "serial", "process pool": pool, "LocalCluster": client}
    overhead_of = {"process pool": pool, "LocalCluster": client.get_executor(pure=False)}
    walls: dict[str, list[float]] = {name: [] for name in executors}
    empty: dict[str, list[float]] = {name: [] for name in overhead_of}
    results: dict[str, np.ndarray] = {}
    order = random.Random(0)
    try:
        for _ in range(rounds):
            names = list(executors)
            order.shuffle(names)
            for name in names:
                t0 = time.perf_counter()
                roa = region_of_attraction(
                    p["robot"],
                    p["controller"],
                    p["x_eq"],
                    p["samples"],
                    executor=executors[name],
                    **settings,
                )
                walls[name].append(time.perf_counter() - t0)
                results[name] = roa.final_error
            for name in names:
                if name in overhead_of:
                    t0 = time.perf_counter()
                    _empty_tasks(overhead_of[name], job, tasks)
                    empty[name].append(time.perf_counter() - t0)
    finally:
        client.close()
        cluster.close()
        pool.shutdown()
    reference = results["serial"]
    for name, errors in results.items():
        if not np.array_equal(errors, reference):
            raise harness.VerificationError(f"{name}: final errors differ from the serial run")
    median = {name: float(np.median(w)) for name, w in walls.items()}
    rows = {}
    for name in executors:
        record: dict[str, Any] = {
            "wall_s": median[name],
            "per_state_ms": 1e3 * median[name] / states,
            "samples_s": walls[name],
        }
        if name in overhead_of:
            share = float(np.median(empty[name])) / median[name]
            record.update(
                speedup=median["serial"] / median[name],
                efficiency=median["serial"] / (WORKERS * median[name]),
                empty_tasks_s=float(np.median(empty[name])),
                overhead_share=share,
            )
            bench.target(
                f"scheduling overhead ÷ wall time, {name}",
                share,
                "<=",
                OVERHEAD_TARGET,
                note=f"{tasks} tasks with empty chunks vs the run of {states} states",
                family="sweep scheduling overhead",
            )
        rows[name] = record
    attracted = float(np.mean(reference <= 1e-3))
    bench.extra.update(
        states=states,
        t_final=t_final,
        dt=5e-3,
        rounds=rounds,
        tasks=tasks,
        chunk=chunk_size(None, states),
        workers=WORKERS,
        attracted_fraction=attracted,
        pool_start_s=pool_start,
        cluster_start_s=cluster_start,
        executors=rows,
    )
    bench.notes.append(
        "identical final errors (to the bit) serial, on the process pool and on the cluster"
    )


def _load(data: dict[str, Any]) -> str:
    start = data["machine"].get("load_average_at_start") or [float("nan")]
    end = data["machine"].get("load_average") or [float("nan")]
    return f"{start[0]:.1f} at the start, {end[0]:.1f} at the end"


def report(data: dict[str, Any]) -> str:
    x = data["extra"]
    out = ["## Sweeps on executors (`benchmarks/sweeps.py`)\n"]
    out.append(
        f"Pendubot LQR region of attraction (upright), {x['states']:,} random initial states "
        "(|Δq_i| ≤ 0.3 rad, |Δq̇_i| ≤ 0.3 rad/s), "
        f"{x['t_final']:g} s at {x['dt'] * 1e3:g} ms (RK4), {x['tasks']} tasks of "
        f"{x['chunk']} states stepped together by `simulate_batch`, {x['workers']} workers; "
        f"median wall time of {x['rounds']} interleaved rounds. The three executors gave the "
        f"same final errors to the bit ({x['attracted_fraction']:.1%} of the states attracted). "
        f"Start-up, not included: process pool {x['pool_start_s']:.2f} s, LocalCluster "
        f"{x['cluster_start_s']:.2f} s.\n"
    )
    rows = []
    for name, r in x["executors"].items():
        rows.append(
            [
                name,
                f"{r['wall_s']:.2f} s",
                f"{r['per_state_ms']:.3f} ms",
                f"{r['speedup']:.2f}×" if "speedup" in r else "1×",
                f"{r['efficiency']:.0%}" if "efficiency" in r else "—",
                f"{r['overhead_share']:.1%}" if "overhead_share" in r else "—",
            ]
        )
    out.append(
        harness.markdown_table(
            ["executor", "wall time", "per state", "speed-up", "parallel efficiency", "overhead"],
            rows,
            "lrrrrr",
        )
    )
    out.append(
        "\nParallel efficiency = T_serial / (workers · T); overhead = wall time of the same "
        "tasks with empty chunks (pickling, scheduling, rebuilding robot and controller) ÷ the "
        "run's wall time. On this shared 2-core machine the other sessions' load (1-minute load "
        f"average {_load(data)}) takes part of both cores, which caps the efficiency whatever "
        "the executor and makes the rounds vary; the overhead is measured in the same rounds.\n"
    )
    out.append(harness.targets_section(data, over="executors"))
    return "\n".join(out)


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
