"""Spherical pendulum of MLS Example 4.1, eqs. (4.6)–(4.7).

A point mass m [kg] on a massless rod of length l [m], r(θ, φ) = (l sθ cφ, l sθ sφ, −l cθ)
(eq. (4.6)); gravity along −z, g0 = −``gravity[2]`` [m/s²].

Joint order: the book's q is (θ, φ); Pinocchio's (the model: a joint φ about z, then a joint θ
about the rotated −y axis) is (φ, θ). **Every function of this module takes and returns
Pinocchio's order q = (φ, θ)**: they map to the book's order inside (:func:`to_book` permutes a
vector, :data:`PERMUTATION` is the index map). In the book's order, eq. (4.7) reads

    M_b = diag(m l², m l² s²θ),
    c_b = (−m l² sθ cθ φ̇², 2 m l² sθ cθ θ̇ φ̇),   N_b = (m g0 l sθ, 0),

whose Christoffel matrix (MLS eq. (4.23)) is C_b = m l² sθ cθ [[0, −φ̇], [φ̇, θ̇]]. In
Pinocchio's order (φ, θ):

    M = diag(m l² s²θ, m l²),   C = m l² sθ cθ [[θ̇, φ̇], [−φ̇, 0]],   g = (0, m g0 l sθ).

M is singular at θ = 0 (the rod along −z, where φ is undefined).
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
    "PERMUTATION",
    "SOURCE",
    "C",
    "M",
    "christoffel",
    "g",
    "rnea",
    "to_book",
]

NAME = "spherical_pendulum"
SOURCE = "mls-ch4-robot-dynamics-and-control.txt, §2.1, Example 4.1, eqs. (4.6)–(4.7)"
JOINTS = ("phi", "theta")
PARAMETERS = ("m", "l")
_N = 2

#: PERMUTATION[i] = the book index of Pinocchio's coordinate i: q_pin = q_book[PERMUTATION].
PERMUTATION = (1, 0)

ERRATA = (
    Erratum(
        source="MLS ch. 4",
        location="Example 4.1, kinetic energy T",
        printed="T = ½ m l² ‖ṙ‖² = ½ m l² (θ̇² + (1 − cos²θ) φ̇²)",
        corrected="T = ½ m ‖ṙ‖² = ½ m l² (θ̇² + (1 − cos²θ) φ̇²)",
        note=(
            "r of eq. (4.6) already carries l, so ‖ṙ‖² = l² (θ̇² + sin²θ φ̇²); the printed first "
            "expression has l⁴ (the same number only for l = 1 m). The second one, used by "
            "eq. (4.7), is right."
        ),
    ),
)


def to_book(x: ArrayLike) -> NDArray[np.float64]:
    """A vector in Pinocchio's order (φ, θ) -> the book's (θ, φ), shape (..., 2) (an involution)."""
    x = np.asarray(x, dtype=np.float64)
    return x[..., list(PERMUTATION)]


def _angles(q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    q = state(q, _N, "q")
    return q[..., 1], q[..., 0]  # (θ, φ) from Pinocchio's (φ, θ)


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Inertia matrix of MLS eq. (4.7), in Pinocchio's order (φ, θ) [kg m²]: -> (..., 2, 2).

    M = diag(m l² sin²θ, m l²) (the book's diag(m l², m l² sin²θ) with rows/columns swapped).
    """
    m, length = require(p, PARAMETERS, NAME)
    theta, _ = _angles(q)
    z = np.zeros_like(theta)
    return matrix([[m * length**2 * np.sin(theta) ** 2, z], [z, z + m * length**2]])


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols (MLS eq. (4.22)), Pinocchio's order (φ, θ): -> (..., 2, 2, 2) [kg m²].

    Book order (θ, φ): Γ_θφφ = −m l² sθ cθ, Γ_φθφ = Γ_φφθ = m l² sθ cθ; in Pinocchio's order
    (index 0 = φ, 1 = θ): Γ[0, 0, 1] = Γ[0, 1, 0] = m l² sθ cθ, Γ[1, 0, 0] = −m l² sθ cθ.
    """
    m, length = require(p, PARAMETERS, NAME)
    theta, _ = _angles(q)
    k = m * length**2 * np.sin(theta) * np.cos(theta)
    gamma = np.zeros((*theta.shape, 2, 2, 2))
    gamma[..., 0, 0, 1] = gamma[..., 0, 1, 0] = k
    gamma[..., 1, 0, 0] = -k
    return gamma


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel Coriolis matrix whose C v is eq. (4.7)'s vector, order (φ, θ): (..., 2, 2).

    C = m l² sθ cθ ``[[θ̇, φ̇], [−φ̇, 0]]`` [kg m²/s]; C v = (2 m l² sθ cθ θ̇ φ̇, −m l² sθ cθ φ̇²).
    """
    m, length = require(p, PARAMETERS, NAME)
    theta, _ = _angles(q)
    v = state(v, _N, "v")
    phi_dot, theta_dot = v[..., 0], v[..., 1]
    k = m * length**2 * np.sin(theta) * np.cos(theta)
    return matrix([[k * theta_dot, k * phi_dot], [-k * phi_dot, 0.0 * k * phi_dot]])


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """Gravity term of eq. (4.7), order (φ, θ): (0, m g0 l sin θ) [N m], -> (..., 2).

    From V = −m g0 l cos θ, g0 = −``gravity[2]`` [m/s²]; an x or y component raises InputError
    naming ``gravity``.
    """
    m, length = require(p, PARAMETERS, NAME)
    g0 = g0_along(gravity, axis=2, ignored=(), robot=NAME)
    theta, _ = _angles(q)
    return vector([np.zeros_like(theta), m * g0 * length * np.sin(theta)])


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """τ = M a + C v + g, the left-hand side of eq. (4.7) in the order (φ, θ) [N m]: (..., 2)."""
    a = state(a, _N, "a")
    v = state(v, _N, "v")
    return matvec(M(q, p), a) + matvec(C(q, v, p), v) + g(q, p, gravity)
