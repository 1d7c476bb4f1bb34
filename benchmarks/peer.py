"""Peers: MuJoCo, Drake and the Robotics Toolbox against pinarm and raw Pinocchio.

**The Panda and the UR5** (issue 13, goal 5), every library reading the same URDF
(:mod:`benchmarks.peer_models`: geometry and mimic tags stripped, URDF damping applied alike).
Before timing, each peer's rnea, M and g are compared with pinarm's on random states: MuJoCo
and Drake must agree to 1e-12 (relative) or the benchmark stops; the Robotics Toolbox's
disagreement on the Panda (its ``rne``, ``inertia`` and ``gravload`` mishandle the joints below
the fixed hand link, whose two fingers are sibling branches) is measured and shown, then checked
to vanish with massless fingers (``peer_models.massless_robot``: the same URDF with the finger
links' mass and inertia zeroed, for pinarm and RTB alike). Timed side by side per call: ``pin``
(+ the force elements), ``robot.*``, MuJoCo (``mj_inverse`` / ``mj_crb`` + ``mj_fullM``, state
copied into ``MjData``), Drake (``CalcInverseDynamics`` with the force elements' contribution,
``CalcMassMatrix``, ``CalcGravityGeneralizedForces``) and RTB (on the UR5, and on the Panda with
massless fingers, where it agrees); then a batch of 10⁴ states: ``robot.rnea(Q, V, A)``
(``rneaInParallel``) and Python loops of ``pin.rnea``, MuJoCo and Drake (RTB's URDF robots
compute in Python, milliseconds per state: left out of the batch).

**The planar arms: Robotics Toolbox DH models.**

For planar_2r_point_mass and planar_2r, an ``rtb.DHRobot`` of ``RevoluteDH`` links is built from
the robot's Pinocchio model: standard DH with a_i the link lengths (joint to joint, the last to
the tip frame), α = d = 0; each link's mass, centre of mass (expressed in the DH frame at the
link's distal end: r = c − (a, 0, 0)) and rotational inertia about the centre of mass (the DH
link frame has the axes of the Pinocchio joint frame). pinarm's planar arms have their joints
about +z and gravity along −y, while RTB's default gravity is (0, 0, −9.81): the DH robot's
``gravity`` is set to the pinarm robot's. planar_2r has no gravity by default (MLS eq. 4.11);
here it is loaded with gravity (0, −9.81, 0) so that the comparison covers the gravity terms.

Before timing, ``rne`` must give pin.rnea's τ to 1e-10 (relative) on random states: otherwise the
benchmark stops. Timed side by side: ``pin.rnea``, ``robot.rnea``, RTB's ``rne`` (its C extension
frne, with the Python argument handling around it) and ``rne_python`` (its pure-Python
recursion); then a batch of 10⁴ states, for which RTB's ``rne`` takes (N, n) arrays in one call.
Target: robot.rnea ≥ 10× faster than the peer's rne.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness, peer_models
from benchmarks.batch import batch_states, pin_loop, row_loop
from benchmarks.harness import Benchmark, Settings, Variant
from pinarm.closed_form import MODULES

NAME = "peer"
ROBOTS = ("planar_2r_point_mass", "planar_2r")
ARMS = peer_models.ROBOTS
AGREE = 1e-12
PEERS = {"mujoco": "MuJoCo", "drake": "Drake", "rtb": "RTB"}
GRAVITY = (0.0, -9.81, 0.0)
TARGET = 10.0
N_BATCH = 10_000


def dh_robot(robot: pinarm.Robot, rtb: Any) -> Any:
    """The RTB DHRobot of a planar serial arm (joints about +z, links along x)."""
    model = robot.model
    links = []
    n = model.njoints - 1
    for j in range(1, model.njoints):
        placement = model.jointPlacements[j]
        if not np.allclose(placement.rotation, np.eye(3)) or model.joints[j].shortname() != (
            "JointModelRZ"
        ):
            raise ValueError(f"{robot.name}: joint {j} is not a revolute z joint aligned with x")
        if j < n:
            nxt = model.jointPlacements[j + 1].translation
        else:
            tip = model.frames[model.getFrameId(robot.tip)]
            nxt = tip.placement.translation
        if abs(nxt[1]) > 1e-15 or abs(nxt[2]) > 1e-15:
            raise ValueError(f"{robot.name}: link {j} does not lie along x")
        a = float(nxt[0])
        inertia = model.inertias[j]
        r = np.array(inertia.lever) - np.array([a, 0.0, 0.0])
        links.append(
            rtb.RevoluteDH(
                a=a,
                alpha=0.0,
                d=0.0,
                m=float(inertia.mass),
                r=r,
                I=np.array(inertia.inertia),
                Jm=0.0,
                G=1.0,
                B=0.0,
                Tc=[0.0, 0.0],
            )
        )
    dh = rtb.DHRobot(links, name=robot.name)
    dh.gravity = robot.gravity
    return dh


def frne_core(dh: Any) -> Variant | None:
    """RTB's C function frne alone, with the arguments that DHRobot.rne prepares, made once."""
    try:
        from roboticstoolbox.robot.frne import frne
    except ImportError:
        return None
    dh.rne(np.zeros(dh.n), np.zeros(dh.n), np.zeros(dh.n))  # builds dh._frne
    handle = dh._frne
    gravity = np.ascontiguousarray(dh.gravity, dtype=float)
    base = np.ascontiguousarray(dh.base.R, dtype=float)
    fext = np.zeros(6)

    return Variant(
        "rtb frne (C core alone)",
        frne,
        lambda s: (
            handle,
            *(np.ascontiguousarray(x, dtype=float).reshape(1, -1) for x in s),
            gravity,
            base,
            fext,
        ),  # rows of a (1, n) trajectory, as rne passes them
        read=lambda ret, args: np.asarray(ret[0]).reshape(-1),
        note="the C recursion RTB's rne calls, arguments prepared outside the timing",
    )


