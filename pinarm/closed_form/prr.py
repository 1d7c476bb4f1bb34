"""PRR robot of the exam's Ex. 1: M(q), the coefficients of eq. (1), c(q, q̇) and g(q) of eq. (2).

q1 [m] prismatic along +z; joint 2 [rad] about y at the top of link 1; joint 3 [rad] at l2 along
y of link 2, about link 2's z axis; p_c3 = (dc3 c2 c3, l2 + dc3 s3, q1 − dc3 s2 c3). Masses m_i
[kg], barycentric inertias Ic2yy, Ic3xx, Ic3yy, Ic3zz [kg m²]. Gravity along −z,
g0 = −``gravity[2]`` [m/s²]. q = (q1, q2, q3), Pinocchio's order (joint1, joint2, joint3).

Exam eq. (1): a1 = m1 + m2 + m3, a2 = Ic2yy + Ic3xx, a3 = Ic3yy − Ic3xx + m3 dc3²,
a4 = m3 dc3, a5 = Ic3zz + m3 dc3², and

    M = [[a1, −a4 c2 c3, a4 s2 s3], [−a4 c2 c3, a2 + a3 c3², 0], [a4 s2 s3, 0, a5]]
    c = (a4 (s2 c3 (q̇2² + q̇3²) + 2 c2 s3 q̇2 q̇3), −2 a3 s3 c3 q̇2 q̇3, a3 s3 c3 q̇2²)
    g = (a1 g0, −a4 g0 c2 c3, a4 g0 s2 s3)                                          (eq. (2))

The exam prints only the vector c; the Christoffel matrix (MLS eq. (4.23)) derived from M is

    C = [[0, a4 (s2 c3 q̇2 + c2 s3 q̇3), a4 (c2 s3 q̇2 + s2 c3 q̇3)],
         [0, −a3 s3 c3 q̇3,             −a3 s3 c3 q̇2            ],
         [0,  a3 s3 c3 q̇2,              0                       ]],

with C q̇ = c. (l2 and dc1 do not enter the dynamics: joint 3's axis meets joint 2's, and dc1
only shifts the potential by a constant.)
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
    "c",
    "christoffel",
    "coefficients",
    "g",
    "regressor",
    "rnea",
]

NAME = "prr"
SOURCE = "robotics2-exam-2024-07-08.txt, Exercise 1, M(q) and eqs. (1)–(3)"
JOINTS = ("joint1", "joint2", "joint3")
PARAMETERS = ("dc3", "m1", "m2", "m3", "Ic2yy", "Ic3xx", "Ic3yy", "Ic3zz")
_N = 3

ERRATA = (
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 1, kinetic energy T2",
        printed="T2 = ½ m2 q̇1² + ½ I_c2,yy q̇1²",
        corrected="T2 = ½ m2 q̇1² + ½ I_c2,yy q̇2²",
        note="Link 2 translates with q̇1 and rotates about y with q̇2 (M22 contains I_c2,yy).",
    ),
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 1, v_c3 = ṗ_c3, first component",
        printed="−d_c3 (s2 c3 q̇2 + c3 s3 q̇3)",
        corrected="−d_c3 (s2 c3 q̇2 + c2 s3 q̇3)",
        note="d/dt (d_c3 c2 c3) = −d_c3 (s2 c3 q̇2 + c2 s3 q̇3).",
    ),
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 1, kinetic energy T3, second term",
        printed="½ m3 (… + (s2 s3 q̇1 − d_c3 q̇3)² + …)",
        corrected="½ m3 (… + (s2 s3 q̇1 + d_c3 q̇3)² + …)",
        note=(
            "The y component of ³v_c3 printed just before is s2 s3 q̇1 + d_c3 q̇3; the printed "
            "M13 = +m3 d_c3 s2 s3 follows from the + sign."
        ),
    ),
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 1, regressor Y of eq. (3), row 2, column 3",
        printed="c3 q̈2 − 2 s3 c3 q̇2 q̇3",
        corrected="c3² q̈2 − 2 s3 c3 q̇2 q̇3",
        note="M22 = a2 + a3 c3², so a3 multiplies c3² q̈2.",
    ),
)


def coefficients(p: Mapping[str, float]) -> tuple[float, float, float, float, float]:
    """(a1, ..., a5) of exam eq. (1) [kg, kg m², kg m², kg m, kg m²]."""
    dc3, m1, m2, m3, ic2yy, ic3xx, ic3yy, ic3zz = require(p, PARAMETERS, NAME)
    a1 = m1 + m2 + m3
    a2 = ic2yy + ic3xx
    a3 = ic3yy - ic3xx + m3 * dc3**2
    a4 = m3 * dc3
    a5 = ic3zz + m3 * dc3**2
    return a1, a2, a3, a4, a5


def _angles(q: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(q, s2, c2, s3, c3): q checked, shape (..., 3), and the sines and cosines of q2, q3."""
    q = state(q, _N, "q")
    return q, np.sin(q[..., 1]), np.cos(q[..., 1]), np.sin(q[..., 2]), np.cos(q[..., 2])


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Inertia matrix M(q) of exam Ex. 1 in the coefficients of eq. (1): -> (..., 3, 3)."""
    a1, a2, a3, a4, a5 = coefficients(p)
    _, s2, c2, s3, c3 = _angles(q)
    m12 = -a4 * c2 * c3
    m13 = a4 * s2 * s3
    zero = np.zeros_like(m12)
    return matrix(
        [
            [zero + a1, m12, m13],
            [m12, a2 + a3 * c3**2, zero],
            [m13, zero, zero + a5],
        ]
    )


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols (MLS eq. (4.22)) of exam Ex. 1's M: -> (..., 3, 3, 3) [kg m, kg m²].

    Nonzero (1-based): Γ122 = Γ133 = a4 s2 c3, Γ123 = Γ132 = a4 c2 s3,
    Γ223 = Γ232 = −a3 s3 c3, Γ322 = a3 s3 c3.
    """
    _, _, a3, a4, _ = coefficients(p)
    q, s2, c2, s3, c3 = _angles(q)
    gamma = np.zeros((*q.shape[:-1], 3, 3, 3))
    gamma[..., 0, 1, 1] = gamma[..., 0, 2, 2] = a4 * s2 * c3
    gamma[..., 0, 1, 2] = gamma[..., 0, 2, 1] = a4 * c2 * s3
    gamma[..., 1, 1, 2] = gamma[..., 1, 2, 1] = -a3 * s3 * c3
    gamma[..., 2, 1, 1] = a3 * s3 * c3
    return gamma


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel Coriolis matrix (MLS eq. (4.23)) with C q̇ = the exam's c(q, q̇): (..., 3, 3)."""
    _, _, a3, a4, _ = coefficients(p)
    _, s2, c2, s3, c3 = _angles(q)
    v = state(v, _N, "v")
    v2, v3 = v[..., 1], v[..., 2]
    k = a3 * s3 * c3
    z = np.zeros_like(k * v2)
    return matrix(
        [
            [z, a4 * (s2 * c3 * v2 + c2 * s3 * v3), a4 * (c2 * s3 * v2 + s2 * c3 * v3)],
            [z, -k * v3, -k * v2],
            [z, k * v2, z],
        ]
    )


