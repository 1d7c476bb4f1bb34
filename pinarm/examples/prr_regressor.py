"""Exam Ex. 1: the PRR robot's linear parametrization Y(q, q̇, q̈) a = τ and its minimal coefficients.

pinarm stacks Pinocchio's joint-torque regressor over random states and finds the base
parameters by QR with column pivoting (:func:`pinarm.analysis.base_parameters`), under the
exercise's assumptions (each link's CoM on its axis — z for link 1, y for link 2, x for link 3
in the URDF's joint frames — and diagonal barycentric inertias) and in general. The exam's
count (30 standard parameters, 15 removed by the assumptions, 7 that never appear, 8 that
appear in 5 combinations a1…a5) is compared; the base combinations are mapped to the a_i of
eq. (1), whose values come from ``robot.parameters``; the regressor of eq. (3) is checked
against Pinocchio's RNEA.

Pinocchio's parameters are inertias about the joint-frame origin (I = I_C + m S(c)ᵀS(c)), the
exam's are barycentric: with the CoM on a link axis the two sets correspond one to one, so the
counts agree, and eq. (1) reads a2 = I2,yy + I3,xx, a3 = I3,yy − I3,xx, a4 = m3 c3,x,
a5 = I3,zz in joint-frame terms (I3,yy = Ic3,yy + m3 dc3², I3,zz = Ic3,zz + m3 dc3²).
pinarm's URDF has Ic3,zz = 0.04 kg m², not the first parameter set's 0.045, which violates the
triangle inequality of inertia (robots/robots.toml).

With an output folder it draws the singular values of the stacked regressor (the columns that
appear, each scaled to unit norm, as :func:`~pinarm.analysis.base_parameters` does) and the
pivoted QR's |R_ii| / |R_11| that the rank tolerance is applied to, under the exercise's
assumptions and in general: 5 and 11 values above the tolerance, the rest at rounding level.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pinarm
from pinarm.analysis import (
    Assumptions,
    BaseParameters,
    base_parameters,
    base_regressor,
    regressor,
    stacked_regressor,
    standard_parameters,
)
from pinarm.examples.report import Report, Row, compare, computed

__all__ = [
    "AXES",
    "KEY",
    "N_STATES",
    "SEED",
    "exam_coefficients",
    "exam_regressor",
    "run",
    "scaled_singular_values",
]

KEY = "prr_regressor"
AXES = ("z", "y", "x")  # each link's axis carrying its CoM, in its joint frame
N_STATES = 20  # random states for the regressor checks
SEED = 7


def exam_coefficients(p: dict[str, float]) -> np.ndarray:
    """a1…a5 of eq. (1) from the barycentric parameters in ``robot.parameters``."""
    m1, m2, m3, dc3 = p["m1"], p["m2"], p["m3"], p["dc3"]
    return np.array(
        [
            m1 + m2 + m3,
            p["Ic2yy"] + p["Ic3xx"],
            p["Ic3yy"] - p["Ic3xx"] + m3 * dc3**2,
            m3 * dc3,
            p["Ic3zz"] + m3 * dc3**2,
        ]
    )


def exam_regressor(
    q: np.ndarray, v: np.ndarray, a: np.ndarray, g0: float, printed: bool
) -> np.ndarray:
    """Y of eq. (3), shape (3, 5); ``printed=True`` keeps the printed Y23 = c3 q̈2 − 2 s3 c3 q̇2 q̇3.

    The correct entry is c3² q̈2 − 2 s3 c3 q̇2 q̇3, since M22 = a2 + a3 c3².
    """
    s2, c2, s3, c3 = np.sin(q[1]), np.cos(q[1]), np.sin(q[2]), np.cos(q[2])
    _, dq2, dq3 = v
    ddq1, ddq2, ddq3 = a
    Y = np.zeros((3, 5))
    Y[0, 0] = ddq1 + g0
    Y[0, 3] = (
        s2 * c3 * (dq2**2 + dq3**2) + 2 * c2 * s3 * dq2 * dq3 - c2 * c3 * ddq2 + s2 * s3 * ddq3
    )
    Y[1, 1] = ddq2
    Y[1, 2] = (c3 if printed else c3**2) * ddq2 - 2 * s3 * c3 * dq2 * dq3
    Y[1, 3] = -(ddq1 + g0) * c2 * c3
    Y[2, 2] = s3 * c3 * dq2**2
    Y[2, 3] = (ddq1 + g0) * s2 * s3
    Y[2, 4] = ddq3
    return Y


def _coefficient_rows(names: tuple[str, ...]) -> np.ndarray:
    """a = F π in Pinocchio's joint-frame parameters, shape (5, p)."""
    index = {n: i for i, n in enumerate(names)}
    F = np.zeros((5, len(names)))
    for body in ("link1", "link2", "link3"):
        F[0, index[f"{body}.m"]] = 1.0
    F[1, index["link2.I_yy"]] = 1.0
    F[1, index["link3.I_xx"]] = 1.0
    F[2, index["link3.I_yy"]] = 1.0
    F[2, index["link3.I_xx"]] = -1.0
    F[3, index["link3.mc_x"]] = 1.0
    F[4, index["link3.I_zz"]] = 1.0
    return F


