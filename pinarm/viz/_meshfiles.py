"""The robot's meshes for meshcat, built from the bytes pinarm read and checked.

Pinocchio's ``MeshcatVisualizer`` opens each mesh path itself and embeds as a texture whatever
file a tag whose name contains "init_from" names, as written, of any size. :func:`visualizer`
gives it instead objects made from the bytes :mod:`pinarm.meshes` read (regular files below the
robot's folders, size-capped per file and per scene): the Collada text with exactly the images
:func:`pinarm.meshes.collada_images` names (those ``pinarm check`` judged), OBJ text and STL
bytes. The meshes are read again for every scene, so a file changed since the robot was loaded
is checked again.
"""

from __future__ import annotations

import base64
import mimetypes
from pathlib import Path
from typing import Any

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import umsgpack
from pinocchio.visualize import MeshcatVisualizer
from pinocchio.visualize.meshcat_visualizer import DaeMeshGeometry, hasMeshFileInfo

from pinarm import meshes
from pinarm.robot import Robot


class _Collada(DaeMeshGeometry):
    """A Collada mesh from its text and its images' data URLs (Pinocchio's DaeMeshGeometry,
    which reads both from files, without the reading)."""

    def __init__(self, text: str, resources: dict[str, str]) -> None:
        mg.ReferenceSceneElement.__init__(self)
        self.path = None
        self.material = None
        self.intrinsic_transform = mg.tf.identity_matrix()
        self.dae_raw = text
        self.img_resources = resources


class _Visualizer(MeshcatVisualizer):
    """MeshcatVisualizer whose mesh files are the objects given, by mesh path."""

    def __init__(self, model: pin.Model, visual: pin.GeometryModel, objects: dict[str, Any]):
        super().__init__(model, None, visual)
        self._objects = objects

    def loadMeshFromFile(self, geometry_object: Any) -> Any:
        return self._objects.get(geometry_object.meshPath)


def _data_url(path: Path, data: bytes) -> str:
    kind = mimetypes.guess_type(path.name)[0] or "image/png"
    return f"data:{kind};base64,{base64.b64encode(data).decode('ascii')}"


def mesh_object(path: Path, allowed: tuple[Path, ...], budget: meshes.Budget) -> Any:
    """The meshcat object of the mesh file ``path`` (.dae, .obj or .stl), from checked bytes."""
    data = budget.read(path, allowed)
    suffix = path.suffix.lower()
    if suffix == ".dae":
        resolved = path.resolve()
        found = meshes.images(resolved, data, allowed, budget)
        resources = {name: _data_url(file, image) for name, (file, image) in found.items()}
        return _Collada(data.decode("utf-8", errors="replace"), resources)
    if suffix == ".obj":
        return mg.MeshGeometry(data.decode("utf-8", errors="replace"), "obj")
    _, code = mg.threejs_type(np.uint8)
    return mg.MeshGeometry(umsgpack.Ext(code, data), "stl")


def visualizer(robot: Robot, visual: pin.GeometryModel) -> MeshcatVisualizer:
    """A ``MeshcatVisualizer`` of ``robot.model`` and the geometry ``visual`` whose meshes come
    from :func:`mesh_object` (URDFError or ResourceLimitError for a file refused)."""
    allowed = meshes.roots(robot.info.urdf, robot.info.package_dirs)
    budget = meshes.Budget()
    objects: dict[str, Any] = {}
    for g in visual.geometryObjects:
        if hasMeshFileInfo(g) and g.meshPath not in objects:
            objects[g.meshPath] = mesh_object(Path(g.meshPath), allowed, budget)
    return _Visualizer(robot.model, visual, objects)
