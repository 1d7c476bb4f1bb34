"""Contacts in simulation: the ``collisions=`` policies of the simulators and their records.

A simulated motion is checked against the plant's collision model
(:attr:`pinarm.Robot.collision_model`: self-collision and the obstacles added to it), at every
recorded sample:

- ``"warn"``: the motion runs unchanged; after the run every sample is tested (one
  ``in_collision`` each, about 10–30 µs on the Panda arm) and the contacts found emit one
  :class:`pinarm.CollisionWarning` naming each link pair, when it first touched and its deepest
  penetration.
- ``"stop"``: the same test after every step; the first contact stops the run with a
  SimulationError (``kind="collision"``) that carries the partial trajectory.
- ``"ignore"``: no test and no cost (:meth:`pinarm.sim.Trajectory.collisions` still tests the
  samples when asked).
- ``None`` (the default): ``"warn"`` when the plant has obstacles
  (:meth:`pinarm.Robot.add_obstacle`), else ``"ignore"``: a robot without obstacles (every
  textbook robot, which has no collision geometry at all) pays nothing, and self-collision is
  checked when asked for.

Like the limits, contacts are seen at the samples only: a link that passes through another
between two samples, or inside an RK4 stage, is not seen.
"""

from __future__ import annotations

import difflib
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pinarm.errors import CollisionWarning, InputError, UnknownNameError
from pinarm.robot import Robot
from pinarm.validation import describe

__all__ = [
    "POLICIES",
    "Contact",
    "contacts",
    "policy_named",
    "warn",
]

POLICIES = ("warn", "stop", "ignore")
"""The values of ``collisions=`` (and None: ``"warn"`` with obstacles, else ``"ignore"``)."""


@dataclass(frozen=True)
class Contact:
    """One link pair in contact during a motion.

    Attributes:
        links: the pair's names (link a, link b; an obstacle is b).
        time: the first sample time at which they touched [s].
        sample: that sample's index.
        depth: the deepest penetration over the samples in contact [m], >= 0 (hull distances:
            minus the signed distance, 0 where they only touch).
    """

    links: tuple[str, str]
    time: float
    sample: int
    depth: float

    def __str__(self) -> str:
        return (
            f"{self.links[0]}–{self.links[1]} (first at t = {self.time:.6g} s, "
            f"deepest {self.depth:.3g} m)"
        )


def policy_named(collisions: Any, plant: Robot) -> str:
    """``collisions`` checked (one of :data:`POLICIES` or None) and resolved for ``plant``;
    asking for checks on a robot without collision geometry raises InputError."""
    if collisions is None:
        return "warn" if plant.has_obstacles else "ignore"
    if not isinstance(collisions, str):
        raise InputError(
            "collisions", f"one of {', '.join(POLICIES)} or None", describe(collisions)
        )
    if collisions not in POLICIES:
        raise UnknownNameError(
            "collisions",
            collisions,
            list(POLICIES),
            difflib.get_close_matches(collisions, POLICIES),
        )
    if collisions != "ignore" and not plant.has_collision_geometry:
        raise InputError(
            "collisions",
            '"ignore" or None for a robot without collision geometry',
            repr(collisions),
            f"{plant.name}'s URDF has no <collision> elements",
        )
    return collisions


def contacts(robot: Robot, t: np.ndarray, Q: np.ndarray) -> tuple[Contact, ...]:
    """Every link pair in contact at some sample (times ``t`` [s], shape (N,); configurations
    ``Q``, shape (N, nq)), in order of first contact; rows with NaN are skipped."""
    model = robot.collision_model
    model.require()
    found: dict[tuple[str, str], list[Any]] = {}
    in_collision = model.in_collision
    for k in range(len(t)):
        q = Q[k]
        if not np.isfinite(q).all() or not in_collision(q):
            continue
        for links, depth in model.depths(q).items():
            record = found.get(links)
            if record is None:
                found[links] = [float(t[k]), k, depth]
            else:
                record[2] = max(record[2], depth)
    out = [Contact(links, time, k, depth) for links, (time, k, depth) in found.items()]
    out.sort(key=lambda c: (c.time, c.links))
    return tuple(out)


def warn(found: Sequence[Contact], stacklevel: int = 2) -> None:
    """One :class:`~pinarm.CollisionWarning` listing ``found`` (nothing when empty)."""
    if found:
        warnings.warn(
            CollisionWarning(
                "the motion brought into contact " + ", ".join(str(c) for c in found),
                tuple(found),
            ),
            stacklevel=stacklevel + 1,
        )
