"""Copies of a robot with other force elements."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.analysis import viscous_damping, with_force_elements
from pinarm.catalog import ForceElementSpec


def test_two_mass_without_the_damper() -> None:
    r = robot("two_mass_elastic")
    specs = [s for s in r.force_elements.specs if s.kind != "damper"]
    undamped = with_force_elements(r, specs)
    assert np.allclose(undamped.force_elements.damping, np.diag([0.5, 0.3]))
    assert np.allclose(undamped.force_elements.stiffness, r.force_elements.stiffness)
    assert undamped.model is not r.model
    q, v = np.array([0.1, 0.3]), np.array([0.4, -0.2])
    diff = r.rnea(q, v, np.zeros(2)) - undamped.rnea(q, v, np.zeros(2))
    assert np.allclose(diff, 0.2 * (v[0] - v[1]) * np.array([1.0, -1.0]))


def test_viscous_damping_adds_to_every_joint() -> None:
    r = viscous_damping(robot("planar_2r_point_mass"), 0.7)
    assert np.allclose(r.force_elements.damping, 0.7 * np.eye(2))
    assert r.dissipated_power([1.0, 1.0]) == pytest.approx(1.4)


def test_bad_elements() -> None:
    r = robot("planar_2r_point_mass")
    with pytest.raises(pinarm.InputError) as info:
        with_force_elements(r, [ForceElementSpec("glue", ("joint1",), 1.0)])
    assert info.value.argument == "elements[0].kind"
    with pytest.raises(pinarm.InputError) as info:
        with_force_elements(r, [ForceElementSpec("viscous", ("joint1",), -1.0)])
    assert info.value.argument == "elements[0].coefficient"
    with pytest.raises(pinarm.MetadataError):
        with_force_elements(r, [ForceElementSpec("viscous", ("elbow",), 1.0)])
