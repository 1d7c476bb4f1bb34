"""URDF reading with yourdfpy: clear parse errors, physical-inertia findings, joint dynamics.

Pinocchio's parser reports a malformed file with a C++ exception and silently drops
``<dynamics damping friction>``; this module reads the file first so that pinarm can say which
element is at fault and keep what Pinocchio drops.
"""

from __future__ import annotations

import contextlib
import io
import logging
import re
import threading
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yourdfpy

from pinarm import native_log
from pinarm.errors import ResourceLimitError, URDFError

__all__ = [
    "INERTIA_TOLERANCE",
    "MAX_DISTANCE",
    "MAX_INERTIA",
    "MAX_JOINTS",
    "MAX_MASS",
    "MIN_AXIS_NORM",
    "Finding",
    "MasslessBody",
    "build_model",
    "findings",
    "geometry_findings",
    "inertia_findings",
    "joint_count_guard",
    "joint_dynamics",
    "limit_findings",
    "massless_moving_links",
    "moving_links",
    "quiet",
    "read",
    "refuse",
    "urdfdom_element",
    "urdfdom_problem",
]

#: Largest plausible link mass [kg]; above it a URDF is refused as absurd (a typo or a unit
#: error: 1e308 overflows the dynamics to inf).
MAX_MASS = 1e6
#: Largest plausible entry of a rotational inertia [kg m²].
MAX_INERTIA = 1e6
#: Largest plausible coordinate of an origin (joint, centre of mass, visual) in its parent [m].
MAX_DISTANCE = 1e3
#: A joint axis shorter than this is zero (Pinocchio would divide by its norm) [-].
MIN_AXIS_NORM = 1e-9
_MOVING_TYPES = ("revolute", "continuous", "prismatic", "planar")

#: Largest number of joint degrees of freedom (velocity coordinates) :func:`pinarm.load`
#: accepts by default, and above which ``pinarm check`` builds no Pinocchio model: Pinocchio's
#: ``createData`` grows as about 70 nv³ bytes (measured with pin 4.1: 100 joints 69 MB, 200
#: joints 0.5 GB), so 150 joints need about 0.24 GB. Humanoids with hands stay below it;
#: ``load(..., max_joints=N)`` raises the bound.
MAX_JOINTS = 150
_DATA_BYTES_PER_NV3 = 70.0


def joint_count_guard(parsed: Any, path: Path, max_joints: int) -> None:
    """Refuse a URDF with more joint degrees of freedom than ``max_joints`` (ResourceLimitError
    with the estimated size of Pinocchio's Data), before Pinocchio builds or allocates anything."""
    dofs = {"revolute": 1, "continuous": 1, "prismatic": 1, "planar": 3, "floating": 6}
    nv = sum(dofs.get(joint.type, 0) for joint in parsed.robot.joints)
    if nv > max_joints:
        estimate = _DATA_BYTES_PER_NV3 * nv**3
        raise ResourceLimitError(
            "joints",
            f"{path}: {nv} joint degrees of freedom; Pinocchio's Data would take about "
            f"{estimate / 1e9:.3g} GB",
            estimate,
            f"max_joints = {max_joints} (pinarm.urdf.MAX_JOINTS = {MAX_JOINTS}); pass "
            f"max_joints={nv} to load it anyway",
        )


# Relative slack on the triangle inequality and on positive semi-definiteness, so that URDFs
# written with a few significant digits (and point masses, whose inertia is exactly zero) pass.
INERTIA_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Finding:
    """One problem found in a URDF.

    Attributes:
        severity: ``"error"`` (non-physical or unusable) or ``"warning"`` (suspicious).
        element: the element at fault, e.g. ``"link 'arm'"``.
        message: what is wrong, with the numbers.
    """

    severity: str
    element: str
    message: str

    def __str__(self) -> str:
        return f"{self.severity}: {self.element}: {self.message}"


def refuse(path: str | Path, findings: list[Finding], context: str = "") -> None:
    """Raise a URDFError listing the error findings (naming the first one's element), if any."""
    errors = [f for f in findings if f.severity == "error"] or findings
    if errors:
        text = "; ".join(f"{f.element}: {f.message}" for f in errors)
        raise URDFError(str(path), context + text, errors[0].element)