def _combination(row: np.ndarray, expressions: tuple[str, ...]) -> str:
    terms = []
    for c, text in zip(row, expressions, strict=True):
        if abs(c) < 1e-9:
            continue
        sign = "-" if c < 0 else "+"
        factor = "" if abs(abs(c) - 1) < 1e-9 else f"{abs(c):g} "
        terms.append(f"{sign} {factor}({text})")
    joined = " ".join(terms)
    return joined[2:] if joined.startswith("+ ") else joined


def scaled_singular_values(W: np.ndarray, base: BaseParameters) -> np.ndarray:
    """σ of the stacked regressor's appearing columns (not removed by the assumptions, not
    zero), each scaled to unit norm as in :func:`~pinarm.analysis.base_parameters`."""
    gone = set(base.removed) | set(base.never_appear)
    columns = [i for i, name in enumerate(base.names) if name not in gone]
    Wa = W[:, columns]
    return np.linalg.svd(Wa / np.linalg.norm(Wa, axis=0), compute_uv=False)


def _figure(
    out: Path, sigma: dict[str, np.ndarray], bases: dict[str, BaseParameters]
) -> tuple[str, ...]:
    from pinarm.viz import plots

    sets: dict[str, np.ndarray] = {}
    for name, base in bases.items():
        sets[f"σ_i / σ_1, {name} ({base.appearing} columns)"] = sigma[name]
        sets[f"pivoted QR |R_ii| / |R_11|, {name}"] = base.r_diagonal
    rtol = next(iter(bases.values())).rtol
    saved = plots.singular_values(
        sets,
        Path(out) / "regressor_singular_values.png",
        tol=rtol,
        ylabel="σ_i / σ_1, |R_ii| / |R_11| [-]",
        title="Stacked regressor of the PRR robot: 5 base parameters (exam), 11 in general",
    )
    return (str(saved.path),)


def _count(quantity: str, value: int, printed: str, note: str = "") -> Row:
    return compare(quantity, value, printed, note)


