"""The result of an identification: parameters with their uncertainty, predictions, a Robot.

**Full parameters.** The consistent method estimates every parameter (the base ones from the
data, the rest held by the prior). Least squares (``"ols"``, ``"wls"``) estimates only the r
base parameters β̂; :attr:`Identification.parameters` is then the full vector closest to the
prior that has them, π = π₀ + S (E S)⁺ (β̂ − E π₀) (S the parameter scales of
:mod:`pinarm.identification.consistent`): E π = β̂ exactly, so its predictions are the base
estimate's, but nothing makes it physical.

**The Robot** (:attr:`Identification.robot`): the nominal robot with each body's inertia from
the full parameters (``pinocchio.Inertia.FromDynamicParameters``), the identified viscous and
Coulomb friction as its force elements (the nominal springs and two-joint dampers kept, and the
friction kinds not identified kept at their nominal values), the identified armature as
``model.armature``. The offsets f_o are not in it: they are no force of the mechanism (a torque
sensor's bias, a cable) and a controller should not compensate them as such;
:meth:`Identification.predict` includes them. For a least-squares estimate it raises
IdentificationError when a body is not physical or a friction coefficient is negative (use
``method="consistent"``).
"""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis.regressor import body_names
from pinarm.analysis.variants import with_force_elements
from pinarm.catalog import ForceElementSpec
from pinarm.errors import IdentificationError
from pinarm.identification.columns import (
    BaseColumns,
    friction_joints,
    identification_regressor,
    known_torque,
    states,
)
from pinarm.identification.measurements import Measurements, as_logs
from pinarm.identification.physical import pseudo_inertia
from pinarm.robot import Robot

__all__ = [
    "Identification",
    "friction_table",
]

_KINDS = {"f_v": "viscous", "f_c": "coulomb", "f_o": "offset", "I_a": "armature"}


@dataclass(frozen=True)
class Identification:
    """Identified parameters of a robot (module docstring).

    Attributes:
        method: ``"ols"``, ``"wls"`` or ``"consistent"``.
        base_names: the r base parameters' names (their pivot columns; :attr:`base` spells the
            combinations out).
        base_parameters: β̂, shape (r,) [SI units of their columns].
        std_percent: relative standard deviations 100 σ(β̂_i) / |β̂_i| [%], shape (r,) (inf
            where β̂_i = 0); for ``"consistent"``, those of the weighted least-squares problem
            (the constraints and the prior ignored).
        covariance: the covariance of β̂, shape (r, r).
        names: the p full parameters' names (:func:`pinarm.identification.column_names`).
        parameters: the full parameters π, shape (p,) (module docstring).
        prior: π₀, shape (p,).
        friction: per joint, its identified coefficients by kind (``"viscous"`` [N m s/rad],
            ``"coulomb"`` [N m], ``"offset"`` [N m], ``"armature"`` [kg m²]).
        residual_rms: RMS of measured − predicted torque on the identification data, per
            joint [N m, N], shape (nv,).
        samples: number of samples used (all logs, after preprocessing).
        base: the base columns (names, the map E, the pivot indices).
        nominal: the robot identified (its kinematics and its known force elements).
    """

    method: str
    base_names: tuple[str, ...]
    base_parameters: NDArray[np.float64]
    std_percent: NDArray[np.float64]
    covariance: NDArray[np.float64]
    names: tuple[str, ...]
    parameters: NDArray[np.float64]
    prior: NDArray[np.float64]
    friction: dict[str, dict[str, float]]
    residual_rms: NDArray[np.float64]
    samples: int
    base: BaseColumns = field(repr=False)
    nominal: Robot = field(repr=False)

    def predict(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> NDArray[np.float64]:
        """Joint torques of the identified model on given states [N m, N], shape (N, nv).

        Y_b(q, v, a) β̂ + tau_known: friction and offsets included, no filtering. q (N, nq),
        v and a (N, nv), or one state as vectors (then shape (1, nv)).
        """
        robot = self.nominal
        Q, V, A = states(robot, q, v, a)
        base = self.base
        W = identification_regressor(
            robot, Q, V, A, friction=base.friction, armature=base.armature
        )[:, base.independent]
        known = known_torque(robot, Q, V, A, friction=base.friction, armature=base.armature)
        return (W @ self.base_parameters).reshape(-1, robot.nv) + known

    def rms(self, data: Measurements | Sequence[Measurements]) -> NDArray[np.float64]:
        """RMS of measured − predicted torque over one log or several, per joint, shape (nv,)."""
        logs = as_logs(data)
        square = np.zeros(self.nominal.nv)
        count = 0
        for log in logs:
            residual = log.tau - self.predict(log.q, log.v, log.a)
            square += (residual**2).sum(axis=0)
            count += len(log)
        return np.sqrt(square / count)

    @functools.cached_property
    def robot(self) -> Robot:
        """A :class:`pinarm.Robot` with the identified inertias and friction (module docstring).

        Raises:
            IdentificationError: (least squares) a body whose parameters are not physical, or
                a negative viscous or Coulomb coefficient, naming it.
        """
        nominal = self.nominal
        bodies = body_names(nominal)
        inertial = self.parameters[: 10 * len(bodies)].reshape(-1, 10)
        hint = "identify with method='consistent' for a physical model"
        for name, row in zip(bodies, inertial, strict=True):
            smallest = float(np.linalg.eigvalsh(pseudo_inertia(row))[0])
            if not smallest > 0:
                raise IdentificationError(
                    f"the {self.method} estimate of body {name!r} is not a physical body "
                    f"(pseudo-inertia eigenvalue {smallest:.3g}); {hint}",
                    name,
                    "not_physical",
                )
        model = nominal.model.copy()
        for jid, row in enumerate(inertial, start=1):
            model.inertias[jid] = pin.Inertia.FromDynamicParameters(np.array(row))
        kinds = self.base.friction
        specs = [
            spec
            for spec in nominal.force_elements.specs
            if spec.kind in ("spring", "damper") or spec.kind not in kinds
        ]
        for joint, iv in friction_joints(nominal):
            values = self.friction[joint]
            for kind in ("viscous", "coulomb"):
                if kind not in values:
                    continue
                if values[kind] < 0:
                    raise IdentificationError(
                        f"the {self.method} estimate of joint {joint!r} has a negative {kind} "
                        f"friction coefficient {values[kind]:.3g}; {hint}",
                        joint,
                        "not_physical",
                    )
                if values[kind] > 0:
                    specs.append(ForceElementSpec(kind, (joint,), values[kind]))
            if "armature" in values:
                model.armature[iv] = max(values["armature"], 0.0)
        return with_force_elements(Robot(model, nominal.info, nominal.force_elements), specs)

    def to_urdf(self, path: str | os.PathLike[str]) -> Path:
        """Write the identified robot as a URDF file (:mod:`pinarm.identification.export`)."""
        from pinarm.identification.export import write_urdf

        return write_urdf(self.robot, path)


def friction_table(
    robot: Robot, names: Sequence[str], parameters: NDArray[np.float64]
) -> dict[str, dict[str, float]]:
    """``{joint: {kind: value}}`` of the friction and armature parameters among ``names``."""
    value = dict(zip(names, parameters.tolist(), strict=True))
    table: dict[str, dict[str, float]] = {}
    for joint, _ in friction_joints(robot):
        table[joint] = {
            kind: value[f"{joint}.{suffix}"]
            for suffix, kind in _KINDS.items()
            if f"{joint}.{suffix}" in value
        }
    return table
