"""Robot's validated dynamics against the raw Pinocchio calls on the same model and data.

For every bundled robot and for ur5 and panda: ``robot.rnea``, ``robot.M``, ``robot.C`` and
``robot.g`` against what they wrap, timed side by side:

* rnea: ``pin.rnea(model, data, q, v, a)`` (plus ``robot.force_elements.force(q, v)`` for a robot
  with force elements, which ``robot.rnea`` adds: like with like);
* M: ``pin.crba`` plus the symmetrization that gives the same matrix (crba fills only the upper
  triangle), done the way Robot does it;
* C: ``pin.computeCoriolisMatrix``; g: ``pin.computeGeneralizedGravity``.

Robots with force elements (two_mass_elastic; panda, whose URDF declares joint damping) get a
second rnea case, ``rnea (rigid)``, with a copy of the robot that has none, so that the pure
cost of the wrapper shows. The costs of the wrapper's parts (each input check, the method call,
the symmetrization, the force elements) are timed on their own.

Targets: wrapper ≤ 1.3× raw for rnea, ≤ 1.5× raw for M.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Variant
from pinarm import validation
from pinarm.force_elements import assemble

NAME = "dynamics"
BUNDLED = (
    "planar_2r_point_mass",
    "planar_2r",
    "pendubot",
    "elbow_3r",
    "scara",
    "prr",
    "two_mass_elastic",
    "spherical_pendulum",
)
ROBOTS = (*BUNDLED, "ur5", "panda")
RNEA_TARGET = 1.3
M_TARGET = 1.5


def rigid_copy(robot: pinarm.Robot) -> pinarm.Robot:
    """The same model and metadata without force elements (benchmark use only)."""
    return pinarm.Robot(robot.model.copy(), robot.info, assemble((), (), robot.nv))


def raw_symmetrizer(nv: int):
    """crba + symmetrization as Robot does it: element copies for nv ≤ 3, a masked copy above."""
    pairs = [(i, j) for j in range(nv) for i in range(j + 1, nv)]
    if len(pairs) <= 3:

        def symmetrize(M: np.ndarray) -> np.ndarray:
            for i, j in pairs:
                M[i, j] = M[j, i]
            return M

    else:
        mask = np.tril(np.ones((nv, nv), dtype=bool), -1)

        def symmetrize(M: np.ndarray) -> np.ndarray:
            np.copyto(M, M.T, where=mask)
            return M

    return symmetrize


def raw_functions(robot: pinarm.Robot) -> dict[str, Variant]:
    """The raw Pinocchio variants of rnea, M, C, g for a robot (same model and data)."""
    model, data = robot.model, robot.data
    fe = None if robot.force_elements.empty else robot.force_elements
    symmetrize = raw_symmetrizer(robot.nv)
    crba = pin.crba

    def crba_symmetric(q: np.ndarray) -> np.ndarray:
        return symmetrize(crba(model, data, q))

    if fe is None:
        rnea = Variant("pin.rnea", pin.rnea, lambda s: (model, data, *s))
    else:
        force = fe.force
        rnea_ = pin.rnea

        def rnea_fe(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
            out = rnea_(model, data, q, v, a)
            out += force(q, v)
            return out

        rnea = Variant(
            "pin.rnea + f_e",
            rnea_fe,
            note="pin.rnea plus the force elements (numpy), as robot.rnea adds them",
        )
    return {
        "rnea": rnea,
        "M": Variant(
            "pin.crba + symmetrize",
            crba_symmetric,
            lambda s: (s[0],),
            note="crba fills the upper triangle; the lower one is copied from it",
        ),
        "C": Variant(
            "pin.computeCoriolisMatrix", pin.computeCoriolisMatrix, lambda s: (model, data, *s[:2])
        ),
        "g": Variant(
            "pin.computeGeneralizedGravity",
            pin.computeGeneralizedGravity,
            lambda s: (model, data, s[0]),
        ),
    }


def wrapper_functions(robot: pinarm.Robot) -> dict[str, Variant]:
    return {
        "rnea": Variant("robot.rnea", robot.rnea),
        "M": Variant("robot.M", robot.M, lambda s: (s[0],)),
        "C": Variant("robot.C", robot.C, lambda s: s[:2]),
        "g": Variant("robot.g", robot.g, lambda s: (s[0],)),
    }


class _Probe:
    """A method with the wrapper's signature that does nothing: the cost of the call itself."""

    def rnea(self, q: Any, v: Any, a: Any) -> Any:
        return q