def read(path: str | Path) -> yourdfpy.URDF:
    """Parse a URDF file (no meshes loaded); raise URDFError naming the faulty element."""
    path = Path(path)
    if not path.is_file():
        raise URDFError(str(path), "no such file")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise URDFError(str(path), f"malformed XML: {exc}") from None
    if root.tag != "robot":
        raise URDFError(str(path), f"the root element is <{root.tag}>, expected <robot>")
    _check_elements(path, root)
    try:
        with quiet():
            return yourdfpy.URDF.load(
                str(path),
                build_scene_graph=False,
                build_collision_scene_graph=False,
                load_meshes=False,
                load_collision_meshes=False,
            )
    except Exception as exc:  # yourdfpy raises bare ValueError/KeyError/AttributeError
        raise URDFError(str(path), f"yourdfpy cannot parse it: {exc}") from None


def build_model(path: str | Path) -> pin.Model:
    """Pinocchio's model of a URDF; urdfdom's complaint (on the C-level stderr) becomes the
    message of a URDFError naming the element, instead of reaching the terminal."""
    with quiet() as captured:
        try:
            return pin.buildModelFromUrdf(str(path))
        except Exception as exc:  # Boost.Python raises ValueError/RuntimeError/IndexError
            failure = str(exc)
    text = captured.getvalue()
    detail = urdfdom_problem(text) or failure
    raise URDFError(
        str(path), f"Pinocchio cannot build a model from it: {detail}", urdfdom_element(text)
    )


class _Quiet(logging.Filter):
    """Drops yourdfpy's log records in threads inside :func:`quiet` (into their buffer)."""

    def __init__(self) -> None:
        super().__init__()
        self.local = threading.local()

    def filter(self, record: logging.LogRecord) -> bool:
        buffer = getattr(self.local, "buffer", None)
        if buffer is None:
            return True
        buffer.write(record.getMessage() + "\n")
        return False


_QUIET = _Quiet()
for _name in ("yourdfpy", "yourdfpy.urdf"):
    logging.getLogger(_name).addFilter(_QUIET)


@contextlib.contextmanager
def quiet() -> Iterator[io.StringIO]:
    """Capture, in this thread only, yourdfpy's log messages and urdfdom's (console_bridge's).

    Yields a buffer that holds them on exit. Nothing global is redirected: other threads'
    messages and the process's standard error are untouched (:mod:`pinarm.native_log`).
    """
    outer = getattr(_QUIET.local, "buffer", None)
    with native_log.capture() as captured:
        _QUIET.local.buffer = captured
        try:
            yield captured
        finally:
            _QUIET.local.buffer = outer


def urdfdom_element(text: str) -> str | None:
    """The element urdfdom's message names (``Joint [j1] is of type REVOLUTE ...``), if any."""
    match = re.search(r"\b(joint|link)\s*\[([^\]]+)\]", text, flags=re.IGNORECASE)
    if match is None:
        return None
    return f"{match.group(1).lower()} {match.group(2)!r}"


def urdfdom_problem(text: str) -> str:
    """urdfdom's first error line, without its source-file location lines."""
    lines = [
        line.strip()
        for line in text.splitlines()
        if line.strip() and not line.strip().startswith("at line")
    ]
    return " / ".join(line.removeprefix("Error:").strip() for line in lines[:2])


def _number(path: Path, element: str, attrib: dict[str, str], key: str) -> None:
    if key not in attrib:
        return
    try:
        value = float(attrib[key])
    except ValueError:
        raise URDFError(str(path), f"{key}={attrib[key]!r} is not a number", element) from None
    if not np.isfinite(value):
        raise URDFError(str(path), f"{key}={attrib[key]!r} is not finite", element)


