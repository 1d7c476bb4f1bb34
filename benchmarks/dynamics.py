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

Each case also times two methods that bound what pure Python can do: ``frame``, a method that
only calls the Pinocchio function (and adds the force elements where the robot has them), and
``floor``, the same plus the cheapest complete test (the result test, or M's test of q) and
nothing else. robot − floor is what pinarm's structure adds (flags, ``try``, the ``threads``
argument); floor − raw is the least any checked Python method pays, compared with the budget
the target leaves, (limit − 1) × raw. The parts of the checks, and the alternatives (the
previous tests: ``isfinite(sum(...))``, nine type, dtype and shape tests and a joint range test
of every argument; numpy's isfinite; crba's default-argument overload; the slow path that a
list takes) are timed on their own.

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
LOCAL = pin.Convention.LOCAL  # robot.M passes crba's default convention explicitly
# The Pinocchio functions as module globals, as pinarm/robot.py binds them (one global load).
_rnea, _crba, _aba = pin.rnea, pin.crba, pin.aba
_nle, _gravity = pin.nonLinearEffects, pin.computeGeneralizedGravity
_hypot = math.hypot
RESULT_TEST = "result test: 0.0 * sum(out.tolist(), 0.0) == 0.0"
FINITE_Q = "M's test, revolute joints only: 0.0 * sum(q.tolist(), 0.0) == 0.0"
BOUNDED_Q = "M's test, other joints: hypot(*q.tolist()) <= 1e100"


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
    """The *frame*: methods that only call the Pinocchio function (force elements added where
    the robot has them), as Robot's fast paths do, and check nothing (benchmark use only):
    unchecked − raw is what a Python method frame and its attribute loads cost."""

    def __init__(self, robot: pinarm.Robot) -> None:
        self.model, self.data, self._fe = robot.model, robot.data, robot._fe

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        out = _rnea(self.model, self.data, q, v, a)
        if self._fe is not None:
            out += self._fe.force(q, v)
        return out

    def M(self, q: np.ndarray) -> np.ndarray:
        return _crba(self.model, self.data, q, LOCAL)

    def aba(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        force = tau if self._fe is None else tau - self._fe.force(q, v)
        return _aba(self.model, self.data, q, v, force, WORLD)

    def nle(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = _nle(self.model, self.data, q, v)
        if self._fe is not None:
            out += self._fe.force(q, v)
        return out

    def g(self, q: np.ndarray) -> np.ndarray:
        return _gravity(self.model, self.data, q)


def _invalid() -> ValueError:
    return ValueError("the floor methods take valid benchmark states only")


class Floor(Unchecked):
    """The frame plus the cheapest complete test and nothing else (no flags, no ``try``, no
    slow path: it raises on what the Robot method would diagnose; benchmark use only). It is
    the least a checked pure-Python method pays over the raw call. Each method spells its test
    out, as Robot's do: a shared helper would add a call to what is timed."""

    def __init__(self, robot: pinarm.Robot) -> None:
        super().__init__(robot)
        self.M = self._M_finite if robot._rotations_only else self._M_bounded  # type: ignore[method-assign]

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        out = _rnea(self.model, self.data, q, v, a)
        if self._fe is not None:
            out += self._fe.force(q, v)
        if 0.0 * sum(out.tolist(), 0.0) == 0.0:
            return out
        raise _invalid()

    def _M_finite(self, q: np.ndarray) -> np.ndarray:
        out = _crba(self.model, self.data, q, LOCAL)
        if 0.0 * sum(q.tolist(), 0.0) == 0.0:
            return out
        raise _invalid()

    def _M_bounded(self, q: np.ndarray) -> np.ndarray:
        out = _crba(self.model, self.data, q, LOCAL)
        if _hypot(*q.tolist()) <= validation.MAGNITUDE:
            return out
        raise _invalid()

    def aba(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        force = tau if self._fe is None else tau - self._fe.force(q, v)
        out = _aba(self.model, self.data, q, v, force, WORLD)
        if 0.0 * sum(out.tolist(), 0.0) == 0.0:
            return out
        raise _invalid()

    def nle(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = _nle(self.model, self.data, q, v)
        if self._fe is not None:
            out += self._fe.force(q, v)
        if 0.0 * sum(out.tolist(), 0.0) == 0.0:
            return out
        raise _invalid()

    def g(self, q: np.ndarray) -> np.ndarray:
        out = _gravity(self.model, self.data, q)
        if 0.0 * sum(out.tolist(), 0.0) == 0.0:
            return out
        raise _invalid()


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
    """raw, robot.op, the frame and the floor, for one operation."""
    bind = _binds(robot)[op]
    return [
        raw_functions(robot)[op],
        Variant(f"robot.{op}", getattr(robot, op), bind),
        Variant(
            f"robot.{op}, frame",
            getattr(Unchecked(robot), op),
            bind,
            note="a method that only calls Pinocchio (and adds f_e): no check",
        ),
        Variant(
            f"robot.{op}, floor",
            getattr(Floor(robot), op),
            bind,
            note="the frame plus the cheapest complete test, nothing else",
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
    return 0.0 * sum(out.tolist(), 0.0) == 0.0


def _previous_result_test(out: np.ndarray) -> bool:
    return math.isfinite(sum(out.tolist()))


def _tolist(out: np.ndarray) -> list:
    return out.tolist()


def _bounded_q(q: np.ndarray) -> bool:
    return _hypot(*q.tolist()) <= validation.MAGNITUDE


def _range_all(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> bool:
    return _hypot(*x.tolist(), *y.tolist(), *z.tolist()) <= validation.MAGNITUDE


def _finite_numpy(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> bool:
    return bool(np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(z).all())


def _previous_rnea(robot: pinarm.Robot):
    """robot.rnea as it was before (the predicate of validation.fast_path, then the call)."""
    check = validation.fast_path(robot.nq, robot.nv, robot.nv)
    model, data = robot.model, robot.data

    def rnea(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        if not check(q, v, a):
            raise ValueError("benchmark states are valid")
        return _rnea(model, data, q, v, a)

    return rnea


def check_costs(bench: Benchmark, robot: pinarm.Robot, state: tuple) -> None:
    """Time the checks' parts and their alternatives on their own (not verified)."""
    q, v, a = state
    model, data = robot.model, robot.data
    out = _rnea(model, data, q, v, a)
    lists = (q.tolist(), v.tolist(), a.tolist())
    parts = [
        ("pin.rnea", _rnea, (model, data, q, v, a), "the raw call alone"),
        ("robot.rnea", robot.rnea, (q, v, a), "Pinocchio's own checks + the result test"),
        (
            "previous robot.rnea check, then pin.rnea",
            _previous_rnea(robot),
            (q, v, a),
            "nine type, dtype and shape tests and the range test of q, v, a, then the call",
        ),
        (RESULT_TEST, _result_test, (out,), "rnea's, nle's, g's and aba's whole check"),
        (
            "previous result test: isfinite(sum(out.tolist()))",
            _previous_result_test,
            (out,),
            "a call of math.isfinite, and sum starting from the int 0",
        ),
        ("out.tolist() alone", _tolist, (out,), "the Python floats every test needs"),
        (FINITE_Q, _result_test, (q,), "M's whole check on a robot with revolute joints only"),
        (BOUNDED_Q, _bounded_q, (q,), "M's whole check on any other robot (prismatic joints)"),
        (
            "range test of q, v, a: hypot(...) <= 1e100",
            _range_all,
            (q, v, a),
            "the previous fast path's range test alone",
        ),
        ("np.isfinite(x).all() × 3", _finite_numpy, (q, v, a), "the numpy way"),
        ("pin.crba(model, data, q)", _crba, (model, data, q), "crba's default convention"),
        (
            "pin.crba(model, data, q, LOCAL)",
            _crba,
            (model, data, q, LOCAL),
            "the same convention passed explicitly (robot.M)",
        ),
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
        bench.case(
            "crba overloads",
            name,
            [
                Variant("pin.crba(model, data, q)", _crba,
                        lambda s, r=robot: (r.model, r.data, s[0])),
                Variant("pin.crba(model, data, q, LOCAL)", _crba,
                        lambda s, r=robot: (r.model, r.data, s[0], LOCAL)),
            ],
            states,
            nv=robot.nv,
            note="the default convention filled in by Boost, or passed explicitly",
        )  # fmt: skip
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
    crba = [c for c in data["cases"] if c["group"] == "crba overloads"]
    if crba:
        parts = [
            f"{c['subject']} {fmt(c['variants'][0]['median_ns'])} → "
            f"{fmt(c['variants'][1]['median_ns'])}"
            for c in crba
        ]
        out.append(
            "\n`pin.crba(model, data, q)` → `pin.crba(model, data, q, LOCAL)` (the same "
            "convention passed explicitly, as `robot.M` does; the same result): "
            + "; ".join(parts)
            + ".\n"
        )
    out.append("\n### Where the time goes\n")
    out.append(
        "Each case also timed, in the same rounds, a method that only calls Pinocchio (*frame*: "
        "the same attribute loads, Pinocchio call and force elements, no check) and the frame "
        "plus the cheapest complete test and nothing else (*floor*: no flags, no `try`, no slow "
        "path). *frame* = frame − raw (the Python method frame and its attribute loads), "
        "*test* = floor − frame, *structure* = robot − floor (what pinarm's method adds beyond "
        "the floor: its flags, `try` and `threads` argument). For the Panda the raw rnea, nle "
        "and aba are themselves Python methods (they add f_e), so their frame is in the raw.\n"
    )
    rows = []
    for s in subjects:
        for op in ops:
            raw, robot, frame, floor = _split(cases[(op, s)], op)
            rows.append(
                [f"`{s}`", op, fmt(raw), fmt(frame), fmt(floor), fmt(robot),
                 fmt(frame - raw), fmt(floor - frame), fmt(robot - floor)]
            )  # fmt: skip
    out.append(
        harness.markdown_table(
            ["robot", "op", "raw", "frame", "floor", "robot", "frame", "test", "structure"],
            rows,
            "llrrrrrrr",
        )
    )
    out.append(_floor_section(cases, subjects, ops))
    costs = [c for c in data["cases"] if c["group"] == "check costs"]
    if costs:
        out.append("\n### What each choice costs\n")
        out.append(
            "Each part timed alone, as a call of a small Python function (median per call, the "
            f"timing loop's {data['settings']['loop_overhead_ns']:.0f} ns included in every "
            "number):\n"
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
    out.append(harness.targets_section(data, _reasons(cases, subjects)))
    return "\n".join(out)


def _median(case: dict[str, Any], name: str) -> float:
    return harness.find_variant(case, name)["median_ns"]


def _split(case: dict[str, Any], op: str) -> tuple[float, float, float, float]:
    """(raw, robot, frame, floor) medians of a case."""
    raw = case["variants"][0]["median_ns"]
    return (
        raw,
        _median(case, f"robot.{op}"),
        _median(case, f"robot.{op}, frame"),
        _median(case, f"robot.{op}, floor"),
    )


def _floor_section(cases: dict, subjects: list[str], ops: list[str]) -> str:
    """Per robot and op: the budget a target leaves against what the floor costs."""
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    out = [
        "\n### The floor: is the target reachable in pure Python?\n",
        "The budget is what the target lets a checked method add to the raw call, "
        "(limit − 1) × raw; the floor's overhead (frame + cheapest complete test) is what any "
        "checked pure-Python method adds at least. A target is reachable only where the floor "
        "fits in the budget (nle and g have no target; their floor is shown for reference).\n",
    ]
    rows = []
    for s in subjects:
        for op in ops:
            raw, robot, frame, floor = _split(cases[(op, s)], op)
            limit = TARGETS.get(op)
            if limit is None:
                budget, verdict = "—", "no target"
            else:
                budget = fmt((limit - 1) * raw)
                reachable = floor <= limit * raw
                verdict = "yes" if reachable else f"**no**: the floor alone is {ratio(floor / raw)}"
                if reachable and robot > limit * raw:
                    verdict += " (robot over it)"
            rows.append(
                [f"`{s}`", op, fmt(raw), budget, fmt(frame - raw), fmt(floor - frame),
                 fmt(floor - raw), ratio(floor / raw), ratio(robot / raw), verdict]
            )  # fmt: skip
    headers = ["robot", "op", "raw", "budget", "frame", "test", "floor − raw", "floor ÷ raw"]
    headers += ["robot ÷ raw", "reachable"]
    out.append(harness.markdown_table(headers, rows, "llrrrrrrrl"))
    return "\n".join(out)


def _choices(costs: list[dict[str, Any]]) -> str:
    fmt = harness.fmt_ns
    lines = ["", "How the checks are made cheaper, with these numbers:", ""]
    for c in costs:
        m = {v["name"]: v["median_ns"] for v in c["variants"]}
        before = m["previous robot.rnea check, then pin.rnea"] - m["pin.rnea"]
        now = m["robot.rnea"] - m["pin.rnea"]
        lines.append(
            f"- {c['subject']}: the first fast path (argument tests) put {fmt(before)} on "
            f"`pin.rnea`, the current one {fmt(now)}. Pinocchio's own type and size checks run "
            f"anyway (a refused argument costs the slow path, "
            f"{fmt(m['robot.rnea on lists (slow path)'])} for lists); the one test left is on "
            f"the result, {fmt(m[RESULT_TEST])} (the previous `isfinite(sum(...))` "
            f"{fmt(m['previous result test: isfinite(sum(out.tolist()))'])}, `out.tolist()` "
            f"alone {fmt(m['out.tolist() alone'])}), where the range test of the three "
            f"arguments took {fmt(m['range test of q, v, a: hypot(...) <= 1e100'])} and numpy's "
            f"isfinite {fmt(m['np.isfinite(x).all() × 3'])}. M tests q: finiteness "
            f"({fmt(m[FINITE_Q])}) on a robot with revolute joints only, the magnitude bound "
            f"({fmt(m[BOUNDED_Q])}) on the others; crba with its convention passed explicitly "
            f"{fmt(m['pin.crba(model, data, q, LOCAL)'])}, filled in by Boost "
            f"{fmt(m['pin.crba(model, data, q)'])}."
        )
    lines.append(
        "- What the result test gives up: a magnitude beyond 1e100 that does not overflow (an "
        "angle of 1e150 rad) is computed instead of refused; one that overflows still raises "
        "the range InputError, as NaN and inf do. M keeps a test of q because crba works in "
        "local frames: a NaN first-joint angle would not reach M. With revolute joints only, a "
        "finite q cannot overflow M (sines and cosines); a prismatic coordinate enters M "
        "squared, so those robots keep the magnitude bound."
    )
    return "\n".join(lines) + "\n"


def _reasons(cases: dict, subjects: list[str]) -> list[str]:
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    lines = []
    for op, limit in TARGETS.items():
        parts = []
        for s in subjects:
            raw, robot, frame, floor = _split(cases[(op, s)], op)
            reach = "reachable" if floor <= limit * raw else "not reachable in pure Python"
            parts.append(
                f"{s} {fmt(robot - raw)} on {fmt(raw)} (budget {fmt((limit - 1) * raw)}; frame "
                f"{fmt(frame - raw)}, test {fmt(floor - frame)}, structure {fmt(robot - floor)}; "
                f"floor {ratio(floor / raw)}: {reach})"
            )
        lines.append(f"- `robot.{op}` adds: " + "; ".join(parts) + ".")
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
