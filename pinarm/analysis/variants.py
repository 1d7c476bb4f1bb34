"""Copies of a robot with other force elements (a damped arm, the exam's D = 0 two-mass system).

``Robot`` itself has no method for this yet; :func:`with_force_elements` builds the copy from
public pieces, as :func:`pinarm.load` does (:func:`pinarm.force_elements.assemble` over
:func:`pinarm.force_elements.joint_slots`, and ``Robot``'s constructor).
"""

from __future__ import annotations

from collections.abc import Iterable

from pinarm.catalog import ForceElementSpec
from pinarm.errors import InputError
from pinarm.force_elements import assemble, joint_slots
from pinarm.robot import Robot
from pinarm.validation import describe

__all__ = ["viscous_damping", "with_force_elements"]

_KINDS = ("spring", "damper", "viscous", "coulomb")


def with_force_elements(
    robot: Robot, elements: Iterable[ForceElementSpec], *, replace: bool = True
) -> Robot:
    """A copy of ``robot`` whose force elements are ``elements`` (or its own plus ``elements``).

    Args:
        robot: the robot to copy (its model is copied; gravity and metadata are kept).
        elements: springs, dampers, viscous and Coulomb friction
            (:class:`pinarm.catalog.ForceElementSpec`, coefficients in SI units).
        replace: True (default): the copy has exactly ``elements`` (URDF friction included only
            if listed); False: ``elements`` are added to the robot's own.

    Returns:
        A new :class:`~pinarm.Robot`.

    Raises:
        InputError: an element of an unknown kind or with a negative coefficient.
        MetadataError: an element names a joint the model lacks.

    Example: the exam's Ex. 3 with D = 0::

        specs = [s for s in robot.force_elements.specs if s.kind != "damper"]
        undamped = with_force_elements(robot, specs)
    """
    specs = list(elements)
    for i, spec in enumerate(specs):
        if not isinstance(spec, ForceElementSpec):
            raise InputError(f"elements[{i}]", "a ForceElementSpec", describe(spec))
        if spec.kind not in _KINDS:
            raise InputError(f"elements[{i}].kind", f"one of {', '.join(_KINDS)}", spec.kind)
        if not spec.coefficient >= 0:
            raise InputError(f"elements[{i}].coefficient", "a number >= 0", spec.coefficient)
    if not replace:
        specs = list(robot.force_elements.specs) + specs
    fe = assemble(specs, joint_slots(robot.model), robot.nv, None)
    return Robot(robot.model.copy(), robot.info, fe)


def viscous_damping(robot: Robot, coefficient: float | dict[str, float]) -> Robot:
    """A copy of ``robot`` with viscous friction added on every joint (or on the named ones).

    Args:
        coefficient: one damping coefficient for every one-coordinate joint [N m s/rad or
            N s/m], or ``{joint_name: coefficient}``.
    """
    if isinstance(coefficient, dict):
        pairs = list(coefficient.items())
    else:
        pairs = [(s.name, float(coefficient)) for s in joint_slots(robot.model) if s.scalar]
    extra = [ForceElementSpec("viscous", (name,), float(c)) for name, c in pairs]
    return with_force_elements(robot, extra, replace=False)
