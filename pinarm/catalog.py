"""Robot names -> URDF files and metadata: the bundled robots and example-robot-data's.

The bundled robots live in ``robots/`` (mapped to ``pinarm/robots`` in an installed wheel), with
their metadata in ``robots/robots.toml``. example-robot-data 6 ships URDFs and meshes but no Python
loader, so :func:`example_robot_data_share` finds its share folder inside the installed
``cmeel.prefix``.
"""

from __future__ import annotations

import difflib
import functools
import importlib.metadata
import importlib.resources
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

from pinarm.errors import MetadataError, UnknownNameError

__all__ = [
    "DEFAULT_GRAVITY",
    "ForceElementSpec",
    "RobotInfo",
    "bundled",
    "example_robot_data_share",
    "info",
    "path_info",
    "robot_names",
    "robots_dir",
]

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)


@dataclass(frozen=True)
class ForceElementSpec:
    """A joint-space force element that URDF cannot express (robots.toml ``force_elements``).

    Attributes:
        kind: ``"spring"``, ``"damper"``, ``"viscous"`` or ``"coulomb"``.
        joints: the joint names: two for springs and dampers (acting on ``q[a] - q[b]``), one
            otherwise.
        coefficient: stiffness [N/m or N m/rad], damping [N s/m or N m s/rad] or Coulomb force
            [N or N m].
    """

    kind: str
    joints: tuple[str, ...]
    coefficient: float


@dataclass(frozen=True)
class RobotInfo:
    """What pinarm knows about a robot besides its URDF.

    Attributes:
        name: catalog name (or the URDF's ``<robot name>`` for a path).
        urdf: the URDF file.
        package_dirs: folders where ``package://`` mesh URIs resolve; meshes and the files they
            reference are read only from below these folders and the URDF's own.
        title: one line saying what the robot is.
        source: the source document (or package) it comes from.
        section: the section of that source.
        gravity: gravity vector in the base frame [m/s²], shape (3,).
        actuated: names of the actuated joints, in model order; ``None`` means all joints.
        tip: name of the tip frame, or ``None``.
        parameters: the numbers the closed forms use [SI units].
        configurations: named reference configurations q, each of length nq.
        force_elements: force elements added to the dynamics.
        locked_joints: joints held fixed (``pinocchio.buildReducedModel``), each with its
            configuration values (one per configuration coordinate of the joint).
        notes: how the parameters were chosen, and known deviations from the source.
        bundled: whether the robot ships with pinarm.
        urdf_limits: whether the URDF's ``<limit>`` values are the robot's limits. ``False``
            for the textbook robots, whose sources give no joint or actuator limits: their
            URDFs carry placeholder values only because the format requires them, and
            :attr:`pinarm.Robot.limits` then declares none.
        urdf_text: the canonical URDF document (:mod:`pinarm.urdf_canonical`) the model was
            built from, set by :func:`pinarm.load` (empty in the catalog): geometry builders
            read this text (``pinocchio.buildGeomFromUrdfString``), never the file again.
        srdf: an SRDF whose ``<disable_collisions>`` pairs the collision checks skip (None:
            example-robot-data's own where it ships one, see :func:`pinarm.geometry.default_srdf`).
    """

    name: str
    urdf: Path
    package_dirs: tuple[Path, ...] = ()
    title: str = ""
    source: str = ""
    section: str = ""
    gravity: tuple[float, float, float] = DEFAULT_GRAVITY
    actuated: tuple[str, ...] | None = None
    tip: str | None = None
    parameters: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    configurations: Mapping[str, tuple[float, ...]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    force_elements: tuple[ForceElementSpec, ...] = ()
    locked_joints: tuple[tuple[str, tuple[float, ...]], ...] = ()
    notes: str = ""
    bundled: bool = False
    urdf_limits: bool = True
    urdf_text: str = field(default="", repr=False, compare=False)
    srdf: Path | None = None

    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        # MappingProxyType does not pickle: send plain dicts, wrap them again on arrival.
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values["parameters"] = dict(self.parameters)
        values["configurations"] = dict(self.configurations)
        return (_restore_info, (values,))


def _restore_info(values: dict[str, Any]) -> RobotInfo:
    values["parameters"] = MappingProxyType(values["parameters"])
    values["configurations"] = MappingProxyType(values["configurations"])
    return RobotInfo(**values)


# name -> (path below example-robot-data/robots, tip frame, title)
_EXAMPLE_ROBOTS: dict[str, tuple[str, str, str]] = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", "Universal Robots UR5, 6R"),
    "panda": (
        "panda_description/urdf/panda.urdf",
        "panda_hand_tcp",
        "Franka Emika Panda, 7R arm + 2 prismatic fingers",
    ),
    "double_pendulum": (
        "double_pendulum_description/urdf/double_pendulum.urdf",
        "link2",
        "Double pendulum, 2R about x",
    ),
    "talos_arm": (
        "talos_data/robots/talos_left_arm.urdf",
        "gripper_left_base_link",
        "PAL Talos left arm, 7R",
    ),
    "kinova": (
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
        "Kinova Jaco2 6-DOF (continuous joints: nq = 9, nv = 6)",
    ),
    "z1": ("z1_description/urdf/z1.urdf", "gripperStator", "Unitree Z1 arm"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "link_eef", "UFactory xArm7, 7R"),
    "so101": ("so_arm_description/urdf/so101.urdf", "gripper_link", "SO-101 arm"),
    "simple_humanoid": (
        "simple_humanoid_description/urdf/simple_humanoid.urdf",
        "r_wrist",
        "Simple humanoid, fixed base (29 joints)",
    ),
    "talos": (
        "talos_data/robots/talos_reduced.urdf",
        "gripper_left_base_link",
        "PAL Talos humanoid, reduced, fixed base (32 joints)",
    ),
}


