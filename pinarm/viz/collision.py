"""Obstacles and contacts in the viewer: what :mod:`pinarm.viz.meshcat` draws of a robot's
collision model.

Scene paths (under ``/meshcat``): ``pinarm/obstacles/<name>``, each obstacle of the robot
(:meth:`pinarm.Robot.add_obstacle`) as a translucent solid at its placement; and
``pinarm/overlays/contacts/<k>``, a red sphere at each link pair's first contact during the
motion (the midpoint of the pair's closest points there), shown from that frame on. Both are
drawn when the robot has obstacles and ``Overlays(collisions=True)`` (the default); meshcat's
controls (Open Controls → Scene → pinarm → obstacles) hide and show them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pinarm.geometry import Box, Cylinder, Mesh, Obstacle, Sphere
from pinarm.robot import Robot
from pinarm.sim.collisions import contacts
from pinarm.sim.trajectory import Trajectory

OBSTACLES = "pinarm/obstacles"
CONTACTS = "pinarm/overlays/contacts"
OBSTACLE_COLOR = 0x8C564B
CONTACT_COLOR = 0xD62728
# three.js cylinders stand along y; pinarm's (and URDF's) along z
_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])


@dataclass(frozen=True)
class ContactMark:
    """A contact shown in a playback.

    Attributes:
        sample: the trajectory sample of the pair's first contact.
        links: the pair (link a, link b).
        point: the midpoint of the pair's closest points there, in the base frame [m], (3,).
    """

    sample: int
    links: tuple[str, str]
    point: np.ndarray


def contact_marks(robot: Robot, trajectory: Trajectory) -> tuple[ContactMark, ...]:
    """The first contact of each link pair during the motion, for a robot with obstacles (none
    otherwise: a robot without obstacles is not checked, as in simulate's default)."""
    if not robot.has_obstacles:
        return ()
    marks = []
    for contact in contacts(robot, trajectory.t, trajectory.q):
        q = trajectory.q[contact.sample]
        (pair,) = [d for d in robot.distances(q) if d.links == contact.links]
        marks.append(ContactMark(contact.sample, contact.links, (pair.point_a + pair.point_b) / 2))
    return tuple(marks)


def _object(obstacle: Obstacle) -> tuple[Any, np.ndarray]:
    """The meshcat geometry of an obstacle and its transform in the base frame."""
    import meshcat.geometry as mg

    shape, placement = obstacle.shape, np.array(obstacle.placement)
    if isinstance(shape, Box):
        return mg.Box([shape.sx, shape.sy, shape.sz]), placement
    if isinstance(shape, Sphere):
        return mg.Sphere(shape.r), placement
    if isinstance(shape, Cylinder):
        return mg.Cylinder(shape.length, shape.r), placement @ _Y_TO_Z
    if isinstance(shape, Mesh):
        mesh = shape.exact_geometry()
        vertices = np.array(mesh.vertices())
        faces = np.array([list(t) for t in mesh.tri_indices()], dtype=np.uint32)
        return mg.TriangularMeshGeometry(vertices, faces), placement
    raise TypeError(f"unknown obstacle shape {shape!r}")  # pragma: no cover - checked on add


def draw_obstacles(viewer: Any, robot: Robot) -> bool:
    """Draw the robot's obstacles into ``viewer``; whether there were any."""
    import meshcat.geometry as mg

    material = mg.MeshLambertMaterial(color=OBSTACLE_COLOR, opacity=0.55, transparent=True)
    obstacles = robot.obstacles.values() if robot.has_obstacles else ()
    for obstacle in obstacles:
        geometry, transform = _object(obstacle)
        node = viewer[f"{OBSTACLES}/{obstacle.name}"]
        node.set_object(geometry, material)
        node.set_transform(transform)
    return bool(obstacles)


def draw_contacts(viewer: Any, marks: tuple[ContactMark, ...], radius: float) -> None:
    """A red sphere of ``radius`` [m] at each contact (hidden: the scene shows each from its
    frame on)."""
    import meshcat.geometry as mg

    material = mg.MeshLambertMaterial(color=CONTACT_COLOR)
    for k, mark in enumerate(marks):
        node = viewer[f"{CONTACTS}/{k}"]
        node.set_object(mg.Sphere(radius), material)
        transform = np.eye(4)
        transform[:3, 3] = mark.point
        node.set_transform(transform)
        node.set_property("visible", False)
