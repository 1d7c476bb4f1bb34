"""Identification: from an arm's joint logs to a physically consistent model.

One concept per module:

- :mod:`~pinarm.identification.columns`: the identification regressor (Pinocchio's inertial
  columns plus per-joint friction and armature columns) and its base parameters.
- :mod:`~pinarm.identification.measurements`: joint logs merged, resampled, filtered,
  differentiated and decimated (:class:`Measurements`).
- :mod:`~pinarm.identification.estimation`: :func:`identify` (ordinary and weighted least
  squares, the physically consistent semidefinite program of
  :mod:`~pinarm.identification.consistent`), its result :class:`Identification`
  (:mod:`~pinarm.identification.result`), written as a URDF by
  :mod:`~pinarm.identification.export`; pseudo-inertias in :mod:`~pinarm.identification.physical`.
- :mod:`~pinarm.identification.excitation`: periodic Fourier excitations optimized for the
  condition number of the base regressor (:func:`excitation`).
"""

from pinarm.errors import IdentificationError
from pinarm.identification.columns import (
    FRICTION,
    BaseColumns,
    base_columns,
    column_names,
    condition_number,
    friction_kinds,
    identification_regressor,
    known_torque,
    nominal_parameters,
)
from pinarm.identification.estimation import METHODS, identify
from pinarm.identification.excitation import Excitation, excitation
from pinarm.identification.measurements import Measurements
from pinarm.identification.physical import pseudo_inertia
from pinarm.identification.result import Identification

__all__ = [
    "FRICTION",
    "METHODS",
    "BaseColumns",
    "Excitation",
    "Identification",
    "IdentificationError",
    "Measurements",
    "base_columns",
    "column_names",
    "condition_number",
    "excitation",
    "friction_kinds",
    "identification_regressor",
    "identify",
    "known_torque",
    "nominal_parameters",
    "pseudo_inertia",
]
