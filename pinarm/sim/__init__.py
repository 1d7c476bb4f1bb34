"""Simulation: fixed-step integrators, :func:`simulate` and its :class:`Trajectory`, the URDF
limit policies (:mod:`pinarm.sim.limits`, :class:`LimitViolation`), and the constrained
simulation of a holonomic constraint (:func:`simulate_constrained`)."""

from pinarm.sim.constrained import (
    ConstrainedDynamics,
    ConstrainedTrajectory,
    simulate_constrained,
    simulate_reduced,
)
from pinarm.sim.integrators import INTEGRATORS, rk4, semi_implicit_euler
from pinarm.sim.limits import POLICIES, LimitViolation
from pinarm.sim.simulate import simulate
from pinarm.sim.trajectory import Trajectory, decay_rate

__all__ = [
    "INTEGRATORS",
    "POLICIES",
    "ConstrainedDynamics",
    "ConstrainedTrajectory",
    "LimitViolation",
    "Trajectory",
    "decay_rate",
    "rk4",
    "semi_implicit_euler",
    "simulate",
    "simulate_constrained",
    "simulate_reduced",
]
