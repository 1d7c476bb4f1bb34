"""Controllers of robot manipulators, one module per family (MLS ch. 4 §5, the notes §14–§19).

Every controller is a callable ``controller(t, q, v) -> tau`` (:class:`Controller`); PD, PD with
gravity compensation and computed torque also have the batched form ``batch(t, Q, V) -> TAU``
for N states (:class:`BatchController`, :func:`vectorized`; used by
:func:`pinarm.sim.simulate_batch`). The joint-space laws and their batched forms also have an
unchecked entry for callers whose states are checked (:class:`UncheckedController`:
``unchecked``, ``unchecked_batch``; used by :func:`pinarm.sim.simulate`). References give the
desired (q_d, v_d, a_d) at time t.
"""

from pinarm.control.augmented_pd import AugmentedPD
from pinarm.control.base import (
    BatchController,
    Controller,
    UncheckedController,
    gain_matrix,
    vectorized,
)
from pinarm.control.cartesian import CartesianLine
from pinarm.control.computed_torque import ComputedTorque
from pinarm.control.hybrid import HybridForcePosition, HybridQP
from pinarm.control.naive import NaiveStateFeedback
from pinarm.control.paths import JointPath
from pinarm.control.pd import PD, PDGravityCompensation
from pinarm.control.redundancy import (
    RedundancyController,
    TaskAccelerationQP,
    TipTask,
    closed_form_acceleration,
)
from pinarm.control.references import (
    Analytic,
    Constant,
    Quintic,
    Reference,
    Sinusoid,
    Step,
    Waypoints,
    as_reference,
    notes_reference,
)
from pinarm.control.timing import LimitRatios, TimeOptimal, time_optimal
from pinarm.control.workspace import WorkspaceComputedTorque

__all__ = [
    "PD",
    "Analytic",
    "AugmentedPD",
    "BatchController",
    "CartesianLine",
    "ComputedTorque",
    "Constant",
    "Controller",
    "HybridForcePosition",
    "HybridQP",
    "JointPath",
    "LimitRatios",
    "NaiveStateFeedback",
    "PDGravityCompensation",
    "Quintic",
    "RedundancyController",
    "Reference",
    "Sinusoid",
    "Step",
    "TaskAccelerationQP",
    "TimeOptimal",
    "TipTask",
    "UncheckedController",
    "Waypoints",
    "WorkspaceComputedTorque",
    "as_reference",
    "closed_form_acceleration",
    "gain_matrix",
    "notes_reference",
    "time_optimal",
    "vectorized",
]
