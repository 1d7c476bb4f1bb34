"""pinarm.sim.simulate against a bare hand-written loop of the same Pinocchio calls.

Every case is one whole simulation at dt = 1 ms (2 s in the full run, 0.25 s in quick mode),
with semi-implicit Euler and with RK4, timed side by side in interleaved rounds
(:mod:`benchmarks.harness`). The reference, ``hand loop``, is the closed loop written out by
hand with the calls simulate makes: the law, ``pin.aba`` (WORLD convention, as simulate) with the
URDF joint damping, ``pin.integrate``, storing q, v, a and tau per step — what a Trajectory holds
before its tip positions and energies, which simulate computes only when first read. ``hand
loop, default aba`` is the same loop with ``pin.aba``'s default (LOCAL) convention, what a user
writes first (Panda, no torque and PD + gravity). Laws:

* ``no torque``: the Panda (example-robot-data, 9 joints) falling from a nominal pose;
* ``PD + gravity``: the Panda regulating to that pose, tau = g(q) − Kv v − Kp (q − q_d)
  (diagonal Kp = 100 M_ii, Kv = 20 M_ii at the pose: the wrist's and fingers' small inertias
  would make uniform gains unstable at 1 ms), from 0.05 rad off on the arm, within every
  limit; ``simulate`` is given the same law as a plain function (the simulator's own cost)
  and ``pinarm.control.PDGravityCompensation`` (the public controller, whose input checks
  and reference add their cost);
* ``computed torque``: tracking a sinusoid (±0.2 rad at 1 rad/s about the pose; the notes'
  θ_d = (sin t, 0.5 cos t) on planar_2r_point_mass), MLS eq. (4.49), Kp = 100, Kv = 20, from
  0.05 rad of initial error, with ``pinarm.control.ComputedTorque``.

The falling Panda also runs in MuJoCo (:mod:`benchmarks.peer_models`, semi-implicit Euler,
the same URDF and damping): ``mj_step`` in a Python loop storing the same four arrays, and
``mujoco.rollout``. A last group times the ``limits=`` policies on the Panda under PD +
gravity (semi-implicit Euler): ``ignore`` (no check), ``warn`` (the default: one vectorised
pass after the run), ``saturate`` (a clip per evaluation) and ``stop`` (a test per step).

A "where the time goes" group times one closed-loop evaluation of the Panda under PD + gravity
in its parts, side by side: ``pin.aba`` in either convention; the law by hand, as
``PDGravityCompensation`` (checked call) and as its ``unchecked`` entry; the range test of one
acceleration (``math.hypot``) against one sample's share of the block test (one product over
256 samples); and the whole evaluation as the hand loop's ``f`` and as simulate's closed loop
(public controller, range test deferred or not; the hand law, read-only states and output test).

Before timing, the final states of all variants of a case are checked to agree to 1e-10.
Reported: the median time of one run, the real-time factor (simulated time ÷ wall time) and
the ratio to the hand loop. Targets: simulate ≤ 1.1× the hand loop on the Panda with no
torque and under PD + gravity, both integrators; ≥ 100× real time with no torque at 1 ms.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Settings, Variant
from pinarm.control import ComputedTorque, PDGravityCompensation, Sinusoid
from pinarm.sim import simulate
from pinarm.sim.simulate import BLOCK, SQUARED_MAGNITUDE, closed_loop

NAME = "simulation"
DT = 1e-3
KP = 100.0
KV = 20.0
RATIO_TARGET = 1.1
RTF_TARGET = 100.0
INTEGRATORS = ("semi_implicit_euler", "rk4")
POLICIES = ("ignore", "warn", "saturate", "stop")

# Panda: a nominal pose (fingers half open), ±0.2 rad at 1 rad/s on the arm joints.
PANDA_POSE = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02, 0.02])


def scenario(name: str, law: str) -> dict[str, Any]:
    """Robot, law, reference and initial state of one case.

    ``law``: ``"no torque"``, ``"PD + gravity"`` or ``"computed torque"``.
    """
    robot = pinarm.load(name)
    s: dict[str, Any] = {"robot": robot, "law": law, "v0": np.zeros(robot.nv)}
    if law == "no torque":
        s["q0"] = PANDA_POSE.copy()
        return s
    if law == "PD + gravity":
        inertia = np.diag(robot.M(PANDA_POSE))  # gains per joint inertia: stable at 1 ms
        q0 = PANDA_POSE + np.r_[np.full(7, 0.05), 0.0, 0.0]
        s.update(offset=PANDA_POSE, q0=q0, kp=KP * inertia, kv=KV * inertia)
        return s
    if name == "panda":
        amplitude, phase, offset = np.r_[np.full(7, 0.2), 0.0, 0.0], np.zeros(9), PANDA_POSE
    else:  # the notes' θ_d = (sin t, 0.5 cos t)
        amplitude, phase, offset = np.array([1.0, 0.5]), np.array([0.0, np.pi / 2]), np.zeros(2)
    reference = Sinusoid(amplitude, 1.0, phase, offset)
    s.update(
        amplitude=amplitude,
        phase=phase,
        offset=offset,
        reference=reference,
        q0=reference(0.0)[0] + 0.05,
    )
    return s


def hand_law(s: dict[str, Any]) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
    """The case's control law written with raw Pinocchio calls: tau = law(t, q, v)."""
    robot = s["robot"]
    model, data = robot.model, robot.data
    nv = robot.nv
    if s["law"] == "no torque":
        zero = np.zeros(nv)
        return lambda t, q, v: zero
    if s["law"] == "PD + gravity":
        gravity = pin.computeGeneralizedGravity
        kp, kv, offset = s["kp"], s["kv"], s["offset"]
        return lambda t, q, v: gravity(model, data, q) - kv * v - kp * (q - offset)
    rnea = pin.rnea
    damping = np.diag(robot.force_elements.damping).copy()
    amp, phase, offset = s["amplitude"], s["phase"], s["offset"]
    kp, kv = np.full(nv, KP), np.full(nv, KV)
    aw, aw2 = amp, -amp  # ω = 1 rad/s on every joint

    def computed_torque(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        angle = phase + t
        sin = np.sin(angle)
        u = aw2 * sin - kv * (v - aw * np.cos(angle)) - kp * (q - (offset + amp * sin))
        return rnea(model, data, q, v, u) + damping * v

    return computed_torque


def hand_dynamics(
    s: dict[str, Any], world: bool = True
) -> Callable[[float, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """The hand loop's closed loop f(t, q, v) -> (tau, a): the law, ``pin.aba`` with the URDF
    damping (WORLD convention, as simulate, or Pinocchio's default)."""
    robot = s["robot"]
    model, data = robot.model, robot.data
    aba, convention = pin.aba, pin.Convention.WORLD
    damping = np.diag(robot.force_elements.damping).copy()
    law = hand_law(s)

    def f(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = law(t, q, v)
        return tau, aba(model, data, q, v, tau - damping * v, convention)

    def f_default(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = law(t, q, v)
        return tau, aba(model, data, q, v, tau - damping * v)

    return f if world else f_default


def hand_loop(
    s: dict[str, Any], integrator: str, t_final: float, world: bool = True
) -> Callable[[], np.ndarray]:
    """The hand-written simulation; returns a function running it and giving the final (q, v)."""
    robot = s["robot"]
    model = robot.model
    nq, nv = robot.nq, robot.nv
    integrate = pin.integrate
    f = hand_dynamics(s, world)
    n = round(t_final / DT)
    h, half, sixth, two = (np.full(nv, c) for c in (DT, DT / 2, DT / 6, 2.0))
    q0, v0 = s["q0"], s["v0"]

    def run() -> np.ndarray:
        Q = np.empty((n + 1, nq))
        V = np.empty((n + 1, nv))
        A = np.empty((n + 1, nv))
        TAU = np.empty((n + 1, nv))
        q, v = q0.copy(), v0.copy()
        Q[0], V[0] = q, v
        for k in range(n):
            t = k * DT
            tau, a = f(t, q, v)
            if integrator == "semi_implicit_euler":
                v = v + h * a
                q = integrate(model, q, h * v)
            else:
                v2 = v + half * a
                _, a2 = f(t + DT / 2, integrate(model, q, half * v), v2)
                v3 = v + half * a2
                _, a3 = f(t + DT / 2, integrate(model, q, half * v2), v3)
                v4 = v + h * a3
                _, a4 = f(t + DT, integrate(model, q, h * v3), v4)
                q_next = integrate(model, q, sixth * (v + two * (v2 + v3) + v4))
                v = v + sixth * (a + two * (a2 + a3) + a4)
                q = q_next
            TAU[k], A[k] = tau, a
            Q[k + 1], V[k + 1] = q, v
        TAU[n], A[n] = f(n * DT, q, v)
        return np.concatenate([q, v])

    return run


def simulate_run(
    s: dict[str, Any], integrator: str, t_final: float, controller: Any, limits: str = "warn"
) -> Callable[[], np.ndarray]:
    """The same simulation through the public API."""
    robot, q0, v0 = s["robot"], s["q0"], s["v0"]

    def run() -> np.ndarray:
        trajectory = simulate(
            robot, controller, q0, v0, t_final, DT, integrator=integrator, limits=limits
        )
        return np.concatenate([trajectory.q[-1], trajectory.v[-1]])

    return run


def mujoco_variants(s: dict[str, Any], t_final: float) -> list[Variant]:
    """The same falling Panda in MuJoCo (the model of :mod:`benchmarks.peer_models`: the same
    URDF, damping as dof_damping, no constraints, semi-implicit Euler): ``mj_step`` in a Python
    loop storing qpos, qvel, qacc and ctrl per step, and ``mujoco.rollout``; none when MuJoCo
    is not installed (the ``bench`` extra)."""
    try:
        import mujoco
        from mujoco import rollout
    except ImportError:
        return []
    from benchmarks.peer_models import mujoco_arm

    arm = mujoco_arm(s["robot"], DT, "Euler")
    model, data = arm.model, arm.data
    nq, nv, nu = model.nq, model.nv, model.nu
    n = round(t_final / DT)
    q0, v0 = s["q0"], s["v0"]
    step = mujoco.mj_step
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(model, spec))

    def reset() -> None:
        mujoco.mj_resetData(model, data)
        data.qpos[arm.qpos] = q0
        data.qvel[arm.dof] = v0

    def loop() -> np.ndarray:
        reset()
        Q, V = np.empty((n + 1, nq)), np.empty((n + 1, nv))
        A, TAU = np.empty((n + 1, nv)), np.empty((n + 1, nu))
        Q[0], V[0] = data.qpos, data.qvel
        for k in range(n):
            step(model, data)
            TAU[k], A[k] = data.ctrl, data.qacc
            Q[k + 1], V[k + 1] = data.qpos, data.qvel
        return np.concatenate([data.qpos[arm.qpos], data.qvel[arm.dof]])

    def rolled() -> np.ndarray:
        reset()
        mujoco.mj_getState(model, data, state0, spec)
        states, _ = rollout.rollout(model, data, state0, nstep=n)
        final = states[0, -1, 1:]
        return np.concatenate([final[:nq][arm.qpos], final[nq : nq + nv][arm.dof]])

    note = "MuJoCo semi-implicit Euler on the same URDF (benchmarks.peer_models)"
    return [
        Variant("MuJoCo mj_step loop", loop, lambda _: (), note=note),
        Variant("mujoco.rollout", rolled, lambda _: (), note=note),
    ]


def variants_of(s: dict[str, Any], integrator: str, t_final: float) -> list[Variant]:
    """hand loop, simulate (the public controller), and simulate given the hand law."""
    robot = s["robot"]
    out = [Variant("hand loop", hand_loop(s, integrator, t_final), lambda _: ())]
    if s["law"] != "computed torque":
        out.append(
            Variant(
                "hand loop, default aba",
                hand_loop(s, integrator, t_final, world=False),
                lambda _: (),
                note="pin.aba in its default (LOCAL) convention",
            )
        )
    if s["law"] == "no torque":
        public = None
    elif s["law"] == "PD + gravity":
        public = PDGravityCompensation(robot, s["offset"], s["kp"], s["kv"])
    else:
        public = ComputedTorque(robot, s["reference"], KP, KV)
    out.append(Variant("simulate", simulate_run(s, integrator, t_final, public), lambda _: ()))
    if public is not None:
        out.append(
            Variant(
                "simulate, hand law",
                simulate_run(s, integrator, t_final, hand_law(s)),
                lambda _: (),
                note="simulate given the hand loop's law function: the simulator's own cost",
            )
        )
    return out


def breakdown(bench: Benchmark) -> None:
    """Where the time goes: one closed-loop evaluation of the Panda under PD + gravity, in its
    parts, each part's ways timed side by side (per call, short batches)."""
    s = scenario("panda", "PD + gravity")
    robot = s["robot"]
    model, data = robot.model, robot.data
    public = PDGravityCompensation(robot, s["offset"], s["kp"], s["kv"])
    law = hand_law(s)
    rng = np.random.default_rng(0)
    states = [(s["q0"] + rng.uniform(-0.05, 0.05, robot.nq), rng.uniform(-0.5, 0.5, robot.nv))]
    force = -np.diag(robot.force_elements.damping) * states[0][1]
    block = np.tile(robot.aba(*states[0], force), (BLOCK, 1))
    fast, deferred = closed_loop(robot, public, None, None, defer=True)
    tested, _ = closed_loop(robot, public, None, None)
    plain, _ = closed_loop(robot, law, None, None)
    world, hypot = pin.Convention.WORLD, math.hypot
    timing = (
        None
        if bench.tiny
        else Settings(repeats=31 if bench.quick else 101, batch_ns=200_000, warmup_ns=2_000_000)
    )

    def both(f: Callable[..., tuple[np.ndarray, np.ndarray]]) -> Callable[..., np.ndarray]:
        return lambda q, v: np.concatenate(f(0.0, q, v))

    parts = {
        "articulated-body algorithm": [
            Variant("pin.aba, WORLD", lambda q, v: pin.aba(model, data, q, v, force, world), tuple),
            Variant(
                "pin.aba, default (LOCAL)", lambda q, v: pin.aba(model, data, q, v, force), tuple
            ),
        ],
        "PD + gravity law": [
            Variant("hand law", lambda q, v: law(0.0, q, v), tuple),
            Variant("PDGravityCompensation()", lambda q, v: public(0.0, q, v), tuple),
            Variant(
                "PDGravityCompensation.unchecked", lambda q, v: public.unchecked(0.0, q, v), tuple
            ),
        ],
        "range test of one acceleration": [
            Variant(
                "math.hypot(*a.tolist()) <= 1e100",
                lambda a: float(hypot(*a.tolist()) <= 1e100),
                lambda state: (block[0],),
            ),
            Variant(
                f"block test of {BLOCK} samples (one product)",
                lambda A: float(A.ravel().dot(A.ravel()) <= SQUARED_MAGNITUDE),
                lambda state: (block,),
                note=f"divide by {BLOCK} for one sample's share",
            ),
        ],
        "closed-loop evaluation": [
            Variant("hand loop's f", both(hand_dynamics(s)), tuple),
            Variant("simulate, PDGravityCompensation, test deferred", both(fast), tuple),
            Variant("simulate, PDGravityCompensation, tested", both(tested), tuple),
            Variant("simulate, hand law (read-only q, v, output test)", both(plain), tuple),
        ],
    }
    assert deferred
    for part, variants in parts.items():
        bench.case("where the time goes", part, variants, states, settings=timing, robot="panda")


def settings(quick: bool) -> Settings:
    """One run is a whole simulation (ms to tens of ms): one call per batch, many rounds."""
    if quick:
        return Settings(repeats=5, batch_ns=1, warmup_ns=30_000_000)
    return Settings(repeats=31, batch_ns=1, warmup_ns=300_000_000)


def _rates(case: dict[str, Any], steps: int, t_final: float) -> None:
    for variant in case["variants"]:
        seconds = variant["median_ns"] * 1e-9
        variant["steps_per_s"] = steps / seconds
        variant["real_time_factor"] = t_final / seconds
        variant["p95_real_time_factor"] = t_final / (variant["p95_ns"] * 1e-9)


@harness.runner(NAME, settings)
def run(bench: Benchmark, robots: Sequence[str] = ("panda", "planar_2r_point_mass")) -> None:
    t_final = 0.05 if bench.tiny else 0.25 if bench.quick else 2.0
    steps = round(t_final / DT)
    laws = {"panda": ("no torque", "PD + gravity", "computed torque")}
    cases = [
        (name, law, integrator)
        for name in robots
        for law in laws.get(name, ("computed torque",))
        for integrator in INTEGRATORS
    ]
    with warnings.catch_warnings():
        # the falling Panda leaves its joint ranges: "warn" still does its work, silently
        warnings.simplefilter("ignore", pinarm.LimitWarning)
        for name, law, integrator in cases:
            s = scenario(name, law)
            variants = variants_of(s, integrator, t_final)
            peers = law == "no torque" and integrator == "semi_implicit_euler"
            if peers:
                variants += mujoco_variants(s, t_final)
            case = bench.case(
                integrator,
                f"{name}, {law}",
                variants,
                [()],
                # the falling arm is chaotic: MuJoCo's rounding (and aba's other convention)
                # differs by 1e-8 after 2 s
                rtol=1e-6 if law == "no torque" else harness.RTOL,
                law=law,
                robot=name,
                nv=s["robot"].nv,
                dt=DT,
                steps=steps,
                simulated_s=t_final,
            )
            _rates(case, steps, t_final)
            if name != "panda" or law == "computed torque":
                continue
            bench.target(
                f"simulate ÷ hand loop, Panda, {law}, {integrator}",
                harness.find_variant(case, "simulate")["ratio"],
                "<=",
                RATIO_TARGET,
                family=f"simulate ÷ hand loop, Panda (≤ {RATIO_TARGET:g}×)",
            )
            if law == "no torque" and integrator == "semi_implicit_euler":
                bench.target(
                    "Panda real-time factor, no torque, semi-implicit Euler, 1 ms",
                    harness.find_variant(case, "simulate")["real_time_factor"],
                    ">=",
                    RTF_TARGET,
                    note="simulated seconds per wall-clock second, median run",
                    family=f"Panda real-time factor, no torque (≥ {RTF_TARGET:g}×)",
                )
        if "panda" in robots:
            s = scenario("panda", "PD + gravity")
            law = hand_law(s)
            variants = [
                Variant("hand loop", hand_loop(s, "semi_implicit_euler", t_final), lambda _: ())
            ]
            variants += [
                Variant(
                    f"limits={policy!r}",
                    simulate_run(s, "semi_implicit_euler", t_final, law, policy),
                    lambda _: (),
                )
                for policy in POLICIES
            ]
            case = bench.case(
                "limits policies",
                "panda, PD + gravity",
                variants,
                [()],
                law="PD + gravity",
                robot="panda",
                nv=s["robot"].nv,
                dt=DT,
                steps=steps,
                simulated_s=t_final,
            )
            _rates(case, steps, t_final)
        if "panda" in robots:
            breakdown(bench)
    bench.notes.append(
        "Each timed call is one whole simulation of "
        f"{t_final:g} s at dt = {DT * 1e3:g} ms ({steps} steps); median over the rounds. "
        "The hand loop stores q, v, a and tau per step, as simulate does; simulate's tip "
        "positions and energies are computed when first read, which these runs never do."
    )


def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    out = ["## Simulation (`benchmarks/simulation.py`)\n"]
    out.append(
        "One whole simulation at dt = 1 ms, median over interleaved rounds: "
        "`pinarm.sim.simulate` against the same closed loop written by hand with the same "
        "Pinocchio calls (`pin.aba` with the URDF damping, `pin.integrate`, the law), storing "
        "q, v, a and tau. `simulate, hand law`: simulate given the hand loop's law function, "
        "so the difference is the simulator's own; `simulate`: with pinarm's controller.\n"
    )
    rows = []
    for case in data["cases"]:
        if case["group"] not in INTEGRATORS:
            continue
        hand = harness.find_variant(case, "hand loop")
        sim = harness.find_variant(case, "simulate")
        own = _variant(case, "simulate, hand law")
        default = _variant(case, "hand loop, default aba")
        rows.append(
            [
                f"`{case['robot']}`",
                case["law"],
                case["group"],
                fmt(hand["median_ns"] / case["steps"]),
                fmt(sim["median_ns"] / case["steps"]),
                ratio(sim["ratio"]),
                "—" if own is None else ratio(own["ratio"]),
                "—" if default is None else ratio(default["ratio"]),
                f"{sim['real_time_factor']:.0f}×",
                f"{hand['real_time_factor']:.0f}×",
            ]
        )
    out.append(
        harness.markdown_table(
            [
                "robot",
                "law",
                "integrator",
                "hand loop / step",
                "simulate / step",
                "simulate ÷ hand",
                "simulate (hand law) ÷ hand",
                "hand (default aba) ÷ hand",
                "simulate RTF",
                "hand RTF",
            ],
            rows,
            "lllrrrrrrr",
        )
    )
    falling = next(
        (
            c
            for c in data["cases"]
            if c.get("law") == "no torque" and c["group"] == "semi_implicit_euler"
        ),
        None,
    )
    if falling is not None:
        out.append(
            "\nThe Panda with no torque, semi-implicit Euler, beside MuJoCo on the same URDF "
            "(`benchmarks/peer_models.py`; final states agree to 1e-6 after the chaotic fall, "
            "to 1e-14 over the first 0.25 s):\n"
        )
        out.append(
            harness.markdown_table(
                ["variant", "µs/step", "real time", "÷ hand loop"],
                [
                    [
                        v["name"],
                        fmt(v["median_ns"] / falling["steps"]),
                        f"{v['real_time_factor']:.0f}×",
                        ratio(v["ratio"]),
                    ]
                    for v in falling["variants"]
                ],
                "lrrr",
            )
        )
    policies = next((c for c in data["cases"] if c["group"] == "limits policies"), None)
    if policies is not None:
        out.append(
            "\n`limits=` policies, Panda under PD + gravity (the law as a plain function), "
            "semi-implicit Euler:\n"
        )
        out.append(
            harness.markdown_table(
                ["variant", "per step", "÷ hand loop"],
                [
                    [v["name"], fmt(v["median_ns"] / policies["steps"]), ratio(v["ratio"])]
                    for v in policies["variants"]
                ],
                "lrr",
            )
        )
    parts = [c for c in data["cases"] if c["group"] == "where the time goes"]
    if parts:
        out.append(
            "\nWhere the time goes: one closed-loop evaluation of the Panda under PD + gravity, "
            "in its parts (per call, median over interleaved rounds, each part's ways side by "
            "side):\n"
        )
        out.append(
            harness.markdown_table(
                ["part", "way", "per call", "÷ first"],
                [
                    [c["subject"], v["name"], _per_call(v), ratio(v["ratio"])]
                    for c in parts
                    for v in c["variants"]
                ],
                "llrr",
            )
        )
    out.append(harness.targets_section(data, _statements(data), over="cases"))
    return "\n".join(out)


def _per_call(variant: dict[str, Any]) -> str:
    text = harness.fmt_ns(variant["median_ns"])
    if variant["name"].startswith("block test"):
        return f"{text} ({harness.fmt_ns(variant['median_ns'] / BLOCK)} per sample)"
    return text


def _variant(case: dict[str, Any], name: str) -> dict[str, Any] | None:
    return next((v for v in case["variants"] if v["name"] == name), None)


def _statements(data: dict[str, Any]) -> list[str]:
    fmt = harness.fmt_ns
    lines = []
    for case in data["cases"]:
        if case.get("law") != "no torque" or case["group"] != "semi_implicit_euler":
            continue
        sim = harness.find_variant(case, "simulate")
        hand = harness.find_variant(case, "hand loop")
        lines.append(
            f"- Panda, no torque, semi-implicit Euler: {fmt(sim['median_ns'] / case['steps'])} "
            f"per 1 ms step, {sim['real_time_factor']:.0f}× real time (p95 of the runs "
            f"{sim['p95_real_time_factor']:.0f}×); the hand loop "
            f"{fmt(hand['median_ns'] / case['steps'])} per step."
        )
    public = [
        c for c in data["cases"] if c.get("law") == "PD + gravity" and c["group"] in INTEGRATORS
    ]
    for case in public:
        sim = harness.find_variant(case, "simulate")
        own = harness.find_variant(case, "simulate, hand law")
        extra = (sim["median_ns"] - own["median_ns"]) / case["steps"]
        lines.append(
            f"- PD + gravity, {case['group']}: simulate with `PDGravityCompensation` takes "
            f"{sim['ratio']:.2f}× the hand loop, given the hand loop's own law as a plain "
            f"function {own['ratio']:.2f}× ({fmt(abs(extra))} per step "
            f"{'less' if extra < 0 else 'more'} with the public controller: its unchecked entry "
            "skips the read-only flags and the output test a plain function gets)."
        )
    lines.append(
        "- What simulate does per evaluation beyond the hand loop: it calls a pinarm controller "
        "through its `unchecked` entry (no input checks, no read-only flags, no output test; "
        "a plain function gets read-only q and v, two `setflags`, and its output tested), "
        "range-tests the acceleration (one `math.hypot`; under semi-implicit Euler with "
        "pinarm's own code, one product per block of 256 samples instead), and goes through "
        "the integrator's step function; after the run, one vectorised pass over the samples "
        "for the limits. Tip positions and energies are not computed unless read. The "
        "absolute rates depend on the machine's load (the load averages above): the hand "
        "loop's own real-time factor is the ceiling of any Python loop of these calls in the "
        "same run."
    )
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