def _check_elements(path: Path, root: ET.Element) -> None:
    """Structural checks with the element named: links, joints, numbers."""
    links = {}
    for link in root.findall("link"):
        name = link.get("name")
        if not name:
            raise URDFError(str(path), "a <link> has no name attribute")
        if name in links:
            raise URDFError(str(path), "duplicate link name", f"link {name!r}")
        links[name] = link
        for inertial in link.findall("inertial"):
            element = f"link {name!r} <inertial>"
            mass = inertial.find("mass")
            if mass is None or "value" not in mass.attrib:
                raise URDFError(str(path), "<mass value=...> is missing", element)
            _number(path, element + " <mass>", mass.attrib, "value")
            inertia = inertial.find("inertia")
            if inertia is None:
                raise URDFError(str(path), "<inertia> is missing", element)
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                if key not in inertia.attrib:
                    raise URDFError(str(path), f"<inertia> lacks {key}", element)
                _number(path, element + " <inertia>", inertia.attrib, key)
    joints = set()
    for joint in root.findall("joint"):
        name = joint.get("name")
        element = f"joint {name!r}"
        if not name:
            raise URDFError(str(path), "a <joint> has no name attribute")
        if name in joints:
            raise URDFError(str(path), "duplicate joint name", element)
        joints.add(name)
        for tag in ("parent", "child"):
            node = joint.find(tag)
            if node is None or node.get("link") not in links:
                target = None if node is None else node.get("link")
                raise URDFError(str(path), f"<{tag} link={target!r}> names no link", element)
        limit = joint.find("limit")
        if limit is not None:
            for key in ("lower", "upper", "effort", "velocity"):
                _number(path, element + " <limit>", limit.attrib, key)
        dynamics = joint.find("dynamics")
        if dynamics is not None:
            for key in ("damping", "friction"):
                _number(path, element + " <dynamics>", dynamics.attrib, key)
    if not links:
        raise URDFError(str(path), "the robot has no <link>")


def inertia_findings(urdf: yourdfpy.URDF) -> list[Finding]:
    """Non-physical inertial data: mass < 0, inertia not PSD, triangle inequality violated.

    A zero rotational inertia (a point mass) is physical and passes. Zero mass is legal (frames
    such as ``tool0`` carry an empty ``<inertial>``): moving links without mass are reported by
    :func:`massless_moving_links` instead.
    """
    findings = []
    for link in urdf.robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        element = f"link {link.name!r}"
        mass = float(inertial.mass) if inertial.mass is not None else 0.0
        if not mass >= 0.0:
            findings.append(Finding("error", element, f"mass must be >= 0, got {mass!r} kg"))
        inertia = np.asarray(inertial.inertia, dtype=float)
        if inertia.shape != (3, 3):
            findings.append(Finding("error", element, "inertia is not a 3x3 tensor"))
            continue
        principal = np.linalg.eigvalsh(inertia)
        scale = max(float(np.abs(principal).max()), 1e-300)
        if principal[0] < -INERTIA_TOLERANCE * scale:
            findings.append(
                Finding(
                    "error",
                    element,
                    f"inertia is not positive semi-definite: principal moments "
                    f"{np.array2string(principal, precision=6)} kg m^2",
                )
            )
        elif principal[0] + principal[1] < principal[2] * (1.0 - INERTIA_TOLERANCE):
            findings.append(
                Finding(
                    "error",
                    element,
                    f"principal moments {np.array2string(principal, precision=6)} kg m^2 "
                    f"violate the triangle inequality I1 + I2 >= I3 "
                    f"({principal[0] + principal[1]:.6g} < {principal[2]:.6g})",
                )
            )
    return findings