# --------------------------------------------------------------------- Panda and UR5
def _error(x: np.ndarray, ref: np.ndarray) -> float:
    return float(np.abs(x - ref).max() / max(float(np.abs(ref).max()), 1.0))


def agreement(robot: pinarm.Robot, arm: Any, states: Sequence[tuple]) -> dict[str, float]:
    """Largest relative error of a peer's rnea, M and g against pinarm's over the states."""
    worst = {"rnea": 0.0, "M": 0.0, "g": 0.0}
    for q, v, a in states:
        worst["rnea"] = max(worst["rnea"], _error(arm.rnea(q, v, a), robot.rnea(q, v, a)))
        worst["M"] = max(worst["M"], _error(arm.M(q), robot.M(q)))
        worst["g"] = max(worst["g"], _error(arm.g(q), robot.g(q)))
    return worst


def _per_call(robot: pinarm.Robot, arms: dict[str, Any]) -> dict[str, list[Variant]]:
    model, data, fe = robot.model, robot.data, robot._fe

    def pin_rnea(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        out = pin.rnea(model, data, q, v, a)
        if fe is not None:
            out += fe.force(q, v)
        return out

    out = {
        "rnea": [Variant("robot.rnea", robot.rnea),
                 Variant("pin.rnea" + (" + f_e" if fe else ""), pin_rnea)],
        "M": [Variant("robot.M", robot.M, lambda s: (s[0],)),
              Variant("pin.crba", pin.crba, lambda s: (model, data, s[0]))],
        "g": [Variant("robot.g", robot.g, lambda s: (s[0],)),
              Variant("pin.computeGeneralizedGravity", pin.computeGeneralizedGravity,
                      lambda s: (model, data, s[0]))],
    }  # fmt: skip
    for key, arm in arms.items():
        label = PEERS[key]
        out["rnea"].append(Variant(f"{label} rnea", arm.rnea))
        out["M"].append(Variant(f"{label} M", arm.M, lambda s: (s[0],)))
        out["g"].append(Variant(f"{label} g", arm.g, lambda s: (s[0],)))
    return out


def _batch(robot: pinarm.Robot, arms: dict[str, Any]) -> list[Variant]:
    variants = [
        Variant("loop over pin.rnea (+ f_e)", pin_loop(robot)),
        Variant("robot.rnea(Q, V, A)", robot.rnea, note="rneaInParallel, default threads"),
    ]
    for key, arm in arms.items():
        if key != "rtb":  # RTB's rne on (N, n) arrays loops in Python over ms-long rows
            variants.append(Variant(f"loop over {PEERS[key]} rnea", row_loop(arm.rnea)))
    return variants


def arms(bench: Benchmark, folder: Any) -> None:
    """The Panda and the UR5 in every peer: agreement first, then per call and batch timings."""
    loaded = {}
    for key, module, make in (
        ("mujoco", "mujoco", peer_models.mujoco_arm),
        ("drake", "pydrake", peer_models.drake_arm),
        ("rtb", "roboticstoolbox", peer_models.rtb_arm),
    ):
        found, why = harness.optional(module)
        if found is None:
            bench.notes.append(f"{PEERS[key]} left out: {why}")
        else:
            loaded[key] = make
    n = 100 if bench.tiny else 2_000 if bench.quick else N_BATCH
    batch_settings = Settings(repeats=1 if bench.tiny else 3 if bench.quick else 7, batch_ns=1,
                              warmup_ns=1)  # fmt: skip
    table: dict[str, dict[str, dict[str, float]]] = {}
    for robot, states in bench.robots(ARMS, (5, 25), seed=9):
        name = robot.name
        peers = {key: make(robot) for key, make in loaded.items()}
        table[name] = {key: agreement(robot, arm, states) for key, arm in peers.items()}
        timed = dict(peers)
        if name == "panda" and "rtb" in peers:
            light = peer_models.massless_robot(robot, peer_models.FINGERS, folder)
            rtb_light = peer_models.rtb_arm(robot, peer_models.FINGERS)
            table[name]["rtb, massless fingers"] = agreement(light, rtb_light, states)
            del timed["rtb"]
            for op, variants in _per_call(light, {"rtb": rtb_light}).items():
                bench.case(f"arm {op}", f"{name}, massless fingers", variants, states,
                           rtol=AGREE, nv=robot.nv)  # fmt: skip
        for key, errors in table[name].items():
            if key != "rtb" and max(errors.values()) > AGREE:
                raise harness.VerificationError(
                    f"peer/{name}: {key} disagrees with pinarm: {errors} (relative, > {AGREE:g})"
                )
        for op, variants in _per_call(robot, timed).items():
            bench.case(f"arm {op}", name, variants, states, rtol=AGREE, nv=robot.nv)
        Q, V, A = batch_states(robot, n, seed=10)
        case = bench.case(
            "arm batch rnea", name, _batch(robot, timed), [(Q, V, A)], rtol=AGREE,
            settings=batch_settings, nv=robot.nv, n_states=n,
        )  # fmt: skip
        for v in case["variants"]:
            v["per_state_ns"] = v["median_ns"] / n
    for name, peers in table.items():
        for key, errors in peers.items():
            if key == "rtb" and name == "panda":
                continue  # its known disagreement, shown in the report with its cause
            label = PEERS.get(key, "RTB (massless fingers)")
            bench.target(
                f"{label} ↔ pinarm, rnea/M/g, {name}",
                max(errors.values()),
                "<=",
                AGREE,
                family="peers agree with pinarm (largest relative error of rnea, M, g)",
                unit="",
            )
    bench.extra["agreement"] = table


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = ROBOTS) -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        arms(bench, folder)
    planar(bench, robots)


