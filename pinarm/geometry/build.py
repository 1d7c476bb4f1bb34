"""The collision geometry of a URDF: meshes checked and loaded, reduced, hulled, paired.

:func:`build` turns a URDF's ``<collision>`` elements into a ``pin.GeometryModel`` ready for
:class:`pinarm.geometry.CollisionModel`:

1. the collision meshes are resolved as the visual ones are (:mod:`pinarm.meshes`): only from
   below the URDF's folder and the package folders; a mesh elsewhere or missing raises
   URDFError naming the link and the file;
2. Pinocchio builds the geometry (``buildGeomFromUrdf``, or ``buildGeomFromUrdfString`` when
   the URDF's text is given) and the locked joints are removed with the model
   (``buildReducedModel`` on both);
3. every mesh becomes its convex hull (coal's ``buildConvexRepresentation``): a hull contains
   its mesh, and hull-hull tests run GJK/EPA, about 3× faster than the meshes' and with a
   signed distance (negative: penetration depth) where mesh-mesh distances cannot give one;
   the meshes as they are stay beside the hulls (:attr:`CollisionGeometry.exact`) to decide the
   pairs the hulls find close (:mod:`pinarm.geometry.collision`);
4. the pairs checked are every pair of geometries on different bodies except: two bodies
   joined by a joint (a body and its parent), and the pairs an SRDF disables
   (``<disable_collisions link1 link2>``; example-robot-data's SRDF for its robots that ship
   one, see :func:`default_srdf`).
"""

from __future__ import annotations

import stat
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from pinarm import catalog, meshes, urdf, urdf_canonical
from pinarm.errors import PinarmError, URDFError
from pinarm.geometry.shapes import hull

__all__ = [
    "MAX_SRDF_BYTES",
    "CollisionGeometry",
    "build",
    "default_srdf",
    "disabled_pairs",
]

MAX_SRDF_BYTES = 8 * 2**20
"""The largest SRDF file read [bytes]."""

# URDF below example-robot-data/robots -> its SRDF there (every link it names is the URDF's:
# tests/test_geometry.py builds each).
_SRDF = {
    "panda_description/urdf/panda.urdf": "panda_description/srdf/panda.srdf",
    "ur_description/urdf/ur5_robot.urdf": "ur_description/srdf/ur5.srdf",
    "xarm_description/urdf/xarm7.urdf": "xarm_description/srdf/xarm7.srdf",
    "talos_data/robots/talos_reduced.urdf": "talos_data/srdf/talos.srdf",
}


@dataclass(frozen=True)
class CollisionGeometry:
    """A robot's collision geometry, built by :func:`build`.

    Attributes:
        model: the (reduced) ``pin.Model`` the geometry is attached to.
        geometry: the ``pin.GeometryModel`` (convex hulls and primitives) with its pairs.
        exact: the same objects and pairs with the URDF's shapes as they are (meshes as
            triangle meshes), which decide the pairs the hulls find close.
        links: the link each geometry object belongs to, by geometry index.
        disabled: the link pairs the SRDF disabled (each sorted), in SRDF order.
    """

    model: pin.Model
    geometry: pin.GeometryModel
    exact: pin.GeometryModel
    links: tuple[str, ...]
    disabled: tuple[tuple[str, str], ...]


def default_srdf(urdf_path: str | Path) -> Path | None:
    """example-robot-data's SRDF for one of its URDFs, or None."""
    share = catalog.example_robot_data_share()
    if share is None:
        return None
    robots = (share / "example-robot-data" / "robots").resolve()
    path = Path(urdf_path).resolve()
    if not path.is_relative_to(robots):
        return None
    relative = _SRDF.get(path.relative_to(robots).as_posix())
    return None if relative is None else robots / relative


def disabled_pairs(srdf: str | Path, links: Sequence[str]) -> tuple[tuple[str, str], ...]:
    """The ``<disable_collisions link1 link2>`` pairs of an SRDF file, each sorted.

    Args:
        srdf: the file (a regular file of at most :data:`MAX_SRDF_BYTES`).
        links: the URDF's link names; a pair naming another link raises URDFError.
    """
    path = Path(srdf)
    try:
        info = path.stat()
    except OSError:
        raise URDFError(str(path), "no such SRDF file") from None
    if not stat.S_ISREG(info.st_mode):
        raise URDFError(str(path), "the SRDF is not a regular file")
    if info.st_size > MAX_SRDF_BYTES:
        raise URDFError(str(path), f"the SRDF has {info.st_size} bytes, over {MAX_SRDF_BYTES}")
    try:
        root = ET.fromstring(path.read_bytes())
    except ET.ParseError as exc:
        raise URDFError(str(path), f"malformed SRDF: {exc}") from None
    if root.tag != "robot":
        raise URDFError(str(path), f"the SRDF's root element is <{root.tag}>, expected <robot>")
    known = set(links)
    out = []
    for element in root.iter("disable_collisions"):
        a, b = element.get("link1", ""), element.get("link2", "")
        for name in (a, b):
            if name not in known:
                raise URDFError(
                    str(path),
                    f"link {name!r} is not a link of the URDF",
                    element=f"disable_collisions link1={a!r} link2={b!r}",
                )
        out.append((a, b) if a <= b else (b, a))
    return tuple(dict.fromkeys(out))


