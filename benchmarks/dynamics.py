"""Robot's checked dynamics against the raw Pinocchio calls on the same model and data.

On planar_2r, ur5 and panda (issue 13's robots): ``robot.rnea``, ``robot.M``, ``robot.aba``,
``robot.nle`` and ``robot.g`` against what they wrap, timed side by side:

* rnea: ``pin.rnea(model, data, q, v, a)``, plus ``robot.force_elements.force(q, v)`` for a
  robot with force elements (the Panda's URDF damping), which ``robot.rnea`` adds: like with
  like; a second case, ``rnea (rigid)``, times a copy of the robot without force elements
  against the bare ``pin.rnea``;
* M: ``pin.crba`` (Pinocchio 4.1's binding returns the full symmetric matrix);
* aba: ``pin.aba`` of the generalized force (tau minus the force elements), in the WORLD
  convention that robot.aba uses (abaInParallel's; a ``aba (LOCAL)`` case times Pinocchio's
  LOCAL default beside it);
* nle: ``pin.nonLinearEffects`` (+ f_e); g: ``pin.computeGeneralizedGravity``.

Each case also times the method's body without any check (``unchecked``), so that the cost of
the checks shows apart from the method frame. The parts of the checks, and the alternatives
(the previous fast path: nine type, dtype and shape tests and a joint range test of every
argument; numpy's isfinite; the slow path that a list takes) are timed on their own.

Targets: robot.rnea ≤ 1.3× raw, robot.M ≤ 1.2× pin.crba, robot.aba ≤ 1.3× raw.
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
ROBOTS = ("planar_2r", "ur5", "panda")
TARGETS = {"rnea": 1.3, "M": 1.2, "aba": 1.3}
OPS = ("rnea", "M", "aba", "nle", "g")
WORLD = pin.Convention.WORLD  # robot.aba's convention (abaInParallel's)
M_TEST = "M's test: hypot(*q.tolist()) <= 1e100"


def rigid_copy(robot: pinarm.Robot) -> pinarm.Robot:
    """The same model and metadata without force elements (benchmark use only)."""
    return pinarm.Robot(robot.model.copy(), robot.info, assemble((), (), robot.nv))


def _binds(robot: pinarm.Robot) -> dict[str, Any]:
    """state (q, v, a) -> the Robot method's arguments, per operation (tau for aba)."""

    def aba_args(s: tuple) -> tuple:
        q, v, a = s
        return q, v, robot.rnea(q, v, a)[: robot.nu]

    return {
        "rnea": lambda s: tuple(s),
        "M": lambda s: (s[0],),
        "aba": aba_args,
        "nle": lambda s: tuple(s[:2]),
        "g": lambda s: (s[0],),
    }