def planar(bench: Benchmark, robots: Sequence[str]) -> None:
    """The planar arms against RTB's DH models."""
    quick = bench.quick
    rtb, why = harness.optional("roboticstoolbox")
    if rtb is None:
        bench.notes.append(f"RTB's planar DH comparison skipped: {why}")
        return
    batch_settings = Settings(
        repeats=1 if bench.tiny else 3 if quick else 9, batch_ns=1, warmup_ns=1
    )
    for robot, states in bench.robots(robots, (5, 25), seed=6, gravity=GRAVITY):
        name = robot.name
        dh = dh_robot(robot, rtb)
        model, data = robot.model, robot.data
        core = frne_core(dh)
        bench.case(
            "rnea",
            name,
            [
                Variant("pin.rnea", pin.rnea, lambda s, m=model, d=data: (m, d, *s)),
                Variant("robot.rnea", robot.rnea),
                Variant("rtb rne", dh.rne, note="DHRobot.rne: C extension frne"),
                Variant("rtb rne_python", dh.rne_python, note="DHRobot.rne_python: pure Python"),
                *([core] if core is not None else []),
            ],
            states,
            nv=robot.nv,
            gravity=list(GRAVITY),
        )
        case = bench.get("rnea", name)
        peer = harness.find_variant(case, "rtb rne")["median_ns"]
        ours = harness.find_variant(case, "robot.rnea")["median_ns"]
        bench.target(
            f"rtb rne ÷ robot.rnea, {name}",
            peer / ours,
            ">=",
            TARGET,
            family="`robot.rnea` ≥ 10× faster than RTB's `rne`",
        )
        size = 100 if bench.tiny else N_BATCH // 5 if quick else N_BATCH
        batch = [batch_states(robot, size, seed=7)]
        module, p, gravity = MODULES[name], robot.parameters, robot.gravity
        bench.case(
            "batch rnea",
            name,
            [
                Variant("loop over pin.rnea", pin_loop(robot)),
                Variant("rtb rne on (N, n) arrays", dh.rne, note="one call, frne loops in C"),
                Variant(
                    "closed form (numpy, vectorized)",
                    module.rnea,
                    lambda s, p=p, gravity=gravity: (*s, p, gravity),
                ),
            ],
            batch,
            settings=batch_settings,
            nv=robot.nv,
            n_states=len(batch[0][0]),
        )
    bench.extra["rtb_version"] = getattr(rtb, "__version__", None)


