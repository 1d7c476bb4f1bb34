"""Physical consistency of inertial parameters: pseudo-inertia matrices and parameter scales.

A body's ten parameters π_b = (m, h = m c, I) about its joint frame are those of a physical
mass distribution if and only if (for densities on a bounded set; Wensing, Kim, Slotine,
"Linear matrix inequalities for physically consistent inertial parameter identification",
IEEE RA-L 3(1), 2018, eq. (12)) its pseudo-inertia

    J(π_b) = [[Σ, h], [hᵀ, m]],   Σ = ½ tr(I) 1₃ − I = ∫ x xᵀ dm,

is positive definite: then m > 0 and I satisfies the triangle inequalities. J is linear in π_b,
which makes J ≻ 0 a linear matrix inequality (Pinocchio's ``PseudoInertia`` gives the same
matrix; a test compares them).

**Scales.** Each body gets a mass scale m_s (its nominal mass; the mean nominal mass for a
massless one) and a length scale ℓ_s = max(‖c‖, r_g, 1 cm) from its nominal centre of mass c
and radius of gyration r_g = √(tr(I_C) / (2 m)); the parameters scale as m_s, m_s ℓ_s and
m_s ℓ_s², J as D = diag(m_s ℓ_s², m_s ℓ_s², m_s ℓ_s², m_s). The consistent estimate uses them
for its prior and its margin J ⪰ ε D (:mod:`pinarm.identification.consistent`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis.regressor import body_names
from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.validation import vector

__all__ = [
    "MIN_LENGTH",
    "PSEUDO_INERTIA_MAP",
    "BodyScales",
    "body_scales",
    "check_physical",
    "pseudo_inertia",
    "smallest_eigenvalues",
]

#: The smallest length scale of a body [m].
MIN_LENGTH = 0.01

# J = Σ_k π_k B[k]: the pseudo-inertia's linear map from (m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz,
# Iyz, Izz) to 4 × 4 matrices.
_B = np.zeros((10, 4, 4))
_B[0, 3, 3] = 1.0
for _k, (_i, _j) in enumerate([(0, 3), (1, 3), (2, 3)], start=1):
    _B[_k, _i, _j] = _B[_k, _j, _i] = 1.0
# Σ = ½ tr(I) 1 − I: diagonal Σ_xx = ½(−Ixx + Iyy + Izz), ...; off-diagonal Σ_xy = −Ixy, ...
for _k, _axis in ((4, 0), (6, 1), (9, 2)):
    for _d in range(3):
        _B[_k, _d, _d] = 0.5 if _d != _axis else -0.5
for _k, (_i, _j) in ((5, (0, 1)), (7, (0, 2)), (8, (1, 2))):
    _B[_k, _i, _j] = _B[_k, _j, _i] = -1.0
PSEUDO_INERTIA_MAP: NDArray[np.float64] = _B
"""B, shape (10, 4, 4): J(π_b) = Σ_k π_b[k] B[k]."""


def pseudo_inertia(pi_body: ArrayLike) -> NDArray[np.float64]:
    """J(π_b), shape (4, 4) [kg m², kg m, kg], of one body's ten parameters (module docstring)."""
    pi_body = vector(pi_body, 10, "pi_body")
    return np.einsum("k,kij->ij", pi_body, PSEUDO_INERTIA_MAP)


@dataclass(frozen=True)
class BodyScales:
    """Mass and length scales of a robot's bodies (module docstring).

    Attributes:
        names: body names, shape (nb,).
        mass: m_s [kg], shape (nb,).
        length: ℓ_s [m], shape (nb,).
    """

    names: tuple[str, ...]
    mass: NDArray[np.float64]
    length: NDArray[np.float64]

    def parameters(self) -> NDArray[np.float64]:
        """The scale of each inertial parameter, shape (10 nb,) [kg, kg m, kg m²]."""
        unit = np.array([1.0, 1, 1, 1, 2, 2, 2, 2, 2, 2])  # powers of ℓ
        return np.concatenate([m * s**unit for m, s in zip(self.mass, self.length, strict=True)])

    def pseudo_inertia(self, body: int) -> NDArray[np.float64]:
        """D_b = diag(m ℓ², m ℓ², m ℓ², m), shape (4, 4), the scale of body ``body``'s J."""
        m, l2 = self.mass[body], self.length[body] ** 2
        return np.diag([m * l2, m * l2, m * l2, m])


def body_scales(robot: Robot, inertial: ArrayLike) -> BodyScales:
    """Scales of every body from nominal inertial parameters, shape (10 nb,) (module docstring)."""
    names = body_names(robot)
    pi = vector(inertial, 10 * len(names), "inertial").reshape(-1, 10)
    masses = pi[:, 0]
    positive = masses[masses > 0]
    fallback = float(positive.mean()) if positive.size else 1.0
    mass = np.where(masses > 0, masses, fallback)
    length = np.empty(len(names))
    for b, row in enumerate(pi):
        if row[0] > 0:
            c = row[1:4] / row[0]
            J = pseudo_inertia(row)
            # tr Σ_C = tr Σ − m |c|² = ∫ |x − c|² dm = m r_g²
            gyration = np.sqrt(max(np.trace(J[:3, :3]) / row[0] - c @ c, 0.0))
            length[b] = max(float(np.linalg.norm(c)), float(gyration), MIN_LENGTH)
        else:
            length[b] = MIN_LENGTH
    return BodyScales(names, mass, length)


def smallest_eigenvalues(
    robot: Robot, inertial: ArrayLike, scales: BodyScales
) -> NDArray[np.float64]:
    """λ_min(D_b^-½ J_b D_b^-½) of every body, shape (nb,): > 0 for physical bodies, and the
    distance to the boundary relative to the body's scale."""
    pi = vector(inertial, 10 * len(scales.names), "inertial").reshape(-1, 10)
    out = np.empty(pi.shape[0])
    for b, row in enumerate(pi):
        d = 1.0 / np.sqrt(np.diag(scales.pseudo_inertia(b)))
        out[b] = np.linalg.eigvalsh(d[:, None] * pseudo_inertia(row) * d[None, :])[0]
    return out


def check_physical(robot: Robot, inertial: ArrayLike, argument: str) -> None:
    """InputError naming ``argument`` and the first body whose pseudo-inertia is not positive
    definite (no physical mass distribution has these parameters)."""
    pi = vector(inertial, 10 * (robot.model.njoints - 1), argument).reshape(-1, 10)
    for name, row in zip(body_names(robot), pi, strict=True):
        eigenvalues = np.linalg.eigvalsh(pseudo_inertia(row))
        if not eigenvalues[0] > 0:
            raise InputError(
                argument,
                "inertial parameters of physical bodies (positive-definite pseudo-inertias)",
                f"body {name!r} with m = {row[0]:.6g} kg and pseudo-inertia eigenvalues "
                f"{np.array2string(eigenvalues, precision=4)}",
            )
