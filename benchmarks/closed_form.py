"""Pinocchio's RNEA, CRBA and Coriolis matrix against the closed forms, one state at a time.

For every bundled robot, τ = M a + C v + g from

(a) ``pin.rnea`` on the robot's model and data (the reference),
(b) ``robot.rnea`` (validated wrapper),
(c) the numpy closed form of :mod:`pinarm.closed_form` (``MODULES[name].rnea(q, v, a, p, g)``),
(d) the same formulas with scalar ``math`` operations in Python
    (:mod:`benchmarks.closed_form_scalar`), arrays in, a new array out,
(e) that scalar form compiled with numba: returning a new array (as pin.rnea does), filling a
    preallocated array, or returning the bare tuple of floats;

likewise M from ``pin.crba`` and C from ``pin.computeCoriolisMatrix``
against their closed forms. Every variant is verified against (a) on random states (1e-10
relative) before anything is timed.

two_mass_elastic has force elements that pin.rnea does not know: its ``rnea`` case adds them
to pin.rnea with pinarm's numpy ``ForceElements.force`` (robot.rnea, the closed form and the
scalar form include them too), and a second case, ``rnea (rigid)``, compares pin.rnea with the
scalar M a + g alone. The target (best closed form ≤ 1× pin.rnea on the 2-joint robots) is
judged on the like-for-like cases: ``rnea`` and, for two_mass_elastic, ``rnea (rigid)``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import closed_form_scalar as scalar
from benchmarks import harness
from benchmarks.dynamics import raw_functions
from benchmarks.harness import Benchmark, Variant
from pinarm.closed_form import MODULES

NAME = "closed_form"
BUNDLED = harness.closed_form_robots()
TARGET = 1.0
CLOSED = (
    "closed form (numpy)",
    "scalar (Python)",
    "scalar (numba)",
    "scalar (numba, into out)",
    "scalar (numba, tuple out)",
)
NEW_ARRAY = ("closed form (numpy)", "scalar (Python)", "scalar (numba)")


def _into(ret: Any, args: tuple) -> Any:
    return args[-1]


def rnea_variants(robot: pinarm.Robot, nb: Any) -> list[Variant]:
    module = MODULES[robot.name]
    p, gravity = robot.parameters, robot.gravity
    kernels = scalar.for_robot(robot)
    py = scalar.python_variants(kernels)
    n = robot.nv
    variants = [
        raw_functions(robot)["rnea"],
        Variant("robot.rnea", robot.rnea),
        Variant(
            "closed form (numpy)",
            module.rnea,
            lambda s: (*s, p, gravity),
            note="pinarm.closed_form module, p = robot.parameters",
        ),
        Variant("scalar (Python)", py.rnea, note="math on q.tolist()..., np.array of the tuple"),
    ]
    if nb is not None:
        variants += [
            Variant("scalar (numba)", nb.rnea, note="njit, a new array per call"),
            Variant(
                "scalar (numba, into out)",
                nb.rnea_into,
                lambda s: (*s, np.empty(n)),
                read=_into,
                note="njit, fills a preallocated array",
            ),
            Variant(
                "scalar (numba, tuple out)",
                nb.rnea_tuple,
                note="the njit kernel alone: a tuple of floats",
            ),
        ]
    return variants


def rigid_variants(robot: pinarm.Robot, nb: Any) -> list[Variant]:
    """two_mass_elastic without force elements: pin.rnea against M a + g."""
    model, data = robot.model, robot.data
    py = scalar.python_variants(scalar.for_robot(robot))
    n = robot.nv
    variants = [
        Variant("pin.rnea", pin.rnea, lambda s: (model, data, *s)),
        Variant("scalar (Python)", py.rigid_rnea),
    ]
    if nb is not None:
        variants += [
            Variant("scalar (numba)", nb.rigid_rnea),
            Variant(
                "scalar (numba, into out)",
                nb.rigid_rnea_into,
                lambda s: (*s, np.empty(n)),
                read=_into,
            ),
        ]
    return variants


def matrix_variants(robot: pinarm.Robot, op: str, nb: Any) -> list[Variant]:
    module = MODULES[robot.name]
    p = robot.parameters
    py = scalar.python_variants(scalar.for_robot(robot))
    n = robot.nv
    k = 1 if op == "M" else 2  # arguments: (q,) or (q, v)
    raw = raw_functions(robot)[op]
    wrapped = {"M": robot.M, "C": robot.C}[op]
    variants = [
        raw,
        Variant(f"robot.{op}", wrapped, lambda s: s[:k]),
        Variant("closed form (numpy)", getattr(module, op), lambda s: (*s[:k], p)),
        Variant("scalar (Python)", getattr(py, op), lambda s: s[:k]),
    ]
    if nb is not None:
        variants += [
            Variant("scalar (numba)", getattr(nb, op), lambda s: s[:k]),
            Variant(
                "scalar (numba, into out)",
                getattr(nb, f"{op}_into"),
                lambda s: (*s[:k], np.empty((n, n))),
                read=_into,
            ),
        ]
    return variants


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = BUNDLED) -> None:
    numba, why = harness.optional("numba")
    if why:
        bench.notes.append(f"numba variants skipped: {why}")
    compile_s = {}
    if bench.tiny:  # numba compiles 9 functions per robot: one robot exercises the code
        robots = list(robots)[:1]
    for robot, states in bench.robots(robots, (5, 25), seed=2):
        name = robot.name
        nb = None
        if numba is not None:
            t0 = time.perf_counter()
            nb = scalar.numba_variants(scalar.for_robot(robot), numba)
            for s in states[:1]:  # compile every signature now, outside timing
                q, v, a = s
                nb.rnea(q, v, a), nb.rnea_into(q, v, a, np.empty(robot.nv)), nb.rnea_tuple(q, v, a)
                nb.M(q), nb.M_into(q, np.empty((robot.nv,) * 2))
                nb.C(q, v), nb.C_into(q, v, np.empty((robot.nv,) * 2))
                if nb.rigid_rnea is not None:
                    nb.rigid_rnea(q, v, a), nb.rigid_rnea_into(q, v, a, np.empty(robot.nv))
            compile_s[name] = round(time.perf_counter() - t0, 3)
        bench.case("rnea", name, rnea_variants(robot, nb), states, nv=robot.nv)
        if not robot.force_elements.empty:
            bench.case(
                "rnea (rigid)",
                name,
                rigid_variants(robot, nb),
                states,
                nv=robot.nv,
                note="without force elements: pin.rnea against M a + g",
            )
        bench.case("M", name, matrix_variants(robot, "M", nb), states, nv=robot.nv)
        bench.case("C", name, matrix_variants(robot, "C", nb), states, nv=robot.nv)
        if robot.nv == 2:
            group = "rnea" if robot.force_elements.empty else "rnea (rigid)"
            case = bench.get(group, name)
            ref = case["reference"]
            best = min(
                (v for v in case["variants"] if v["name"] in CLOSED), key=lambda v: v["median_ns"]
            )
            bench.target(
                f"best closed form ({best['name']}) ÷ {ref}, {name}",
                best["ratio"],
                "<=",
                TARGET,
                family="best closed form ≤ 1× pin.rnea on the 2-joint robots",
            )
            new = [v for v in case["variants"] if v["name"] in NEW_ARRAY]
            best_new = min(new, key=lambda v: v["median_ns"])
            if best_new is not best:
                bench.target(
                    f"best closed form returning a new array ({best_new['name']}) ÷ {ref}, {name}",
                    best_new["ratio"],
                    "<=",
                    TARGET,
                    family="same, among closed forms returning a new array (as pin.rnea does)",
                )
    bench.extra["numba_compile_s"] = compile_s


# ------------------------------------------------------------------------------ report
def report(data: dict[str, Any]) -> str:
    fmt, ratio = harness.fmt_ns, harness.fmt_ratio
    out = [
        "## RNEA, CRBA and the Coriolis matrix against the closed forms "
        "(`benchmarks/closed_form.py`)\n"
    ]
    out.append(
        "One state per call, median time per call and ratio to the Pinocchio call (÷ pin). "
        "Every variant was first checked against Pinocchio on "
        f"{data['cases'][0]['verified']['states']} random states (1e-10 relative). "
        "*numpy*: `pinarm.closed_form.MODULES[name]`; *Python*: the same formulas in scalar "
        "`math` (`benchmarks/closed_form_scalar.py`), arrays in, new array out; *numba*: that "
        "source compiled, returning a new array (as Pinocchio does); *into*: filling a "
        "preallocated array; *tuple*: the bare compiled kernel returning floats.\n"
    )
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    for group, title in (
        ("rnea", "τ = M a + C v + g"),
        ("rnea (rigid)", "τ without f_e"),
        ("M", "M(q)"),
        ("C", "C(q, v)"),
    ):
        cases = [c for c in data["cases"] if c["group"] == group]
        if not cases:
            continue
        references = {c["reference"] for c in cases}
        names = list(
            dict.fromkeys(
                v["name"] for c in cases for v in c["variants"] if v["name"] not in references
            )
        )
        short = {n: _short(n) for n in names}
        counts = [c["reference"] for c in cases]
        ref_label = max(references, key=counts.count)  # the most common; others are marked
        rows = []
        for c in cases:
            by = {v["name"]: v for v in c["variants"]}
            ref = by[c["reference"]]
            marker = "" if c["reference"] == ref_label else f" ({c['reference']})"
            row = [f"`{c['subject']}`", str(c.get("nv", "")), fmt(ref["median_ns"]) + marker]
            for n in names:
                v = by.get(n)
                row.append("—" if v is None else f"{fmt(v['median_ns'])} ({ratio(v['ratio'])})")
            rows.append(row)
        out.append(f"\n### {group}: {title}\n")
        if group == "rnea (rigid)":
            out.append("two_mass_elastic's rigid-body part, which is what pin.rnea computes:\n")
        elif group == "rnea":
            out.append(
                "For two_mass_elastic the reference is pin.rnea + f_e (pinarm's numpy "
                "`ForceElements.force`), as robot.rnea computes it, and every variant includes "
                "f_e; its like-for-like comparison with pin.rnea is the next table.\n"
            )
        out.append(
            harness.markdown_table(
                ["robot", "nv", f"`{ref_label}`", *[short[n] for n in names]],
                rows,
                "lrr" + "r" * len(names),
            )
        )
    out.append(harness.targets_section(data, _statements(data), heading=HEADING))
    compile_s = data.get("extra", {}).get("numba_compile_s")
    if compile_s:
        out.append(
            f"\nnumba compilation of the 9 functions of a robot took "
            f"{min(compile_s.values()):.1f}–{max(compile_s.values()):.1f} s (not timed).\n"
        )
    return "\n".join(out)


def _short(name: str) -> str:
    return {
        "closed form (numpy)": "numpy",
        "scalar (Python)": "Python",
        "scalar (numba)": "numba",
        "scalar (numba, into out)": "numba into",
        "scalar (numba, tuple out)": "numba tuple",
    }.get(name, f"`{name}`")


HEADING = (
    "What the numbers say (per call, against pin.rnea; all robots, two_mass_elastic without "
    "its force elements):"
)


def _statements(data: dict[str, Any]) -> list[str]:
    lines = []
    # like for like with pin.rnea: the rnea cases whose reference is pin.rnea, and the rigid case
    rnea = [
        c
        for c in data["cases"]
        if c["group"] in ("rnea", "rnea (rigid)") and c["reference"] == "pin.rnea"
    ]

    def stat(name: str) -> tuple[float, float] | None:
        r = [v["ratio"] for c in rnea for v in c["variants"] if v["name"] == name]
        return (min(r), max(r)) if r else None

    for name, what in (
        ("closed form (numpy)", "The numpy closed form"),
        ("scalar (Python)", "The scalar closed form in Python"),
        ("scalar (numba)", "The numba closed form returning a new array"),
        ("scalar (numba, into out)", "The numba closed form filling a preallocated array"),
        ("scalar (numba, tuple out)", "The bare numba kernel (a tuple of floats)"),
    ):
        s = stat(name)
        if s:
            lines.append(f"- {what}: {s[0]:.2f}× to {s[1]:.2f}× pin.rnea.")
    boxing = [
        harness.find_variant(c, "scalar (numba)")["median_ns"]
        - harness.find_variant(c, "scalar (numba, into out)")["median_ns"]
        for c in rnea
        if any(v["name"] == "scalar (numba, into out)" for v in c["variants"])
    ]
    box = f"{float(np.median(boxing)) / 1e3:.2f} µs" if boxing else "a few tenths of a µs"
    lines.append(
        "- One call of the numpy closed form is dozens of numpy calls on 2- to 4-element "
        "arrays (input checks, M and C assembled entry by entry, einsum products), each about "
        "1 µs (the known pitfall): the slowest way to evaluate one state; numpy pays off in "
        "batches (next section). pin.rnea itself is only a few hundred ns from Python, and "
        "much of that is converting three arrays and allocating the result: a compiled closed "
        "form that also returns a new array pays the same (allocating and boxing numba's "
        f"result costs {box}, the median difference numba − numba into) and gains little or "
        "nothing; it wins by about 2× when it writes into a preallocated array or returns "
        "bare floats."
    )
    return lines


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
