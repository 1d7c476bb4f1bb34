"""N copies of the Panda simulated together: pinarm.sim.simulate_batch against mujoco.rollout.

The case of issue 13 item 4: the Panda of example-robot-data (9 joints, the URDF's joint
damping), N = 1000 copies from random configurations within the joint limits and random
velocities (±0.5 rad/s), no torque, 2 s at dt = 1 ms, semi-implicit Euler, the same number of
threads for both libraries (:func:`pinarm.parallel.default_threads`: the machine's cores, up to 8).
The MuJoCo model is :func:`benchmarks.peer_models.mujoco_arm` (the same URDF, constraints and
Euler's implicit damping off, so that MuJoCo's Euler is the same semi-implicit Euler).

Before timing, the two libraries are run for the first 0.1 s from the same states and must
agree (q and v of every copy at every step) to 1e-9: the same model. Over the full 2 s the
falling arm is chaotic: a difference of 1e-16 in one step grows to about 1e-3 at the end (the
report gives the measured growth), so the 2 s runs are timed, not compared.

Variants, timed side by side in interleaved rounds (each call is one whole simulation):

* ``mujoco.rollout`` (the reference): ``mujoco.rollout.rollout`` with one ``MjData`` per
  thread and no controls (zero); it returns the full physics state of every copy at every
  step;
* ``simulate_batch, record="all"``: q, v, a and tau of every copy at every sample;
* ``simulate_batch, record="final"``: the final state only;
* ``abaInParallel alone``: the bare batched ABA of one step times the number of steps (what
  the simulation costs without integration, records or checks).

Reported: time per robot-step (run time ÷ (N × steps)) and the speed-up over mujoco.rollout,
the median over the rounds of the two times measured in the same round (the load of this shared
machine drifts by several times between rounds). Target: that speed-up of simulate_batch
(record="all") >= 1.5.
A second case times a batched closed loop (PD + gravity compensation through
``rneaInParallel``) against the open loop, as information.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Settings, Variant
from pinarm.control import PDGravityCompensation
from pinarm.parallel import default_threads
from pinarm.sim import simulate_batch

NAME = "batch_simulation"
N = 1000
T_FINAL = 2.0
DT = 1e-3
TARGET = 1.5
AGREEMENT_T = 0.1
AGREEMENT_RTOL = 1e-9
INTEGRATOR = "semi_implicit_euler"


def initial_states(robot: pinarm.Robot, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(Q0, V0): configurations within the joint limits, velocities uniform in ±0.5 rad/s."""
    rng = np.random.default_rng(seed)
    Q0 = np.array([robot.random_configuration(rng) for _ in range(n)])
    return Q0, rng.uniform(-0.5, 0.5, (n, robot.nv))


def mujoco_rollout(robot: pinarm.Robot, Q0: np.ndarray, V0: np.ndarray, threads: int) -> Any:
    """``run(steps) -> state`` of mujoco.rollout from (Q0, V0), shape (N, steps, nstate)."""
    import mujoco
    from mujoco import rollout

    from benchmarks.peer_models import mujoco_arm

    arm = mujoco_arm(robot, DT, "Euler")
    model, data = arm.model, arm.data
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    initial = np.empty((Q0.shape[0], mujoco.mj_stateSize(model, spec)))
    for i, (q, v) in enumerate(zip(Q0, V0, strict=True)):
        data.qpos[arm.qpos] = q
        data.qvel[arm.dof] = v
        data.time = 0.0
        mujoco.mj_getState(model, data, initial[i], spec)
    datas = [mujoco.MjData(model) for _ in range(threads)]

    def run(steps: int) -> np.ndarray:
        state, _ = rollout.rollout(model, datas, initial, None, nstep=steps)  # zero controls
        return state

    run.qpos = 1 + arm.qpos  # the state starts with the time
    run.qvel = 1 + model.nq + arm.dof
    return run