def limit_findings(parsed: yourdfpy.URDF) -> list[Finding]:
    """Missing or inconsistent joint limits: lower > upper, no effort or velocity limit."""
    findings = []
    for joint in parsed.robot.joints:
        if joint.type not in ("revolute", "prismatic", "continuous"):
            continue
        element = f"joint {joint.name!r}"
        limit = joint.limit
        if limit is None:
            if joint.type != "continuous":
                findings.append(
                    Finding(
                        "error",
                        element,
                        f"a {joint.type} joint needs <limit lower upper effort velocity> "
                        f"(URDF requires it; Pinocchio refuses the file without it)",
                    )
                )
            continue
        if joint.type != "continuous":
            lower = 0.0 if limit.lower is None else float(limit.lower)
            upper = 0.0 if limit.upper is None else float(limit.upper)
            if lower > upper:
                findings.append(
                    Finding("error", element, f"lower limit {lower:g} > upper limit {upper:g}")
                )
            elif lower == upper:
                findings.append(
                    Finding(
                        "warning",
                        element,
                        f"lower limit = upper limit = {lower:g}: the joint cannot move"
                        + (
                            " (lower/upper missing: URDF's default is 0)"
                            if limit.lower is None and limit.upper is None
                            else ""
                        ),
                    )
                )
        for key, unit in (("effort", "N or N m"), ("velocity", "m/s or rad/s")):
            value = getattr(limit, key)
            if value is None:
                findings.append(
                    Finding(
                        "error",
                        element,
                        f"<limit> has no {key} (URDF requires it; Pinocchio refuses the file "
                        f"without it)",
                    )
                )
            elif not float(value) > 0.0:
                findings.append(
                    Finding("warning", element, f"{key} limit {float(value):g} {unit} is not > 0")
                )
    return findings


def _origin_findings(element: str, origin: np.ndarray | None, what: str) -> list[Finding]:
    if origin is None:
        return []
    origin = np.asarray(origin, dtype=float)
    if not np.isfinite(origin).all():
        return [Finding("error", element, f"<origin> of {what} is not finite (xyz or rpy NaN/inf)")]
    distance = float(np.abs(origin[:3, 3]).max())
    if distance > MAX_DISTANCE:
        return [
            Finding(
                "error",
                element,
                f"<origin> of {what} is {distance:.3g} m away, beyond {MAX_DISTANCE:g} m",
            )
        ]
    return []


def geometry_findings(parsed: yourdfpy.URDF, root: ET.Element) -> list[Finding]:
    """Non-finite or absurd numbers: origins, axes, masses, inertias; dropped ``<inertial>``.

    urdfdom skips an ``<inertial>`` it cannot parse (a NaN in its origin) and leaves the link
    massless, so such an element is an error here, as are a zero or non-finite joint axis (M
    singular) and values beyond :data:`MAX_MASS`, :data:`MAX_INERTIA` and :data:`MAX_DISTANCE`.
    """
    findings: list[Finding] = []
    for link in parsed.robot.links:
        element = f"link {link.name!r}"
        inertial = link.inertial
        if inertial is not None:
            dropped = _origin_findings(element + " <inertial>", inertial.origin, "the inertial")
            if dropped and "not finite" in dropped[0].message:
                dropped = [
                    Finding(
                        dropped[0].severity,
                        dropped[0].element,
                        dropped[0].message + ": urdfdom would drop this <inertial> and leave "
                        "the link massless",
                    )
                ]
            findings += dropped
            mass = float(inertial.mass or 0.0)
            if abs(mass) > MAX_MASS:
                findings.append(
                    Finding("error", element, f"mass {mass:.6g} kg is beyond {MAX_MASS:g} kg")
                )
            inertia = np.abs(np.asarray(inertial.inertia, dtype=float))
            if inertia.size and float(inertia.max()) > MAX_INERTIA:
                findings.append(
                    Finding(
                        "error",
                        element,
                        f"inertia entry {float(inertia.max()):.6g} kg m^2 is beyond "
                        f"{MAX_INERTIA:g} kg m^2",
                    )
                )
        for k, visual in enumerate(link.visuals):
            findings += _origin_findings(element, visual.origin, f"<visual> {k}")
    # urdfdom parses <axis> itself; read it from the XML (yourdfpy defaults and normalizes it).
    axes = {}
    for joint in root.findall("joint"):
        node = joint.find("axis")
        if node is not None and "xyz" in node.attrib:
            axes[joint.get("name")] = node.get("xyz", "")
    for joint in parsed.robot.joints:
        element = f"joint {joint.name!r}"
        findings += _origin_findings(element, joint.origin, "the joint")
        if joint.type not in _MOVING_TYPES or joint.name not in axes:
            continue
        text = axes[joint.name]
        try:
            axis = np.array([float(x) for x in text.split()])
        except ValueError:
            findings.append(Finding("error", element, f"<axis xyz={text!r}> is not 3 numbers"))
            continue
        if axis.shape != (3,) or not np.isfinite(axis).all():
            findings.append(
                Finding("error", element, f"<axis xyz={text!r}> is not 3 finite numbers")
            )
        elif float(np.linalg.norm(axis)) < MIN_AXIS_NORM:
            findings.append(
                Finding(
                    "error",
                    element,
                    f"zero joint axis <axis xyz={text!r}>: the joint moves nothing (M(q) singular)",
                )
            )
    return findings


