"""Idealized SCARA manipulator of MLS Example 4.4.

Joints 1–3 revolute about z through (0, 0, 0), (0, l1, 0), (0, l1 + l2, 0), joint 4 prismatic
along +z; link frames aligned with the base frame at the centres of mass: links 1 and 2 at
distance r1, r2 from their joints along the arm, links 3 and 4 on the joint-3 axis; masses m_i
[kg], inertias Iz_i about z [kg m²] (the other moments never enter: every rotation is about z).
Gravity along −z, g0 = −``gravity[2]`` [m/s²]. q = (θ1, θ2, θ3 [rad], θ4 [m]), Pinocchio's order
(joint1, ..., joint4).

MLS Example 4.4:

    α = Iz1 + r1² m1 + l1² (m2 + m3 + m4),   β = Iz2 + Iz3 + Iz4 + l2² (m3 + m4) + m2 r2²,
    γ = l1 l2 (m3 + m4) + l1 m2 r2,          δ = Iz3 + Iz4

    M = [[α + β + 2γ c2, β + γ c2, δ, 0],
         [β + γ c2,      β,        δ, 0],
         [δ,             δ,        δ, 0],      (printed "δ δ δ δ 0": see ERRATA)
         [0,             0,        0, m4]]
    N = (0, 0, 0, m4 g0)

The Coriolis matrix is announced but not printed; from eq. (4.22)–(4.23), M depending on θ2 only:
C11 = −γ s2 θ̇2, C12 = −γ s2 (θ̇1 + θ̇2), C21 = γ s2 θ̇1, all other entries 0.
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

NAME = "scara"
SOURCE = "mls-ch4-robot-dynamics-and-control.txt, §3.3, Example 4.4"
JOINTS = ("joint1", "joint2", "joint3", "joint4")
PARAMETERS = ("l1", "l2", "r1", "r2", "m1", "m2", "m3", "m4", "Iz1", "Iz2", "Iz3", "Iz4")
_N = 4

ERRATA = (
    Erratum(
        source="MLS ch. 4",
        location="Example 4.4, M(θ), third row",
        printed="δ δ δ δ 0",
        corrected="δ δ δ 0",
        note="A 4 × 4 matrix: the row has one δ too many (M33 = Iz3 + Iz4 = δ, M34 = 0).",
    ),
    Erratum(
        source="MLS ch. 4",
        location="Example 4.4, Coriolis matrix",
        printed='(announced, "The Coriolis matrix is given by", but not printed)',
        corrected=(
            "C = [[−γ s2 θ̇2, −γ s2 (θ̇1 + θ̇2), 0, 0], [γ s2 θ̇1, 0, 0, 0], "
            "[0, 0, 0, 0], [0, 0, 0, 0]]"
        ),
        note=(
            "Derived from eq. (4.23): M depends on θ2 only (∂M11/∂θ2 = −2γ s2, "
            "∂M12/∂θ2 = −γ s2), so Γ112 = Γ121 = Γ122 = −γ s2, Γ211 = γ s2, others 0."
        ),
    ),
    Erratum(
        source="MLS ch. 4",
        location="Example 4.4, joint twists ξ1 … ξ4",
        printed="ξ1 = (0, 0, 0, 0, 1), ξ2 = (l1, 0, 0, 0, 1), ξ3 = (l1 + l2, 0, 0, 0, 1), "
        "ξ4 = (0, 0, 1, 0, 0)",
        corrected="ξ1 = (0, 0, 0, 0, 0, 1), ξ2 = (l1, 0, 0, 0, 0, 1), "
        "ξ3 = (l1 + l2, 0, 0, 0, 0, 1), ξ4 = (0, 0, 1, 0, 0, 0)",
        note="Twists have 6 coordinates (v, ω); v = −ω × q with q = (0, l1, 0) gives (l1, 0, 0).",
    ),
    Erratum(
        source="MLS ch. 4",
        location="Example 4.4, transformed link inertia M'_i",
        printed="[[I, 0], [−p̂_i, I]] [[m_i I, 0], [0, 𝓘]] [[I, p̂_i], [0, I]] = "
        "[[m_i I, m_i p̂_i], [−m_i p̂_i, 𝓘]]",
        corrected="[[I, 0], [p̂_i, I]] [[m_i I, 0], [0, 𝓘]] [[I, −p̂_i], [0, I]] = "
        "[[m_i I, −m_i p̂_i], [m_i p̂_i, 𝓘 − m_i p̂_i²]]",
        note=(
            "Eq. (4.28) with g_sl_i(0) = (I, p_i): Ad_{g⁻¹} = [[I, −p̂], [0, I]]. The printed "
            "product drops the parallel-axis term −m p̂² (= m (‖p‖² I − p pᵀ)), and its signs "
            "are those of p ↦ −p. The corrected matrix is the link's spatial inertia in the "
            "base frame (Pinocchio's oMi.act(inertia) at θ = 0)."
        ),
    ),
)


def coefficients(p: Mapping[str, float]) -> tuple[float, float, float, float]:
    """(α, β, γ, δ) of MLS Example 4.4 [kg m²]."""
    l1, l2, r1, r2, m1, m2, m3, m4, iz1, iz2, iz3, iz4 = require(p, PARAMETERS, NAME)
    alpha = iz1 + r1**2 * m1 + l1**2 * m2 + l1**2 * m3 + l1**2 * m4
    beta = iz2 + iz3 + iz4 + l2**2 * m3 + l2**2 * m4 + m2 * r2**2
    gamma = l1 * l2 * m3 + l1 * l2 * m4 + l1 * m2 * r2
    delta = iz3 + iz4
    return alpha, beta, gamma, delta


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Inertia matrix of MLS Example 4.4 (third row corrected) [kg, kg m²]: -> (..., 4, 4)."""
    alpha, beta, gamma, delta = coefficients(p)
    m4 = require(p, ("m4",), NAME)[0]
    q = state(q, _N, "q")
    c2 = np.cos(q[..., 1])
    m12 = beta + gamma * c2
    return matrix(
        [
            [alpha + beta + 2.0 * gamma * c2, m12, delta, 0.0],
            [m12, beta, delta, 0.0],
            [delta, delta, delta, 0.0],  # printed "δ δ δ δ 0" (ERRATA)
            [0.0, 0.0, 0.0, m4],
        ]
    )


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols (MLS eq. (4.22)) of Example 4.4's M: -> (..., 4, 4, 4) [kg m²].

    Γ112 = Γ121 = Γ122 = −γ s2, Γ211 = γ s2, all others 0 (1-based indices).
    """
    _, _, gamma_, _ = coefficients(p)
    q = state(q, _N, "q")
    h = gamma_ * np.sin(q[..., 1])
    gamma = np.zeros((*q.shape[:-1], 4, 4, 4))
    gamma[..., 0, 0, 1] = gamma[..., 0, 1, 0] = gamma[..., 0, 1, 1] = -h
    gamma[..., 1, 0, 0] = h
    return gamma


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Coriolis matrix (MLS eq. (4.23)), derived: Example 4.4 does not print it: (..., 4, 4)."""
    _, _, gamma, _ = coefficients(p)
    q = state(q, _N, "q")
    v = state(v, _N, "v")
    h = gamma * np.sin(q[..., 1])
    v1, v2 = v[..., 0], v[..., 1]
    z = np.zeros_like(h * v1)
    return matrix(
        [
            [-h * v2, -h * (v1 + v2), z, z],
            [h * v1, z, z, z],
            [z, z, z, z],
            [z, z, z, z],
        ]
    )


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """N = (0, 0, 0, m4 g0) of MLS Example 4.4 [N m, N]: q (..., 4) -> (..., 4).

    g0 = −``gravity[2]`` [m/s²]; an x or y component raises InputError naming ``gravity``.
    """
    m4 = require(p, ("m4",), NAME)[0]
    g0 = g0_along(gravity, axis=2, ignored=(), robot=NAME)
    q = state(q, _N, "q")
    z = np.zeros(q.shape[:-1])
    return vector([z, z, z, z + m4 * g0])


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """τ = M θ̈ + C θ̇ + N of MLS eq. (4.24) [N m, N]: -> (..., 4)."""
    a = state(a, _N, "a")
    v = state(v, _N, "v")
    return matvec(M(q, p), a) + matvec(C(q, v, p), v) + g(q, p, gravity)
