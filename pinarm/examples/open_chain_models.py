"""MLS §2–§3: the open-chain models of the sources by four routes.

For each bundled robot with a closed form, at random states: the largest norm-relative
difference between the hand-written closed form (:mod:`pinarm.closed_form`) and Pinocchio for M
(``crba``), C (``computeCoriolisMatrix``), g and τ (``rnea``); the skew-symmetry residual of
Ṁ − 2C (MLS Lemma 4.2) and the symmetry Γ_ijk = Γ_ikj of the Christoffel symbols (MLS eq. (4.22))
that build C (eq. (4.23)); the Lagrangian derived by sympy from the URDF
(:func:`pinarm.symbolic.derive`) against Pinocchio, and M, C by the product-of-exponentials
formulas of MLS Prop. 4.3 (:func:`pinarm.symbolic.poe_model`) against Pinocchio; symbolically,
the derived M equals the notes' §7.3 and MLS eq. (4.10) formulas; and every slip found in the
sources, with the printed and corrected expressions.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

import pinarm
from pinarm import symbolic
from pinarm.closed_form import MODULES, for_robot
from pinarm.examples.report import Report, Row, computed

__all__ = [
    "KEY",
    "ROBOTS",
    "SEED",
    "STATES",
    "SYMBOLIC_STATES",
    "TOLERANCE",
    "book_formulas_hold",
    "compare_robot",
    "run",
    "symbolic_routes",
]

KEY = "open_chain_models"
ROBOTS = (
    "planar_2r",
    "elbow_3r",
    "scara",
    "spherical_pendulum",
    "planar_2r_point_mass",
    "pendubot",
    "prr",
    "two_mass_elastic",
)
STATES = 200
SYMBOLIC_STATES = 20
SEED = 0
TOLERANCE = 1e-10


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / (1.0 + np.linalg.norm(b)))


def compare_robot(name: str, states: int = STATES, seed: int = SEED) -> dict[str, float]:
    """Worst differences closed form vs Pinocchio over random states, and the two residuals."""
    robot = pinarm.load(name)
    closed = for_robot(robot, check=False)  # the comparison below is the check
    rng = np.random.default_rng(seed)
    worst = dict.fromkeys(("M", "C", "g", "rnea", "skew", "christoffel symmetry"), 0.0)
    for _ in range(states):
        q = robot.random_configuration(rng)
        v, a = rng.uniform(-2, 2, robot.nv), rng.uniform(-2, 2, robot.nv)
        worst["M"] = max(worst["M"], _rel(closed.M(q), robot.M(q)))
        worst["C"] = max(worst["C"], _rel(closed.C(q, v), robot.C(q, v)))
        worst["g"] = max(worst["g"], _rel(closed.g(q), robot.g(q)))
        worst["rnea"] = max(worst["rnea"], _rel(closed.rnea(q, v, a), robot.rnea(q, v, a)))
        N = robot.Mdot(q, v) - 2 * robot.C(q, v)
        worst["skew"] = max(worst["skew"], _rel(N + N.T, np.zeros_like(N)))
        gamma = closed.christoffel(q)
        worst["christoffel symmetry"] = max(
            worst["christoffel symmetry"], _rel(gamma, np.swapaxes(gamma, -1, -2))
        )
    return worst


def symbolic_routes(name: str, states: int = SYMBOLIC_STATES, seed: int = SEED) -> dict[str, float]:
    """Worst differences of the sympy derivation and of the PoE formulas against Pinocchio."""
    robot = pinarm.load(name)
    derivation = symbolic.derive(robot)
    poe = symbolic.poe_model(robot)
    rng = np.random.default_rng(seed)
    worst = dict.fromkeys(("sympy M", "sympy C", "sympy g", "PoE M", "PoE C"), 0.0)
    for _ in range(states):
        q = robot.random_configuration(rng)
        v = rng.uniform(-2, 2, robot.nv)
        M, C = robot.M(q), robot.C(q, v)
        pairs = {
            "sympy M": (derivation.evaluate(derivation.M, q), M),
            "sympy C": (derivation.evaluate(derivation.C, q, v), C),
            "sympy g": (derivation.evaluate(derivation.g, q), robot.g(q)),
            "PoE M": (poe.M(q), M),
            "PoE C": (poe.C(q, v), C),
        }
        for key, (value, reference) in pairs.items():
            value = np.asarray(value, dtype=float).reshape(reference.shape)
            worst[key] = max(worst[key], _rel(value, reference))
    worst["derivation time [s]"] = derivation.seconds
    return worst


def book_formulas_hold() -> dict[str, bool]:
    """The sympy M with symbolic parameters equals the printed formulas, symbolically."""
    point = symbolic.derive(pinarm.load("planar_2r_point_mass"), numeric=False)
    s = {sym.name: sym for sym in point.parameters}
    L1, L2, m1, m2 = sp.symbols("L1 L2 m1 m2", positive=True)
    c2 = sp.cos(point.q[1])
    notes = sp.Matrix(  # notes §7.3 / §22.1
        [
            [
                (m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c2,
                m2 * L2**2 + m2 * L1 * L2 * c2,
            ],
            [m2 * L2**2 + m2 * L1 * L2 * c2, m2 * L2**2],
        ]
    )
    derived = point.M.subs({s["c1x"]: L1, s["d2x"]: L1, s["c2x"]: L2, s["m1"]: m1, s["m2"]: m2})
    bars = symbolic.derive(pinarm.load("planar_2r"), numeric=False)
    b = {sym.name: sym for sym in bars.parameters}
    alpha = (
        b["I1zz"] + b["I2zz"] + b["m1"] * b["c1x"] ** 2 + b["m2"] * (b["d2x"] ** 2 + b["c2x"] ** 2)
    )
    beta, delta = b["m2"] * b["d2x"] * b["c2x"], b["I2zz"] + b["m2"] * b["c2x"] ** 2
    c = sp.cos(bars.q[1])
    mls = sp.Matrix([[alpha + 2 * beta * c, delta + beta * c], [delta + beta * c, delta]])  # (4.10)
    return {
        "planar_2r_point_mass: sympy M = notes §7.3, symbolically": bool(
            sp.simplify(derived - notes) == sp.zeros(2, 2)
        ),
        "planar_2r: sympy M = MLS eq. (4.10), symbolically": bool(
            sp.simplify(bars.M - mls) == sp.zeros(2, 2)
        ),
    }


def run() -> Report:
    """Compare every closed form with Pinocchio and list the sources' slips."""
    rows: list[Row] = []
    checks: dict[str, bool] = {}
    for name in ROBOTS:
        module = MODULES[name]
        worst = compare_robot(name)
        for quantity, value in worst.items():
            rows.append(
                computed(
                    f"{name}: max rel. difference, {quantity}",
                    value,
                    f"{module.SOURCE}; {STATES} random states",
                )
            )
            checks[f"{name}: {quantity} below {TOLERANCE:g}"] = value < TOLERANCE
        for quantity, value in symbolic_routes(name).items():
            note = "pinarm.symbolic.derive" if quantity.startswith("sympy") else "MLS Prop. 4.3"
            if quantity.startswith("derivation"):
                rows.append(computed(f"{name}: {quantity}", round(value, 3), "sympy, exact"))
                continue
            rows.append(
                computed(f"{name}: max rel. difference, {quantity} vs Pinocchio", value, note)
            )
            checks[f"{name}: {quantity} below {TOLERANCE:g}"] = value < TOLERANCE
        for erratum in module.ERRATA:
            rows.append(
                Row(
                    quantity=f"{name}: {erratum.source}, {erratum.location}",
                    value=erratum.corrected,
                    printed=erratum.printed,
                    verdict="erratum",
                    note=erratum.note,
                )
            )
    for check, holds in book_formulas_hold().items():
        rows.append(computed(check, holds, "sympy: the simplified difference is zero"))
        checks[check] = holds
    return Report(
        key=KEY,
        title="closed forms of the sources against Pinocchio",
        source="mls-ch4 §2–§3 (eqs. 4.7, 4.11, 4.22–4.23, Examples 4.1–4.4); "
        "exam Ex. 1, 3, 4; notes §7.3",
        rows=tuple(rows),
        checks=checks,
    )
