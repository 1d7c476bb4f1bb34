"""Fixtures of the identification tests: a "true" Panda (other inertias, a payload, published
friction and offsets) and random states."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import pytest

import pinarm
from pinarm.analysis.variants import with_force_elements
from pinarm.catalog import ForceElementSpec
from pinarm.identification import Measurements, column_names, nominal_parameters

#: Viscous [N m s/rad], Coulomb and offset [N m] friction per joint, of the size Gaz et al.
#: (2019) publish for the Panda (Coulomb 0.2-1.3 N m).
VISCOUS = np.array([0.05, 0.15, 0.06, 0.18, 0.03, 0.08, 0.02])
COULOMB = np.array([0.25, 0.45, 0.20, 0.60, 0.30, 0.15, 0.35])
OFFSET = np.array([-0.02, -0.15, 0.05, -0.2, 0.01, 0.05, 0.03])


@dataclass(frozen=True)
class Truth:
    """The plant the logs come from, and its parameters in column_names order."""

    nominal: pinarm.Robot
    robot: pinarm.Robot
    parameters: np.ndarray
    viscous: np.ndarray = field(default_factory=VISCOUS.copy)
    coulomb: np.ndarray = field(default_factory=COULOMB.copy)
    offset: np.ndarray = field(default_factory=OFFSET.copy)

    def torque(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        """Joint torques of the true plant, offsets included, shape (N, 7)."""
        return self.robot.rnea(Q, V, A) + OFFSET

    @staticmethod
    def states(robot: pinarm.Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """n states: q uniform within the limits, v and a uniform in ±2 rad/s, ±3 rad/s²."""
        rng = np.random.default_rng(seed)
        Q = np.array([robot.random_configuration(rng) for _ in range(n)])
        return Q, rng.uniform(-2, 2, (n, robot.nv)), rng.uniform(-3, 3, (n, robot.nv))

    def exact(self, n: int, seed: int) -> Measurements:
        """A log of n random states of the true plant, exact v, a and tau, no preprocessing."""
        Q, V, A = self.states(self.robot, n, seed)
        return Measurements(np.arange(n) * 1e-3, Q, self.torque(Q, V, A), V, A, cutoff=None)


@pytest.fixture(scope="session")
def truth() -> Truth:
    """panda_arm with links scaled by 0.9-1.1, a 1 kg payload 10 cm beyond the flange (on link
    7), and the friction and offsets above."""
    nominal = pinarm.load("panda_arm")
    scaled = nominal.with_scaled_inertias([0.9, 1.1, 1.05, 0.95, 1.1, 0.9, 1.0])
    model = scaled.model
    payload = pin.Inertia(1.0, np.array([0.0, 0.0, 0.207]), np.diag([1e-3, 1e-3, 1e-3]))
    model.inertias[7] = model.inertias[7] + payload
    joints = nominal.joint_names
    specs = [
        ForceElementSpec("viscous", (j,), float(c)) for j, c in zip(joints, VISCOUS, strict=True)
    ]
    specs += [
        ForceElementSpec("coulomb", (j,), float(c)) for j, c in zip(joints, COULOMB, strict=True)
    ]
    robot = with_force_elements(pinarm.Robot(model, nominal.info, nominal.force_elements), specs)
    pi = nominal_parameters(robot)
    names = column_names(robot)
    for joint, offset in zip(joints, OFFSET, strict=True):
        pi[names.index(f"{joint}.f_o")] = offset
    return Truth(nominal, robot, pi)
