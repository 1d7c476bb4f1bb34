"""Obstacle shapes and their placements: boxes, spheres, cylinders and meshes, checked.

Each shape gives the coal geometry that :mod:`pinarm.geometry.collision` checks; a mesh becomes
its convex hull (which contains it: a contact with the mesh is never missed, one with the hull's
extra volume is reported too). Sizes are full lengths [m], as in URDF's ``<box size>`` and
``<cylinder length>``.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pinarm.errors import InputError, ResourceLimitError
from pinarm.validation import describe, scalar

__all__ = [
    "MAX_MESH_BYTES",
    "Box",
    "Cylinder",
    "Mesh",
    "Sphere",
    "hull",
    "placement",
]

MAX_MESH_BYTES = 64 * 2**20
"""The largest obstacle mesh file read [bytes]."""
_ROTATION_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Box:
    """A box centred on its placement's origin, sides along its axes.

    Attributes:
        sx: side along x [m] (> 0).
        sy: side along y [m] (> 0).
        sz: side along z [m] (> 0).
    """

    sx: float
    sy: float
    sz: float

    def __post_init__(self) -> None:
        for name in ("sx", "sy", "sz"):
            object.__setattr__(self, name, scalar(getattr(self, name), name, positive=True))

    def geometry(self) -> coal.CollisionGeometry:
        """The coal shape."""
        return coal.Box(self.sx, self.sy, self.sz)


@dataclass(frozen=True)
class Sphere:
    """A sphere centred on its placement's origin.

    Attributes:
        r: radius [m] (> 0).
    """

    r: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "r", scalar(self.r, "r", positive=True))

    def geometry(self) -> coal.CollisionGeometry:
        """The coal shape."""
        return coal.Sphere(self.r)


@dataclass(frozen=True)
class Cylinder:
    """A cylinder centred on its placement's origin, its axis along z.

    Attributes:
        r: radius [m] (> 0).
        length: length along z [m] (> 0).
    """

    r: float
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "r", scalar(self.r, "r", positive=True))
        object.__setattr__(self, "length", scalar(self.length, "length", positive=True))

    def geometry(self) -> coal.CollisionGeometry:
        """The coal shape."""
        return coal.Cylinder(self.r, self.length)


@dataclass(frozen=True)
class Mesh:
    """A mesh file (STL, OBJ, DAE... whatever coal's loader reads), in its own frame [m].

    Checked when built: a regular file (symbolic links resolved) of at most
    :data:`MAX_MESH_BYTES`. Collisions are checked against its convex hull.

    Attributes:
        path: the file, resolved.
    """

    path: Path

    def __post_init__(self) -> None:
        if not isinstance(self.path, str | os.PathLike):
            raise InputError("path", "a mesh file path", describe(self.path))
        path = Path(self.path).resolve()
        try:
            info = path.stat()
        except OSError:
            raise InputError("path", "an existing mesh file", str(path), "no such file") from None
        if not stat.S_ISREG(info.st_mode):
            raise InputError("path", "a regular file", str(path))
        if info.st_size > MAX_MESH_BYTES:
            raise ResourceLimitError(
                "mesh bytes",
                f"{path} has {info.st_size} bytes",
                info.st_size,
                f"{MAX_MESH_BYTES} bytes (pinarm.geometry.shapes.MAX_MESH_BYTES)",
            )
        object.__setattr__(self, "path", path)

    def geometry(self) -> coal.CollisionGeometry:
        """The convex hull of the mesh (coal's ``buildConvexRepresentation``)."""
        return hull(self.exact_geometry())

    def exact_geometry(self) -> coal.CollisionGeometry:
        """The mesh as it is (a coal BVH of its triangles)."""
        try:
            mesh = coal.MeshLoader().load(str(self.path))
        except (RuntimeError, ValueError) as exc:
            raise InputError("path", "a mesh file coal reads", str(self.path), str(exc)) from None
        if mesh.num_vertices < 4:
            raise InputError("path", "a mesh with at least 4 vertices", str(self.path))
        return mesh


Shape = Box | Sphere | Cylinder | Mesh
"""The obstacle shapes."""


def hull(mesh: Any) -> coal.CollisionGeometry:
    """The convex hull of a coal BVH mesh (it contains the mesh)."""
    mesh.buildConvexRepresentation(False)
    return mesh.convex


def placement(value: Any, name: str = "placement") -> pin.SE3:
    """A rigid transform from a ``pin.SE3`` or a 4×4 homogeneous matrix [m], checked: finite,
    last row (0, 0, 0, 1), rotation orthonormal with determinant +1 (to 1e-6)."""
    matrix: NDArray[np.float64]
    if isinstance(value, pin.SE3):
        matrix = np.array(value.homogeneous)
    else:
        try:
            matrix = np.array(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(name, "a pin.SE3 or a 4×4 rigid transform", describe(value)) from None
        if matrix.shape != (4, 4):
            raise InputError(name, "a pin.SE3 or a 4×4 rigid transform", describe(value))
    if not np.isfinite(matrix).all():
        raise InputError(name, "finite values", "a transform with NaN or inf")
    if not np.array_equal(matrix[3], [0.0, 0.0, 0.0, 1.0]):
        raise InputError(name, "a last row (0, 0, 0, 1)", matrix[3].tolist())
    rotation = matrix[:3, :3]
    error = float(np.abs(rotation.T @ rotation - np.eye(3)).max())
    if error > _ROTATION_TOLERANCE or np.linalg.det(rotation) < 0:
        raise InputError(
            name,
            "a rotation block with RᵀR = I and det R = +1 (a rigid transform)",
            f"‖RᵀR − I‖max = {error:.3g}, det R = {np.linalg.det(rotation):.3g}",
        )
    return pin.SE3(rotation, matrix[:3, 3])
