"""Fuzz test of the canonical URDF path (issue 23): random robots written as URDF documents, some
mutated (a namespace, a typo, a duplicated element, a number C cannot read).

A mutated document is refused with a URDFError; an intact one loads, and its model equals the
model a trusted builder makes from the same values with Pinocchio's own API (``addJoint``,
``appendBodyToJoint``, ``addFrame``), never reading XML. Documents stay far below the size
bounds, so Pinocchio's parser runs in-process only on what pinarm accepted.
"""

from __future__ import annotations

import math
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers import model_difference
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pinarm
from pinarm.errors import URDFError

_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_ALIGNED = {
    "revolute": ("RX", "RY", "RZ"),
    "continuous": ("RUBX", "RUBY", "RUBZ"),
    "prismatic": ("PX", "PY", "PZ"),
}
_UNALIGNED = {
    "revolute": pin.JointModelRevoluteUnaligned,
    "continuous": pin.JointModelRevoluteUnboundedUnaligned,
    "prismatic": pin.JointModelPrismaticUnaligned,
}


@dataclass(frozen=True)
class Link:
    name: str
    mass: float
    com: tuple[float, float, float]
    rpy: tuple[float, float, float]
    principal: tuple[float, float, float]  # ixx, iyy, izz in the inertial frame [kg m²]


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str
    parent: int
    child: int
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    limits: tuple[float, float, float, float]  # lower, upper, effort, velocity
    damping: float
    friction: float


@dataclass(frozen=True)
class Robot:
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]


finite = st.floats(-2.0, 2.0, allow_nan=False, width=64)
angle = st.floats(-math.pi, math.pi, allow_nan=False)
triple = st.tuples(finite, finite, finite)


@st.composite
def principal_moments(draw: st.DrawFn) -> tuple[float, float, float]:
    a = draw(st.floats(0.0, 1.0))
    b = draw(st.floats(0.0, 1.0))
    c = draw(st.floats(abs(a - b), a + b))  # the triangle inequality
    return (a, b, c)


@st.composite
def axes(draw: st.DrawFn) -> tuple[float, float, float]:
    if draw(st.booleans()):
        return draw(st.sampled_from(_AXES))
    x, y, z = draw(st.tuples(*[st.floats(0.2, 1.0)] * 3))
    signs = draw(st.tuples(*[st.sampled_from((-1.0, 1.0))] * 3))
    return (signs[0] * x, signs[1] * y, signs[2] * z)


@st.composite
def robots(draw: st.DrawFn) -> Robot:
    n = draw(st.integers(1, 6))
    links = [Link("l0", 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))]
    joints = []
    for i in range(1, n + 1):
        links.append(
            Link(
                f"l{i}",
                draw(st.floats(0.01, 10.0)),
                draw(triple),
                draw(st.tuples(angle, angle, angle)),
                draw(principal_moments()),
            )
        )
        lower = draw(st.floats(-3.0, 3.0))
        upper = draw(st.floats(lower, 3.0))
        kind = draw(st.sampled_from(("revolute", "continuous", "prismatic", "fixed")))
        # Pinocchio's Python binding cannot make an unaligned unbounded revolute joint.
        axis = draw(st.sampled_from(_AXES) if kind == "continuous" else axes())
        joints.append(
            Joint(
                f"j{i:02d}",
                kind,
                draw(st.integers(0, i - 1)),
                i,
                draw(triple),
                draw(st.tuples(angle, angle, angle)),
                axis,
                (lower, upper, draw(st.floats(0.0, 100.0)), draw(st.floats(0.0, 10.0))),
                draw(st.floats(0.0, 1.0)),
                draw(st.floats(0.0, 1.0)),
            )
        )
    return Robot(tuple(links), tuple(joints))


def numbers(values: tuple[float, ...], style: int) -> str:
    """The values as C reads them, in one of three spellings of the same doubles."""
    spell = (repr, lambda x: f"{x:.17e}", lambda x: f"{x:+.17g}")[style]
    return " ".join(spell(v) for v in values)


