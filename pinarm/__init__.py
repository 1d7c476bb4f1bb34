"""pinarm: robot arm models and controllers on Pinocchio, checked against their textbooks.

>>> import pinarm
>>> robot = pinarm.load("planar_2r_point_mass")
>>> robot.M([0.5, 0.2]).shape
(2, 2)
"""

import importlib
from types import ModuleType

from pinarm import _openmp  # noqa: F401  (before anything imports pinocchio)
from pinarm.certify import certify
from pinarm.check import check_urdf
from pinarm.errors import (
    CollisionWarning,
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

#: Subpackages and modules reachable as ``pinarm.<name>`` after a plain ``import pinarm``,
#: imported when first used (``pinarm.ik.solve(...)``, ``pinarm.sim.simulate(...)``).
SUBMODULES = frozenset(
    {
        "analysis",
        "closed_form",
        "constraints",
        "control",
        "geometry",
        "ik",
        "qp",
        "sim",
        "symbolic",
        "viz",
    }
)


def __getattr__(name: str) -> ModuleType:
    if name in SUBMODULES:
        return importlib.import_module(f"pinarm.{name}")
    raise AttributeError(f"module 'pinarm' has no attribute {name!r}")

__all__ = [
    "CollisionWarning",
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
