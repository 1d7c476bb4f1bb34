"""Joint-space force elements that URDF cannot express: springs, dampers, joint friction.

They enter the dynamics as a generalized force f_e(q, v) on the left-hand side,

    M(q) a + C(q, v) v + g(q) + f_e(q, v) = S tau,

with f_e(q, v) = K x(q) + D v + F_c sign(v), where x(q) are the coordinates of the one-coordinate
joints (revolute, prismatic) in velocity order, K collects the springs (potential ½ xᵀ K x),
D the dampers and viscous friction (dissipated power vᵀ D v) and F_c the Coulomb friction
(dissipated power F_c·|v|). The exam's Ex. 3, eqs. (7)–(8), is of this form.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pinarm.catalog import ForceElementSpec
from pinarm.errors import MetadataError

__all__ = ["ForceElements", "JointSlot", "assemble", "force_function", "joint_slots"]


@dataclass(frozen=True)
class ForceElements:
    """The force elements of one robot, assembled into matrices.

    Attributes:
        stiffness: K, shape (nv, nv), symmetric positive semi-definite [N/m, N m/rad].
        damping: D, shape (nv, nv), symmetric positive semi-definite [N s/m, N m s/rad].
        coulomb: F_c, shape (nv,), >= 0 [N, N m].
        specs: the elements they were built from, with the joints they act on.
        q_index: for each velocity coordinate, the index of its configuration coordinate
            (used only by springs, which live on one-coordinate joints), shape (nv,).
    """

    stiffness: np.ndarray
    damping: np.ndarray
    coulomb: np.ndarray
    specs: tuple[ForceElementSpec, ...]
    q_index: np.ndarray
    # Derived once, for the hot path: which terms exist, and D's diagonal when D is diagonal
    # (viscous friction only: an elementwise product instead of a matrix product).
    _springs: bool = field(init=False, repr=False, compare=False)
    _coulomb: bool = field(init=False, repr=False, compare=False)
    _diagonal: np.ndarray | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        diagonal = np.diag(self.damping).copy()
        is_diagonal = np.array_equal(self.damping, np.diag(diagonal))
        object.__setattr__(self, "_springs", bool(self.stiffness.any()))
        object.__setattr__(self, "_coulomb", bool(self.coulomb.any()))
        object.__setattr__(self, "_diagonal", diagonal if is_diagonal else None)

    @property
    def empty(self) -> bool:
        """True when there is no element at all."""
        return not self.specs

    @property
    def has_coulomb(self) -> bool:
        """True when some joint has Coulomb friction (a non-smooth term)."""
        return self._coulomb

    def _x(self, q: np.ndarray) -> np.ndarray:
        return q if q.shape[0] == self.q_index.shape[0] else q[self.q_index]

    def force(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """f_e(q, v) = K x(q) + D v + F_c sign(v), shape (nv,) [N or N m]."""
        f = self._diagonal * v if self._diagonal is not None else self.damping @ v
        if self._springs:
            f += self.stiffness @ self._x(q)
        if self._coulomb:
            f += self.coulomb * np.sign(v)
        return f

    def force_rows(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        """f_e of every row of a batch: Q shape (N, nq), V shape (N, nv) -> (N, nv) [N or N m]."""
        F = V * self._diagonal if self._diagonal is not None else V @ self.damping.T
        if self._springs:
            X = Q if Q.shape[1] == self.q_index.shape[0] else Q[:, self.q_index]
            F += X @ self.stiffness.T
        if self._coulomb:
            F += self.coulomb * np.sign(V)
        return F

    def potential(self, q: np.ndarray) -> float:
        """Elastic potential energy ½ xᵀ K x [J]."""
        x = self._x(q)
        return 0.5 * float(x @ self.stiffness @ x)

    def dissipation(self, v: np.ndarray) -> float:
        """Power dissipated, vᵀ D v + F_c·|v| >= 0 [W]."""
        return float(v @ self.damping @ v + self.coulomb @ np.abs(v))

    def dissipative_force(self, v: np.ndarray) -> np.ndarray:
        """The dissipative part D v + F_c sign(v), shape (nv,)."""
        return self.damping @ v + self.coulomb * np.sign(v)


def force_function(
    elements: ForceElements,
) -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
    """f_e(q, v) = K x(q) + D v + F_c sign(v) (``elements.force``, unchecked, for the hot
    paths of the simulators and controllers), or None when there is no element."""
    return None if elements.empty else elements.force


@dataclass(frozen=True)
class JointSlot:
    """Where a joint's coordinates are: its name, first q and v indices, and nq = nv = 1 or not."""

    name: str
    idx_q: int
    idx_v: int
    scalar: bool


def joint_slots(model: Any) -> list[JointSlot]:
    """The :class:`JointSlot` of every joint of a ``pin.Model`` (the universe excluded)."""
    return [
        JointSlot(
            model.names[j],
            model.idx_qs[j],
            model.idx_vs[j],
            model.nqs[j] == 1 and model.nvs[j] == 1,
        )
        for j in range(1, model.njoints)
    ]


def assemble(
    specs: Iterable[ForceElementSpec],
    joints: Sequence[JointSlot],
    nv: int,
    urdf_dynamics: dict[str, tuple[float, float]] | None = None,
) -> ForceElements:
    """Build the matrices from robots.toml specs and URDF ``<dynamics damping friction>``.

    Args:
        specs: force elements from the metadata.
        joints: the model's joints (universe excluded).
        nv: the model's number of velocity coordinates.
        urdf_dynamics: ``{joint: (damping, friction)}`` read from the URDF.
    """
    n = nv
    slots = {joint.name: joint for joint in joints}
    q_index = np.zeros(n, dtype=np.intp)
    for joint in joints:
        if joint.scalar:
            q_index[joint.idx_v] = joint.idx_q
    stiffness = np.zeros((n, n))
    damping = np.zeros((n, n))
    coulomb = np.zeros(n)
    all_specs = list(specs)
    for name, (viscous, friction) in (urdf_dynamics or {}).items():
        if viscous:
            all_specs.append(ForceElementSpec("viscous", (name,), viscous))
        if friction:
            all_specs.append(ForceElementSpec("coulomb", (name,), friction))
    for spec in all_specs:
        idx = []
        for name in spec.joints:
            if name not in slots:
                raise MetadataError(
                    f"force element {spec.kind} names joint {name!r}, which the model lacks "
                    f"(joints: {', '.join(slots)})"
                )
            if not slots[name].scalar:
                raise MetadataError(
                    f"force element {spec.kind} on joint {name!r}: only joints with one "
                    f"coordinate (revolute, prismatic) can carry force elements"
                )
            idx.append(slots[name].idx_v)
        if spec.kind in ("spring", "damper"):
            a, b = idx
            direction = np.zeros(n)
            direction[a] += 1.0
            direction[b] -= 1.0
            target = stiffness if spec.kind == "spring" else damping
            target += spec.coefficient * np.outer(direction, direction)
        elif spec.kind == "viscous":
            damping[idx[0], idx[0]] += spec.coefficient
        else:
            coulomb[idx[0]] += spec.coefficient
    return ForceElements(stiffness, damping, coulomb, tuple(all_specs), q_index)
