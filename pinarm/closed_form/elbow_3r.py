"""Three-link elbow manipulator of MLS Example 4.3 (M, Christoffel symbols, eq. (4.25)).

Joint twists as printed: ξ1 about z through the origin, ξ2 and ξ3 about −x through (0, 0, l0) and
(0, l1, l0). Link frames at the centres of mass, (0, 0, r0), (0, r1, l0), (0, l1 + r2, l0) at
θ = 0, aligned with the base frame; masses m_i [kg], principal inertias Ix_i, Iy_i, Iz_i [kg m²].
Gravity along −z, g0 = −``gravity[2]`` [m/s²]. q = θ = (θ1, θ2, θ3) [rad], Pinocchio's order
(joint1, joint2, joint3).

With s_i = sin θ_i, s23 = sin(θ2 + θ3) (and c likewise), MLS Example 4.3:

    M11 = Iy2 s2² + Iy3 s23² + Iz1 + Iz2 c2² + Iz3 c23² + m2 r1² c2² + m3 (l1 c2 + r2 c23)²
    M22 = Ix2 + Ix3 + m3 l1² + m2 r1² + m3 r2² + 2 m3 l1 r2 c3
    M23 = M32 = Ix3 + m3 r2² + m3 l1 r2 c3,   M33 = Ix3 + m3 r2²,   M12 = M13 = 0

the Christoffel symbols listed there (with Γ312 = 0, see ERRATA) and eq. (4.25) for N = ∂V/∂θ
(with the g its second row lacks).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.closed_form import (
    Erratum,
    contract,
    g0_along,
    matrix,
    matvec,
    require,
    state,
    vector,
)

__all__ = ["ERRATA", "JOINTS", "NAME", "PARAMETERS", "SOURCE", "C", "M", "christoffel", "g", "rnea"]

NAME = "elbow_3r"
SOURCE = "mls-ch4-robot-dynamics-and-control.txt, §3.2, Example 4.3 and eq. (4.25)"
JOINTS = ("joint1", "joint2", "joint3")
PARAMETERS = (
    "l1",
    "r1",
    "r2",
    "m2",
    "m3",
    "Iz1",
    "Ix2",
    "Iy2",
    "Iz2",
    "Ix3",
    "Iy3",
    "Iz3",
)
_N = 3

ERRATA = (
    Erratum(
        source="MLS ch. 4",
        location="Example 4.3, Christoffel symbols, Γ312",
        printed="Γ312 = l1 m3 r2 s3",
        corrected="Γ312 = 0",
        note=(
            "Γ312 = ½ (∂M31/∂θ2 + ∂M32/∂θ1 − ∂M21/∂θ3) = 0, since M31 = M21 = 0 and M32 does "
            "not depend on θ1. (The nonzero l1 m3 r2 s3 is Γ322, listed just above it.)"
        ),
    ),
    Erratum(
        source="MLS ch. 4",
        location="Example 4.3, eq. (4.25), second row of N",
        printed="−(m2 g r1 + m3 g l1) cos θ2 − m3 r2 cos(θ2 + θ3))",
        corrected="−(m2 g r1 + m3 g l1) cos θ2 − m3 g r2 cos(θ2 + θ3)",
        note=(
            "The last term lacks the factor g (and rows 2 and 3 have an unmatched closing "
            "parenthesis): N2 = ∂V/∂θ2 with h3 = l0 − l1 s2 − r2 s23."
        ),
    ),
    Erratum(
        source="MLS ch. 4",
        location="Example 4.3, link frames g_sl1(0), g_sl2(0), g_sl3(0)",
        printed="positions (0, 0, 0), (0, r1, 0), (0, l1 + r2, l0) with homogeneous entry 0",
        corrected="positions (0, 0, r0), (0, r1, l0), (0, l1 + r2, l0) with homogeneous entry 1",
        note=(
            "The book's own heights h1 = r0 and h2 = l0 − r1 s2 need the centre of mass of link 1 "
            "at height r0 and that of link 2 at height l0; the printed g_sl3(0) has 0 where a "
            "homogeneous matrix has 1. The inertia matrix and the Γ do not depend on these "
            "offsets (they lie along the axes of joints 1 and 2)."
        ),
    ),
)


def _p(p: Mapping[str, float]) -> tuple[float, ...]:
    return require(p, PARAMETERS, NAME)


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Inertia matrix of MLS Example 4.3 [kg m²]: q (..., 3) -> (..., 3, 3)."""
    l1, r1, r2, m2, m3, iz1, ix2, iy2, iz2, ix3, iy3, iz3 = _p(p)
    q = state(q, _N, "q")
    t2, t3 = q[..., 1], q[..., 2]
    s2, c2 = np.sin(t2), np.cos(t2)
    s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
    c3 = np.cos(t3)
    m11 = (
        iy2 * s2**2
        + iy3 * s23**2
        + iz1
        + iz2 * c2**2
        + iz3 * c23**2
        + m2 * r1**2 * c2**2
        + m3 * (l1 * c2 + r2 * c23) ** 2
    )
    m22 = ix2 + ix3 + m3 * l1**2 + m2 * r1**2 + m3 * r2**2 + 2.0 * m3 * l1 * r2 * c3
    m23 = ix3 + m3 * r2**2 + m3 * l1 * r2 * c3
    m33 = ix3 + m3 * r2**2
    zero = np.zeros_like(t2)
    return matrix([[m11, zero, zero], [zero, m22, m23], [zero, m23, m33]])


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols Γ_ijk (MLS eq. (4.22)) as listed in Example 4.3: -> (..., 3, 3, 3).

    1-based, with A = l1 c2 + r2 c23 and B = l1 s2 + r2 s23 [kg m²]:

        Γ112 = Γ121 = (Iy2 − Iz2 − m2 r1²) c2 s2 + (Iy3 − Iz3) c23 s23 − m3 A B
        Γ113 = Γ131 = (Iy3 − Iz3) c23 s23 − m3 r2 s23 A
        Γ211 = −Γ112,   Γ311 = −Γ113
        Γ223 = Γ232 = Γ233 = −l1 m3 r2 s3,   Γ322 = l1 m3 r2 s3

    and all others 0, Γ312 included (printed as l1 m3 r2 s3: see ERRATA).
    """
    l1, r1, r2, m2, m3, _, _, iy2, iz2, _, iy3, iz3 = _p(p)
    q = state(q, _N, "q")
    t2, t3 = q[..., 1], q[..., 2]
    s2, c2 = np.sin(t2), np.cos(t2)
    s23, c23 = np.sin(t2 + t3), np.cos(t2 + t3)
    s3 = np.sin(t3)
    A = l1 * c2 + r2 * c23
    B = l1 * s2 + r2 * s23
    g112 = (iy2 - iz2 - m2 * r1**2) * c2 * s2 + (iy3 - iz3) * c23 * s23 - m3 * A * B
    g113 = (iy3 - iz3) * c23 * s23 - m3 * r2 * s23 * A
    k = l1 * m3 * r2 * s3
    gamma = np.zeros((*q.shape[:-1], 3, 3, 3))
    gamma[..., 0, 0, 1] = gamma[..., 0, 1, 0] = g112
    gamma[..., 0, 0, 2] = gamma[..., 0, 2, 0] = g113
    gamma[..., 1, 0, 0] = -g112
    gamma[..., 1, 1, 2] = gamma[..., 1, 2, 1] = gamma[..., 1, 2, 2] = -k
    gamma[..., 2, 0, 0] = -g113
    gamma[..., 2, 1, 1] = k
    # Γ312 (gamma[..., 2, 0, 1]) stays 0: the book's l1 m3 r2 s3 is a slip (ERRATA).
    return gamma


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Coriolis matrix C_ij = Σ_k Γ_ijk θ̇_k (MLS eq. (4.23)) [kg m²/s]: -> (..., 3, 3)."""
    v = state(v, _N, "v")
    return contract(christoffel(q, p), v)


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """N = ∂V/∂θ of MLS eq. (4.25), corrected [N m]: q (..., 3) -> (..., 3).

    N = (0, −(m2 r1 + m3 l1) g0 c2 − m3 g0 r2 c23, −m3 g0 r2 c23), g0 = −``gravity[2]`` [m/s²];
    an x or y component of gravity raises InputError naming ``gravity``.
    """
    l1, r1, r2, m2, m3 = _p(p)[:5]
    g0 = g0_along(gravity, axis=2, ignored=(), robot=NAME)
    q = state(q, _N, "q")
    c2 = np.cos(q[..., 1])
    g3 = -m3 * g0 * r2 * np.cos(q[..., 1] + q[..., 2])
    return vector([np.zeros_like(c2), -(m2 * r1 + m3 * l1) * g0 * c2 + g3, g3])


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """τ = M θ̈ + C θ̇ + N of MLS eq. (4.24) [N m]: -> (..., 3)."""
    a = state(a, _N, "a")
    v = state(v, _N, "v")
    return matvec(M(q, p), a) + matvec(C(q, v, p), v) + g(q, p, gravity)
