"""Collision geometry: self-collision and obstacles, signed distances, the velocity damper.

>>> import pinarm
>>> from pinarm.geometry import Box
>>> robot = pinarm.load("panda_arm")
>>> robot.add_obstacle("box", Box(0.2, 0.2, 0.2), [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0.3],
...                                                 [0, 0, 0, 1]])
>>> robot.in_collision(robot.neutral())
False

Modules: :mod:`~pinarm.geometry.shapes` (obstacle shapes, placements),
:mod:`~pinarm.geometry.build` (a URDF's collision geometry: meshes checked, reduced, hulled,
paired, SRDF), :mod:`~pinarm.geometry.collision` (the queries), and
:mod:`~pinarm.geometry.constraints` (the velocity damper G δq ≤ h).
"""

from pinarm.geometry.build import CollisionGeometry, build, default_srdf, disabled_pairs
from pinarm.geometry.collision import CollisionModel, Distance, Obstacle
from pinarm.geometry.constraints import DistanceConstraints, distance_constraints, point_jacobian
from pinarm.geometry.shapes import Box, Cylinder, Mesh, Shape, Sphere, placement

__all__ = [
    "Box",
    "CollisionGeometry",
    "CollisionModel",
    "Cylinder",
    "Distance",
    "DistanceConstraints",
    "Mesh",
    "Obstacle",
    "Shape",
    "Sphere",
    "build",
    "default_srdf",
    "disabled_pairs",
    "distance_constraints",
    "placement",
    "point_jacobian",
]