class Unchecked:
    """The Robot methods' bodies with no check at all (benchmark use only): robot.X −
    unchecked.X is what the checks cost, unchecked.X − raw what the method frame costs."""

    def __init__(self, robot: pinarm.Robot) -> None:
        self.model, self.data, self._fe = robot.model, robot.data, robot._fe

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        out = pin.rnea(self.model, self.data, q, v, a)
        if self._fe is not None:
            out += self._fe.force(q, v)
        return out

    def M(self, q: np.ndarray) -> np.ndarray:
        return pin.crba(self.model, self.data, q)

    def aba(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        force = tau if self._fe is None else tau - self._fe.force(q, v)
        return pin.aba(self.model, self.data, q, v, force, WORLD)

    def nle(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = pin.nonLinearEffects(self.model, self.data, q, v)
        if self._fe is not None:
            out += self._fe.force(q, v)
        return out

    def g(self, q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, q)


def raw_functions(robot: pinarm.Robot) -> dict[str, Variant]:
    """The raw Pinocchio calls of rnea, M, aba, nle, g and C (force elements added in numpy
    where the robot has them), by operation; benchmarks/closed_form.py uses them too."""
    model, data = robot.model, robot.data
    binds = _binds(robot)
    fe = robot._fe
    coriolis = Variant(
        "pin.computeCoriolisMatrix", pin.computeCoriolisMatrix, lambda s: (model, data, *s[:2])
    )
    if fe is None:
        return {
            "rnea": Variant("pin.rnea", pin.rnea, lambda s: (model, data, *s)),
            "M": Variant("pin.crba", pin.crba, lambda s: (model, data, s[0])),
            "aba": Variant("pin.aba (WORLD)", pin.aba,
                           lambda s: (model, data, *binds["aba"](s), WORLD)),
            "nle": Variant("pin.nonLinearEffects", pin.nonLinearEffects,
                           lambda s: (model, data, *s[:2])),
            "g": Variant("pin.computeGeneralizedGravity", pin.computeGeneralizedGravity,
                         lambda s: (model, data, s[0])),
            "C": coriolis,
        }  # fmt: skip
    unchecked = Unchecked(robot)
    note = "the Pinocchio call plus the force elements (numpy), as the Robot method adds them"
    return {
        "rnea": Variant("pin.rnea + f_e", unchecked.rnea, note=note),
        "M": Variant("pin.crba", pin.crba, lambda s: (model, data, s[0])),
        "aba": Variant("pin.aba(tau − f_e) (WORLD)", unchecked.aba, binds["aba"], note=note),
        "nle": Variant("pin.nonLinearEffects + f_e", unchecked.nle, binds["nle"], note=note),
        "g": Variant("pin.computeGeneralizedGravity", pin.computeGeneralizedGravity,
                     lambda s: (model, data, s[0])),
        "C": coriolis,
    }  # fmt: skip


def case_variants(robot: pinarm.Robot, op: str) -> list[Variant]:
    """raw, robot.op, and robot.op's body unchecked, for one operation."""
    bind = _binds(robot)[op]
    unchecked = Unchecked(robot)
    return [
        raw_functions(robot)[op],
        Variant(f"robot.{op}", getattr(robot, op), bind),
        Variant(
            f"robot.{op}, unchecked",
            getattr(unchecked, op),
            bind,
            note="the Robot method's body without its checks",
        ),
    ]


def aba_conventions(robot: pinarm.Robot) -> list[Variant]:
    """pin.aba in its LOCAL default and in the WORLD convention that robot.aba uses."""
    model, data, bind = robot.model, robot.data, _binds(robot)["aba"]
    return [
        Variant("pin.aba (LOCAL, the default)", pin.aba, lambda s: (model, data, *bind(s))),
        Variant("pin.aba (WORLD)", pin.aba, lambda s: (model, data, *bind(s), WORLD)),
    ]


# ------------------------------------------------------------------ the checks' parts
def _result_test(out: np.ndarray) -> bool:
    return math.isfinite(sum(out.tolist()))


def _range_q(q: np.ndarray) -> bool:
    return math.hypot(*q.tolist()) <= validation.MAGNITUDE


def _range_all(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> bool:
    return math.hypot(*x.tolist(), *y.tolist(), *z.tolist()) <= validation.MAGNITUDE


def _finite_numpy(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> bool:
    return bool(np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(z).all())


def _previous_rnea(robot: pinarm.Robot):
    """robot.rnea as it was before (the predicate of validation.fast_path, then the call)."""
    check = validation.fast_path(robot.nq, robot.nv, robot.nv)
    model, data = robot.model, robot.data

    def rnea(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        if not check(q, v, a):
            raise ValueError("benchmark states are valid")
        return pin.rnea(model, data, q, v, a)

    return rnea


def check_costs(bench: Benchmark, robot: pinarm.Robot, state: tuple) -> None:
    """Time the checks' parts and their alternatives on their own (not verified)."""
    q, v, a = state
    model, data = robot.model, robot.data
    out = pin.rnea(model, data, q, v, a)
    lists = (q.tolist(), v.tolist(), a.tolist())
    parts = [
        ("pin.rnea", pin.rnea, (model, data, q, v, a), "the raw call alone"),
        ("robot.rnea", robot.rnea, (q, v, a), "Pinocchio's own checks + the result test"),
        (
            "previous robot.rnea check, then pin.rnea",
            _previous_rnea(robot),
            (q, v, a),
            "nine type, dtype and shape tests and the range test of q, v, a, then the call",
        ),
        (
            "result test: isfinite(sum(out.tolist()))",
            _result_test,
            (out,),
            "rnea's, nle's, g's and aba's whole check on the fast path",
        ),
        (M_TEST, _range_q, (q,), "M's whole check"),
        (
            "range test of q, v, a: hypot(...) <= 1e100",
            _range_all,
            (q, v, a),
            "the previous fast path's range test alone",
        ),
        ("np.isfinite(x).all() × 3", _finite_numpy, (q, v, a), "the numpy way"),
        (
            "robot.rnea on lists (slow path)",
            robot.rnea,
            lists,
            "Pinocchio refuses, the full diagnosis converts and checks, then the call",
        ),
    ]
    if robot._fe is not None:
        parts.append(
            (
                "force_elements.force(q, v)",
                robot._fe.force,
                (q, v),
                "the terms that exist: D v elementwise (numpy)",
            )
        )
    variants = [
        Variant(name, fn, lambda _, args=args: args, note=note) for name, fn, args, note in parts
    ]
    bench.measure("check costs", robot.name, variants, state, nv=robot.nv)


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = ROBOTS) -> None:
    for robot, states in bench.robots(robots, (3, 20), seed=1):
        name = robot.name
        for op in OPS:
            bench.case(op, name, case_variants(robot, op), states, nv=robot.nv)
        bench.case(
            "aba (LOCAL)",
            name,
            aba_conventions(robot),
            states,
            rtol=1e-8,
            nv=robot.nv,
            note="Pinocchio's two ABA conventions (robot.aba and abaInParallel use WORLD)",
        )
        if robot._fe is not None:
            rigid = rigid_copy(robot)
            bench.case(
                "rnea (rigid)",
                name,
                [
                    Variant("pin.rnea", pin.rnea, lambda s, r=rigid: (r.model, r.data, *s)),
                    Variant("robot.rnea", rigid.rnea),
                ],
                states,
                nv=robot.nv,
                note="a copy of the robot without its force elements",
            )
        for op, limit in TARGETS.items():
            raw = bench.get(op, name)["variants"][0]["name"]
            bench.target(
                f"`robot.{op}` ÷ `{raw}`, {name}",
                bench.ratio(op, name, f"robot.{op}", raw),
                "<=",
                limit,
                family=f"`robot.{op}` ≤ {limit:g}× the raw Pinocchio call",
            )
        check_costs(bench, robot, states[0])
    bench.notes.append(
        "Raw variants run on the robot's own model and data; for robots with force elements "
        "the raw rnea, nle and aba add them with the same numpy code the Robot methods use."
    )


# ------------------------------------------------------------------------------ report
def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    cases = {(c["group"], c["subject"]): c for c in data["cases"]}
    subjects = [c["subject"] for c in data["cases"] if c["group"] == "rnea"]
    out = ["## Robot's checked dynamics against raw Pinocchio (`benchmarks/dynamics.py`)\n"]
    out.append(
        "Median time per call of the checked `Robot` methods and of the Pinocchio calls they "
        "wrap, on the same model and data, timed side by side (interleaved rounds). For a "
        "robot with force elements (the Panda's URDF damping) the raw rnea, nle and aba "
        "include the same numpy `force_elements.force(q, v)` that the methods add.\n"
    )
    ops = [op for op in OPS if (op, subjects[0]) in cases] if subjects else []
    rows = []
    for s in subjects:
        row = [f"`{s}`", str(cases[("rnea", s)].get("nv", ""))]
        for op in ops:
            raw, wrapped = cases[(op, s)]["variants"][:2]
            row += [fmt(raw["median_ns"]), fmt(wrapped["median_ns"]), ratio(wrapped["ratio"])]
        rows.append(row)
    headers = ["robot", "nv"]
    for op in ops:
        headers += [f"raw {op}", f"robot.{op}", "÷"]
    out.append(harness.markdown_table(headers, rows, "lr" + "rrr" * len(ops)))
    for c in (c for c in data["cases"] if c["group"] == "aba (LOCAL)"):
        local, world = c["variants"]
        out.append(
            f"\n`{c['subject']}`: Pinocchio's default ABA (LOCAL convention) "
            f"{fmt(local['median_ns'])}, the WORLD convention that `robot.aba` and "
            f"`abaInParallel` run {fmt(world['median_ns'])} ({ratio(world['ratio'])}).\n"
        )
    rigid = [c for c in data["cases"] if c["group"] == "rnea (rigid)"]
    for c in rigid:
        raw, wrapped = c["variants"][:2]
        out.append(
            f"\n`{c['subject']}` without its force elements (a copy with none): `pin.rnea` "
            f"{fmt(raw['median_ns'])}, `robot.rnea` {fmt(wrapped['median_ns'])} "
            f"({ratio(wrapped['ratio'])}).\n"
        )
    out.append("\n### Where the time goes\n")
    out.append(
        "Each case also timed the method's body with no check (*unchecked*: the same lookups, "
        "Pinocchio call and force elements) in the same rounds: *checks* = robot − unchecked, "
        "*frame* = unchecked − raw (the Python method frame and its attribute lookups).\n"
    )
    rows = []
    for s in subjects:
        for op in ops:
            raw, robot, unchecked = _split(cases[(op, s)], op)
            rows.append(
                [f"`{s}`", op, fmt(raw), fmt(unchecked), fmt(robot),
                 fmt(robot - unchecked), fmt(unchecked - raw)]
            )  # fmt: skip
    out.append(
        harness.markdown_table(
            ["robot", "op", "raw", "unchecked", "robot", "checks", "frame"], rows, "llrrrrr"
        )
    )
    costs = [c for c in data["cases"] if c["group"] == "check costs"]
    if costs:
        out.append("\n### What each choice costs\n")
        out.append(
            "Each part timed alone (median per call, the timing loop's "
            f"{data['settings']['loop_overhead_ns']:.0f} ns included in every number):\n"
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
        out.append(_choices(costs))
    out.append(harness.targets_section(data, _reasons(data, cases, subjects)))
    return "\n".join(out)


def _median(case: dict[str, Any], name: str) -> float:
    return harness.find_variant(case, name)["median_ns"]


def _split(case: dict[str, Any], op: str) -> tuple[float, float, float]:
    """(raw, robot, unchecked) medians of a case."""
    raw = case["variants"][0]["median_ns"]
    return raw, _median(case, f"robot.{op}"), _median(case, f"robot.{op}, unchecked")


def _choices(costs: list[dict[str, Any]]) -> str:
    fmt = harness.fmt_ns
    lines = ["", "How the checks are made cheaper, with these numbers:", ""]
    for c in costs:
        m = {v["name"]: v["median_ns"] for v in c["variants"]}
        before = m["previous robot.rnea check, then pin.rnea"] - m["pin.rnea"]
        now = m["robot.rnea"] - m["pin.rnea"]
        lines.append(
            f"- {c['subject']}: the previous check put {fmt(before)} on `pin.rnea`, the current "
            f"one {fmt(now)}. Pinocchio's own type and size checks run anyway (a refused "
            f"argument costs the slow path, {fmt(m['robot.rnea on lists (slow path)'])} for "
            f"lists); the one test left is on the result, "
            f"{fmt(m['result test: isfinite(sum(out.tolist()))'])}, where the range test of "
            f"the three arguments took {fmt(m['range test of q, v, a: hypot(...) <= 1e100'])} "
            f"and numpy's isfinite {fmt(m['np.isfinite(x).all() × 3'])}; M tests q "
            f"({fmt(m[M_TEST])})."
        )
    lines.append(
        "- What the result test gives up: a magnitude beyond 1e100 that does not overflow (an "
        "angle of 1e150 rad) is computed instead of refused; one that overflows still raises "
        "the range InputError, as NaN and inf do. M keeps the argument test because crba works "
        "in local frames: a NaN first-joint angle would not reach M."
    )
    return "\n".join(lines) + "\n"


def _reasons(data: dict[str, Any], cases: dict, subjects: list[str]) -> list[str]:
    fmt = harness.fmt_ns
    lines = []
    for op in TARGETS:
        parts = []
        for s in subjects:
            raw, robot, unchecked = _split(cases[(op, s)], op)
            parts.append(
                f"{s} {fmt(robot - raw)} on {fmt(raw)} (checks {fmt(robot - unchecked)}, "
                f"frame {fmt(unchecked - raw)})"
            )
        lines.append(f"- `robot.{op}` adds: " + "; ".join(parts) + ".")
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
