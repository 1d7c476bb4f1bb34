"""Elastic two-mass system of the exam's Ex. 3, eqs. (7)–(8).

Mass B [kg] moved horizontally by θ [m] (no gravity on it), mass M [kg] at q [m], positive
downward, under gravity; a spring K [N/m] on the deformation q − θ (zero at q = θ), a damper
D [N s/m] on q̇ − θ̇, viscous friction F_θ, F_q [N s/m]. Only θ is actuated. q = (θ, q),
Pinocchio's order (B_theta, M_q). Gravity along −z, g0 = −``gravity[2]`` [m/s²] (a y component does
no work on either mass and is ignored; an x component would act on B and raises InputError).

Exam eqs. (7)–(8):

    B θ̈ + K (θ − q) + D (θ̇ − q̇) + F_θ θ̇ = τ
    M q̈ + K (q − θ) − M g0 + D (q̇ − θ̇) + F_q q̇ = 0

so M = diag(B, M), C = 0, g = (0, −M g0) and the force elements
f_e = (K (θ − q) + D (θ̇ − q̇) + F_θ θ̇, K (q − θ) + D (q̇ − θ̇) + F_q q̇).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.closed_form import Erratum, g0_along, matrix, matvec, require, state, vector
from pinarm.errors import InputError

__all__ = [
    "ERRATA",
    "JOINTS",
    "NAME",
    "PARAMETERS",
    "SOURCE",
    "C",
    "M",
    "christoffel",
    "f_e",
    "g",
    "inverse_dynamics",
    "rnea",
]

NAME = "two_mass_elastic"
SOURCE = "robotics2-exam-2024-07-08.txt, Exercise 3, eqs. (7)–(8)"
JOINTS = ("B_theta", "M_q")
PARAMETERS = ("B", "M", "K", "D", "F_theta", "F_q")
_N = 2

ERRATA = (
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 3 a), elastic potential energy U_e",
        printed="U_e = ½ K (θ̇ − q̇)²",
        corrected="U_e = ½ K (θ − q)²",
        note="A potential depends on positions; eqs. (7)–(8) have K (θ − q) and K (q − θ).",
    ),
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 3 b), forced equilibrium conditions before eq. (9)",
        printed="K (θ̄ − q̄) = τ̄,  K (θ̄ − q̄) − M g0 = 0",
        corrected="K (θ̄ − q̄) = τ̄,  K (q̄ − θ̄) − M g0 = 0",
        note=(
            "Eq. (8) at rest gives K (q̄ − θ̄) = M g0; the printed pair would give τ̄ = +M g0, "
            "the exam's eq. (9) has τ̄ = −M g0 (which is right)."
        ),
    ),
    Erratum(
        source="exam 2024-07-08",
        location="Ex. 3 c), inverse dynamics τ_d(t), last expression",
        printed=(
            "B M K⁻¹ q⃛_d + (F_θ M + F_q B) K⁻¹ q⃛_d + ((B + M) + F_θ F_q) K⁻¹) q̈_d "
            "+ (F_θ + F_q) q̇_d − M g0"
        ),
        corrected=(
            "B M K⁻¹ q⁗_d + (F_θ M + F_q B) K⁻¹ q⃛_d + (B + M + F_θ F_q K⁻¹) q̈_d "
            "+ (F_θ + F_q) q̇_d − M g0"
        ),
        note=(
            "Unbalanced parentheses: read as ((B + M) + F_θ F_q) K⁻¹ the coefficient of q̈_d is "
            "wrong, it is B + M + F_θ F_q / K. The first term has the fourth derivative (the "
            "conversion lost dots throughout part c): θ̇_d = q̇_d + K⁻¹ (M q⃛_d + F_q q̈_d), "
            "θ̈_d = q̈_d + K⁻¹ (M q⁗_d + F_q q⃛_d) and τ_d = B θ̈_d + K (θ_d − q_d) + F_θ θ̇_d, "
            "printed with B θ̇_d)."
        ),
    ),
)


def _p(p: Mapping[str, float]) -> tuple[float, ...]:
    return require(p, PARAMETERS, NAME)


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """M = diag(B, M) of exam eqs. (7)–(8) [kg]: q (..., 2) -> (..., 2, 2)."""
    b, m = _p(p)[:2]
    q = state(q, _N, "q")
    z = np.zeros(q.shape[:-1])
    return matrix([[z + b, z], [z, z + m]])


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols: all zero (M is constant): -> (..., 2, 2, 2)."""
    _p(p)
    q = state(q, _N, "q")
    return np.zeros((*q.shape[:-1], 2, 2, 2))


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Coriolis matrix: zero (eqs. (7)–(8) are linear in the velocities): -> (..., 2, 2)."""
    _p(p)
    q = state(q, _N, "q")
    v = state(v, _N, "v")
    return np.zeros((*np.broadcast_shapes(q.shape, v.shape), 2))


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """g = ∂U_g/∂(θ, q) = (0, −M g0), U_g = −M g0 q (exam Ex. 3) [N]: -> (..., 2).

    g0 = −``gravity[2]`` [m/s²]; an x component (acting on B) raises InputError naming ``gravity``.
    """
    m = _p(p)[1]
    g0 = g0_along(gravity, axis=2, ignored=(1,), robot=NAME)
    q = state(q, _N, "q")
    z = np.zeros(q.shape[:-1])
    return vector([z, z - m * g0])


def f_e(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Spring, damper and viscous friction of exam eqs. (7)–(8) [N]: -> (..., 2).

    f_e = (K (θ − q) + D (θ̇ − q̇) + F_θ θ̇, K (q − θ) + D (q̇ − θ̇) + F_q q̇).
    """
    _, _, k, d, f_theta, f_q = _p(p)
    q = state(q, _N, "q")
    v = state(v, _N, "v")
    spring = k * (q[..., 0] - q[..., 1])
    damper = d * (v[..., 0] - v[..., 1])
    return vector([spring + damper + f_theta * v[..., 0], -spring - damper + f_q * v[..., 1]])


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """Left-hand sides of exam eqs. (7)–(8), M a + g + f_e [N] (= (τ, 0)): -> (..., 2)."""
    a = state(a, _N, "a")
    return matvec(M(q, p), a) + g(q, p, gravity) + f_e(q, v, p)