def check_costs(bench: Benchmark, robot: pinarm.Robot, state: tuple) -> None:
    """Time the parts of the wrapper on their own (not verified: they compute parts)."""
    q, v, _ = state
    n = robot.nv
    M = robot.M(q)
    probe = _Probe()
    variants = [
        Variant(
            "validation.vector(q)",
            validation.vector,
            lambda s: (q, n, "q"),
            note="the whole fast path for a float64 vector of the right shape",
        ),
        Variant(
            "robot._q(q)",
            robot._q,
            lambda s: (q,),
            note="vector() plus the normalization test for nq != nv",
        ),
        Variant(
            "type/dtype/shape tests",
            _type_tests,
            lambda s: (q, n),
            note="type(x) is ndarray, dtype is float64, shape == (n,)",
        ),
        Variant(
            "math.isfinite(sum(x.tolist()))",
            _finite_sum,
            lambda s: (q,),
            note="a finiteness test through a Python list",
        ),
        Variant(
            "x.dot(x) <= 1e200",
            _finite_dot,
            lambda s: (q,),
            note="a finiteness and magnitude test through one BLAS call",
        ),
        Variant(
            "math.hypot(*x.tolist()) <= 1e100",
            _finite_hypot,
            lambda s: (q,),
            note="finiteness and magnitude through a Python list (NaN and inf fail)",
        ),
        Variant(
            "np.isfinite(x).all()",
            _finite_numpy,
            lambda s: (q,),
            note="the numpy way (two numpy calls)",
        ),
        Variant(
            "method call (3 args, no work)",
            probe.rnea,
            lambda s: (q, v, q),
            note="the Python frame of a wrapper method",
        ),
        Variant(
            "robot._symmetrize(M)",
            robot._symmetrize,
            lambda s: (M,),
            note="mirror crba's upper triangle",
        ),
    ]
    if not robot.force_elements.empty:
        variants.append(
            Variant(
                "force_elements.force(q, v)",
                robot.force_elements.force,
                lambda s: (q, v),
                note="K x + D v (+ F_c sign v), numpy",
            )
        )
    bench.measure("check costs", robot.name, variants, state, nv=n)


def _type_tests(x: Any, n: int) -> bool:
    return type(x) is np.ndarray and x.dtype is validation._FLOAT64 and x.shape == (n,)


def _finite_sum(x: np.ndarray) -> bool:
    return math.isfinite(sum(x.tolist()))


def _finite_hypot(x: np.ndarray) -> bool:
    return math.hypot(*x.tolist()) <= 1e100


def _finite_dot(x: np.ndarray) -> bool:
    return bool(x.dot(x) <= 1e200)


def _finite_numpy(x: np.ndarray) -> bool:
    return bool(np.isfinite(x).all())


def run(
    quick: bool = False,
    results_dir: Path | str = harness.RESULTS_DIR,
    robots: Sequence[str] = ROBOTS,
) -> Path:
    bench = Benchmark(NAME, quick=quick)
    n_states = 5 if quick else 20
    for name in robots:
        robot = pinarm.load(name)
        states = harness.robot_states(robot, n_states, seed=1)
        raw, wrapped = raw_functions(robot), wrapper_functions(robot)
        for op in ("rnea", "M", "C", "g"):
            bench.case(op, name, [raw[op], wrapped[op]], states, nv=robot.nv)
        if not robot.force_elements.empty:
            rigid = rigid_copy(robot)
            bench.case(
                "rnea (rigid)",
                name,
                [raw_functions(rigid)["rnea"], Variant("robot.rnea", rigid.rnea)],
                states,
                nv=robot.nv,
                note="a copy of the robot without its force elements",
            )
        ratio_rnea = bench.get("rnea", name)["variants"][1]["ratio"]
        ratio_m = bench.get("M", name)["variants"][1]["ratio"]
        bench.target(
            f"`robot.rnea` ÷ raw, {name}",
            ratio_rnea,
            "<=",
            RNEA_TARGET,
            family="`robot.rnea` ≤ 1.3× the raw pin.rnea",
        )
        bench.target(
            f"`robot.M` ÷ raw, {name}",
            ratio_m,
            "<=",
            M_TARGET,
            family="`robot.M` ≤ 1.5× the raw pin.crba + symmetrization",
        )
    for name in ("planar_2r", "two_mass_elastic", "panda"):
        if name in robots:
            robot = pinarm.load(name)
            check_costs(bench, robot, harness.robot_states(robot, 1, seed=1)[0])
    bench.notes.append(
        "Raw variants run on the robot's own model and data; for robots with force elements "
        "the raw rnea adds them with the same numpy code robot.rnea uses."
    )
    return bench.write(results_dir)


