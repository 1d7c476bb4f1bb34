"""A robot's collision model: self-collision and obstacles, contacts and signed distances.

:class:`CollisionModel` holds the geometry of :func:`pinarm.geometry.build` (convex hulls of the
collision meshes, the URDF's primitives) and the obstacles added to it, and answers for a
configuration q: is any checked pair in contact, which link pairs are, and the signed distance
of every link pair (``computeDistances`` on the hulls: GJK, and EPA's penetration depth in
contact) with its closest points.

Contacts are found in two stages: a broad phase (an AABB tree) and GJK on the hulls find the
pairs closer than :data:`MARGIN`; those alone are decided on the exact shapes (the meshes as
triangle meshes, coal's BVH test). A configuration far from contact costs the hull test only; the
answer is that of coal on the meshes, unless GJK's error on the hulls exceeds the margin.

A Robot builds one on first use (:attr:`pinarm.Robot.collision_model`); its methods
``in_collision``, ``collisions``, ``distances``, ``min_distance`` and ``add_obstacle`` delegate
here.

Distances are per link pair: a link made of several geometries (the Panda's fingers: four
boxes each) reports its closest one. Sign convention (coal's): ``point_b − point_a = distance ·
normal``, the normal a unit vector from link a towards link b, so the distance grows when b moves
along the normal; it is negative in contact (minus the penetration depth).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pinarm.errors import InputError, PinarmError
from pinarm.geometry.build import CollisionGeometry
from pinarm.geometry.shapes import Box, Cylinder, Mesh, Shape, Sphere, placement
from pinarm.validation import describe, frozen

__all__ = [
    "GJK_TOLERANCE",
    "MARGIN",
    "CollisionModel",
    "Distance",
    "Obstacle",
]

_SHAPES = (Box, Sphere, Cylinder, Mesh)
GJK_TOLERANCE = 1e-9
"""GJK's tolerance in every request (coal's default: 1e-6)."""
MARGIN = 5e-3
"""Pairs whose hulls come within this distance [m] are decided on the exact shapes (meshes as
triangle meshes). GJK on the Panda's hulls, whose supports coal finds by hill climbing, was seen
to report pairs 0.1–0.3 mm apart whose meshes intersect (and to disagree with itself by as much
between GJK variants): the hulls alone missed 5 of 2200 mesh contacts near the boundary."""


@dataclass(frozen=True)
class Obstacle:
    """An obstacle fixed in the world.

    Attributes:
        name: its name (the second link name of its pairs).
        shape: its shape (:class:`Box`, :class:`Sphere`, :class:`Cylinder` or :class:`Mesh`).
        placement: its pose in the base frame, a 4×4 homogeneous transform [m] (read-only).
    """

    name: str
    shape: Shape
    placement: NDArray[np.float64]


@dataclass(frozen=True)
class Distance:
    """The signed distance of a link pair and its closest points.

    Attributes:
        links: the pair's names (link a, link b); an obstacle is always b.
        distance: signed distance [m]: > 0 apart, ≤ 0 in contact (minus the penetration depth).
        point_a: closest point of link a in the base frame [m], shape (3,).
        point_b: closest point of link b in the base frame [m], shape (3,).
        normal: unit vector from a towards b, shape (3,): point_b − point_a = distance · normal.
        joints: the joints carrying a and b (model indices; 0 for the base and obstacles).
    """

    links: tuple[str, str]
    distance: float
    point_a: NDArray[np.float64]
    point_b: NDArray[np.float64]
    normal: NDArray[np.float64]
    joints: tuple[int, int]


class CollisionModel:
    """The collision geometry of one robot and its obstacles (not thread-safe: one per thread).

    Args:
        built: the robot's geometry (:func:`pinarm.geometry.build`).
        name: the robot's name, for messages.
    """

    def __init__(self, built: CollisionGeometry, name: str) -> None:
        self.model = built.model
        self.data = built.model.createData()
        self.geometry = built.geometry.copy()
        self.exact = built.exact.copy()
        self.disabled = built.disabled
        self._name = name
        self._robot_geometries = len(built.links)
        self._links = list(built.links)
        self._obstacles: dict[str, Obstacle] = {}
        self._refresh()

    def _refresh(self) -> None:
        """Rebuild the GeometryData and the pair bookkeeping after the geometry changed."""
        self.geometry_data = pin.GeometryData(self.geometry)
        self.exact_data = pin.GeometryData(self.exact)
        for request in self.geometry_data.collisionRequests:
            request.gjk_tolerance = GJK_TOLERANCE
            request.security_margin = MARGIN
        for request in self.geometry_data.distanceRequests:
            request.gjk_tolerance = GJK_TOLERANCE
        # The broad phase (an AABB tree over the placed geometries) skips the pairs whose boxes
        # are apart; it narrows only the pairs of collisionPairs (benchmarks/geometry.py).
        self._broad_phase = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(
            self.model, self.geometry, self.geometry_data
        )
        objects = self.geometry.geometryObjects
        groups: dict[tuple[str, str], list[int]] = {}
        self._pair_links = []
        for k, pair in enumerate(self.geometry.collisionPairs):
            links = (self._links[pair.first], self._links[pair.second])
            self._pair_links.append(links)
            groups.setdefault(links, []).append(k)
        self._groups = {links: tuple(ks) for links, ks in groups.items()}
        self._pair_joints = [
            (objects[p.first].parentJoint, objects[p.second].parentJoint)
            for p in self.geometry.collisionPairs
        ]

    # ------------------------------------------------------------------------ contents
    @property
    def has_geometry(self) -> bool:
        """True when the robot's URDF has ``<collision>`` elements."""
        return self._robot_geometries > 0

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The link pairs checked (obstacle pairs included), in the order of :meth:`distances`."""
        return tuple(self._groups)

    @property
    def obstacles(self) -> Mapping[str, Obstacle]:
        """The obstacles, by name (read-only view)."""
        return MappingProxyType(self._obstacles)

    def add_obstacle(self, name: str, shape: Shape, pose: object) -> Obstacle:
        """Add an obstacle fixed in the base frame, checked against every link that moves.

        Args:
            name: a new name (not a link's, nor another obstacle's).
            shape: a :class:`Box`, :class:`Sphere`, :class:`Cylinder` or :class:`Mesh`.
            pose: its placement, a ``pin.SE3`` or a 4×4 rigid transform [m].
        """
        if not isinstance(name, str) or not name:
            raise InputError("name", "a non-empty string", describe(name))
        if name in self._links or self.geometry.existGeometryName(name):
            raise InputError("name", "a name no link or obstacle has", repr(name))
        if not isinstance(shape, _SHAPES):
            raise InputError("shape", "a Box, Sphere, Cylinder or Mesh", describe(shape))
        se3 = placement(pose)
        obstacle = Obstacle(name, shape, frozen(se3.homogeneous))
        exact = shape.exact_geometry() if isinstance(shape, Mesh) else shape.geometry()
        for model, geometry in ((self.geometry, shape.geometry()), (self.exact, exact)):
            index = model.addGeometryObject(pin.GeometryObject(name, 0, 0, se3, geometry))
            for i in range(self._robot_geometries):
                # A link welded to the base (the Panda's link0 on its table) keeps its distance
                # to an obstacle whatever q is: no motion can change that pair, so none is made.
                if model.geometryObjects[i].parentJoint != 0:
                    model.addCollisionPair(pin.CollisionPair(i, index))
        self._links.append(name)
        self._obstacles[name] = obstacle
        self._refresh()
        return obstacle

    def remove_obstacle(self, name: str) -> None:
        """Remove the obstacle ``name``."""
        if name not in self._obstacles:
            raise InputError("name", f"one of the obstacles {sorted(self._obstacles)}", repr(name))
        index = self.geometry.getGeometryId(name)
        self.geometry.removeGeometryObject(name)
        self.exact.removeGeometryObject(name)
        del self._links[index]
        del self._obstacles[name]
        self._refresh()

    def require(self) -> None:
        """Raise PinarmError when the robot has no collision geometry."""
        if not self._robot_geometries:
            raise PinarmError(
                f"{self._name} has no collision geometry (its URDF has no <collision> elements): "
                "nothing to check"
            )

    # ------------------------------------------------------------------------ queries
    def in_collision(self, q: NDArray[np.float64]) -> bool:
        """True when any checked pair is in contact at q (the meshes as they are decide the
        pairs whose hulls come within :data:`MARGIN`)."""
        if not self._robot_geometries:
            self.require()
        if not pin.computeCollisions(self.model, self.data, self._broad_phase, q, True):
            return False
        return bool(self._touching(q, first=True))

    def _touching(self, q: NDArray[np.float64], first: bool = False) -> list[int]:
        """The pairs in contact at q: those whose hulls come within the margin, decided on the
        exact shapes (only the first one found with ``first``)."""
        pin.computeCollisions(self.model, self.data, self.geometry, self.geometry_data, q, False)
        pin.updateGeometryPlacements(self.model, self.data, self.exact, self.exact_data)
        results = self.geometry_data.collisionResults
        out = []
        for k in range(len(results)):
            if results[k].isCollision() and pin.computeCollision(self.exact, self.exact_data, k):
                out.append(k)
                if first:
                    break
        return out

    def collisions(self, q: NDArray[np.float64]) -> tuple[tuple[str, str], ...]:
        """The link pairs in contact at q, in the order of :attr:`pairs`."""
        self.require()
        touching = set(self._touching(q))
        return tuple(links for links, ks in self._groups.items() if touching.intersection(ks))

    def depths(self, q: NDArray[np.float64]) -> dict[tuple[str, str], float]:
        """The link pairs in contact at q and their penetration depths [m] (>= 0: minus the
        signed distance of their closest geometries in contact, 0 where they only touch)."""
        self.require()
        out: dict[tuple[str, str], float] = {}
        for k in self._touching(q):
            links = self._pair_links[k]
            # the placements are q's already: the distance of this pair alone
            d = pin.computeDistance(self.geometry, self.geometry_data, k).min_distance
            out[links] = max(out.get(links, 0.0), -d)
        return {links: out[links] for links in self._groups if links in out}

    def min_distance(self, q: NDArray[np.float64]) -> float:
        """The smallest signed distance over the checked pairs [m] (≤ 0 in contact)."""
        self.require()
        # computeDistances returns the index of the closest pair.
        k = pin.computeDistances(self.model, self.data, self.geometry, self.geometry_data, q)
        return float(self.geometry_data.distanceResults[k].min_distance)

    def distances(self, q: NDArray[np.float64]) -> tuple[Distance, ...]:
        """Every link pair's signed distance and closest points at q, in the order of
        :attr:`pairs` (the closest of the pair's geometries)."""
        return self.closest(q, np.inf)

    def closest(self, q: NDArray[np.float64], below: float) -> tuple[Distance, ...]:
        """The link pairs whose signed distance at q is below ``below`` [m], as
        :meth:`distances`; the placements and joint placements of ``data`` are q's after."""
        self.require()
        pin.computeDistances(self.model, self.data, self.geometry, self.geometry_data, q)
        results = self.geometry_data.distanceResults
        d = [r.min_distance for r in results]
        out = []
        for links, ks in self._groups.items():
            k = min(ks, key=d.__getitem__)
            if not d[k] < below:
                continue
            r = results[k]
            normal = np.array(r.normal)
            out.append(
                Distance(
                    links,
                    float(d[k]),
                    np.array(r.getNearestPoint1()),
                    np.array(r.getNearestPoint2()),
                    normal / np.linalg.norm(normal),
                    self._pair_joints[k],
                )
            )
        return tuple(out)
