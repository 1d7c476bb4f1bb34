"""MLS §2–§3: the open-chain models of the sources' closed forms against Pinocchio.

For each bundled robot with a closed form, at random states: the largest norm-relative
difference between the hand-written closed form (:mod:`pinarm.closed_form`) and Pinocchio for M
(``crba``), C (``computeCoriolisMatrix``), g and τ (``rnea``); the skew-symmetry residual of
Ṁ − 2C (MLS Lemma 4.2) and the symmetry Γ_ijk = Γ_ikj of the Christoffel symbols (MLS eq. (4.22))
that build C (eq. (4.23)); and every slip found in the sources, with the printed and corrected
expressions.
"""

from __future__ import annotations

import numpy as np

import pinarm
from pinarm.closed_form import MODULES, for_robot
from pinarm.examples.report import Report, Row, computed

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
    return Report(
        key=KEY,
        title="closed forms of the sources against Pinocchio",
        source="mls-ch4 §2–§3 (eqs. 4.7, 4.11, 4.22–4.23, Examples 4.1–4.4); "
        "exam Ex. 1, 3, 4; notes §7.3",
        rows=tuple(rows),
        checks=checks,
    )
