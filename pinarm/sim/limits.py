"""URDF joint limits in simulation: the ``limits=`` policies of the simulators and their records.

A simulated motion is checked against the plant's declared limits (:attr:`pinarm.Robot.limits`:
position, velocity, effort; undeclared ones are never checked):

- ``"warn"`` (default): the motion runs unchanged; after the run the sampled q, v and applied
  tau are compared with the limits in one vectorised pass, and each kind of violation emits one
  :class:`pinarm.LimitWarning` naming every joint at fault, when it first happened and its
  worst value.
- ``"saturate"``: the efforts are clipped to the URDF effort limits at every evaluation (the
  same as ``torque_limits="urdf"``); positions and velocities are still warned about.
- ``"stop"``: a per-sample test; the first violation stops the run with a SimulationError that
  carries the partial trajectory.
- ``"ignore"``: no check, no warning (the records are still computed).

Checks look at the samples (t_k, q_k, v_k, tau_k): a limit crossed and recrossed between two
samples, or only inside an RK4 stage, is not seen.
"""

from __future__ import annotations

import difflib
import warnings
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from pinarm.errors import InputError, LimitWarning, UnknownNameError
from pinarm.robot import Robot
from pinarm.validation import describe, scalar, vector

__all__ = [
    "GAIN_HINT",
    "KINDS",
    "POLICIES",
    "LimitViolation",
    "PlantLimits",
    "effort_bounds",
    "hinted",
    "plant_limits",
    "policy_named",
    "warn",
]

POLICIES = ("warn", "saturate", "stop", "ignore")
"""The values of ``limits=``."""

KINDS = ("position", "velocity", "effort")
_UNITS = {
    "position": ("rad", "m"),
    "velocity": ("rad/s", "m/s"),
    "effort": ("N m", "N"),
}


@dataclass(frozen=True)
class LimitViolation:
    """One joint exceeding one of its declared limits during a motion.

    Attributes:
        joint: the coordinate's name (:attr:`pinarm.limits.JointLimits.q_names` / ``v_names``).
        kind: ``"position"``, ``"velocity"`` or ``"effort"``.
        time: the first sample time at which the limit was exceeded [s].
        value: the worst value reached [rad, m; rad/s, m/s; N m, N].
        limit: the bound it exceeded, with the value's side (lower or upper position; −limit
            or +limit for velocity and effort) [same unit].
        index: the column of ``q`` (position), ``v`` (velocity) or ``tau`` (effort).
        unit: the unit of ``value`` and ``limit``.
    """

    joint: str
    kind: str
    time: float
    value: float
    limit: float
    index: int
    unit: str

    def __str__(self) -> str:
        return (
            f"{self.joint} (first at t = {self.time:.6g} s, worst {self.value:.6g} {self.unit} "
            f"against the limit {self.limit:.6g} {self.unit})"
        )


def policy_named(limits: Any) -> str:
    """``limits`` checked to be one of :data:`POLICIES` (InputError / UnknownNameError)."""
    if not isinstance(limits, str):
        raise InputError("limits", f"one of {', '.join(POLICIES)}", describe(limits))
    if limits not in POLICIES:
        raise UnknownNameError(
            "limits", limits, list(POLICIES), difflib.get_close_matches(limits, POLICIES)
        )
    return limits


