"""The joint limits a URDF declares: position, velocity and effort, and which ones it declares.

Pinocchio's URDF parser fills ``model.lowerPositionLimit`` / ``upperPositionLimit`` (shape
(nq,)), ``velocityLimit`` and ``effortLimit`` (shape (nv,)) whether or not the file gives a
``<limit>``. A limit counts as declared when it is a real bound:

- position: a joint of one coordinate (revolute, prismatic) with finite lower < upper; urdfdom
  reads a missing ``lower``/``upper`` as 0, so 0 = 0 is not a bound. Continuous joints
  (cos θ, sin θ) and multi-coordinate joints have none.
- velocity and effort: finite and > 0 (URDFs write 0 for "not given"; Pinocchio writes inf when
  the ``<limit>`` element is missing).

Undeclared entries hold −inf / +inf, so that comparisons and clips with them are no-ops.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinarm.validation import frozen

__all__ = ["JointLimits", "coordinate_names", "joint_limits"]


@dataclass(frozen=True)
class JointLimits:
    """A robot's joint limits from its URDF (read-only arrays).

    Attributes:
        lower: lower position limits [rad, m], shape (nq,); −inf where undeclared.
        upper: upper position limits [rad, m], shape (nq,); +inf where undeclared.
        velocity: velocity limits |v_i| <= velocity_i [rad/s, m/s], shape (nv,); inf where
            undeclared.
        effort: effort limits |tau_i| <= effort_i [N m, N], shape (nv,); inf where undeclared.
        position_declared: which position limits the URDF declares, bool, shape (nq,).
        velocity_declared: which velocity limits it declares, bool, shape (nv,).
        effort_declared: which effort limits it declares, bool, shape (nv,).
        q_names: the joint of each configuration coordinate, shape (nq,): the joint's name,
            with ``[i]`` appended for a joint of several coordinates.
        v_names: the same for the velocity coordinates, shape (nv,).
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    position_declared: np.ndarray
    velocity_declared: np.ndarray
    effort_declared: np.ndarray
    q_names: tuple[str, ...]
    v_names: tuple[str, ...]

    @property
    def any_declared(self) -> bool:
        """True when at least one limit of any kind is declared."""
        return bool(
            self.position_declared.any()
            or self.velocity_declared.any()
            or self.effort_declared.any()
        )


def coordinate_names(model: pin.Model) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The name of every configuration and velocity coordinate of ``model``: its joint's name,
    with ``[i]`` appended when the joint has several (the universe excluded)."""
    q_names: list[str] = []
    v_names: list[str] = []
    for jid in range(1, model.njoints):
        name = model.names[jid]
        for count, out in ((model.nqs[jid], q_names), (model.nvs[jid], v_names)):
            out.extend([name] if count == 1 else [f"{name}[{i}]" for i in range(count)])
    return tuple(q_names), tuple(v_names)


def joint_limits(model: pin.Model, declared: bool = True) -> JointLimits:
    """The :class:`JointLimits` of a ``pin.Model`` built from a URDF; with ``declared=False``
    (a URDF whose ``<limit>`` values are placeholders) every limit is undeclared."""
    lower = np.array(model.lowerPositionLimit, dtype=np.float64)
    upper = np.array(model.upperPositionLimit, dtype=np.float64)
    scalar_q = np.zeros(model.nq, dtype=bool)
    for jid in range(1, model.njoints):
        if model.nqs[jid] == 1 and model.nvs[jid] == 1:
            scalar_q[model.idx_qs[jid]] = True
    position = scalar_q & np.isfinite(lower) & np.isfinite(upper) & (lower < upper) & declared
    velocity = np.array(model.velocityLimit, dtype=np.float64)
    effort = np.array(model.effortLimit, dtype=np.float64)
    velocity_declared = np.isfinite(velocity) & (velocity > 0) & declared
    effort_declared = np.isfinite(effort) & (effort > 0) & declared
    q_names, v_names = coordinate_names(model)
    return JointLimits(
        lower=frozen(np.where(position, lower, -np.inf)),
        upper=frozen(np.where(position, upper, np.inf)),
        velocity=frozen(np.where(velocity_declared, velocity, np.inf)),
        effort=frozen(np.where(effort_declared, effort, np.inf)),
        position_declared=_frozen_mask(position),
        velocity_declared=_frozen_mask(velocity_declared),
        effort_declared=_frozen_mask(effort_declared),
        q_names=q_names,
        v_names=v_names,
    )


def _frozen_mask(mask: np.ndarray) -> np.ndarray:
    out = np.array(mask, dtype=bool)
    out.flags.writeable = False
    return out
