"""An identified robot written back as a URDF file.

The robot's own URDF is rewritten: every joint's body gets the identified ``<inertial>`` (its
mass, centre of mass and barycentric inertia, in the link frame, which is Pinocchio's joint
frame), and the links rigidly attached to it (fixed joints, locked joints), whose inertia
Pinocchio merged into that body and the identification estimated with it, lose theirs. Locked
joints (``load(locked_joints=...)``, the Panda's fingers) become fixed joints at their locked
values, so that the file loads as the identified model without arguments. Each one-coordinate
joint gets ``<dynamics damping="f_v" friction="f_c">`` from the robot's viscous and Coulomb
force elements.

URDF has no element for what remains: the offsets f_o (no force element either), the armature
(``model.armature``; urdfdom reads no such element), springs and two-joint dampers, and gravity
(pass ``gravity=`` to :func:`pinarm.load` for robots whose gravity is not −z). Meshes keep
their URIs: load the file with the robot's ``package_dirs`` when they are ``package://`` ones.
The file is written through :mod:`pinarm.files` (a new file renamed into place; never through
a symbolic link).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from pinarm.analysis.regressor import body_names
from pinarm.errors import IdentificationError, InputError
from pinarm.files import write_text
from pinarm.robot import Robot

__all__ = [
    "write_urdf",
]


def _number(x: float) -> str:
    return f"{float(x):.17g}"


def _numbers(values: np.ndarray) -> str:
    return " ".join(_number(x) for x in values)


def _inertial(link: ET.Element, inertia: pin.Inertia) -> None:
    for old in link.findall("inertial"):
        link.remove(old)
    inertial = ET.Element("inertial")
    ET.SubElement(inertial, "origin", xyz=_numbers(np.asarray(inertia.lever)), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=_number(inertia.mass))
    I_c = np.asarray(inertia.inertia)
    ET.SubElement(
        inertial,
        "inertia",
        ixx=_number(I_c[0, 0]),
        ixy=_number(I_c[0, 1]),
        ixz=_number(I_c[0, 2]),
        iyy=_number(I_c[1, 1]),
        iyz=_number(I_c[1, 2]),
        izz=_number(I_c[2, 2]),
    )
    link.insert(0, inertial)


def _origin(joint: ET.Element) -> pin.SE3:
    origin = joint.find("origin")
    xyz = np.zeros(3) if origin is None else np.fromstring(origin.get("xyz", "0 0 0"), sep=" ")
    rpy = np.zeros(3) if origin is None else np.fromstring(origin.get("rpy", "0 0 0"), sep=" ")
    return pin.SE3(pin.rpy.rpyToMatrix(rpy), xyz)


def _lock(joint: ET.Element, values: tuple[float, ...]) -> None:
    """Make ``joint`` fixed at ``values`` (a revolute or prismatic joint's one coordinate)."""
    kind = joint.get("type", "")
    placement = _origin(joint)
    if kind in ("revolute", "continuous", "prismatic"):
        axis_element = joint.find("axis")
        axis = (
            np.fromstring(axis_element.get("xyz", "1 0 0"), sep=" ")
            if axis_element is not None
            else np.array([1.0, 0.0, 0.0])
        )
        axis = axis / np.linalg.norm(axis)
        q = float(values[0])
        if kind == "prismatic":
            motion = pin.SE3(np.eye(3), axis * q)
        else:
            motion = pin.SE3(pin.exp3(axis * q), np.zeros(3))
        placement = placement * motion
    for tag in ("origin", "axis", "limit", "dynamics", "mimic", "safety_controller", "calibration"):
        for old in joint.findall(tag):
            joint.remove(old)
    joint.set("type", "fixed")
    origin = ET.Element(
        "origin",
        xyz=_numbers(placement.translation),
        rpy=_numbers(pin.rpy.matrixToRpy(placement.rotation)),
    )
    joint.insert(0, origin)


def write_urdf(robot: Robot, path: str | os.PathLike[str]) -> Path:
    """Write ``robot``'s inertias and friction into a copy of its URDF (module docstring).

    Raises:
        InputError: naming ``path`` when it cannot be written.
        IdentificationError: a body that is not a link of the URDF.
    """
    root = ET.parse(robot.info.urdf).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    model = robot.model
    for jid, name in enumerate(body_names(robot), start=1):
        if name not in links:
            raise IdentificationError(
                f"cannot write the URDF: body {name!r} (joint {model.names[jid]!r}) is no link "
                f"of {robot.info.urdf}",
                name,
                "no_link",
            )
        _inertial(links[name], model.inertias[jid])
        for frame in model.frames:
            if (
                frame.type == pin.FrameType.BODY
                and frame.parentJoint == jid
                and frame.name != name
                and frame.name in links
            ):
                for old in links[frame.name].findall("inertial"):
                    links[frame.name].remove(old)
    for name, values in robot.info.locked_joints:
        if name in joints:
            _lock(joints[name], values)
    viscous: dict[str, float] = {}
    coulomb: dict[str, float] = {}
    for spec in robot.force_elements.specs:
        target = {"viscous": viscous, "coulomb": coulomb}.get(spec.kind)
        if target is not None:
            target[spec.joints[0]] = target.get(spec.joints[0], 0.0) + spec.coefficient
    for jid in range(1, model.njoints):
        name = model.names[jid]
        if name not in joints or model.nvs[jid] != 1:
            continue
        joint = joints[name]
        for old in joint.findall("dynamics"):
            joint.remove(old)
        ET.SubElement(
            joint,
            "dynamics",
            damping=_number(viscous.get(name, 0.0)),
            friction=_number(coulomb.get(name, 0.0)),
        )
    ET.indent(root)
    text = '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
    try:
        return write_text(path, text)
    except OSError as exc:
        raise InputError("path", "a writable file path", str(path), str(exc)) from None
