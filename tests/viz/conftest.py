"""Fixtures of the viz tests: a short simulated motion of the point-mass 2R arm, a fake example."""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.control import ComputedTorque
from pinarm.control.references import notes_reference
from pinarm.examples.report import Motion, Report, computed
from pinarm.sim import Trajectory, simulate

ROBOT = "planar_2r_point_mass"


@pytest.fixture(scope="session")
def arm() -> pinarm.Robot:
    return robot(ROBOT)


@pytest.fixture(scope="session")
def motion(arm: pinarm.Robot) -> tuple[Trajectory, np.ndarray, np.ndarray]:
    """2 s of computed-torque tracking from rest; the desired q and tip at the same times."""
    reference = notes_reference()
    trajectory = simulate(
        arm, ComputedTorque(arm, reference, Kp=100.0, Kv=20.0), np.zeros(2), np.zeros(2), 2.0, 0.01
    )
    q_desired = np.array([reference(t)[0] for t in trajectory.t])
    tip_desired = np.array([arm.tip_position(q) for q in q_desired])
    return trajectory, q_desired, tip_desired


def fake_example(trajectory: Trajectory, q_desired: np.ndarray, tip_desired: np.ndarray):
    """An example module as the tour discovers them: KEY and run(out) -> Report with a Motion."""
    module = types.ModuleType("fake_motion_example")
    module.KEY = "fake_motion"

    def run(out: Path | None = None) -> Report:
        motions = ()
        if out is not None:
            force = np.tile([0.0, -5.0, 0.0], (len(trajectory), 1))
            motions = (
                Motion(
                    "tracking",
                    ROBOT,
                    trajectory,
                    title="fake: computed-torque tracking",
                    desired_q=q_desired,
                    desired_tip=tip_desired,
                    slot=[[1.2, -1.0, 0.0], [1.2, 1.0, 0.0]],
                    force=force,
                ),
            )
            # A trajectory saved without a Motion, named after its robot: played as well.
            trajectory.save(Path(out) / f"{ROBOT}_saved.npz")
        return Report(
            key="fake_motion",
            title="a fake example with a motion",
            source="tests/viz",
            rows=(
                computed(
                    "final error [rad]", float(np.abs(q_desired[-1] - trajectory.q[-1]).max())
                ),
            ),
            checks={"ran": True},
            motions=motions,
        )

    module.run = run
    return module


@pytest.fixture
def fake_tour(monkeypatch: pytest.MonkeyPatch, motion):
    """The tour's examples: the fake one and the notes' computed-torque numbers."""
    from pinarm.examples import tour

    real = tour.examples()
    chosen = {
        "planar_2r_computed_torque": real["planar_2r_computed_torque"],
        "fake_motion": fake_example(*motion),
    }
    monkeypatch.setattr(tour, "examples", lambda: dict(chosen))
    return tour