def build(
    model: pin.Model,
    urdf_path: str | Path,
    *,
    document: urdf_canonical.CanonicalURDF | None = None,
    package_dirs: Sequence[str | Path] = (),
    locked: Sequence[tuple[str, Sequence[float]]] = (),
    srdf: str | Path | None = None,
) -> CollisionGeometry:
    """The collision geometry of a URDF, for the model Pinocchio built from it.

    Args:
        model: the full model built from the URDF (no joint locked yet).
        urdf_path: the URDF file: relative mesh paths start from its folder, which is also one
            of the folders meshes may be read from.
        document: the canonical URDF the model was built from (:mod:`pinarm.urdf_canonical`;
            None: read from ``urdf_path``): the geometry is built from its text
            (``buildGeomFromUrdfString``), never from the file.
        package_dirs: folders where ``package://NAME/...`` resolves (each holds ``NAME/``).
        locked: joints to lock, each (name, configuration values), as ``RobotInfo.locked_joints``.
        srdf: an SRDF whose disabled pairs are not checked (None: none).

    Raises:
        URDFError: a collision mesh outside the robot's folders or missing, a URDF Pinocchio
            cannot read, an SRDF that is missing, malformed or names an unknown link.
    """
    urdf_path = Path(urdf_path)
    dirs = [Path(p).resolve() for p in package_dirs]
    if document is None:
        document = urdf_canonical.canonical(urdf_path)
    parsed = urdf.parse(document)
    references = meshes.references(parsed, urdf_path, dirs, "collisions")
    problems = [r.finding() for r in references if r.severity and r.source is None]
    urdf.refuse(urdf_path, problems, "cannot load the collision geometry: ")
    geometry = meshes.build_geometry(model, document, pin.GeometryType.COLLISION, urdf_path, dirs)
    reduced, exact = _reduce(model, geometry, locked)
    geometry = exact.copy()  # the objects' shapes are shared until replaced by their hulls
    for obj in geometry.geometryObjects:
        if isinstance(obj.geometry, coal.BVHModelBase):
            obj.geometry = hull(obj.geometry)
    links = tuple(reduced.frames[obj.parentFrame].name for obj in geometry.geometryObjects)
    names = [link.name for link in parsed.robot.links]
    disabled = () if srdf is None else disabled_pairs(srdf, names)
    for model_ in (geometry, exact):
        _add_pairs(reduced, model_, links, {frozenset(p) for p in disabled})
    return CollisionGeometry(reduced, geometry, exact, links, disabled)


def _reduce(
    model: pin.Model, geometry: pin.GeometryModel, locked: Sequence[tuple[str, Sequence[float]]]
) -> tuple[pin.Model, pin.GeometryModel]:
    """``pinocchio.buildReducedModel`` of the model and its geometry, the joints ``locked``
    fixed at their values (the same reference configuration as :func:`pinarm.load`'s)."""
    if not locked:
        return model, geometry
    q_ref = pin.neutral(model)
    ids = []
    for name, values in locked:
        if not model.existJointName(name):
            raise PinarmError(f"locked joint {name!r} is not in the model")
        jid = model.getJointId(name)
        q_ref[model.idx_qs[jid] : model.idx_qs[jid] + model.nqs[jid]] = np.asarray(values)
        ids.append(jid)
    reduced, (reduced_geometry,) = pin.buildReducedModel(model, [geometry], ids, q_ref)
    return reduced, reduced_geometry


def _add_pairs(
    model: pin.Model,
    geometry: pin.GeometryModel,
    links: Sequence[str],
    disabled: set[frozenset[str]],
) -> None:
    """Every pair of geometries on two bodies that no joint joins and the SRDF leaves enabled."""
    objects = geometry.geometryObjects
    parents = model.parents
    for i in range(len(objects)):
        for j in range(i + 1, len(objects)):
            a, b = objects[i].parentJoint, objects[j].parentJoint
            if a == b or parents[a] == b or parents[b] == a:
                continue
            if frozenset((links[i], links[j])) in disabled:
                continue
            geometry.addCollisionPair(pin.CollisionPair(i, j))
