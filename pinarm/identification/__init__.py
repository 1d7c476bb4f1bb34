"""Identification: from an arm's joint logs to a physically consistent model.

One concept per module:

- :mod:`~pinarm.identification.columns`: the identification regressor (Pinocchio's inertial
  columns plus per-joint friction and armature columns) and its base parameters.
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

__all__ = [
    "FRICTION",
    "BaseColumns",
    "base_columns",
    "column_names",
    "condition_number",
    "friction_kinds",
    "identification_regressor",
    "known_torque",
    "nominal_parameters",
]