class PlantLimits:
    """A robot's declared limits in the layout of a trajectory's q, v and tau columns.

    Attributes:
        effort: effort bounds of the actuated coordinates [N m, N], shape (nu,); inf where
            undeclared (the saturation of ``"saturate"``).
        any_effort: whether any actuated coordinate has a declared effort limit.
    """

    def __init__(self, robot: Robot) -> None:
        limits = robot.limits
        model = robot.model
        actuated = np.argmax(np.asarray(robot.S), axis=0) if robot.nu else np.zeros(0, int)
        prismatic_v = np.zeros(robot.nv, dtype=bool)
        prismatic_q = np.zeros(robot.nq, dtype=bool)
        for jid, joint in enumerate(model.joints):
            if joint.shortname().startswith(("JointModelP", "JointModelTranslation")):
                prismatic_v[model.idx_vs[jid] : model.idx_vs[jid] + model.nvs[jid]] = True
                prismatic_q[model.idx_qs[jid] : model.idx_qs[jid] + model.nqs[jid]] = True
        self.effort = np.array(limits.effort[actuated])
        self.any_effort = bool(np.isfinite(self.effort).any())
        # Per kind: the checked columns, their bounds, names and units.
        self._columns = {
            "position": np.flatnonzero(limits.position_declared),
            "velocity": np.flatnonzero(limits.velocity_declared),
            "effort": np.flatnonzero(limits.effort_declared[actuated]),
        }
        cq, cv, ce = (self._columns[k] for k in KINDS)
        self._lower, self._upper = limits.lower[cq], limits.upper[cq]
        self._velocity = limits.velocity[cv]
        self._effort = self.effort[ce]
        # Full-length bounds (±inf where undeclared) for the per-step test: no indexing.
        self._bounds = (limits.lower, limits.upper, limits.velocity, self.effort)
        self._names = {
            "position": [limits.q_names[i] for i in cq],
            "velocity": [limits.v_names[i] for i in cv],
            "effort": [limits.v_names[actuated[i]] for i in ce],
        }
        self._units = {
            "position": [_UNITS["position"][int(prismatic_q[i])] for i in cq],
            "velocity": [_UNITS["velocity"][int(prismatic_v[i])] for i in cv],
            "effort": [_UNITS["effort"][int(prismatic_v[actuated[i]])] for i in ce],
        }

    def exceeded(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> bool:
        """Whether one sample (q, v, tau) exceeds a declared limit (the per-step test of
        ``"stop"``); NaN entries (not yet computed) exceed nothing."""
        lower, upper, velocity, effort = self._bounds
        return bool(
            (q > upper).any()
            or (q < lower).any()
            or (np.abs(v) > velocity).any()
            or (np.abs(tau) > effort).any()
        )

    def exceeded_rows(self, Q: np.ndarray, V: np.ndarray, TAU: np.ndarray) -> np.ndarray:
        """:meth:`exceeded` of every row: Q, V, TAU of shapes (..., nq), (..., nv), (..., nu)
        -> bool, shape (...) (the batches of :func:`pinarm.sim.simulate_batch`)."""
        cq, cv, ce = self._columns["position"], self._columns["velocity"], self._columns["effort"]
        positions = Q[..., cq]
        return (
            (positions > self._upper).any(axis=-1)
            | (positions < self._lower).any(axis=-1)
            | (np.abs(V[..., cv]) > self._velocity).any(axis=-1)
            | (np.abs(TAU[..., ce]) > self._effort).any(axis=-1)
        )

    def violations(
        self, t: np.ndarray, Q: np.ndarray, V: np.ndarray, TAU: np.ndarray
    ) -> tuple[LimitViolation, ...]:
        """Every (coordinate, kind) exceeding its limit in the samples, in order of first time.

        Args:
            t: sample times [s], shape (N,).
            Q: configurations, shape (N, nq); rows with NaN are skipped (also in V, TAU).
            V: velocities, shape (N, nv).
            TAU: efforts, shape (N, nu).
        """
        found: list[LimitViolation] = []
        for kind, X in (("position", Q), ("velocity", V), ("effort", TAU)):
            columns = self._columns[kind]
            if not columns.size:
                continue
            x = X if columns.size == X.shape[1] else X[:, columns]
            if kind == "position":
                lower, upper = self._lower, self._upper
                hit_columns = np.flatnonzero(((x > upper) | (x < lower)).any(axis=0))
            else:
                bound = self._velocity if kind == "velocity" else self._effort
                hit_columns = np.flatnonzero((np.abs(x) > bound).any(axis=0))
            if not hit_columns.size:
                continue
            x = x[:, hit_columns]  # the details of the columns at fault only
            if kind == "position":
                above = x - upper[hit_columns]
                excess = np.fmax(above, lower[hit_columns] - x)
            else:
                excess = np.abs(x) - bound[hit_columns]
            first = np.argmax(excess > 0, axis=0)
            worst = np.nanargmax(excess, axis=0)
            for i, j in enumerate(hit_columns.tolist()):
                k_first, k_worst = int(first[i]), int(worst[i])
                value = float(x[k_worst, i])
                if kind == "position":
                    limit = float(upper[j] if above[k_worst, i] > 0 else lower[j])
                else:
                    limit = float(np.copysign(bound[j], value))
                found.append(
                    LimitViolation(
                        joint=self._names[kind][j],
                        kind=kind,
                        time=float(t[k_first]),
                        value=value,
                        limit=limit,
                        index=int(columns[j]),
                        unit=self._units[kind][j],
                    )
                )
        found.sort(key=lambda r: (r.time, KINDS.index(r.kind), r.index))
        return tuple(found)


_PLANTS: weakref.WeakKeyDictionary[Robot, PlantLimits] = weakref.WeakKeyDictionary()


def plant_limits(robot: Robot) -> PlantLimits:
    """The :class:`PlantLimits` of ``robot``, built once per robot."""
    limits = _PLANTS.get(robot)
    if limits is None:
        limits = _PLANTS[robot] = PlantLimits(robot)
    return limits


GAIN_HINT = (
    "if the motion oscillates or diverges under a PD law with one gain for all joints, the "
    "light joints (a wrist's inertia can be a thousandth of the shoulder's) are far stiffer "
    "than the heavy ones: give per-joint gains scaled by the joint-space inertia, "
    "Kp = ω² diag(M(q0)), Kv = 2ζω diag(M(q0)) (the guide's Controllers page, gains per joint)"
)
"""The hint a velocity or effort limit warning and a diverged simulation carry."""


def hinted(kind: str, message: str) -> str:
    """``message`` with :data:`GAIN_HINT` for a velocity or effort limit."""
    return f"{message}; {GAIN_HINT}" if kind in ("velocity", "effort") else message


def warn(violations: tuple[LimitViolation, ...], stacklevel: int = 2) -> None:
    """One :class:`~pinarm.LimitWarning` per kind of limit among ``violations``."""
    for kind in KINDS:
        records = tuple(r for r in violations if r.kind == kind)
        if records:
            warnings.warn(
                LimitWarning(
                    hinted(
                        kind,
                        f"the motion exceeded the URDF {kind} limit of "
                        + ", ".join(str(r) for r in records),
                    ),
                    kind,
                    records,
                ),
                stacklevel=stacklevel + 1,
            )


def effort_bounds(
    torque_limits: ArrayLike | str | None, policy: str, plant: Robot
) -> np.ndarray | None:
    """The symmetric saturation |tau_i| <= bound_i [N m, N], shape (nu,), of a simulation, or
    None when nothing is clipped.

    ``torque_limits``: None, a scalar > 0, a vector of shape (nu,) > 0, or ``"urdf"`` (the
    plant's declared effort limits). ``policy`` ``"saturate"`` adds the URDF limits too; where
    both apply the smaller bound wins, and undeclared URDF limits clip nothing.
    """
    nu = plant.nu
    if torque_limits is None:
        bounds = None
    elif isinstance(torque_limits, str):
        if torque_limits != "urdf":
            raise InputError(
                "torque_limits", 'None, a number, a vector or "urdf"', repr(torque_limits)
            )
        bounds = plant_limits(plant).effort
    elif isinstance(torque_limits, int | float | np.integer | np.floating) and not isinstance(
        torque_limits, bool
    ):
        bounds = np.full(nu, scalar(torque_limits, "torque_limits", positive=True))
    else:
        bounds = vector(torque_limits, nu, "torque_limits")
        if not (bounds > 0).all():
            raise InputError("torque_limits", "limits > 0 [N m, N]", describe(torque_limits))
    if policy == "saturate":
        urdf = plant_limits(plant).effort
        bounds = urdf if bounds is None else np.minimum(bounds, urdf)
    if bounds is None or not np.isfinite(bounds).any():
        return None
    return bounds
