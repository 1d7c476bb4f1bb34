"""Obstacles and contacts in the viewer: what :mod:`pinarm.viz.meshcat` draws of a robot's
collision model.

Scene paths (under ``/meshcat``): ``pinarm/obstacles/<name>``, each obstacle of the robot
(:meth:`pinarm.Robot.add_obstacle`) as a translucent solid at its placement; and
``pinarm/overlays/contacts/<k>``, a red sphere at each link pair's first contact during the
motion (the midpoint of the pair's closest points there), shown from that frame on. Both are
drawn when the robot has obstacles and ``Overlays(collisions=True)`` (the default); meshcat's
controls (Open Controls → Scene → pinarm → obstacles) hide and show them. With
``Overlays(collision_geometry=True)`` the robot's own collision shapes move with it too
(``pinarm/collision/<geometry>``, translucent blue; off by default: they add one transform per
shape and frame to the page).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pinarm.errors import PinarmError
from pinarm.geometry import Box, Cylinder, Mesh, Obstacle, Sphere
from pinarm.robot import Robot
from pinarm.sim.collisions import contacts
from pinarm.sim.trajectory import Trajectory

__all__ = [
    "COLLISION",
    "COLLISION_COLOR",
    "CONTACTS",
    "CONTACT_COLOR",
    "OBSTACLES",
    "OBSTACLE_COLOR",
    "CollisionShapes",
    "ContactMark",
    "contact_marks",
    "draw_collision_geometry",
    "draw_contacts",
    "draw_obstacles",
]

OBSTACLES = "pinarm/obstacles"
COLLISION = "pinarm/collision"
COLLISION_COLOR = 0x1F77B4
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
        return _triangles(shape.exact_geometry()), placement
    raise TypeError(f"unknown obstacle shape {shape!r}")  # pragma: no cover - checked on add


def _triangles(mesh: Any) -> Any:
    """A coal BVH mesh as a meshcat triangle mesh."""
    import meshcat.geometry as mg

    faces = [mesh.tri_indices(i) for i in range(mesh.num_tris)]
    return mg.TriangularMeshGeometry(
        np.array(mesh.vertices()), np.array([[f[0], f[1], f[2]] for f in faces], dtype=np.uint32)
    )


def _shape(geometry: Any) -> tuple[Any, np.ndarray]:
    """A robot's collision shape as meshcat geometry, and the transform from the geometry
    object's frame to the meshcat object's."""
    import coal
    import meshcat.geometry as mg

    if isinstance(geometry, coal.BVHModelBase):
        return _triangles(geometry), np.eye(4)
    if isinstance(geometry, coal.Box):
        return mg.Box((2 * np.asarray(geometry.halfSide)).tolist()), np.eye(4)
    if isinstance(geometry, coal.Sphere):
        return mg.Sphere(geometry.radius), np.eye(4)
    if isinstance(geometry, coal.Cylinder):
        return mg.Cylinder(2 * geometry.halfLength, geometry.radius), _Y_TO_Z
    raise PinarmError(f"cannot draw a collision shape of type {type(geometry).__name__}")


@dataclass(frozen=True)
class CollisionShapes:
    """The robot's own collision geometry in a playback (the exact shapes, as checked).

    Attributes:
        names: the meshcat paths, one per geometry object.
        placements: their transforms at each frame, shape (K, G, 4, 4) [m].
    """

    names: tuple[str, ...]
    placements: np.ndarray


def draw_collision_geometry(viewer: Any, robot: Robot, Q: np.ndarray) -> CollisionShapes:
    """Draw the robot's collision shapes (translucent, under ``pinarm/collision``) and return
    their placements at the configurations ``Q`` (the frames), shape (K, nq)."""
    import meshcat.geometry as mg
    import pinocchio as pin

    model = robot.collision_model
    model.require()
    material = mg.MeshLambertMaterial(color=COLLISION_COLOR, opacity=0.45, transparent=True)
    robot_objects = [g for g in model.exact.geometryObjects if g.name not in model.obstacles]
    names, offsets = [], []
    for g in robot_objects:
        geometry, offset = _shape(g.geometry)
        name = f"{COLLISION}/{g.name}"
        viewer[name].set_object(geometry, material)
        names.append(name)
        offsets.append(offset)
    data = model.model.createData()
    geometry_data = pin.GeometryData(model.exact)
    ids = [model.exact.getGeometryId(g.name) for g in robot_objects]
    placements = np.empty((len(Q), len(ids), 4, 4))
    for k, q in enumerate(Q):
        pin.forwardKinematics(model.model, data, q)
        pin.updateGeometryPlacements(model.model, data, model.exact, geometry_data)
        for j, (i, offset) in enumerate(zip(ids, offsets, strict=True)):
            placements[k, j] = geometry_data.oMg[i].homogeneous @ offset
    return CollisionShapes(tuple(names), placements)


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