# ------------------------------------------------------------------------------ report
def _arms_report(data: dict[str, Any]) -> list[str]:
    fmt = harness.fmt_ns
    table = data.get("extra", {}).get("agreement")
    if not table:
        return []
    v = data["versions"]
    out = [
        "### The Panda and the UR5: MuJoCo, Drake, the Robotics Toolbox\n",
        f"MuJoCo {v.get('mujoco')}, Drake {v.get('drake')}, roboticstoolbox-python "
        f"{v.get('roboticstoolbox-python')}, each reading example-robot-data's URDF with its "
        "meshes and mimic tag stripped and the URDF damping applied alike "
        "(`benchmarks/peer_models.py`). Largest relative error against pinarm "
        "(max|x − pinarm| ÷ max(max|pinarm|, 1)) over the random states, before any timing:\n",
    ]
    rows = []
    for robot, peers in table.items():
        for peer, errors in peers.items():
            rows.append([f"`{robot}`", peer, *(f"{errors[k]:.1e}" for k in ("rnea", "M", "g"))])
    out.append(harness.markdown_table(["robot", "peer", "rnea", "M", "g"], rows, "llrrr"))
    panda = table.get("panda", {})
    if "rtb" in panda:
        light = panda.get("rtb, massless fingers", {})
        out.append(
            f"\nRTB gets the Panda wrong by {100 * min(panda['rtb'].values()):.1f}–"
            f"{100 * max(panda['rtb'].values()):.1f} % of the largest entry: its `rne`, "
            "`inertia` and "
            "`gravload` mishandle joints below a fixed link when the tree branches there, and "
            "the Panda's fixed hand carries two sibling finger branches. With the finger links "
            "massless (the same URDF with their mass and inertia zeroed, loaded by pinarm and "
            "RTB alike) it agrees to "
            f"{max(light.values()):.0e}, so the error is the fingers' inertia handled in the "
            "wrong frame, not the arm. On the UR5 (a plain chain) RTB agrees to rounding. "
            "MuJoCo and Drake agree with pinarm to rounding on both arms.\n"
        )
    out.append("Median per call (ratio to the raw Pinocchio call):\n")
    rows = []
    for c in data["cases"]:
        if not c["group"].startswith("arm ") or c["group"] == "arm batch rnea":
            continue
        raw = c["variants"][1]["median_ns"]
        cells = [
            f"{v['name']} {fmt(v['median_ns'])} ({v['median_ns'] / raw:.2f}×)"
            for v in c["variants"]
        ]
        rows.append([c["group"].removeprefix("arm "), f"`{c['subject']}`", "; ".join(cells)])
    out.append(harness.markdown_table(["op", "robot", "per call"], rows, "lll"))
    batches = [c for c in data["cases"] if c["group"] == "arm batch rnea"]
    if batches:
        out.append(f"\nA batch of {batches[0]['n_states']:,} states, time per state:\n")
        rows = []
        for c in batches:
            loop = c["variants"][0]["per_state_ns"]
            cells = [
                f"{v['name']} {fmt(v['per_state_ns'])} ({loop / v['per_state_ns']:.1f}×)"
                for v in c["variants"]
            ]
            rows.append([f"`{c['subject']}`", "; ".join(cells)])
        out.append(harness.markdown_table(["robot", "per state (speed-up over the pin loop)"],
                                          rows, "ll"))  # fmt: skip
    return out


