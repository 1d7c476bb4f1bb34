"""pinarm.sim.simulate against a minimal hand-written loop of the same Pinocchio calls.

Cases: Panda (example-robot-data, 9 joints, joint damping from its URDF) and
planar_2r_point_mass, each under joint-space computed torque (MLS eq. (4.49), Kp = 100,
Kv = 20) tracking a sinusoidal reference (±0.2 rad at 1 rad/s about a nominal pose for the
Panda, the notes' θ_d = (sin t, 0.5 cos t) for the 2R arm) from 0.05 rad of initial error, at
dt = 1 ms, with semi-implicit Euler and with RK4; and the Panda regulating to its nominal pose
(a ``Constant`` set-point) with semi-implicit Euler, which shows what the reference costs. Per
case three variants run the same simulation side by side (interleaved rounds,
:mod:`benchmarks.harness`):

* ``hand loop`` (the reference): the closed loop written out by hand — the reference sinusoid,
  u = a_d − Kv ė − Kp e, ``pin.rnea`` + joint damping for τ, ``pin.aba`` with the damping for a,
  ``pin.integrate`` for q — storing what a Trajectory holds (q, v, a, τ, then the tip position
  and T + V of every sample via ``computeMechanicalEnergy`` and ``updateFramePlacement``);
* ``simulate``: ``pinarm.sim.simulate`` with ``pinarm.control.ComputedTorque`` and a
  ``pinarm.control.Sinusoid`` reference, i.e. the public API;
* ``hand loop, state only``: the hand loop storing only q and v (no a, τ, tip, energy).

Before timing, the final states of the three are checked to agree to 1e-10. Reported: the
median time of one run, steps per second, the real-time factor (simulated time ÷ wall time)
and the ratio simulate ÷ hand loop. Targets: simulate ≤ 1.25× the hand loop; Panda tracking ≥ 80×
real time with semi-implicit Euler.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Settings, Variant
from pinarm.control import ComputedTorque, Constant, Sinusoid
from pinarm.sim import simulate

NAME = "simulation"
DT = 1e-3
KP = 100.0
KV = 20.0
RATIO_TARGET = 1.25
RTF_TARGET = 80.0
INTEGRATORS = ("semi_implicit_euler", "rk4")

# Panda: a nominal pose (fingers half open), ±0.2 rad at 1 rad/s on the arm joints.
PANDA_POSE = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02, 0.02])


def scenario(name: str, kind: str = "tracking") -> dict[str, Any]:
    """Robot, reference and initial state of one case; ``kind``: "tracking" or "set-point"."""
    robot = pinarm.load(name)
    if kind == "set-point":  # regulation to the nominal pose: a Constant reference
        offset = PANDA_POSE if name == "panda" else np.array([0.5, 0.2])
        return {
            "robot": robot,
            "kind": kind,
            "offset": offset,
            "reference": Constant(offset),
            "q0": offset + 0.05,
            "v0": np.zeros(robot.nv),
        }
    if name == "panda":
        amplitude = np.r_[np.full(7, 0.2), 0.0, 0.0]
        phase = np.zeros(9)
        offset = PANDA_POSE
    else:  # the notes' θ_d = (sin t, 0.5 cos t)
        amplitude = np.array([1.0, 0.5])
        phase = np.array([0.0, np.pi / 2])
        offset = np.zeros(2)
    reference = Sinusoid(amplitude, 1.0, phase, offset)
    q0 = reference(0.0)[0] + 0.05
    v0 = np.zeros(robot.nv)
    return {
        "robot": robot,
        "kind": kind,
        "amplitude": amplitude,
        "phase": phase,
        "offset": offset,
        "reference": reference,
        "q0": q0,
        "v0": v0,
    }


def hand_loop(
    s: dict[str, Any], integrator: str, t_final: float, records: bool
) -> Callable[[], np.ndarray]:
    """The hand-written simulation; returns a function running it and giving the final (q, v)."""
    robot = s["robot"]
    model, data = robot.model, robot.data
    nq, nv = robot.nq, robot.nv
    rnea, aba, integrate = pin.rnea, pin.aba, pin.integrate
    mechanical, place = pin.computeMechanicalEnergy, pin.updateFramePlacement
    fid = model.getFrameId(robot.tip, pin.FrameType.BODY)
    damping = np.diag(robot.force_elements.damping).copy()
    has_damping = bool(damping.any())
    tracking = s["kind"] == "tracking"
    offset = s["offset"]
    if tracking:
        amp, phase = s["amplitude"], s["phase"]
        omega = 1.0  # rad/s, every joint
        aw, aw2 = amp * omega, -amp * omega * omega
    kp, kv = np.full(nv, KP), np.full(nv, KV)
    n = round(t_final / DT)
    h, half, sixth, two = (np.full(nv, c) for c in (DT, DT / 2, DT / 6, 2.0))
    q0, v0 = s["q0"], s["v0"]

    def f(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if tracking:
            angle = phase + omega * t
            sin = np.sin(angle)
            u = aw2 * sin - kv * (v - aw * np.cos(angle)) - kp * (q - (offset + amp * sin))
        else:
            u = -kv * v - kp * (q - offset)
        if has_damping:
            tau = rnea(model, data, q, v, u) + damping * v
            return tau, aba(model, data, q, v, tau - damping * v)
        tau = rnea(model, data, q, v, u)
        return tau, aba(model, data, q, v, tau)

    def run() -> np.ndarray:
        Q = np.empty((n + 1, nq))
        V = np.empty((n + 1, nv))
        if records:
            A = np.empty((n + 1, nv))
            TAU = np.empty((n + 1, nv))
        q, v = q0.copy(), v0.copy()
        Q[0], V[0] = q, v
        for k in range(n):
            t = k * DT
            if integrator == "semi_implicit_euler":
                tau, a = f(t, q, v)
                v = v + h * a
                q = integrate(model, q, h * v)
            else:
                tau, a = f(t, q, v)
                v2 = v + half * a
                _, a2 = f(t + DT / 2, integrate(model, q, half * v), v2)
                v3 = v + half * a2
                _, a3 = f(t + DT / 2, integrate(model, q, half * v2), v3)
                v4 = v + h * a3
                _, a4 = f(t + DT, integrate(model, q, h * v3), v4)
                q_next = integrate(model, q, sixth * (v + two * (v2 + v3) + v4))
                v = v + sixth * (a + two * (a2 + a3) + a4)
                q = q_next
            if records:
                TAU[k], A[k] = tau, a
            Q[k + 1], V[k + 1] = q, v
        if records:
            TAU[n], A[n] = f(n * DT, q, v)
            energy = np.empty(n + 1)
            tip = np.empty((n + 1, 3))
            for k, (qk, vk) in enumerate(zip(Q, V, strict=True)):
                energy[k] = mechanical(model, data, qk, vk)
                tip[k] = place(model, data, fid).translation
        return np.concatenate([q, v])

    return run


def simulate_run(s: dict[str, Any], integrator: str, t_final: float) -> Callable[[], np.ndarray]:
    """The same simulation through the public API."""
    robot = s["robot"]
    controller = ComputedTorque(robot, s["reference"], KP, KV)
    q0, v0 = s["q0"], s["v0"]

    def run() -> np.ndarray:
        trajectory = simulate(robot, controller, q0, v0, t_final, DT, integrator=integrator)
        return np.concatenate([trajectory.q[-1], trajectory.v[-1]])

    return run


def settings(quick: bool) -> Settings:
    """One run is a whole simulation (ms to tens of ms): one call per batch, many rounds."""
    if quick:
        return Settings(repeats=7, batch_ns=1, warmup_ns=50_000_000)
    return Settings(repeats=31, batch_ns=1, warmup_ns=300_000_000)


@harness.runner(NAME, settings)
def run(bench: Benchmark, robots: Sequence[str] = ("panda", "planar_2r_point_mass")) -> None:
    t_final = 0.25 if bench.quick else 1.0
    steps = round(t_final / DT)
    cases = [(name, "tracking", integrator) for name in robots for integrator in INTEGRATORS]
    if "panda" in robots:
        cases.insert(2, ("panda", "set-point", "semi_implicit_euler"))
    for name, kind, integrator in cases:
        s = scenario(name, kind)
        variants = [
            Variant("hand loop", hand_loop(s, integrator, t_final, True), lambda _: ()),
            Variant("simulate", simulate_run(s, integrator, t_final), lambda _: ()),
            Variant(
                "hand loop, state only",
                hand_loop(s, integrator, t_final, False),
                lambda _: (),
            ),
        ]
        case = bench.case(
            integrator,
            name if kind == "tracking" else f"{name} ({kind})",
            variants,
            [()],
            kind=kind,
            nv=s["robot"].nv,
            dt=DT,
            steps=steps,
            simulated_s=t_final,
        )
        for variant in case["variants"]:
            seconds = variant["median_ns"] * 1e-9
            variant["steps_per_s"] = steps / seconds
            variant["real_time_factor"] = t_final / seconds
            variant["p95_real_time_factor"] = t_final / (variant["p95_ns"] * 1e-9)
        sim = harness.find_variant(case, "simulate")
        target = bench.target(
            f"simulate ÷ hand loop, {case['subject']}, {integrator}",
            sim["ratio"],
            "<=",
            RATIO_TARGET,
        )
        target["family"] = f"simulate ÷ hand loop (≤ {RATIO_TARGET:g}×)"
        if name == "panda" and kind == "tracking" and integrator == "semi_implicit_euler":
            target = bench.target(
                "Panda real-time factor, tracking, semi-implicit Euler",
                sim["real_time_factor"],
                ">=",
                RTF_TARGET,
                note="simulated seconds per wall-clock second, median run",
            )
            target["family"] = f"Panda real-time factor, semi-implicit Euler (≥ {RTF_TARGET:g}×)"
    bench.notes.append(
        "Each timed call is one whole simulation of "
        f"{t_final:g} s at dt = {DT * 1e3:g} ms ({steps} steps); median over the rounds. "
        "The hand loop stores what a Trajectory holds; 'state only' stores q and v."
    )


def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    out = ["## Simulation (`benchmarks/simulation.py`)\n"]
    out.append(
        "One whole simulation under computed torque at dt = 1 ms, median over interleaved "
        "rounds: `pinarm.sim.simulate` with `ComputedTorque` against the same loop written by "
        "hand with the same Pinocchio calls.\n"
    )
    rows = []
    for case in data["cases"]:
        hand = harness.find_variant(case, "hand loop")
        sim = harness.find_variant(case, "simulate")
        bare = harness.find_variant(case, "hand loop, state only")
        rows.append(
            [
                f"`{case['subject']}`",
                case["group"],
                fmt(hand["median_ns"]),
                fmt(sim["median_ns"]),
                ratio(sim["ratio"]),
                f"{sim['steps_per_s']:,.0f}",
                f"{sim['real_time_factor']:.1f}×",
                f"{hand['real_time_factor']:.1f}×",
                f"{bare['real_time_factor']:.1f}×",
                ratio(sim["median_ns"] / bare["median_ns"]),
            ]
        )
    out.append(
        harness.markdown_table(
            [
                "robot",
                "integrator",
                "hand loop",
                "simulate",
                "÷",
                "simulate steps/s",
                "simulate RTF",
                "hand RTF",
                "hand (state only) RTF",
                "simulate ÷ state only",
            ],
            rows,
            "llrrrrrrrr",
        )
    )
    out.append(harness.targets_section(data, _statements(data), over="cases"))
    return "\n".join(out)


def _statements(data: dict[str, Any]) -> list[str]:
    fmt = harness.fmt_ns
    lines = []
    ratios = {
        f"{c['subject']}, {c['group']}": harness.find_variant(c, "simulate")["ratio"]
        for c in data["cases"]
    }
    fastest, slowest = min(ratios, key=ratios.get), max(ratios, key=ratios.get)
    worst = next(c for c in data["cases"] if f"{c['subject']}, {c['group']}" == slowest)
    extra_per_step = (
        harness.find_variant(worst, "simulate")["median_ns"]
        - harness.find_variant(worst, "hand loop")["median_ns"]
    ) / worst["steps"]
    lines.append(
        f"- `simulate` against the hand loop: {min(ratios.values()):.2f}× ({fastest}) to "
        f"{max(ratios.values()):.2f}× ({slowest}: {fmt(extra_per_step)} more per step"
        + (
            ", on a robot whose Pinocchio calls are short, so the fixed Python cost weighs most"
            if worst["nv"] <= 3
            else ""
        )
        + "). Both make the same "
        "Pinocchio calls per step; the difference is what each does around them (the "
        "controller's and the reference's calls and checks, the simulator's per-step tests of "
        "the controller's output and of divergence, the Trajectory's records)"
        + (
            "; below 1×, `simulate` does with fewer numpy calls what the hand loop does."
            if min(ratios.values()) < 1
            else "."
        )
    )
    panda = next(
        (
            c
            for c in data["cases"]
            if c["subject"] == "panda" and c["group"] == "semi_implicit_euler"
        ),
        None,
    )
    if panda is not None:
        sim = harness.find_variant(panda, "simulate")
        hand = harness.find_variant(panda, "hand loop")
        bare = harness.find_variant(panda, "hand loop, state only")
        step = sim["median_ns"] / panda["steps"]
        lines.append(
            f"- Panda, semi-implicit Euler: {fmt(step)} per 1 ms step, a real-time factor of "
            f"{sim['real_time_factor']:.1f}× (p95 of the runs: "
            f"{sim['p95_real_time_factor']:.1f}×). The hand loop reaches "
            f"{hand['real_time_factor']:.1f}×, and storing only q and v "
            f"{bare['real_time_factor']:.1f}×: "
            + f"{RTF_TARGET:g}× real time means {fmt(1e6 / RTF_TARGET)} per step"
            + (
                ", and even the bare loop of the same Pinocchio calls (rnea and aba with the "
                "joint damping, integrate, the reference) from Python does not fit in it."
                if bare["real_time_factor"] < RTF_TARGET
                else f", which the bare loop of the same Pinocchio calls fits in "
                f"({fmt(bare['median_ns'] / panda['steps'])} per step)"
                + (
                    f"; `simulate` adds {fmt(step - bare['median_ns'] / panda['steps'])} per "
                    "step to it (the controller's and the reference's calls and checks, the "
                    "per-step output and divergence tests, the Trajectory's records), which is "
                    "what misses the target."
                    if sim["real_time_factor"] < RTF_TARGET
                    else "."
                )
            )
        )
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