def c(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """The exam's Coriolis and centrifugal vector c(q, q̇) [N, N m]: -> (..., 3)."""
    _, _, a3, a4, _ = coefficients(p)
    _, s2, c2, s3, c3 = _angles(q)
    v = state(v, _N, "v")
    v2, v3 = v[..., 1], v[..., 2]
    return vector(
        [
            a4 * (s2 * c3 * (v2**2 + v3**2) + 2.0 * c2 * s3 * v2 * v3),
            -2.0 * a3 * s3 * c3 * v2 * v3,
            a3 * s3 * c3 * v2**2,
        ]
    )


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """g(q) of exam eq. (2): (a1 g0, −a4 g0 c2 c3, a4 g0 s2 s3) [N, N m], -> (..., 3).

    g0 = −``gravity[2]`` [m/s²]; an x or y component raises InputError naming ``gravity``.
    """
    a1, _, _, a4, _ = coefficients(p)
    g0 = g0_along(gravity, axis=2, ignored=(), robot=NAME)
    _, s2, c2, s3, c3 = _angles(q)
    return vector([np.zeros_like(s2) + a1 * g0, -a4 * g0 * c2 * c3, a4 * g0 * s2 * s3])


def regressor(q: ArrayLike, v: ArrayLike, a: ArrayLike, gravity: ArrayLike) -> NDArray[np.float64]:
    """Y(q, q̇, q̈) of exam eq. (3) (row 2 corrected), with Y a = τ: -> (..., 3, 5).

    a = (a1, ..., a5) of eq. (1) (:func:`coefficients`); g0 = −``gravity[2]`` [m/s²].
    """
    g0 = g0_along(gravity, axis=2, ignored=(), robot=NAME)
    _, s2, c2, s3, c3 = _angles(q)
    v = state(v, _N, "v")
    a = state(a, _N, "a")
    v2, v3 = v[..., 1], v[..., 2]
    a1, a2, a3 = a[..., 0], a[..., 1], a[..., 2]
    z = np.zeros_like(s2 * v2 * a1)
    y14 = s2 * c3 * (v2**2 + v3**2) + 2.0 * c2 * s3 * v2 * v3 - c2 * c3 * a2 + s2 * s3 * a3
    return matrix(
        [
            [a1 + g0 + z, z, z, y14, z],
            # printed c3 q̈2 in column 3 (ERRATA): M22 = a2 + a3 c3²
            [z, a2 + z, c3**2 * a2 - 2.0 * s3 * c3 * v2 * v3, -(a1 + g0) * c2 * c3, z],
            [z, z, s3 * c3 * v2**2, (a1 + g0) * s2 * s3, a3 + z],
        ]
    )


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """τ = M(q) q̈ + c(q, q̇) + g(q) of exam Ex. 1 [N, N m]: -> (..., 3)."""
    a = state(a, _N, "a")
    v = state(v, _N, "v")
    return matvec(M(q, p), a) + matvec(C(q, v, p), v) + g(q, p, gravity)