def run(out: Path | None = None) -> Report:
    """Base parameters of the PRR robot under the exam's assumptions and in general.

    With ``out``, the singular-value figure goes there (see the module docstring)."""
    robot = pinarm.load("prr")
    p = robot.parameters
    g0 = p["g0"]
    assumptions = Assumptions.links_along(AXES)
    base = base_parameters(robot, assumptions=assumptions)
    general = base_parameters(robot)
    pi = standard_parameters(robot)
    # The matrix base_parameters factorizes (its defaults: 40 states, seed 0), by SVD.
    W = stacked_regressor(robot, 40, np.random.default_rng(0))
    sigma = {"exam's assumptions": scaled_singular_values(W, base)}
    sigma["general"] = scaled_singular_values(W, general)
    svd_rank = [int(np.sum(s / s[0] > base.rtol)) for s in sigma.values()]

    # Base parameters ↔ a1…a5: a = T β with T from the two combination matrices.
    F = _coefficient_rows(base.names)
    T = F @ np.linalg.pinv(base.combinations)
    same_span = bool(np.allclose(T @ base.combinations, F, atol=1e-9))
    a_params = exam_coefficients(p)
    a_from_base = T @ base.values
    a_from_model = F @ pi

    rng = np.random.default_rng(SEED)
    err_full = err_base = err_exam = err_printed = 0.0
    for _ in range(N_STATES):
        q = robot.random_configuration(rng)
        v = rng.uniform(-2, 2, robot.nv)
        a = rng.uniform(-2, 2, robot.nv)
        tau = robot.rnea(q, v, a)
        scale = 1.0 + np.abs(tau).max()
        err_full = max(err_full, np.abs(regressor(robot, q, v, a) @ pi - tau).max() / scale)
        Yb = base_regressor(robot, base, q, v, a)
        err_base = max(err_base, np.abs(Yb @ base.values - tau).max() / scale)
        err_exam = max(
            err_exam, np.abs(exam_regressor(q, v, a, g0, False) @ a_params - tau).max() / scale
        )
        err_printed = max(
            err_printed, np.abs(exam_regressor(q, v, a, g0, True) @ a_params - tau).max() / scale
        )

    T_rounded = np.round(T, 12) + 0.0
    expressions = base.expressions()
    matched = [f"a{k + 1} = {_combination(T_rounded[k], expressions)}" for k in range(5)]
    rows = (
        _count("standard parameters 10 n", len(base.names), "30"),
        _count(
            "removed by the assumptions (CoM on the link axis, diagonal I_C)",
            len(base.removed),
            "15",
        ),
        _count("never appear", len(base.never_appear), "7"),
        computed("parameters that never appear (joint-frame names)", list(base.never_appear)),
        _count("appear in combinations", base.appearing, "8"),
        _count("base parameters p (exam's assumptions)", base.rank, "5"),
        computed("base parameters β (QR with pivoting)", list(base.expressions())),
        computed("β values from the URDF [kg, kg m, kg m²]", base.values),
        computed("a = T β (rows a1…a5, columns β1…β5)", T_rounded),
        computed("a1…a5 matched to the base parameters", matched),
        compare(
            "a1…a5 from robot.parameters, eq. (1) [kg, kg m², kg m², kg m, kg m²]",
            a_params,
            ["7.5", "0.034", "0.21975", "0.525", "0.22375"],
            "printed: the symbolic eq. (1) evaluated with robots.toml's numbers",
        ),
        computed("a1…a5 from the base parameters (T β)", a_from_base),
        computed(
            "base parameters without assumptions",
            general.rank,
            f"{general.appearing} appear, {len(general.never_appear)} never appear",
        ),
        computed("base parameters without assumptions, β", list(general.expressions())),
        computed(
            f"rank by SVD of the stacked regressor (σ_i / σ_1 > {base.rtol:g}): exam's "
            "assumptions, general",
            svd_rank,
            "appearing columns scaled to unit norm; the next σ_i / σ_1 is below 1e-15",
        ),
        computed("max |Y π − τ| / (1 + |τ|), Pinocchio's regressor", err_full),
        computed("max |Y_b β − τ| / (1 + |τ|), base regressor", err_base),
        Row(
            "eq. (3) Y23",
            "c3² q̈2 − 2 s3 c3 q̇2 q̇3",
            "c3 q̈2 − 2 s3 c3 q̇2 q̇3",
            "erratum",
            f"M22 = a2 + a3 c3² needs c3²; printed entry gives max |Y a − τ|/(1+|τ|) = "
            f"{err_printed:.3g}, corrected {err_exam:.1e}",
        ),
    )
    checks = {
        "Y π = rnea to 1e-10": bool(err_full <= 1e-10),
        "Y_b β = rnea to 1e-10": bool(err_base <= 1e-10),
        "eq. (3) corrected: Y a = rnea to 1e-10": bool(err_exam <= 1e-10),
        "base parameters span a1…a5 (same row space)": same_span,
        "a1…a5 from robot.parameters equal T β": bool(
            np.allclose(a_from_base, a_params, atol=1e-12)
        ),
        "a1…a5 from the URDF's inertias equal robot.parameters": bool(
            np.allclose(a_from_model, a_params, atol=1e-12)
        ),
        "exam's count 5 / 7 / 15 / 8": (
            base.rank,
            len(base.never_appear),
            len(base.removed),
            base.appearing,
        )
        == (5, 7, 15, 8),
    }
    figures = (
        () if out is None else _figure(out, sigma, {"exam's assumptions": base, "general": general})
    )
    return Report(
        key=KEY,
        title="PRR robot: regressor, base parameters, coefficients a1…a5",
        source="robotics2-exam-2024-07-08 Ex. 1, eqs. (1)–(3)",
        rows=rows,
        checks=checks,
        figures=figures,
    )
