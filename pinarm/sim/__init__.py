"""Simulation: fixed-step integrators, :func:`simulate` and its :class:`Trajectory`, N copies
stepped together (:func:`simulate_batch`, :class:`BatchTrajectory`), the URDF limit policies
(:mod:`pinarm.sim.limits`, :class:`LimitViolation`), and the constrained
simulation of a holonomic constraint (:func:`simulate_constrained`)."""

from pinarm.sim.batch import BatchTrajectory, simulate_batch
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
    "BatchTrajectory",
    "ConstrainedDynamics",
    "ConstrainedTrajectory",
    "LimitViolation",
    "Trajectory",
    "decay_rate",
    "rk4",
    "semi_implicit_euler",
    "simulate",
    "simulate_batch",
    "simulate_constrained",
    "simulate_reduced",
]
