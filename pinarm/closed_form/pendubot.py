"""Pendubot: a 2R arm in the vertical xy-plane, only joint 1 actuated (exam Ex. 4, eq. (20)).

Links l1 [m], centres of mass at dc1, dc2 from the joints, masses m1, m2 [kg], barycentric
inertias I1, I2 about z [kg m²]; angles from +x, gravity along −y, g0 = −``gravity[1]`` [m/s²] (a z
component does no work in the plane and is ignored). q = (q1, q2) [rad], Pinocchio's order
(joint1, joint2).

Exam eq. (20), with the dynamic coefficients (the exam leaves them symbolic; a4 is eq. (22))

    a1 = I1 + m1 dc1² + I2 + m2 (l1² + dc2²),  a2 = m2 l1 dc2,  a3 = I2 + m2 dc2²,
    a4 = g0 (m1 dc1 + m2 l1),  a5 = g0 m2 dc2:

    M = [[a1 + 2 a2 c2, a3 + a2 c2], [a3 + a2 c2, a3]]
    c = (−a2 s2 (q̇2² + 2 q̇1 q̇2), a2 s2 q̇1²)       (printed with q̈2², q̈1²: see ERRATA)
    g = (a4 c1 + a5 c12, a5 c12)
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.closed_form import Erratum, g0_along, matrix, matvec, require, state, vector

__all__ = [
    "ERRATA",
    "JOINTS",
    "NAME",
    "PARAMETERS",
    "SOURCE",
    "C",
    "M",
    "christoffel",
    "coefficients",
    "g",
    "rnea",
]

NAME = "pendubot"
SOURCE = "robotics2-exam-2024-07-08.txt, Exercise 4, eqs. (20)–(22)"
JOINTS = ("joint1", "joint2")
PARAMETERS = ("m1", "m2", "l1", "dc1", "dc2", "I1", "I2")
_N = 2

ERRATA = (
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 4, eq. (20), Coriolis and centrifugal vector",
        printed="(−a2 sin q2 (q̈2² + 2 q̇1 q̇2), a2 sin q2 q̈1²)",
        corrected="(−a2 sin q2 (q̇2² + 2 q̇1 q̇2), a2 sin q2 q̇1²)",
        note="Velocities squared, not accelerations: the terms are quadratic in q̇.",
    ),
)


def coefficients(p: Mapping[str, float], g0: float = 0.0) -> tuple[float, ...]:
    """(a1, ..., a5) of exam eq. (20); a4, a5 carry g0 [m/s²] (a4 as in eq. (22))."""
    m1, m2, l1, dc1, dc2, i1, i2 = require(p, PARAMETERS, NAME)
    a1 = i1 + m1 * dc1**2 + i2 + m2 * (l1**2 + dc2**2)
    a2 = m2 * l1 * dc2
    a3 = i2 + m2 * dc2**2
    a4 = g0 * (m1 * dc1 + m2 * l1)
    a5 = g0 * m2 * dc2
    return a1, a2, a3, a4, a5


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Inertia matrix of exam eq. (20) [kg m²]: q (..., 2) -> (..., 2, 2)."""
    a1, a2, a3, _, _ = coefficients(p)
    q = state(q, _N, "q")
    c2 = np.cos(q[..., 1])
    return matrix([[a1 + 2.0 * a2 * c2, a3 + a2 * c2], [a3 + a2 * c2, a3]])


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols (MLS eq. (4.22)) of the M of eq. (20): -> (..., 2, 2, 2) [kg m²].

    Γ112 = Γ121 = Γ122 = −a2 s2, Γ211 = a2 s2, all others 0 (1-based indices).
    """
    _, a2, _, _, _ = coefficients(p)
    q = state(q, _N, "q")
    h = a2 * np.sin(q[..., 1])
    gamma = np.zeros((*q.shape[:-1], 2, 2, 2))
    gamma[..., 0, 0, 1] = gamma[..., 0, 1, 0] = gamma[..., 0, 1, 1] = -h
    gamma[..., 1, 0, 0] = h
    return gamma


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel Coriolis matrix (MLS eq. (4.23)) whose C q̇ is eq. (20)'s vector: (..., 2, 2).

    C = ``[[−a2 s2 q̇2, −a2 s2 (q̇1 + q̇2)], [a2 s2 q̇1, 0]]`` [kg m²/s].
    """
    _, a2, _, _, _ = coefficients(p)
    q = state(q, _N, "q")
    v = state(v, _N, "v")
    h = a2 * np.sin(q[..., 1])
    v1, v2 = v[..., 0], v[..., 1]
    return matrix([[-h * v2, -h * (v1 + v2)], [h * v1, 0.0]])


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """Gravity vector of exam eq. (20): (a4 c1 + a5 c12, a5 c12) [N m], -> (..., 2).

    g0 = −``gravity[1]`` [m/s²]; an x component of gravity raises InputError naming ``gravity``.
    """
    g0 = g0_along(gravity, axis=1, ignored=(2,), robot=NAME)
    _, _, _, a4, a5 = coefficients(p, g0)
    q = state(q, _N, "q")
    c12 = np.cos(q[..., 0] + q[..., 1])
    return vector([a4 * np.cos(q[..., 0]) + a5 * c12, a5 * c12])


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """Left-hand side of exam eq. (20), M q̈ + c + g [N m]: -> (..., 2) (equals (τ, 0))."""
    a = state(a, _N, "a")
    v = state(v, _N, "v")
    return matvec(M(q, p), a) + matvec(C(q, v, p), v) + g(q, p, gravity)