def report(data: dict[str, Any]) -> str:
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    out = ["## Peers: MuJoCo, Drake, the Robotics Toolbox (`benchmarks/peer.py`)\n"]
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    out += _arms_report(data)
    single = [c for c in data["cases"] if c["group"] == "rnea"]
    if not single:
        out.append(harness.targets_section(data, over="cases"))
        return "\n".join(out)
    out.append("\n### The planar arms: RTB's DH models\n")
    out.append(
        f"roboticstoolbox-python {data['versions'].get('roboticstoolbox-python')}: a DH model "
        "(`rtb.DHRobot` of `RevoluteDH` links) built from each robot's Pinocchio model with the "
        "same masses, centres of mass and inertias, and RTB's gravity set to (0, −9.81, 0) "
        "(the planar arms' joints are about +z; RTB's default is −z; planar_2r is loaded with "
        "this gravity instead of its default zero). Its `rne` agreed with `pin.rnea` to 1e-10 "
        f"on {single[0]['verified']['states']} random states before timing. Median per call, "
        "ratio to `pin.rnea`:\n"
    )
    names = [v["name"] for v in single[0]["variants"]]
    rows = []
    for c in single:
        by = {v["name"]: v for v in c["variants"]}
        row = [f"`{c['subject']}`"]
        for n in names:
            v = by[n]
            row.append(fmt(v["median_ns"]) + ("" if n == "pin.rnea" else f" ({ratio(v['ratio'])})"))
        rows.append(row)
    out.append(
        harness.markdown_table(["robot", *[f"`{n}`" for n in names]], rows, "l" + "r" * len(names))
    )
    batches = [c for c in data["cases"] if c["group"] == "batch rnea"]
    if batches:
        n = batches[0].get("n_states")
        out.append(
            f"\nA batch of {n:,} states, time per state (speed-up over the pin.rnea loop):\n"
        )
        names = [v["name"] for v in batches[0]["variants"]]
        rows = []
        for c in batches:
            row = [f"`{c['subject']}`"]
            for v in c["variants"]:
                per = v["median_ns"] / c["n_states"]
                row.append(
                    fmt(per) + ("" if v is c["variants"][0] else f" ({1 / v['ratio']:.1f}×)")
                )
            rows.append(row)
        out.append(harness.markdown_table(["robot", *names], rows, "l" + "r" * len(names)))
    lines = []
    for c in single:
        by = {v["name"]: v["median_ns"] for v in c["variants"]}
        lines.append(
            f"- `{c['subject']}`: RTB's `rne` takes {fmt(by['rtb rne'])}, "
            f"{by['rtb rne'] / by['robot.rnea']:.1f}× `robot.rnea` and "
            f"{by['rtb rne'] / by['pin.rnea']:.1f}× `pin.rnea`; its pure-Python `rne_python` "
            f"{fmt(by['rtb rne_python'])}."
            + (
                f" RTB's C recursion alone (`frne`, arguments prepared beforehand) takes "
                f"{fmt(by['rtb frne (C core alone)'])}: the rest of its `rne`, "
                f"{fmt(by['rtb rne'] - by['rtb frne (C core alone)'])}, is the Python around it "
                "(symbolic-input tests, getvector on q, qd, qdd, ascontiguousarray copies, "
                "gravity, base rotation, fext, reshaping), as most of robot.rnea's time is its "
                "input checks."
                if "rtb frne (C core alone)" in by
                else ""
            )
            + (
                f" For {TARGET:g}×, `robot.rnea` would have to take {fmt(by['rtb rne'] / TARGET)}"
                f" or less: that is {fmt(by['rtb rne'] / TARGET - by['pin.rnea'])} on top of "
                f"`pin.rnea` for the checks and the method frame, which cost "
                f"{fmt(by['robot.rnea'] - by['pin.rnea'])} (see the first section)."
                if by["rtb rne"] / by["robot.rnea"] < TARGET
                else ""
            )
        )
    out.append(harness.targets_section(data, lines, over="cases"))
    return "\n".join(out)


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