# ------------------------------------------------------------------------------ report
def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    cases = {(c["group"], c["subject"]): c for c in data["cases"]}
    subjects = [c["subject"] for c in data["cases"] if c["group"] == "rnea"]
    out = ["## Robot's dynamics against the raw Pinocchio calls (`benchmarks/dynamics.py`)\n"]
    out.append(
        "Median time per call of the validated `Robot` methods and of the Pinocchio calls "
        "they wrap, on the same model and data, timed side by side (interleaved rounds). "
        "Raw M is `pin.crba` plus the copy of its upper triangle into the lower one; for a "
        "robot with force elements the raw rnea is `pin.rnea` plus the same numpy "
        "`force_elements.force(q, v)` that `robot.rnea` adds.\n"
    )
    rows = []
    for s in subjects:
        row = [f"`{s}`", str(cases[("rnea", s)].get("nv", ""))]
        for op in ("rnea", "M", "C", "g"):
            raw, wrapped = cases[(op, s)]["variants"][:2]
            row += [fmt(raw["median_ns"]), fmt(wrapped["median_ns"]), ratio(wrapped["ratio"])]
        rows.append(row)
    headers = ["robot", "nv"]
    for op in ("rnea", "M", "C", "g"):
        headers += [f"raw {op}", f"robot.{op}", "÷"]
    out.append(harness.markdown_table(headers, rows, "lr" + "rrr" * 4))
    rigid = [c for c in data["cases"] if c["group"] == "rnea (rigid)"]
    if rigid:
        out.append(
            "\nRobots with force elements, rnea without them (a copy of the robot with none), "
            "and what the force elements cost on their own:\n"
        )
        rows = []
        for c in rigid:
            raw, wrapped = c["variants"][:2]
            with_fe = cases[("rnea", c["subject"])]["variants"]
            rows.append(
                [
                    f"`{c['subject']}`",
                    fmt(raw["median_ns"]),
                    fmt(wrapped["median_ns"]),
                    ratio(wrapped["ratio"]),
                    fmt(with_fe[0]["median_ns"]),
                    fmt(with_fe[1]["median_ns"]),
                    ratio(with_fe[1]["ratio"]),
                ]
            )
        out.append(
            harness.markdown_table(
                [
                    "robot",
                    "pin.rnea",
                    "robot.rnea (no f_e)",
                    "÷",
                    "pin.rnea + f_e",
                    "robot.rnea",
                    "÷",
                ],
                rows,
                "lrrrrrr",
            )
        )
    costs = [c for c in data["cases"] if c["group"] == "check costs"]
    if costs:
        out.append("\n### What the wrapper's parts cost\n")
        out.append(
            "Each part timed alone (median per call; the timing loop's own cost, "
            f"{data['settings']['loop_overhead_ns']:.0f} ns per call of a no-op function, "
            "is included in every number):\n"
        )
        names = [v["name"] for v in costs[0]["variants"]]
        extra = [v["name"] for c in costs for v in c["variants"] if v["name"] not in names]
        names += list(dict.fromkeys(extra))
        rows = []
        for name in names:
            row = [f"`{name}`"]
            for c in costs:
                v = next((v for v in c["variants"] if v["name"] == name), None)
                row.append(fmt(v["median_ns"]) if v else "—")
            rows.append(row)
        out.append(
            harness.markdown_table(
                ["part", *[f"{c['subject']} (nv={c.get('nv')})" for c in costs]],
                rows,
                "l" + "r" * len(costs),
            )
        )
        out.append("\n" + _decomposition(cases, costs) + "\n")
    out.append("\n### Targets\n")
    out.append(harness.targets_table(data["targets"]))
    out.append("\n" + _statements(data, cases, subjects) + "\n")
    return "\n".join(out)


def _median(case: dict[str, Any], name: str) -> float:
    return harness.find_variant(case, name)["median_ns"]