def document(robot: Robot, style: int) -> str:
    parts = ['<?xml version="1.0"?>', '<robot name="fuzz">']
    for link in robot.links:
        if link.mass == 0.0:
            parts.append(f'<link name="{link.name}"/>')
            continue
        ixx, iyy, izz = link.principal
        parts += [
            f'<link name="{link.name}">',
            "  <inertial>",
            f'    <origin xyz="{numbers(link.com, style)}" rpy="{numbers(link.rpy, style)}"/>',
            f'    <mass value="{numbers((link.mass,), style)}"/>',
            f'    <inertia ixx="{numbers((ixx,), style)}" ixy="0" ixz="0" '
            f'iyy="{numbers((iyy,), style)}" iyz="0" izz="{numbers((izz,), style)}"/>',
            "  </inertial>",
            "</link>",
        ]
    for joint in robot.joints:
        parts += [
            f'<joint name="{joint.name}" type="{joint.kind}">',
            f'  <parent link="l{joint.parent}"/>',
            f'  <child link="l{joint.child}"/>',
            f'  <origin xyz="{numbers(joint.xyz, style)}" rpy="{numbers(joint.rpy, style)}"/>',
        ]
        if joint.kind != "fixed":
            parts.append(f'  <axis xyz="{numbers(joint.axis, style)}"/>')
            lower, upper, effort, velocity = joint.limits
            parts.append(
                f'  <limit lower="{numbers((lower,), style)}" upper="{numbers((upper,), style)}" '
                f'effort="{numbers((effort,), style)}" velocity="{numbers((velocity,), style)}"/>'
            )
            parts.append(
                f'  <dynamics damping="{numbers((joint.damping,), style)}" '
                f'friction="{numbers((joint.friction,), style)}"/>'
            )
        parts.append("</joint>")
    return "\n".join([*parts, "</robot>"]) + "\n"


def se3(xyz: tuple[float, ...], rpy: tuple[float, ...]) -> pin.SE3:
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz))


def body(link: Link) -> pin.Inertia:
    if link.mass == 0.0:
        return pin.Inertia.Zero()
    rotation = pin.rpy.rpyToMatrix(*link.rpy)
    inertia = rotation @ np.diag(link.principal) @ rotation.T
    return pin.Inertia(link.mass, np.array(link.com), inertia)


def joint_model(joint: Joint) -> pin.JointModel:
    axis = np.array(joint.axis)
    if joint.axis in _AXES:
        return getattr(pin, "JointModel" + _ALIGNED[joint.kind][_AXES.index(joint.axis)])()
    return _UNALIGNED[joint.kind](axis / np.linalg.norm(axis))


def trusted(robot: Robot) -> pin.Model:
    """The model of ``robot`` built with Pinocchio's API, as its URDF parser lays it out: joints
    depth first from the root link, children in the order of their joints' names; a JOINT (or
    FIXED_JOINT) frame per joint and a BODY frame per link; fixed joints merged into their parent
    body, the FIXED_JOINT frame carrying the merged link's inertia."""
    model = pin.Model()
    model.name = "fuzz"
    frame = {0: model.addFrame(pin.Frame("l0", 0, 0, pin.SE3.Identity(), pin.FrameType.BODY))}
    where = {0: (0, pin.SE3.Identity())}  # link -> (its joint, its placement in that joint)
    children: dict[int, list[Joint]] = {}
    for joint in robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    order = []
    todo = sorted(children.get(0, []), key=lambda j: j.name, reverse=True)
    while todo:  # depth first, children in name order
        joint = todo.pop()
        order.append(joint)
        todo += sorted(children.get(joint.child, []), key=lambda j: j.name, reverse=True)
    for joint in order:
        parent_joint, parent_place = where[joint.parent]
        placement = parent_place * se3(joint.xyz, joint.rpy)
        inertia = body(robot.links[joint.child])
        if joint.kind == "fixed":
            # addFrame appends the frame's inertia to its joint's body: the link is merged.
            fid = model.addFrame(
                pin.Frame(
                    joint.name,
                    parent_joint,
                    frame[joint.parent],
                    placement,
                    pin.FrameType.FIXED_JOINT,
                    inertia,
                )
            )
            frame[joint.child] = model.addFrame(
                pin.Frame(
                    robot.links[joint.child].name,
                    parent_joint,
                    fid,
                    placement,
                    pin.FrameType.BODY,
                )
            )
            where[joint.child] = (parent_joint, placement)
            continue
        lower, upper, effort, velocity = joint.limits
        if joint.kind == "continuous":
            low, high = np.array([-1.01, -1.01]), np.array([1.01, 1.01])
        else:
            low, high = np.array([lower]), np.array([upper])
        jid = model.addJoint(
            parent_joint,
            joint_model(joint),
            placement,
            joint.name,
            np.array([-effort]),
            np.array([effort]),
            np.array([-velocity]),
            np.array([velocity]),
            low,
            high,
            np.array([-joint.friction]),
            np.array([joint.friction]),
            np.array([joint.damping]),
        )
        fid = model.addJointFrame(jid, frame[joint.parent])
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        frame[joint.child] = model.addBodyFrame(
            robot.links[joint.child].name, jid, pin.SE3.Identity(), fid
        )
        where[joint.child] = (jid, pin.SE3.Identity())
    return model


