"""Pinocchio's RNEA, CRBA, ABA and Coriolis matrix against the number of joints.

example-robot-data robots from 2 to 32 degrees of freedom, loaded with ``pinarm.load`` (gravity
−z): double_pendulum, ur5, kinova, z1, talos_arm, panda, simple_humanoid, talos. The raw Pinocchio
calls are timed (Python call included), each first cross-checked against an independent
combination of other algorithms on random states (1e-10 relative):

* ``pin.rnea(q, v, a)`` against M a + C v + g (crba, computeCoriolisMatrix,
  computeGeneralizedGravity);
* ``pin.crba(q)`` against the columns M e_i = rnea(q, 0, e_i) − g(q);
* ``pin.aba(q, v, τ)`` against the solution of M a = τ − C v − g (numpy);
* ``pin.computeCoriolisMatrix(q, v)``: C v against rnea(q, v, 0) − g(q).

The plot (results/scaling.png) shows the median time against nv.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Variant

NAME = "scaling"
ROBOTS = (
    "double_pendulum",
    "ur5",
    "kinova",
    "z1",
    "talos_arm",
    "panda",
    "simple_humanoid",
    "talos",
)
ALGORITHMS = ("rnea", "crba", "aba", "coriolis")
LABELS = {
    "rnea": "RNEA (pin.rnea)",
    "crba": "CRBA (pin.crba)",
    "aba": "ABA (pin.aba)",
    "coriolis": "Coriolis matrix (pin.computeCoriolisMatrix)",
}


def cases(robot: pinarm.Robot) -> dict[str, list[Variant]]:
    """Per algorithm: the timed Pinocchio call and its (untimed) independent check."""
    model, data = robot.model, robot.data
    check_data = model.createData()  # the checks never touch the timed data
    nv = robot.nv

    def g(q):
        return pin.computeGeneralizedGravity(model, check_data, q).copy()

    def M_crba(q):
        return pin.crba(model, check_data, q)

    def C(q, v):
        return pin.computeCoriolisMatrix(model, check_data, q, v).copy()

    def rnea_check(q, v, a):
        return M_crba(q) @ a + C(q, v) @ v + g(q)

    def M_columns(q):
        zero = np.zeros(nv)
        base = pin.rnea(model, check_data, q, zero, zero).copy()
        cols = [pin.rnea(model, check_data, q, zero, e) - base for e in np.eye(nv)]
        return np.column_stack(cols)

    def aba_check(q, v, tau):
        return np.linalg.solve(M_crba(q), tau - C(q, v) @ v - g(q))

    def coriolis_check(q, v):
        zero = np.zeros(nv)
        return pin.rnea(model, check_data, q, v, zero) - g(q)

    return {
        "rnea": [
            Variant("check: M a + C v + g", rnea_check, timed=False),
            Variant("pin.rnea", pin.rnea, lambda s: (model, data, *s)),
        ],
        "crba": [
            Variant("check: columns of rnea", M_columns, lambda s: (s[0],), timed=False),
            Variant(
                "pin.crba",
                pin.crba,
                lambda s: (model, data, s[0]),
                note="the full symmetric M (pin 4.1's binding)",
            ),
        ],
        "aba": [
            Variant("check: solve(M, τ − C v − g)", aba_check, timed=False),
            Variant("pin.aba", pin.aba, lambda s: (model, data, *s)),
        ],
        "coriolis": [
            Variant("check: rnea(q, v, 0) − g", coriolis_check, lambda s: s[:2], timed=False),
            Variant(
                "pin.computeCoriolisMatrix",
                pin.computeCoriolisMatrix,
                lambda s: (model, data, *s[:2]),
                read=lambda ret, args: ret @ args[3],
                note="C v is checked",
            ),
        ],
    }


@harness.runner(NAME)
def run(bench: Benchmark, robots: Sequence[str] = ROBOTS) -> None:
    for robot, states in bench.robots(robots, (3, 10), seed=5):
        for algorithm, variants in cases(robot).items():
            bench.case(
                algorithm,
                robot.name,
                variants,
                states,
                nv=robot.nv,
                nq=robot.nq,
                njoints=robot.model.njoints - 1,
            )
    bench.extra["fits"] = fits(bench.cases)
    plot(bench.payload(), bench.results_dir / "scaling.png")


def series(
    cases_: list[dict[str, Any]], algorithm: str
) -> tuple[list[int], list[float], list[str]]:
    rows = sorted(
        (c for c in cases_ if c["group"] == algorithm), key=lambda c: (c["nv"], c["subject"])
    )
    return (
        [c["nv"] for c in rows],
        [c["variants"][0]["median_ns"] for c in rows],
        [c["subject"] for c in rows],
    )


def fits(cases_: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Least-squares t = a + b nv + c nv² per algorithm [ns], and t(nv) / nv at the largest."""
    out = {}
    for algorithm in ALGORITHMS:
        nv, t, _ = series(cases_, algorithm)
        if len(nv) < 3:
            continue
        x = np.asarray(nv, dtype=float)
        y = np.asarray(t)
        linear = np.polyfit(x, y, 1)
        quadratic = np.polyfit(x, y, 2)
        out[algorithm] = {
            "linear_slope_ns_per_joint": float(linear[0]),
            "linear_intercept_ns": float(linear[1]),
            "quadratic_ns": [float(c) for c in quadratic],
            "growth_2_to_max": float(y[-1] / y[0]),
            **(
                {"exponent_above_6": float(np.polyfit(np.log(x[x >= 6]), np.log(y[x >= 6]), 1)[0])}
                if (x >= 6).sum() >= 3
                else {}
            ),
            "nv_range": [int(x[0]), int(x[-1])],
        }
    return out