def inverse_dynamics(
    qd: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> tuple[np.ndarray, ...]:
    """Exam Ex. 3 c) (D = 0): θ_d and τ_d from q_d and its first four time derivatives.

    Args:
        qd: (q_d, q̇_d, q̈_d, q⃛_d, q⁗_d) [m, m/s, ...], shape (..., 5).
        p: the parameters; ``p["D"]`` must be 0, as in part c).
        gravity: the gravity vector [m/s²], shape (3,).

    Returns:
        (θ_d, θ̇_d, θ̈_d, τ_d), each of shape (...):
        θ_d = q_d + K⁻¹ (M q̈_d + F_q q̇_d − M g0), its two derivatives, and (corrected, see
        ERRATA) τ_d = B M K⁻¹ q⁗_d + (F_θ M + F_q B) K⁻¹ q⃛_d + (B + M + F_θ F_q K⁻¹) q̈_d
        + (F_θ + F_q) q̇_d − M g0 [N].
    """
    b, m, k, d, f_theta, f_q = _p(p)
    if d != 0.0:
        raise InputError("p", "D = 0 (exam Ex. 3 c) sets D = 0)", f"D = {d}")
    g0 = g0_along(gravity, axis=2, ignored=(1,), robot=NAME)
    qd = state(qd, 5, "qd")
    x0, x1, x2, x3, x4 = (qd[..., i] for i in range(5))
    theta = x0 + (m * x2 + f_q * x1 - m * g0) / k
    theta_dot = x1 + (m * x3 + f_q * x2) / k
    theta_ddot = x2 + (m * x4 + f_q * x3) / k
    tau = (
        b * m / k * x4
        + (f_theta * m + f_q * b) / k * x3
        + (b + m + f_theta * f_q / k) * x2
        + (f_theta + f_q) * x1
        - m * g0
    )
    return theta, theta_dot, theta_ddot, tau