# Mutations: each makes the document one that urdfdom and pinarm's readers would see differently.
_TYPOS = {
    ' rpy="': ' rpz="',
    "<origin ": "<orign ",
    ' xyz="': ' xzy="',
    "<mass ": "<mas ",
    ' effort="': ' efort="',
    "<axis ": "<axes ",
}
_BAD_NUMBERS = ("1_0", "\u0661", "nan", "inf", "0x10", "1e999", "1,5", "")


@st.composite
def mutations(draw: st.DrawFn, text: str) -> str:
    kind = draw(st.sampled_from(("namespace", "typo", "duplicate", "number")))
    lines = text.splitlines()
    if kind == "namespace":
        opening = [i for i, line in enumerate(lines) if _OPENING.match(line)]
        i = draw(st.sampled_from(opening))
        lines[i] = _OPENING.sub(r'\1 xmlns="urn:x"', lines[i])
        return "\n".join(lines)
    if kind == "typo":
        found = [(old, new) for old, new in _TYPOS.items() if old in text]
        old, new = draw(st.sampled_from(found))
        return text.replace(old, new, 1)
    if kind == "duplicate":
        candidates = [
            i
            for i, line in enumerate(lines)
            if line.lstrip().startswith(
                ("<origin", "<axis", "<limit", "<mass", "<inertia ", "<dynamics", "<parent")
            )
        ]
        i = draw(st.sampled_from(candidates))
        lines.insert(i + 1, lines[i])
        return "\n".join(lines)
    bad = draw(st.sampled_from(_BAD_NUMBERS))
    spans = [m.span() for m in _QUOTED_NUMBER.finditer(text)]
    start, end = draw(st.sampled_from(spans))
    return text[:start] + bad + text[end:]


_OPENING = re.compile(r"^(\s*<[a-z_]+)")
_QUOTED_NUMBER = re.compile(r'(?<=value=")[^"]+|(?<=lower=")[^"]+|(?<=ixx=")[^"]+|(?<=xyz=")[^ "]+')


def load_text(text: str) -> pinarm.Robot:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.urdf"
        path.write_text(text, encoding="utf-8")
        return pinarm.load(path, force_elements=False)


_SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_SETTINGS
@given(robot=robots(), style=st.integers(0, 2))
def test_a_random_robot_loads_to_the_trusted_model(robot: Robot, style: int) -> None:
    loaded = load_text(document(robot, style))
    expected = trusted(robot)
    assert model_difference(loaded.model, expected, tol=1e-12) is None
    # and the canonical text is built bit for bit alike, whichever spelling of the numbers
    assert loaded.info.urdf_text == load_text(document(robot, 0)).info.urdf_text


@_SETTINGS
@given(data=st.data(), robot=robots(), style=st.integers(0, 2))
def test_a_mutated_robot_is_refused_with_a_urdf_error(
    data: st.DataObject, robot: Robot, style: int
) -> None:
    text = data.draw(mutations(document(robot, style)))
    with pytest.raises(URDFError) as caught:
        load_text(text)
    assert caught.value.element, caught.value
    assert "line " in caught.value.problem, caught.value