def robots_dir() -> Path:
    """The folder of the bundled URDFs and robots.toml (installed or in the source tree)."""
    installed = Path(str(importlib.resources.files("pinarm"))) / "robots"
    if (installed / "robots.toml").is_file():
        return installed
    source_tree = Path(__file__).resolve().parent.parent / "robots"
    if (source_tree / "robots.toml").is_file():
        return source_tree
    raise MetadataError(
        f"robots.toml not found in {installed} nor {source_tree}: the installation is incomplete"
    )


@functools.cache
def example_robot_data_share() -> Path | None:
    """The ``share`` folder holding ``example-robot-data/robots``, or None if not installed."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    share = Path(str(dist.locate_file("cmeel.prefix/share")))
    if (share / "example-robot-data" / "robots").is_dir():
        return share
    return None


def _tuple_of_floats(value: Any, where: str) -> tuple[float, ...]:
    if not isinstance(value, list) or not all(isinstance(v, int | float) for v in value):
        raise MetadataError(f"robots.toml {where}: expected a list of numbers, got {value!r}")
    out = tuple(float(v) for v in value)
    if not all(math.isfinite(v) for v in out):
        raise MetadataError(f"robots.toml {where}: expected finite numbers, got {value!r}")
    return out


def _force_element(spec: Mapping[str, Any], where: str) -> ForceElementSpec:
    kind = spec.get("type")
    if kind in ("spring", "damper"):
        joints = spec.get("joints")
        if not (isinstance(joints, list) and len(joints) == 2):
            raise MetadataError(f"robots.toml {where}: a {kind} needs joints = [a, b]")
        key = "stiffness" if kind == "spring" else "coefficient"
    elif kind in ("viscous", "coulomb"):
        joints = [spec.get("joint")]
        if not isinstance(joints[0], str):
            raise MetadataError(f"robots.toml {where}: a {kind} element needs joint = NAME")
        key = "coefficient"
    else:
        raise MetadataError(
            f"robots.toml {where}: type must be spring, damper, viscous or coulomb, got {kind!r}"
        )
    value = spec.get(key)
    if not isinstance(value, int | float) or not math.isfinite(value) or value < 0:
        raise MetadataError(f"robots.toml {where}: {key} must be a finite number >= 0")
    return ForceElementSpec(kind=kind, joints=tuple(joints), coefficient=float(value))


def _bundled_info(name: str, entry: Mapping[str, Any], folder: Path) -> RobotInfo:
    where = f"[{name}]"
    configurations = {
        key: _tuple_of_floats(q, f"{where} configurations.{key}")
        for key, q in entry.get("configurations", {}).items()
    }
    gravity = _tuple_of_floats(entry.get("gravity", list(DEFAULT_GRAVITY)), f"{where} gravity")
    if len(gravity) != 3:
        raise MetadataError(f"robots.toml {where} gravity: expected 3 numbers, got {gravity}")
    parameters = {k: float(v) for k, v in entry.get("parameters", {}).items()}
    actuated = entry.get("actuated")
    urdf_limits = entry.get("urdf_limits", True)
    if not isinstance(urdf_limits, bool):
        raise MetadataError(
            f"robots.toml {where} urdf_limits: expected true or false, got {urdf_limits!r}"
        )
    return RobotInfo(
        name=name,
        urdf=folder / entry["urdf"],
        package_dirs=(folder,),
        title=entry.get("title", ""),
        source=entry.get("source", ""),
        section=entry.get("section", ""),
        gravity=(gravity[0], gravity[1], gravity[2]),
        actuated=tuple(actuated) if actuated is not None else None,
        tip=entry.get("tip"),
        parameters=MappingProxyType(parameters),
        configurations=MappingProxyType(configurations),
        force_elements=tuple(
            _force_element(spec, f"{where} force_elements[{i}]")
            for i, spec in enumerate(entry.get("force_elements", []))
        ),
        notes=entry.get("notes", ""),
        bundled=True,
        urdf_limits=urdf_limits,
    )


@functools.cache
def _table() -> Mapping[str, Mapping[str, Any]]:
    with open(robots_dir() / "robots.toml", "rb") as fh:
        return MappingProxyType(tomllib.load(fh))


@functools.cache
def bundled() -> Mapping[str, RobotInfo]:
    """The bundled robots (a URDF in ``robots/``), by name, as declared in robots.toml."""
    folder = robots_dir()
    return MappingProxyType(
        {name: _bundled_info(name, e, folder) for name, e in _table().items() if "urdf" in e}
    )


def _derived() -> dict[str, Mapping[str, Any]]:
    """robots.toml entries built on an example-robot-data robot (``base = NAME``), by name."""
    return {name: entry for name, entry in _table().items() if "base" in entry}


def _example_info(name: str) -> RobotInfo | None:
    share = example_robot_data_share()
    if share is None:
        return None
    relative, tip, title = _EXAMPLE_ROBOTS[name]
    urdf = share / "example-robot-data" / "robots" / relative
    if not urdf.is_file():
        return None
    return RobotInfo(
        name=name,
        urdf=urdf,
        package_dirs=(share,),
        title=title,
        source="example-robot-data " + importlib.metadata.version("example-robot-data"),
        section=relative,
        tip=tip,
    )


def _derived_info(name: str, entry: Mapping[str, Any]) -> RobotInfo | None:
    where = f"[{name}]"
    base_name = entry["base"]
    if base_name not in _EXAMPLE_ROBOTS:
        raise MetadataError(
            f"robots.toml {where}: base = {base_name!r} is not an example-robot-data robot "
            f"({', '.join(_EXAMPLE_ROBOTS)})"
        )
    base = _example_info(base_name)
    if base is None:
        return None
    locked = entry.get("locked_joints", {})
    if not isinstance(locked, Mapping):
        raise MetadataError(f"robots.toml {where}: locked_joints must be a table name = value")
    return replace(
        base,
        name=name,
        title=entry.get("title", base.title),
        section=entry.get("section", base.section),
        tip=entry.get("tip", base.tip),
        configurations=MappingProxyType(
            {
                key: _tuple_of_floats(q, f"{where} configurations.{key}")
                for key, q in entry.get("configurations", {}).items()
            }
        ),
        locked_joints=tuple(
            (joint, _tuple_of_floats(value if isinstance(value, list) else [value], where))
            for joint, value in locked.items()
        ),
        notes=entry.get("notes", ""),
    )


def robot_names() -> list[str]:
    """Every robot name :func:`pinarm.load` accepts: bundled first, then example-robot-data's."""
    names = list(bundled())
    if example_robot_data_share() is not None:
        for example in _EXAMPLE_ROBOTS:
            if _example_info(example) is not None:
                names.append(example)
                names += [n for n, e in _derived().items() if e["base"] == example]
    return names


def info(name: str) -> RobotInfo:
    """The metadata of a robot by name; raises UnknownNameError listing close matches."""
    table = bundled()
    if name in table:
        return table[name]
    derived = _derived()
    if name in _EXAMPLE_ROBOTS or name in derived:
        found = _example_info(name) if name in _EXAMPLE_ROBOTS else None
        if name in derived:
            found = _derived_info(name, derived[name])
        if found is not None:
            return found
    valid = robot_names()
    close = difflib.get_close_matches(name, valid, n=3, cutoff=0.5)
    raise UnknownNameError("name", name, valid, close)


def path_info(urdf: Path, name: str) -> RobotInfo:
    """Metadata for a URDF given by path, named ``name`` (its ``<robot name>``): defaults
    (gravity −z, all joints actuated, meshes from below the URDF's folder)."""
    return RobotInfo(name=name, urdf=urdf, package_dirs=(urdf.parent,), source=str(urdf))
