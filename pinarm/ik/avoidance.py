"""Collision avoidance in IK steps: the velocity-damper rows of :mod:`pinarm.geometry` in the
step QP.

With ``avoid_collisions``, a step of :func:`pinarm.ik.solve` at q minimizes the same
Levenberg–Marquardt model as without, subject to the joint limits and, for every link pair
(self-collision or obstacle) closer than the influence distance d_i, the damper row

    −n̂ᵀ (J_b − J_a) δq <= ξ (d − d_s)

(Faverjon and Tournassoud 1987; Kanehiro et al. 2008; :mod:`pinarm.geometry.constraints`): to
first order the step closes at most the fraction ξ of the gap to the safety distance d_s, so a
start near an obstacle slides along it instead of through it. The step is a proxsuite QP
(:class:`pinarm.qp.DenseQP`, built cold: the rows change in number from step to step).

An IK step can be long (tenths of a radian), so a pair farther than d_i can be crossed in one
step. The distances are therefore checked again at q ⊕ δq (one ``computeDistances``, about
0.1 ms on the Panda's hulls): when a pair ends closer than d_s (and was not already), the step
is solved again with the rows of every pair within twice the distance, up to
:data:`MAX_DOUBLINGS` times.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pinarm.errors import InputError
from pinarm.geometry.collision import CollisionModel
from pinarm.geometry.constraints import DistanceConstraints, damper
from pinarm.qp import DenseQP
from pinarm.robot import Robot
from pinarm.validation import describe, scalar

if TYPE_CHECKING:
    from pinarm.ik.solver import PositionLimits

__all__ = [
    "DAMPER_GAIN",
    "INFLUENCE_DISTANCE",
    "MAX_DOUBLINGS",
    "SAFETY_DISTANCE",
    "Avoidance",
    "avoidance",
    "bounded_step",
]

#: The damper's default distances [m] and its gain ξ (the fraction of the gap one step closes).
SAFETY_DISTANCE = 0.01
INFLUENCE_DISTANCE = 0.05
DAMPER_GAIN = 0.5
#: How many times a step may double the distance within which pairs get rows.
MAX_DOUBLINGS = 3
# The step QP's absolute tolerance: the step feeds the next iteration, not the answer.
_EPS_ABS = 1e-9


@dataclass(frozen=True)
class Avoidance:
    """The collision avoidance of one solve.

    Attributes:
        collision: the robot's collision model (its obstacles included).
        influence: pairs closer than this get a damper row [m].
        safety: the distance the rows keep [m].
        gain: ξ, the fraction of the gap d − d_s one step may close.
    """

    collision: CollisionModel
    influence: float
    safety: float
    gain: float

    def in_collision(self, q: NDArray[np.float64]) -> bool:
        """Whether any checked pair is in contact at q."""
        return self.collision.in_collision(q)

    def step(
        self,
        model: pin.Model,
        q: NDArray[np.float64],
        H: NDArray[np.float64],
        rhs: NDArray[np.float64],
        limits: PositionLimits,
        iq: NDArray[np.int_] | slice,
    ) -> tuple[NDArray[np.float64], bool]:
        """q ⊕ δq for the step of the module docstring, and whether damper rows shaped it.

        δq minimizes ½ δqᵀHδq − rhsᵀδq within the joint limits and the rows.
        """
        within = self.influence
        rows = damper(self.collision, q, within, self.safety, self.gain)
        # the distance no pair may end below: d_s, or a pair's distance if already closer
        floor = min([self.safety] + [pair.distance for pair in rows.pairs])
        for doubling in range(MAX_DOUBLINGS + 1):
            if doubling:
                within *= 2.0
                rows = damper(self.collision, q, within, self.safety, self.gain)
            step = bounded_step(H, rhs, limits.iv, limits.lower - q[iq], limits.upper - q[iq], rows)
            q_next = pin.integrate(model, q, step)
            q_next[iq] = np.clip(q_next[iq], limits.lower, limits.upper)
            if self.collision.min_distance(q_next) >= floor:
                break
        return q_next, bool(rows.pairs)


def avoidance(
    robot: Robot, avoid_collisions: bool, safety: float, influence: float
) -> Avoidance | None:
    """The checked settings of a solve (None when ``avoid_collisions`` is False).

    Raises:
        InputError: a non-bool ``avoid_collisions``, a negative safety distance, an influence
            distance <= the safety distance.
        PinarmError: ``avoid_collisions`` on a robot without collision geometry.
    """
    if not isinstance(avoid_collisions, bool):
        raise InputError("avoid_collisions", "True or False", describe(avoid_collisions))
    safety = scalar(safety, "safety_distance", nonnegative=True)
    influence = scalar(influence, "influence_distance", positive=True)
    if influence <= safety:
        raise InputError(
            "influence_distance", f"a distance > safety_distance = {safety:g} m", influence
        )
    if not avoid_collisions:
        return None
    collision = robot.collision_model
    collision.require()
    return Avoidance(collision, influence, safety, DAMPER_GAIN)


def bounded_step(
    H: NDArray[np.float64],
    rhs: NDArray[np.float64],
    iv: NDArray[np.int_],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    rows: DistanceConstraints,
) -> NDArray[np.float64]:
    """Minimize ½ δᵀHδ − rhsᵀδ subject to lower <= δ[iv] <= upper and G δ <= h.

    A zero step when the QP is not solved (rows that contradict each other or the limits): the
    start then stalls and is abandoned.
    """
    n, k, m = H.shape[0], iv.size, rows.h.size
    if k + m == 0:
        return np.asarray(np.linalg.solve(H, rhs), dtype=np.float64)
    C = np.zeros((k + m, n))
    C[np.arange(k), iv] = 1.0
    C[k:] = rows.G
    qp = DenseQP(n, 0, k + m, eps_abs=_EPS_ABS, warm_start=False, problem="IK step")
    result = qp.solve(
        H=H,
        g_vec=-rhs,
        C=C,
        l=np.concatenate([lower, np.full(m, -np.inf)]),
        u=np.concatenate([upper, rows.h]),
    )
    return result.x if result.found else np.zeros(n)