def agreement(robot: pinarm.Robot, run_mujoco: Any, Q0: np.ndarray, V0: np.ndarray) -> dict:
    """Max relative difference of q and v between the libraries, per step, over AGREEMENT_T;
    raises VerificationError beyond AGREEMENT_RTOL."""
    steps = round(AGREEMENT_T / DT)
    state = run_mujoco(steps)
    ours = simulate_batch(robot, None, Q0, V0, steps * DT, DT, INTEGRATOR, limits="ignore")
    q_mj = state[:, :, run_mujoco.qpos].transpose(1, 0, 2)  # (steps, N, nq), after each step
    v_mj = state[:, :, run_mujoco.qvel].transpose(1, 0, 2)
    error = np.maximum(
        np.abs(q_mj - ours.q[1:]).max(axis=(1, 2)) / max(1.0, float(np.abs(ours.q).max())),
        np.abs(v_mj - ours.v[1:]).max(axis=(1, 2)) / max(1.0, float(np.abs(ours.v).max())),
    )
    if not error.max() <= AGREEMENT_RTOL:
        raise harness.VerificationError(
            f"{NAME}: simulate_batch and mujoco.rollout differ by {error.max():.3g} "
            f"(> {AGREEMENT_RTOL:g}) within {AGREEMENT_T:g} s"
        )
    return {"steps": steps, "max_error": float(error.max()), "error_per_step": error.tolist()}