def findings(parsed: yourdfpy.URDF, path: str | Path) -> list[Finding]:
    """Every finding that needs neither Pinocchio nor the mesh files: inertia, limits, numbers.

    :func:`pinarm.load` refuses a URDF with any error among them; ``pinarm check`` adds the
    findings of the meshes, of Pinocchio's parser and of the forward-kinematics comparison.
    """
    root = ET.parse(path).getroot()
    return inertia_findings(parsed) + geometry_findings(parsed, root) + limit_findings(parsed)


def moving_links(urdf: yourdfpy.URDF) -> set[str]:
    """Links downstream of at least one non-fixed joint."""
    children: dict[str, list[tuple[str, str]]] = {}
    for joint in urdf.robot.joints:
        children.setdefault(joint.parent, []).append((joint.child, joint.type))
    child_links = {joint.child for joint in urdf.robot.joints}
    roots = [link.name for link in urdf.robot.links if link.name not in child_links]
    moving: set[str] = set()
    stack = [(root, False) for root in roots]
    while stack:
        link, moves = stack.pop()
        if moves:
            moving.add(link)
        for child, kind in children.get(link, []):
            stack.append((child, moves or kind != "fixed"))
    return moving


@dataclass(frozen=True)
class MasslessBody:
    """A moving rigid body without mass.

    Attributes:
        link: the body's first link (the child of the joint that moves it).
        joint: that joint's name.
        joint_type: its URDF type.
        mass_downstream: whether links further down the tree carry mass (a gimbal's middle
            link); if not, the joint moves no inertia at all and M(q) is singular.
    """

    link: str
    joint: str
    joint_type: str
    mass_downstream: bool


def massless_moving_links(urdf: yourdfpy.URDF) -> list[MasslessBody]:
    """Children of non-fixed joints whose rigid body carries no mass.

    A rigid body is the link plus the links welded to it by fixed joints (tip frames, tool
    flanges), as Pinocchio merges them. Such a massless body is legitimate in a gimbal (the
    spherical pendulum's) but usually means a forgotten ``<inertial>``.
    """
    mass = {
        link.name: float(link.inertial.mass or 0.0) if link.inertial is not None else 0.0
        for link in urdf.robot.links
    }
    children: dict[str, list] = {}
    for joint in urdf.robot.joints:
        children.setdefault(joint.parent, []).append(joint)

    def total(link: str, rigid_only: bool) -> float:
        # Iterative: a chain of thousands of fixed joints must not exhaust the Python stack.
        out, stack, seen = 0.0, [link], set()
        while stack:
            current = stack.pop()
            if current in seen:  # a malformed URDF with a cycle
                continue
            seen.add(current)
            out += mass.get(current, 0.0)
            stack += [
                j.child for j in children.get(current, []) if not rigid_only or j.type == "fixed"
            ]
        return out

    return [
        MasslessBody(joint.child, joint.name, joint.type, total(joint.child, False) > 0.0)
        for joint in urdf.robot.joints
        if joint.type != "fixed" and total(joint.child, True) <= 0.0
    ]


def joint_dynamics(urdf: yourdfpy.URDF) -> dict[str, tuple[float, float]]:
    """``{joint: (damping, friction)}`` for joints that declare non-zero ``<dynamics>``."""
    out = {}
    for joint in urdf.robot.joints:
        dynamics = joint.dynamics
        if dynamics is None:
            continue
        damping = float(dynamics.damping or 0.0)
        friction = float(dynamics.friction or 0.0)
        if damping or friction:
            out[joint.name] = (damping, friction)
    return out