def plot(data: dict[str, Any], path: Path) -> Path:
    """Median time [µs] against nv, one line per algorithm, robots labelled."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    markers = {"rnea": "o", "crba": "s", "aba": "^", "coriolis": "D"}
    for algorithm in ALGORITHMS:
        nv, t, _ = series(data["cases"], algorithm)
        if nv:
            ax.plot(nv, np.asarray(t) / 1e3, marker=markers[algorithm], label=LABELS[algorithm])
    nv, _, names = series(data["cases"], "rnea")
    by_nv: dict[int, list[str]] = {}
    for x, name in zip(nv, names, strict=True):
        by_nv.setdefault(x, []).append(name)
    ax.set_xlabel("degrees of freedom nv")
    ax.set_ylabel("median time per call [µs]")
    ax.set_yscale("log")
    ax.set_xscale("log")
    ax.set_xticks(sorted(by_nv))
    ax.set_xticklabels([str(x) for x in sorted(by_nv)])
    legend = "\n".join(f"nv = {x}: {', '.join(by_nv[x])}" for x in sorted(by_nv))
    ax.text(
        0.98,
        0.03,
        legend,
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=7,
        color="0.3",
        multialignment="left",
        bbox={"facecolor": "white", "edgecolor": "0.8", "alpha": 0.9},
    )
    ax.minorticks_off()
    ticks = [0.2, 0.3, 0.5, 1, 2, 3, 5, 10, 20]
    ax.set_yticks(ticks)
    ax.set_yticklabels([f"{t:g}" for t in ticks])
    ax.grid(True, which="major", alpha=0.3)
    low = min(min(series(data["cases"], a)[1]) for a in ALGORITHMS) / 1e3
    high = max(max(series(data["cases"], a)[1]) for a in ALGORITHMS) / 1e3
    ax.set_ylim(low / 1.3, high * 1.3)
    machine = data["machine"]
    ax.set_title(
        f"Pinocchio {data['versions'].get('pin')} from Python, {machine['cpu']}", fontsize=9
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


# ------------------------------------------------------------------------------ report
def report(data: dict[str, Any]) -> str:
    fmt = harness.fmt_ns
    out = ["## Scaling with the number of joints (`benchmarks/scaling.py`)\n"]
    out.append(
        "Median time per call of the raw Pinocchio algorithms from Python on "
        "example-robot-data robots (gravity −z). Each algorithm was first checked on "
        f"{data['cases'][0]['verified']['states']} random states against an independent "
        "combination of the others (RNEA = M a + C v + g; CRBA = columns of RNEA; "
        "ABA = M⁻¹(τ − C v − g); C v = RNEA(q, v, 0) − g), 1e-10 relative.\n"
    )
    out.append("![time against nv](results/scaling.png)\n")
    subjects = []
    for c in data["cases"]:
        if c["subject"] not in [s for s, _ in subjects]:
            subjects.append((c["subject"], c))
    subjects.sort(key=lambda sc: (sc[1]["nv"], sc[0]))
    rows = []
    by = {(c["group"], c["subject"]): c for c in data["cases"]}
    for subject, c in subjects:
        row = [f"`{subject}`", str(c["nv"]), str(c.get("nq", c["nv"]))]
        for algorithm in ALGORITHMS:
            case = by.get((algorithm, subject))
            row.append(fmt(case["variants"][0]["median_ns"]) if case else "—")
        rows.append(row)
    out.append(
        harness.markdown_table(
            ["robot", "nv", "nq", "RNEA", "CRBA", "ABA", "Coriolis matrix"], rows, "lrrrrrr"
        )
    )
    fits_ = data.get("extra", {}).get("fits", {})
    if fits_:
        lines = ["", "What the numbers say:", ""]
        for algorithm in ALGORITHMS:
            f = fits_.get(algorithm)
            if not f:
                continue
            lo, hi = f["nv_range"]
            lines.append(
                f"- {LABELS[algorithm]}: {f['growth_2_to_max']:.1f}× longer at nv = {hi} than at "
                f"nv = {lo}; a straight-line fit gives {f['linear_intercept_ns']:.0f} ns + "
                f"{f['linear_slope_ns_per_joint']:.0f} ns per joint."
            )
        exponents = {a: f["exponent_above_6"] for a, f in fits_.items() if "exponent_above_6" in f}
        if exponents:
            text = ", ".join(f"{a} {k:.2f}" for a, k in exponents.items())
            superlinear = [a for a, k in exponents.items() if k > 1.15]
            lines.append(
                f"- From nv = 6 up, the times grow as nv^k with k = {text} (a power-law fit). "
                + (
                    f"Superlinear: {', '.join(superlinear)}. "
                    if superlinear
                    else "None grows measurably faster than linearly: CRBA and the Coriolis "
                    "matrix cost O(n d) for a tree of depth d, and the humanoids' branched "
                    "trees (legs, arms, head from the torso) are shallow. "
                )
                + "Below about 7 joints the fixed cost of a call from Python (argument "
                "conversion, allocation of the result) is a large share of the time."
            )
        out.append("\n".join(lines) + "\n")
    return "\n".join(out)


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
