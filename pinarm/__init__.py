"""pinarm: robot arm models and controllers on Pinocchio, checked against their textbooks.

>>> import pinarm
>>> robot = pinarm.load("planar_2r_point_mass")
>>> robot.M([0.5, 0.2]).shape
(2, 2)
"""

from pinarm import _openmp  # noqa: F401  (before anything imports pinocchio)
from pinarm.certify import certify
from pinarm.check import check_urdf
from pinarm.errors import (
    DependencyError,
    InputError,
    LimitWarning,
    MetadataError,
    PinarmError,
    QPError,
    ResourceLimitError,
    SimulationError,
    SingularityError,
    UnknownNameError,
    UnreachableError,
    URDFError,
)
from pinarm.robot import Robot, load, robots

__version__ = "0.1.0"

__all__ = [
    "DependencyError",
    "InputError",
    "LimitWarning",
    "MetadataError",
    "PinarmError",
    "QPError",
    "ResourceLimitError",
    "Robot",
    "SimulationError",
    "SingularityError",
    "URDFError",
    "UnknownNameError",
    "UnreachableError",
    "__version__",
    "certify",
    "check_urdf",
    "load",
    "robots",
]
