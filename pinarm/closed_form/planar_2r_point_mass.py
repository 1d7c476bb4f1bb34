"""2-DOF planar arm with point masses: the notes' model (§4–§7, written out in §7.3 and §22).

Massless links L1, L2 [m], point masses m1 at the elbow and m2 at the tip [kg], in the xy-plane
with joints about +z and θ measured from +x; gravity along −y, g0 = −``gravity[1]`` [m/s²] (a z
component does no work in the plane and is ignored). q = (θ1, θ2) [rad], Pinocchio's order
(joint1, joint2).

With c2 = cos θ2, h = m2 L1 L2 sin θ2 (notes §7.3):

    M = [[(m1 + m2) L1² + m2 L2² + 2 m2 L1 L2 c2,  m2 L2² + m2 L1 L2 c2],
         [m2 L2² + m2 L1 L2 c2,                    m2 L2²            ]]
    C = [[−h θ̇2, −h (θ̇1 + θ̇2)],
         [ h θ̇1,  0          ]]                  (Christoffel form, MLS eq. (4.23))
    G = [(m1 + m2) g0 L1 cos θ1 + m2 g0 L2 cos(θ1 + θ2),  m2 g0 L2 cos(θ1 + θ2)]
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.closed_form import Erratum, g0_along, matrix, matvec, require, state, vector

__all__ = ["ERRATA", "JOINTS", "NAME", "PARAMETERS", "SOURCE", "C", "M", "christoffel", "g", "rnea"]

NAME = "planar_2r_point_mass"
SOURCE = "planar-2dof-arm-notes.txt, §4–§7 (model), §22 (M, C, G written out)"
JOINTS = ("joint1", "joint2")
PARAMETERS = ("L1", "L2", "m1", "m2")
_N = 2

ERRATA = (
    Erratum(
        source="notes",
        location="§22.2, C(θ, θ̇)",
        printed="[[−2 m2 L1 L2 θ̇2 s2, −m2 L1 L2 θ̇2 s2], [m2 L1 L2 θ̇1 s2, 0]]",
        corrected="[[−m2 L1 L2 θ̇2 s2, −m2 L1 L2 (θ̇1 + θ̇2) s2], [m2 L1 L2 θ̇1 s2, 0]]",
        note=(
            "The printed matrix gives the right vector C θ̇ (that of §7.3) but is not the "
            "Christoffel matrix of MLS eq. (4.23): with it Ṁ − 2C is not skew-symmetric, which "
            "the notes' own Lyapunov argument (§38) needs. pinarm uses the Christoffel form, "
            "as Pinocchio's computeCoriolisMatrix does."
        ),
    ),
    Erratum(
        source="notes",
        location="§6, Lagrangian",
        printed=(
            "L = T − (m1 + m2) g L1 s1 − m2 g L2 s12 c2 − (m1 + m2) g L1 s1 − m2 g L2 s12 c2 "
            "− (m1 + m2) g L1 s1 − m2 g L2 s1 + m2 g L2 s1 − m2 g L2 c1 − m2 g L2 c…"
        ),
        corrected="L = T − (m1 + m2) g L1 s1 − m2 g L2 s12",
        note=(
            "The printed potential part repeats terms and multiplies by cos θ2 (a conversion "
            "slip); L = T − V with V of §5.3, which is what §7 differentiates."
        ),
    ),
)


def _p(p: Mapping[str, float]) -> tuple[float, ...]:
    return require(p, PARAMETERS, NAME)


def M(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Inertia matrix of notes §7.3 (and §22.1) [kg m²]: q (..., 2) -> (..., 2, 2)."""
    L1, L2, m1, m2 = _p(p)
    q = state(q, _N, "q")
    c2 = np.cos(q[..., 1])
    m12 = m2 * L2**2 + m2 * L1 * L2 * c2
    m11 = (m1 + m2) * L1**2 + m2 * L2**2 + 2.0 * m2 * L1 * L2 * c2
    return matrix([[m11, m12], [m12, m2 * L2**2]])


def christoffel(q: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Christoffel symbols of MLS eq. (4.22) for the M of notes §7.3 [kg m²]: -> (..., 2, 2, 2).

    With h = m2 L1 L2 sin θ2 (∂M11/∂θ2 = −2h, ∂M12/∂θ2 = −h): Γ112 = Γ121 = Γ122 = −h,
    Γ211 = h, all others 0 (1-based indices; the array is 0-based).
    """
    L1, L2, _, m2 = _p(p)
    q = state(q, _N, "q")
    h = m2 * L1 * L2 * np.sin(q[..., 1])
    gamma = np.zeros((*q.shape[:-1], 2, 2, 2))
    gamma[..., 0, 0, 1] = gamma[..., 0, 1, 0] = gamma[..., 0, 1, 1] = -h
    gamma[..., 1, 0, 0] = h
    return gamma


def C(q: ArrayLike, v: ArrayLike, p: Mapping[str, float]) -> NDArray[np.float64]:
    """Coriolis matrix (Christoffel form, MLS eq. (4.23)) of notes §7.3 [kg m²/s]: -> (..., 2, 2).

    C = [[−h θ̇2, −h (θ̇1 + θ̇2)], [h θ̇1, 0]], h = m2 L1 L2 sin θ2. C θ̇ equals the notes'
    §7.3 terms −m2 L1 L2 (2 θ̇1 + θ̇2) θ̇2 s2 and m2 L1 L2 θ̇1² s2; the matrix printed in §22.2
    gives the same C θ̇ but is not the Christoffel matrix (see ERRATA).
    """
    L1, L2, _, m2 = _p(p)
    q = state(q, _N, "q")
    v = state(v, _N, "v")
    h = m2 * L1 * L2 * np.sin(q[..., 1])
    v1, v2 = v[..., 0], v[..., 1]
    return matrix([[-h * v2, -h * (v1 + v2)], [h * v1, 0.0]])


def g(q: ArrayLike, p: Mapping[str, float], gravity: ArrayLike) -> NDArray[np.float64]:
    """Gravity vector G(θ) of notes §7.3 / §22.3 [N m]: q (..., 2) -> (..., 2).

    G = ((m1 + m2) g0 L1 c1 + m2 g0 L2 c12, m2 g0 L2 c12), g0 = −``gravity[1]`` [m/s²]. Raises
    InputError naming ``gravity`` if it has an x component (not in the notes' model).
    """
    L1, L2, m1, m2 = _p(p)
    g0 = g0_along(gravity, axis=1, ignored=(2,), robot=NAME)
    q = state(q, _N, "q")
    c1 = np.cos(q[..., 0])
    c12 = np.cos(q[..., 0] + q[..., 1])
    g2 = m2 * g0 * L2 * c12
    return vector([(m1 + m2) * g0 * L1 * c1 + g2, g2])


def rnea(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, p: Mapping[str, float], gravity: ArrayLike
) -> NDArray[np.float64]:
    """τ = M(θ) θ̈ + C(θ, θ̇) θ̇ + G(θ) of notes eq. (1) / §7.3 [N m]: -> (..., 2)."""
    a = state(a, _N, "a")
    v = state(v, _N, "v")
    return matvec(M(q, p), a) + matvec(C(q, v, p), v) + g(q, p, gravity)