def divergence(robot: pinarm.Robot, run_mujoco: Any, Q0: np.ndarray, V0: np.ndarray, steps: int):
    """The max |q| difference between the libraries at a few times of the full run [rad]."""
    state = run_mujoco(steps)
    ours = simulate_batch(robot, None, Q0, V0, steps * DT, DT, INTEGRATOR, limits="ignore")
    marks = sorted({max(1, steps // d) for d in (20, 4, 2, 1)})
    return {
        f"{k * DT:g}": float(np.abs(state[:, k - 1, run_mujoco.qpos] - ours.q[k]).max())
        for k in marks
    }


def bare_aba(robot: pinarm.Robot, Q0: np.ndarray, V0: np.ndarray, threads: int):
    """``steps`` calls of the batched ABA on (Q0, V0) with the damping force: the floor."""
    import pinocchio as pin

    batch = robot.parallel(threads)
    F = -robot.force_elements.force_rows(Q0, V0)
    A = np.empty_like(V0)
    aba, pool = pin.abaInParallel, batch.pool

    def run(steps: int) -> None:
        for _ in range(steps):
            aba(threads, pool, Q0.T, V0.T, F.T, A.T)

    return run


def bare_gravity(robot: pinarm.Robot, Q0: np.ndarray, threads: int):
    """``steps`` calls of the batched RNEA at v = a = 0 (g of every copy): what PD + gravity
    compensation adds to the open loop."""
    import pinocchio as pin

    pool = robot.parallel(threads).pool
    zeros = np.zeros((Q0.shape[0], robot.nv))
    G = np.empty_like(zeros)
    rnea = pin.rneaInParallel

    def run(steps: int) -> None:
        for _ in range(steps):
            rnea(threads, pool, Q0.T, zeros.T, zeros.T, G.T)

    return run


def records_alone(robot: pinarm.Robot, n: int, samples: int):
    """Allocate the (samples, n, nq + 2 nv + nu) floats of record="all" and write them once:
    the memory traffic, first-touch page faults included, that record="all" adds."""

    def run() -> None:
        np.empty((samples, n, robot.nq + 2 * robot.nv + robot.nu)).fill(0.0)

    return run


@harness.runner(NAME)
def run(bench: Benchmark, n: int = N, t_final: float = T_FINAL) -> None:
    if bench.tiny:
        n, t_final = 4, 0.008
    elif bench.quick:
        n, t_final = 100, 0.1
    side = t_final / 4  # the horizon of the side cases (one thread, closed loop)
    repeats = 1 if bench.tiny else 3 if bench.quick else 9
    settings = Settings(repeats=repeats, batch_ns=1, warmup_ns=1)
    threads = default_threads()
    robot = pinarm.load("panda")
    Q0, V0 = initial_states(robot, n, seed=13)
    bench.extra.update(
        n_copies=n,
        t_final=t_final,
        side_t_final=side,
        dt=DT,
        threads=threads,
        omp_wait_policy=os.environ.get("OMP_WAIT_POLICY"),
    )

    def ours(record: str | int, horizon: float, controller: Any = None, threads: int = threads):
        def simulate() -> Any:
            return simulate_batch(
                robot, controller, Q0, V0, horizon, DT, INTEGRATOR, record,
                limits="ignore", threads=threads,
            )  # fmt: skip

        return simulate

    def timed(group: str, variants: list[Variant], horizon: float) -> dict[str, Any]:
        case = bench.measure(group, "panda", variants, settings=settings, t_final=horizon)
        reference = case["variants"][0]["samples_ns"]
        for v in case["variants"]:
            v["per_robot_step_ns"] = v["median_ns"] / (n * round(horizon / DT))
            # the median over the rounds of reference ÷ variant, both timed in the same round:
            # the load of the shared machine drifts by several times between rounds
            v["speedup"] = float(
                np.median([r / x for r, x in zip(reference, v["samples_ns"], strict=True)])
            )
        return case

    steps = round(t_final / DT)
    side_steps = round(side / DT)
    variants = [
        Variant('simulate_batch, record="all"', ours("all", t_final), lambda s: ()),
        Variant('simulate_batch, record="final"', ours("final", t_final), lambda s: ()),
        Variant("abaInParallel alone", bare_aba(robot, Q0, V0, threads), lambda s: (steps,)),
        Variant("records alone (first touch)", records_alone(robot, n, steps + 1), tuple),
    ]
    mujoco, why = harness.optional("mujoco")
    if mujoco is None:
        bench.notes.append(f"mujoco.rollout skipped: {why}")
        timed(f"open loop, {threads} threads", variants, t_final)
    else:
        run_mujoco = mujoco_rollout(robot, Q0, V0, threads)
        bench.extra["agreement"] = agreement(robot, run_mujoco, Q0, V0)
        bench.extra["divergence_q"] = divergence(robot, run_mujoco, Q0, V0, steps)
        variants.insert(0, Variant("mujoco.rollout", run_mujoco, lambda s: (steps,)))
        case = timed(f"open loop, {threads} threads", variants, t_final)
        ratio = harness.find_variant(case, 'simulate_batch, record="all"')["speedup"]
        bench.target(
            f"mujoco.rollout ÷ simulate_batch per robot-step, panda, N = {n}, {t_final:g} s",
            ratio,
            ">=",
            TARGET,
            family="simulate_batch ≥ 1.5× faster per robot-step than mujoco.rollout",
        )
        one = mujoco_rollout(robot, Q0, V0, 1)
        timed(
            "open loop, 1 thread",
            [
                Variant("mujoco.rollout", one, lambda s: (side_steps,)),
                Variant('simulate_batch, record="final"', ours("final", side, threads=1), tuple),
                Variant("abaInParallel alone", bare_aba(robot, Q0, V0, 1), lambda s: (side_steps,)),
            ],
            side,
        )
    counts = sorted({1, threads, 2 * threads})
    timed(
        "abaInParallel alone per thread count",
        [
            Variant(
                f"{c} thread{'s' if c > 1 else ''}",
                bare_aba(robot, Q0, V0, c),
                lambda s: (side_steps,),
            )
            for c in [threads, *(c for c in counts if c != threads)]
        ],
        side,
    )
    # gains the semi-implicit Euler step keeps stable on the light wrist and the 15 g fingers
    gains = np.r_[np.full(7, 25.0), 1.0, 1.0], np.r_[np.full(7, 2.0), 0.05, 0.05]
    pdg = PDGravityCompensation(robot, robot.neutral(), *gains)
    timed(
        "closed loop",
        [
            Variant("no torque", ours("final", side), tuple),
            Variant("PD + gravity (batched)", ours("final", side, pdg), tuple),
            Variant(
                "rneaInParallel alone (g)",
                bare_gravity(robot, Q0, threads),
                lambda s: (side_steps,),
            ),
        ],
        side,
    )


# ------------------------------------------------------------------------------ report
def report(data: dict[str, Any]) -> str:
    extra = data["extra"]
    fmt = harness.fmt_ns
    out = [
        f"## {extra['n_copies']:,} Panda copies, {extra['t_final']:g} s at "
        f"{extra['dt'] * 1e3:g} ms (`benchmarks/batch_simulation.py`)\n",
        "Semi-implicit Euler, no torque, the same URDF in both libraries, "
        f"{extra['threads']} threads each (OMP_WAIT_POLICY = {extra['omp_wait_policy']}). "
        "Time per robot-step = median run time ÷ (copies × steps); speed-up = the median over "
        "the rounds of mujoco.rollout's time ÷ the variant's in the same round "
        f"({data['cases'][0]['variants'][0]['repeats']} interleaved rounds, one run of each "
        "variant per round).\n",
    ]
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    rows = [
        [
            f"{case['group']}, {case['t_final']:g} s",
            v["name"],
            fmt(v["per_robot_step_ns"]),
            f"{v['speedup']:.2f}×",
        ]
        for case in data["cases"]
        for v in case["variants"]
    ]
    out.append(
        harness.markdown_table(["case", "variant", "per robot-step", "speed-up"], rows, "llrr")
    )
    out.append(
        "\nSpeed-ups are against the first variant of each case (mujoco.rollout; per thread "
        f"count, {extra['threads']} threads; in the closed loop, the same batch without torque).\n"
    )
    cases = {case["group"]: {v["name"]: v for v in case["variants"]} for case in data["cases"]}
    names = cases[data["cases"][0]["group"]]
    per = {name: v["per_robot_step_ns"] for name, v in names.items()}
    lines = []
    if "mujoco.rollout" in names:
        bare = names["abaInParallel alone"]["speedup"]
        reach = "is" if bare >= TARGET else "is not"
        one = cases.get("open loop, 1 thread", {}).get("abaInParallel alone")
        single = f"; with 1 thread it is {one['speedup']:.2f}× MuJoCo's rollout" if one else ""
        lines.append(
            f"- The bound. {TARGET:g}× needs at most {fmt(per['mujoco.rollout'] / TARGET)} per "
            f"robot-step. The bare batched ABA of Pinocchio, one `abaInParallel` call per step "
            f"and nothing else, takes {fmt(per['abaInParallel alone'])}, {bare:.2f}× faster "
            f"than MuJoCo's whole step at the same threads{single}: that is the bound of any "
            "simulator stepping through `abaInParallel` (Pinocchio 4.1 offers no faster batched "
            "forward dynamics: its binding has no convention argument and runs ABA in the WORLD "
            f"convention). {TARGET:g}× {reach} reachable through abaInParallel on this machine."
        )
    floor = per["abaInParallel alone"]
    final, every = (per[f'simulate_batch, record="{r}"'] - floor for r in ("final", "all"))
    megabytes = 8 * 36 * extra["n_copies"] * (round(extra["t_final"] / extra["dt"]) + 1) / 1e6
    lines.append(
        f'- simulate_batch\'s own cost over the bare ABA: record="final" {fmt(final)} per '
        f'robot-step, record="all" {fmt(every)}, of which allocating and writing the records '
        f"once (first-touch page faults included) takes "
        f"{fmt(per['records alone (first touch)'])}: q, v, a and tau of every copy at every "
        f"sample, {megabytes:.0f} MB for the Panda's 9 joints (MuJoCo's rollout returns its "
        "19-number state)."
    )
    closed = cases.get("closed loop")
    if closed:
        added = closed["PD + gravity (batched)"]["per_robot_step_ns"]
        added -= closed["no torque"]["per_robot_step_ns"]
        lines.append(
            f"- Closed loop: PD + gravity compensation adds {fmt(added)} per robot-step to the "
            f"open loop; the one `rneaInParallel` call per step it needs (g of every copy) "
            f"takes {fmt(closed['rneaInParallel alone (g)']['per_robot_step_ns'])} alone."
        )
    if "agreement" in extra:
        agree = extra["agreement"]
        lines.append(
            f"- Same model: over the first {agree['steps']} steps the two libraries agree on q "
            f"and v of every copy at every step to {agree['max_error']:.1e} (relative)."
        )
        growth = ", ".join(f"{v:.1e} rad at {t} s" for t, v in extra["divergence_q"].items())
        lines.append(
            f"- The falling arm is chaotic: the largest |q| difference grows to {growth}; the "
            "full runs are timed, not compared."
        )
    return "\n".join(out) + "\n" + harness.targets_section(data, lines)


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