def _decomposition(cases: dict, costs: list[dict[str, Any]]) -> str:
    lines = []
    for c in costs:
        s = c["subject"]
        group = "rnea (rigid)" if ("rnea (rigid)", s) in cases else "rnea"
        rnea = cases[(group, s)]["variants"]
        overhead = rnea[1]["median_ns"] - rnea[0]["median_ns"]
        q = _median(c, "robot._q(q)")
        vec = _median(c, "validation.vector(q)")
        call = _median(c, "method call (3 args, no work)")
        predicted = q + 2 * vec + call
        lines.append(
            f"- `{s}`: `robot.rnea` costs {harness.fmt_ns(overhead)} more than the raw call "
            f"({'both without force elements' if group != 'rnea' else 'same work'}). Its "
            f"parts, timed separately: `_q(q)` {harness.fmt_ns(q)} + 2 × `vector()` "
            f"{harness.fmt_ns(vec)} + the method call {harness.fmt_ns(call)} = "
            f"{harness.fmt_ns(predicted)}; the rest is attribute lookups and the force-element "
            "branch inside the method."
        )
    return "\n".join(lines)


def _statements(data: dict[str, Any], cases: dict, subjects: list[str]) -> str:
    rnea = {s: cases[("rnea", s)]["variants"][1]["ratio"] for s in subjects}
    m = {s: cases[("M", s)]["variants"][1]["ratio"] for s in subjects}
    raw_rnea = {s: cases[("rnea", s)]["variants"][0]["median_ns"] for s in subjects}
    extra = {s: cases[("rnea", s)]["variants"][1]["median_ns"] - raw_rnea[s] for s in subjects}
    met_r = [s for s in subjects if rnea[s] <= RNEA_TARGET]
    met_m = [s for s in subjects if m[s] <= M_TARGET]
    lines = [
        "What the numbers say:",
        "",
        f"- `robot.rnea` costs {min(rnea.values()):.2f}× to {max(rnea.values()):.2f}× the raw "
        f"call; the target ≤ {RNEA_TARGET}× is met on {len(met_r)} of {len(subjects)} robots"
        + (f" ({', '.join(met_r)})" if met_r else "")
        + ". The wrapper adds a roughly constant "
        f"{harness.fmt_ns(float(np.median(list(extra.values()))))} (median over robots) — three "
        "input checks and a Python method frame — to a raw call of "
        f"{harness.fmt_ns(min(raw_rnea.values()))} to {harness.fmt_ns(max(raw_rnea.values()))}: "
        "a constant cost cannot stay within 30 % of a call this short.",
        f"- `robot.M` costs {min(m.values()):.2f}× to {max(m.values()):.2f}× the raw crba + "
        f"symmetrization; the target ≤ {M_TARGET}× is met on {len(met_m)} of {len(subjects)} "
        "robots" + (f" ({', '.join(met_m)})" if met_m else "") + ".",
    ]
    costs = [c for c in data["cases"] if c["group"] == "check costs"]
    if costs:
        c = costs[0]
        fmt = harness.fmt_ns
        vec = _median(c, "validation.vector(q)")
        tests = _median(c, "type/dtype/shape tests")
        dot = _median(c, "x.dot(x) <= 1e200")
        hypot = _median(c, "math.hypot(*x.tolist()) <= 1e100")
        isfinite = _median(c, "np.isfinite(x).all()")
        lines.append(
            f"- Each checked vector costs {fmt(vec)} (`validation.vector`, nv = {c.get('nv')}): "
            f"the type, dtype and shape tests {fmt(tests)}, the range test `x.dot(x) <= 1e200` "
            f"{fmt(dot)} (a numpy call on a tiny array). `math.hypot(*x.tolist()) <= 1e100` "
            f"refuses the same NaN, inf and huge vectors for {fmt(hypot)}; "
            f"`np.isfinite(x).all()` would cost {fmt(isfinite)}. rnea checks three vectors, "
            "M and g one, C two: with the method frame that is the whole overhead measured "
            "above."
        )
        fe = [
            (x["subject"], _median(x, "force_elements.force(q, v)"))
            for x in costs
            if any(v["name"] == "force_elements.force(q, v)" for v in x["variants"])
        ]
        if fe:
            lines.append(
                "- The force elements are the largest single cost where a robot has them: "
                + "`force_elements.force(q, v)` takes "
                + ", ".join(f"{fmt(t)} on {s}" for s, t in fe)
                + " (numpy matrix products and sums on tiny arrays), several times pin.rnea "
                "itself. panda has them because its URDF declares joint damping."
            )
    lines.append(
        f"- A budget of 30 % of a {harness.fmt_ns(min(raw_rnea.values()))} call is about "
        f"{harness.fmt_ns(0.3 * min(raw_rnea.values()))}: less than one Python function call "
        "plus three type tests. No per-call check written in Python fits in it on the small "
        "robots; only skipping the checks for trusted inputs (an unchecked fast path) would."
    )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    return harness.script_main(run, argv, __doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
