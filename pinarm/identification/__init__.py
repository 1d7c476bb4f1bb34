"""Identification: from an arm's joint logs to a physically consistent model.

One concept per module:

- :mod:`~pinarm.identification.columns`: the identification regressor (Pinocchio's inertial
  columns plus per-joint friction and armature columns) and its base parameters.
- :mod:`~pinarm.identification.measurements`: joint logs merged, resampled, filtered,
  differentiated and decimated (:class:`Measurements`).
"""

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
from pinarm.identification.measurements import Measurements

__all__ = [
    "FRICTION",
    "BaseColumns",
    "Measurements",
    "base_columns",
    "column_names",
    "condition_number",
    "friction_kinds",
    "identification_regressor",
    "known_torque",
    "nominal_parameters",
]
