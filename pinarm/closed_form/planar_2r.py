"""Two-link planar manipulator of MLS §2.3, eqs. (4.10)–(4.11), links as homogeneous bars.

Links of length l1, l2 [m] with the centre of mass at r1, r2 from the joints, masses m1, m2 [kg]
and Iz_i = m_i (l_i² + w²) / 12 [kg m²] (MLS Example 4.2, a bar of width w along the link,
rotating about its height axis z). xy-plane, joints about +z, q = (θ1, θ2) [rad] from +x,
Pinocchio's order (joint1, joint2).

MLS eq. (4.10)–(4.11):

    α = Iz1 + Iz2 + m1 r1² + m2 (l1² + r2²),   β = m2 l1 r2,   δ = Iz2 + m2 r2²
    M = [[α + 2β c2, δ + β c2], [δ + β c2, δ]]
    C = [[−β s2 θ̇2, −β s2 (θ̇1 + θ̇2)], [β s2 θ̇1, 0]]

Eq. (4.11) has no gravity (the robot's default gravity is zero). For a gravity along −y,
g0 = −``gravity[1]`` [m/s²] (V = m1 g0 r1 s1 + m2 g0 (l1 s1 + r2 s12), from the CoM positions of
§2.3): g1 = (m1 r1 + m2 l1) g0 c1 + m2 r2 g0 c12, g2 = m2 r2 g0 c12. A z component does no work in
the plane and is ignored; an x component raises InputError naming ``gravity``.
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

NAME = "planar_2r"
SOURCE = "mls-ch4-robot-dynamics-and-control.txt, §2.3, eqs. (4.10)–(4.11); Example 4.2"
JOINTS = ("joint1", "joint2")
PARAMETERS = ("l1", "l2", "r1", "r2", "m1", "m2", "w")
_N = 2

ERRATA: tuple[Erratum, ...] = ()


def coefficients(p: Mapping[str, float]) -> tuple[float, float, float]:
    """(α, β, δ) of MLS eq. (4.10) [kg m²], with Iz_i = m_i (l_i² + w²) / 12 (Example 4.2)."""
    l1, l2, r1, r2, m1, m2, w = require(p, PARAMETERS, NAME)
    iz1 = m1 * (l1**2 + w**2) / 12.0
    iz2 = m2 * (l2**2 + w**2) / 12.0
    alpha = iz1 + iz2 + m1 * r1**2 + m2 * (l1**2 + r2**2)
    beta = m2 * l1 * r2
    delta = iz2 + m2 * r2**2
    return alpha, beta, delta


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Inertia matrix of MLS eq. (4.10) [kg m²]: q (..., 2) -> (..., 2, 2)."""
    alpha, beta, delta = coefficients(p)
    q = state(q, _N, "q")
    c2 = np.cos(q[..., 1])
    return matrix([[alpha + 2.0 * beta * c2, delta + beta * c2], [delta + beta * c2, delta]])


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols of MLS eq. (4.22) for eq. (4.10): -> (..., 2, 2, 2) [kg m²].

    Γ112 = Γ121 = Γ122 = −β s2, Γ211 = β s2, all others 0 (1-based indices).
    """
    _, beta, _ = coefficients(p)
    q = state(q, _N, "q")
    b = beta * np.sin(q[..., 1])
    gamma = np.zeros((*q.shape[:-1], 2, 2, 2))
    gamma[..., 0, 0, 1] = gamma[..., 0, 1, 0] = gamma[..., 0, 1, 1] = -b
    gamma[..., 1, 0, 0] = b
    return gamma


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Coriolis matrix of MLS eq. (4.11) [kg m²/s]: -> (..., 2, 2)."""
    _, beta, _ = coefficients(p)
    q = state(q, _N, "q")
    v = state(v, _N, "v")
    b = beta * np.sin(q[..., 1])
    v1, v2 = v[..., 0], v[..., 1]
    return matrix([[-b * v2, -b * (v1 + v2)], [b * v1, 0.0]])


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """Generalized gravity for gravity along −y (not in eq. (4.11)) [N m]: -> (..., 2).

    g1 = (m1 r1 + m2 l1) g0 c1 + m2 r2 g0 c12, g2 = m2 r2 g0 c12, g0 = −``gravity[1]`` [m/s²].
    """
    l1, _, r1, r2, m1, m2, _ = require(p, PARAMETERS, NAME)
    g0 = g0_along(gravity, axis=1, ignored=(2,), robot=NAME)
    q = state(q, _N, "q")
    c1 = np.cos(q[..., 0])
    c12 = np.cos(q[..., 0] + q[..., 1])
    g2 = m2 * r2 * g0 * c12
    return vector([(m1 * r1 + m2 * l1) * g0 * c1 + g2, g2])


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """τ = M θ̈ + C θ̇ (+ g) of MLS eq. (4.11) [N m]: -> (..., 2)."""
    a = state(a, _N, "a")
    v = state(v, _N, "v")
    return matvec(M(q, p), a) + matvec(C(q, v, p), v) + g(q, p, gravity)
