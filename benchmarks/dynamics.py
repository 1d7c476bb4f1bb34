"""Robot's validated dynamics against the raw Pinocchio calls on the same model and data.

For every bundled robot with a closed form and for ur5 and panda: ``robot.rnea``, ``robot.M``,
``robot.C`` and ``robot.g`` against what they wrap, timed side by side:

* rnea: ``pin.rnea(model, data, q, v, a)`` (plus ``robot.force_elements.force(q, v)`` for a robot
  with force elements, which ``robot.rnea`` adds: like with like);
* M: ``pin.crba`` plus the symmetrization that gives the same matrix (crba fills only the upper
  triangle), done the way Robot does it;
* C: ``pin.computeCoriolisMatrix``; g: ``pin.computeGeneralizedGravity``.

Robots with force elements (two_mass_elastic; panda, whose URDF declares joint damping) get a
second rnea case, ``rnea (rigid)``, with a copy of the robot that has none, so that the pure
cost of the wrapper shows. The rnea and M cases also time the method's body without its input
check (``Unchecked``), which splits the wrapper's cost into the check and the method frame; the
parts (the fast-path predicates of :func:`pinarm.validation.fast_path`, the joint range test,
the method call, the symmetrization, the force elements) are also timed on their own.

Targets: wrapper ≤ 1.3× raw for rnea, ≤ 1.5× raw for M.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Variant
from pinarm import validation
from pinarm.force_elements import assemble

NAME = "dynamics"
BUNDLED = harness.closed_form_robots()  # the bundled robots that have a closed form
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


class Unchecked:
    """robot.rnea and robot.M with their input checks left out (benchmark use only).

    The same attribute lookups, Pinocchio call, force elements and symmetrization as the
    Robot methods: robot.X − unchecked.X is what the checks cost, unchecked.X − raw what the
    method frame and its lookups cost.
    """

    def __init__(self, robot: pinarm.Robot) -> None:
        self.model, self.data, self._fe = robot.model, robot.data, robot._fe
        self._symmetrize = robot._symmetrize

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        out = pin.rnea(self.model, self.data, q, v, a)
        if self._fe is not None:
            out += self._fe.force(q, v)
        return out

    def M(self, q: np.ndarray) -> np.ndarray:
        return self._symmetrize(pin.crba(self.model, self.data, q))


def unchecked_functions(robot: pinarm.Robot) -> dict[str, Variant]:
    unchecked = Unchecked(robot)
    note = "the Robot method's body without its input check"
    return {
        "rnea": Variant("robot.rnea, unchecked", unchecked.rnea, note=note),
        "M": Variant("robot.M, unchecked", unchecked.M, lambda s: (s[0],), note=note),
    }


def check_costs(bench: Benchmark, robot: pinarm.Robot, state: tuple) -> None:
    """Time the parts of the wrapper on their own (not verified: they compute parts)."""
    q, v, a = state
    n = robot.nv
    M = robot.M(q)
    model, data, check = robot.model, robot.data, robot._fast_qva

    def checked_rnea(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        check(q, v, a)
        return pin.rnea(model, data, q, v, a)

    parts = [
        ("pin.rnea", pin.rnea, (model, data, q, v, a), "the raw call alone"),
        (
            "_fast_qva, then pin.rnea",
            checked_rnea,
            (q, v, a),
            "the predicate and the raw call in one function: their cost together",
        ),
        (
            "robot._fast_qva(q, v, a)",
            robot._fast_qva,
            (q, v, a),
            "rnea's whole check: 3 type, dtype and shape tests, one joint range test",
        ),
        ("robot._fast_qv(q, v)", robot._fast_qv, (q, v), "C's check"),
        ("robot._fast_q(q)", robot._fast_q, (q,), "M's and g's check"),
        (
            "math.hypot(*q, *v, *a) <= 1e100",
            _joint_range,
            (q, v, a),
            "the joint range test: three tolist() and one hypot (NaN and inf fail)",
        ),
        (
            "np.isfinite(x).all() × 3",
            _finite_numpy,
            (q, v, a),
            "the numpy way, for comparison (two numpy calls per vector)",
        ),
        (
            "validation.vector(q)",
            validation.vector,
            (q, n, "q"),
            "one argument's check, the slow path's first step when the fast path says no",
        ),
        ("method call (3 args, no work)", _Probe().rnea, (q, v, q), "a Python method frame"),
        ("robot._symmetrize(M)", robot._symmetrize, (M,), "mirror crba's upper triangle"),
    ]
    if not robot.force_elements.empty:
        parts.append(
            (
                "force_elements.force(q, v)",
                robot.force_elements.force,
                (q, v),
                "the terms that exist: D v elementwise (+ K x, F_c sign v), numpy",
            )
        )
    variants = [
        Variant(name, fn, lambda _, args=args: args, note=note) for name, fn, args, note in parts
    ]
    bench.measure("check costs", robot.name, variants, state, nv=n)


def _joint_range(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> bool:
    return math.hypot(*x.tolist(), *y.tolist(), *z.tolist()) <= 1e100


def _finite_numpy(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> bool:
    return bool(np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(z).all())


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = ROBOTS) -> None:
    for robot, states in bench.robots(robots, (5, 20), seed=1):
        name = robot.name
        raw, wrapped = raw_functions(robot), wrapper_functions(robot)
        unchecked = unchecked_functions(robot)
        for op in ("rnea", "M", "C", "g"):
            extra = [unchecked[op]] if op in unchecked else []
            bench.case(op, name, [raw[op], wrapped[op], *extra], states, nv=robot.nv)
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
        for op, limit, family in (
            ("rnea", RNEA_TARGET, "`robot.rnea` ≤ 1.3× the raw pin.rnea"),
            ("M", M_TARGET, "`robot.M` ≤ 1.5× the raw pin.crba + symmetrization"),
        ):
            bench.target(
                f"`robot.{op}` ÷ raw, {name}",
                bench.get(op, name)["variants"][1]["ratio"],
                "<=",
                limit,
                family=family,
            )
    for robot, states in bench.robots(
        [r for r in ("planar_2r", "two_mass_elastic", "panda") if r in robots], (1, 1), seed=1
    ):
        check_costs(bench, robot, states[0])
    bench.notes.append(
        "Raw variants run on the robot's own model and data; for robots with force elements "
        "the raw rnea adds them with the same numpy code robot.rnea uses."
    )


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
    out.append("\n### Where the wrapper's time goes\n")
    out.append(
        "Each case also timed the Robot method's body with its input check left out "
        "(`unchecked`: the same lookups, Pinocchio call, force elements and symmetrization), "
        "in the same interleaved rounds: *checks* = robot − unchecked, *frame* = unchecked − "
        "raw (the Python method frame and its attribute lookups).\n"
    )
    rows = []
    for s in subjects:
        row = [f"`{s}`"]
        for op in ("rnea", "M"):
            raw, robot, unchecked = _split(cases[(op, s)], op)
            row += [
                fmt(raw),
                fmt(unchecked),
                fmt(robot),
                fmt(robot - unchecked),
                fmt(unchecked - raw),
            ]
        rows.append(row)
    headers = ["robot"]
    for op in ("rnea", "M"):
        headers += [f"raw {op}", "unchecked", f"robot.{op}", "checks", "frame"]
    out.append(harness.markdown_table(headers, rows, "l" + "r" * 10))
    costs = [c for c in data["cases"] if c["group"] == "check costs"]
    if costs:
        out.append("\n### What the wrapper's parts cost\n")
        out.append(
            "Each part timed alone (median per call; the timing loop's own cost, "
            f"{data['settings']['loop_overhead_ns']:.0f} ns per call of a no-op function, "
            "is included in every number):\n"
        )
        names = list(dict.fromkeys(v["name"] for c in costs for v in c["variants"]))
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
    reasons, paragraph = _statements(data, cases, subjects)
    out.append(harness.targets_section(data, reasons, after=paragraph))
    return "\n".join(out)


def _median(case: dict[str, Any], name: str) -> float:
    return harness.find_variant(case, name)["median_ns"]


def _split(case: dict[str, Any], op: str) -> tuple[float, float, float]:
    """(raw, robot, unchecked) medians of an rnea or M case."""
    raw = case["variants"][0]["median_ns"]
    return raw, _median(case, f"robot.{op}"), _median(case, f"robot.{op}, unchecked")


def _statements(data: dict[str, Any], cases: dict, subjects: list[str]) -> tuple[list[str], str]:
    """The reasons (bullet lines) and the paragraph on what the input checks cost."""
    fmt = harness.fmt_ns
    split = {(op, s): _split(cases[(op, s)], op) for op in ("rnea", "M") for s in subjects}

    def median(values: Any) -> float:
        return float(np.median(list(values)))

    def over(op: str, i: int, j: int) -> float:
        """Median over the robots of (time i − time j) in the op's split (raw, robot, unchecked)."""
        return median(split[(op, s)][i] - split[(op, s)][j] for s in subjects)

    checks = {op: over(op, 1, 2) for op in ("rnea", "M")}
    frame = {op: over(op, 2, 0) for op in ("rnea", "M")}
    lines = []
    for op in ("rnea", "M"):
        met = [
            t["what"].rsplit(", ", 1)[1]
            for t in data["targets"]
            if f"robot.{op}`" in t["what"] and t["met"]
        ]
        unchecked = median(split[(op, s)][2] / split[(op, s)][0] for s in subjects)
        lines.append(
            f"- `robot.{op}` adds a nearly constant {fmt(checks[op] + frame[op])} to the raw "
            f"call whatever the robot: {fmt(checks[op])} of input check and {fmt(frame[op])} of "
            f"method frame and attribute lookups (medians over the robots). It meets its target "
            + (f"only where the raw call is long: {', '.join(met)}" if met else "on no robot")
            + f". Without the check the wrapper would cost {unchecked:.2f}× the raw call "
            "(median of the unchecked column)."
        )
    costs = [c for c in data["cases"] if c["group"] == "check costs"]
    if not costs:
        return lines, ""
    c = costs[0]
    s, nv = c["subject"], c.get("nv")
    qva = _median(c, "robot._fast_qva(q, v, a)")
    fq = _median(c, "robot._fast_q(q)")
    hypot = _median(c, "math.hypot(*q, *v, *a) <= 1e100")
    isfinite = _median(c, "np.isfinite(x).all() × 3")
    sym = ", ".join(
        f"{fmt(_median(x, 'robot._symmetrize(M)'))} at nv = {x.get('nv')}"
        for x in {x.get("nv"): x for x in costs}.values()
    )
    raw_r, robot_r, unchecked_r = split[("rnea", s)]
    raw_m, robot_m, unchecked_m = split[("M", s)]
    budget_r, budget_m = (RNEA_TARGET - 1) * raw_r, (M_TARGET - 1) * raw_m
    types = max(qva - hypot, 0.0)
    in_place = robot_r - unchecked_r
    paragraph = [
        f"**What the input checks cost.** Every call of `robot.rnea` runs one fast-path "
        "predicate built by `pinarm.validation.fast_path`: nine type, dtype and shape tests and "
        "a single joint range test `math.hypot(*q.tolist(), *v.tolist(), *a.tolist()) <= 1e100` "
        "(NaN fails the comparison; ±inf and overflowing magnitudes exceed the bound). Timed "
        f"alone on {s} (nv = {nv}) it costs {fmt(qva)}, the range test {fmt(hypot)} of it "
        f"(`np.isfinite(x).all()` on the three vectors would take {fmt(isfinite)}); `robot.M` "
        f"and `robot.g` check q alone, {fmt(fq)}. M's symmetrization ({sym}) is part of the "
        "raw reference too, so it costs the wrapper nothing but the call of a method."
    ]
    if in_place > 1.2 * qva:
        alone = _median(c, "pin.rnea")
        together = _median(c, "_fast_qva, then pin.rnea")
        paragraph.append(
            f"In place the check costs more than alone: robot − unchecked is {fmt(in_place)} "
            f"for rnea on {s} and {fmt(robot_m - unchecked_m)} for M. Pinocchio's call runs "
            "slower right after a few hundred ns of interpreted code: the predicate followed by "
            f"`pin.rnea` takes {fmt(together)}, not {fmt(qva)} + {fmt(alone)} "
            "(most likely the interpreter's and Pinocchio's code displacing each other in the "
            "CPU's instruction caches and branch predictors). The method frame adds "
            f"{fmt(unchecked_r - raw_r)}."
        )
    if robot_r > RNEA_TARGET * raw_r:
        paragraph.append(
            f"The 1.3× target leaves {fmt(budget_r)} on top of a {fmt(raw_r)} `pin.rnea`: the "
            f"type, dtype and shape tests alone (about {fmt(types)}) exceed it before any range "
            "test, so a wrapper that checks its inputs in Python cannot meet it around a call "
            f"this short (measured {robot_r / raw_r:.2f}×); skipping the check for trusted "
            f"inputs would ({unchecked_r / raw_r:.2f}×), and the target is met or nearly met "
            "only where the raw call is long (the force elements of two_mass_elastic and panda)."
        )
    else:
        paragraph.append(
            f"The 1.3× target leaves {fmt(budget_r)} on top of a {fmt(raw_r)} `pin.rnea`, and the "
            f"wrapper meets it here ({robot_r / raw_r:.2f}×)."
        )
    paragraph.append(
        f"M's 1.5× leaves {fmt(budget_m)} on a {fmt(raw_m)} crba + symmetrization; its check "
        f"and frame take {fmt(robot_m - raw_m)} in place, "
        + (
            "within the budget."
            if robot_m <= M_TARGET * raw_m
            else f"{(robot_m - raw_m) / budget_m:.2f}× the budget on the 2-joint robots, which "
            "is why M misses narrowly there and meets it once crba is longer (nv ≥ 3)."
        )
    )
    fe = [
        (x["subject"], _median(x, "force_elements.force(q, v)"))
        for x in costs
        if any(v["name"] == "force_elements.force(q, v)" for v in x["variants"])
    ]
    if fe:
        paragraph.append(
            "The force elements (only the terms that exist, diagonal damping elementwise) cost "
            + ", ".join(f"{fmt(t)} on {x}" for x, t in fe)
            + "; they are in both the raw and the wrapped rnea."
        )
    return lines, " ".join(paragraph)


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
