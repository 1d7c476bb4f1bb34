"""A peer: Robotics Toolbox for Python's inverse dynamics against pinarm's and Pinocchio's.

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
from benchmarks import harness
from benchmarks.batch import batch_states, pin_loop
from benchmarks.harness import Benchmark, Settings, Variant
from pinarm.closed_form import MODULES

NAME = "peer"
ROBOTS = ("planar_2r_point_mass", "planar_2r")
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


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = ROBOTS) -> None:
    quick = bench.quick
    rtb, why = harness.optional("roboticstoolbox")
    if rtb is None:
        bench.notes.append(f"peer benchmark skipped: {why}")
        return
    batch_settings = Settings(repeats=3 if quick else 9, batch_ns=1, warmup_ns=1)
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
        batch = [batch_states(robot, N_BATCH if not quick else N_BATCH // 5, seed=7)]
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
def report(data: dict[str, Any]) -> str:
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    out = ["## A peer: Robotics Toolbox for Python (`benchmarks/peer.py`)\n"]
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    single = [c for c in data["cases"] if c["group"] == "rnea"]
    if not single:
        return "\n".join(out)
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
    out.append(harness.targets_section(data, lines))
    return "\n".join(out)


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
