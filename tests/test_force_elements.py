"""Force elements: assembly from specs and URDF dynamics, energy and power, metadata errors."""

from __future__ import annotations

import numpy as np
import pytest

from pinarm.catalog import ForceElementSpec
from pinarm.errors import MetadataError
from pinarm.force_elements import JointSlot, assemble

SLOTS = [JointSlot("a", 0, 0, True), JointSlot("b", 1, 1, True)]


def test_spring_damper_viscous_coulomb() -> None:
    specs = [
        ForceElementSpec("spring", ("a", "b"), 10.0),
        ForceElementSpec("damper", ("a", "b"), 2.0),
        ForceElementSpec("viscous", ("b",), 0.5),
    ]
    fe = assemble(specs, SLOTS, 2, {"a": (0.0, 0.3)})
    q, v = np.array([0.4, 0.1]), np.array([-1.0, 2.0])
    spring = 10.0 * (q[0] - q[1])
    damper = 2.0 * (v[0] - v[1])
    expected = [spring + damper - 0.3, -spring - damper + 0.5 * v[1]]
    assert np.allclose(fe.force(q, v), expected)
    assert np.isclose(fe.potential(q), 0.5 * 10.0 * (q[0] - q[1]) ** 2)
    assert np.isclose(fe.dissipation(v), 2.0 * (v[0] - v[1]) ** 2 + 0.5 * v[1] ** 2 + 0.3)
    assert np.isclose(v @ fe.dissipative_force(v), fe.dissipation(v))
    assert [s.kind for s in fe.specs][-1] == "coulomb"


def test_no_elements_is_empty() -> None:
    fe = assemble([], SLOTS, 2)
    assert fe.empty
    assert np.array_equal(fe.force(np.ones(2), np.ones(2)), np.zeros(2))


def test_unknown_and_multi_coordinate_joints_are_refused() -> None:
    with pytest.raises(MetadataError, match="joint 'c'"):
        assemble([ForceElementSpec("viscous", ("c",), 1.0)], SLOTS, 2)
    slots = [JointSlot("ball", 0, 0, False)]
    with pytest.raises(MetadataError, match="one coordinate"):
        assemble([ForceElementSpec("viscous", ("ball",), 1.0)], slots, 3)


def test_springs_on_robots_with_more_configuration_coordinates() -> None:
    """x(q) picks each joint's own coordinate when nq != nv (e.g. after a continuous joint)."""
    slots = [
        JointSlot("wheel", 0, 0, False),
        JointSlot("a", 2, 1, True),
        JointSlot("b", 3, 2, True),
    ]
    fe = assemble([ForceElementSpec("spring", ("a", "b"), 4.0)], slots, 3)
    q = np.array([1.0, 0.0, 0.5, 0.25])  # (cos, sin) of the wheel, then a, b
    assert np.allclose(fe.force(q, np.zeros(3)), [0.0, 1.0, -1.0])
    assert np.isclose(fe.potential(q), 0.5 * 4.0 * 0.25**2)


@pytest.mark.parametrize("viscous_only", [True, False])
def test_forces_of_rows_equal_force_of_each_state(viscous_only: bool) -> None:
    """The batch form, with a diagonal D (viscous only) and with every kind of element, also
    when nq != nv (the springs read their own coordinate of each row)."""
    slots = [
        JointSlot("wheel", 0, 0, False),
        JointSlot("a", 2, 1, True),
        JointSlot("b", 3, 2, True),
    ]
    specs = [ForceElementSpec("viscous", ("a",), 0.7)]
    if not viscous_only:
        specs += [
            ForceElementSpec("spring", ("a", "b"), 4.0),
            ForceElementSpec("damper", ("a", "b"), 2.0),
        ]
    fe = assemble(specs, slots, 3, {"b": (0.1, 0.3)})
    rng = np.random.default_rng(0)
    Q, V = rng.standard_normal((6, 4)), rng.standard_normal((6, 3))
    V[0, 1] = 0.0  # sign(0) = 0 in both forms
    F = fe.force_rows(Q, V)
    assert F.shape == (6, 3)
    np.testing.assert_allclose(F, [fe.force(q, v) for q, v in zip(Q, V, strict=True)], atol=1e-15)
