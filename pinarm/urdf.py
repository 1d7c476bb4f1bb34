"""URDF models: the canonical document parsed by yourdfpy and built by Pinocchio, and checked.

A URDF file is read once and strictly into its canonical document
(:mod:`pinarm.urdf_canonical`); yourdfpy parses that text for pinarm's findings (inertia, limits,
numbers, joint dynamics, which Pinocchio drops) and Pinocchio builds the model from the same text
(:func:`build_model`), never from the file. The model Pinocchio built is checked as well
(:func:`model_findings`), so that a disagreement between the two parsers is caught either way.
"""

from __future__ import annotations

import contextlib
import io
import logging
import re
import threading
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import yourdfpy

from pinarm import native_log
from pinarm.errors import ResourceLimitError, URDFError
from pinarm.urdf_canonical import MAX_TREE_DEPTH, MAX_URDF_JOINTS, CanonicalURDF, canonical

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


def joint_count_guard(document: CanonicalURDF, max_joints: int) -> None:
    """Refuse, before Pinocchio builds or allocates anything, a URDF whose canonical document
    has more joint degrees of freedom than ``max_joints`` (with the estimated size of
    Pinocchio's Data), more joints than :data:`~pinarm.urdf_canonical.MAX_URDF_JOINTS` (fixed ones
    included) or a chain deeper than :data:`~pinarm.urdf_canonical.MAX_TREE_DEPTH` (Pinocchio's
    parser overflows the stack). Raises ResourceLimitError."""
    nv = document.n_dofs
    if nv > max_joints:
        estimate = _DATA_BYTES_PER_NV3 * nv**3
        raise ResourceLimitError(
            "joints",
            f"{document.path}: {nv} joint degrees of freedom; Pinocchio's Data would take about "
            f"{estimate / 1e9:.3g} GB",
            estimate,
            f"max_joints = {max_joints} (pinarm.urdf.MAX_JOINTS = {MAX_JOINTS}); pass "
            f"max_joints={nv} to load it anyway",
        )
    if document.n_joints > MAX_URDF_JOINTS:
        raise ResourceLimitError(
            "joints",
            f"{document.path}: {document.n_joints} joints, fixed ones included",
            document.n_joints,
            f"pinarm.urdf_canonical.MAX_URDF_JOINTS = {MAX_URDF_JOINTS} joints of any type",
        )
    if document.depth > MAX_TREE_DEPTH:
        raise ResourceLimitError(
            "joints in a chain",
            f"{document.path}: a chain of {document.depth} joints from the root link "
            f"(Pinocchio's URDF parser recurses once per joint and overflows its stack)",
            document.depth,
            f"pinarm.urdf_canonical.MAX_TREE_DEPTH = {MAX_TREE_DEPTH}",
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
        line: the element's line in the file, where known.
    """

    severity: str
    element: str
    message: str
    line: int | None = None

    def __str__(self) -> str:
        where = f"line {self.line}: " if self.line is not None else ""
        return f"{self.severity}: {where}{self.element}: {self.message}"


def located(found: list[Finding], document: CanonicalURDF) -> list[Finding]:
    """The findings with the line of their link or joint in the original file, where known."""
    out = []
    for f in found:
        owner = re.match(r"(?:link|joint) '[^']*'", f.element)
        line = document.lines.get(owner.group(0)) if owner and f.line is None else None
        out.append(f if line is None else replace(f, line=line))
    return out


def refuse(path: str | Path, findings: list[Finding], context: str = "") -> None:
    """Raise a URDFError listing the error findings (naming the first one's element), if any."""
    errors = [f for f in findings if f.severity == "error"] or findings
    if errors:
        text = "; ".join(
            (f"line {f.line}: " if f.line is not None else "") + f"{f.element}: {f.message}"
            for f in errors
        )
        raise URDFError(str(path), context + text, errors[0].element)


def parse(document: CanonicalURDF) -> yourdfpy.URDF:
    """yourdfpy's reading of a canonical document (no meshes loaded)."""
    try:
        with quiet():
            return yourdfpy.URDF.load(
                io.StringIO(document.text),
                build_scene_graph=False,
                build_collision_scene_graph=False,
                load_meshes=False,
                load_collision_meshes=False,
            )
    except Exception as exc:  # yourdfpy raises bare ValueError/KeyError/AttributeError
        raise URDFError(document.path, f"yourdfpy cannot parse it: {exc}") from None


def read(path: str | Path) -> yourdfpy.URDF:
    """Parse a URDF file through its canonical document; raise URDFError naming the element."""
    return parse(canonical(path))


def build_model(document: CanonicalURDF | str | Path) -> pin.Model:
    """Pinocchio's model of a canonical document (``buildModelFromXML``), or of a URDF file's
    (read strictly first: :func:`pinarm.urdf_canonical.canonical`); urdfdom's complaint (on the
    C-level stderr) becomes the message of a URDFError naming the element, instead of reaching
    the terminal."""
    if not isinstance(document, CanonicalURDF):
        document = canonical(document)
    with quiet() as captured:
        try:
            return pin.buildModelFromXML(document.text)
        except Exception as exc:  # Boost.Python raises ValueError/RuntimeError/IndexError
            failure = str(exc)
    text = captured.getvalue()
    detail = urdfdom_problem(text) or failure
    raise URDFError(
        document.path,
        f"Pinocchio cannot build a model from it: {detail}",
        urdfdom_element(text),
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


def findings(parsed: yourdfpy.URDF, document: CanonicalURDF | str | Path) -> list[Finding]:
    """Every finding that needs neither Pinocchio nor the mesh files: inertia, limits, numbers
    (of ``parsed``, yourdfpy's reading of ``document``: a canonical document or a URDF file's).

    :func:`pinarm.load` refuses a URDF with any error among them; ``pinarm check`` adds the
    findings of the meshes, of Pinocchio's parser and of the forward-kinematics comparison.
    """
    if not isinstance(document, CanonicalURDF):
        document = canonical(document)
    root = ET.fromstring(document.text)
    return inertia_findings(parsed) + geometry_findings(parsed, root) + limit_findings(parsed)


_UNALIGNED = frozenset(
    {
        "JointModelRevoluteUnaligned",
        "JointModelRevoluteUnboundedUnaligned",
        "JointModelPrismaticUnaligned",
    }
)


def _physical(inertia: np.ndarray) -> str:
    """What is wrong with a rotational inertia about the centre of mass, or ''."""
    if not np.isfinite(inertia).all():
        return "is not finite"
    principal = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    scale = max(float(np.abs(principal).max()), 1e-300)
    if principal[0] < -INERTIA_TOLERANCE * scale:
        return f"is not positive semi-definite: principal moments {principal.tolist()} kg m^2"
    if principal[0] + principal[1] < principal[2] * (1.0 - INERTIA_TOLERANCE):
        return f"violates the triangle inequality: principal moments {principal.tolist()} kg m^2"
    return ""


def model_findings(model: pin.Model) -> list[Finding]:
    """Checks of the model Pinocchio built: what pinarm's parse found must hold there too.

    Masses finite, >= 0 and at most :data:`MAX_MASS` per merged link, rotational inertias
    physical (PSD, triangle inequality), lower <= upper position limits, effort and velocity
    limits >= 0, unaligned joint axes of unit norm, joint and frame placements finite and within
    :data:`MAX_DISTANCE` per frame of the model (a placement composes a chain of fixed joints).
    """
    found: list[Finding] = []
    reach = MAX_DISTANCE * max(model.nframes, 1)
    for jid in range(1, model.njoints):
        element = f"joint {model.names[jid]!r} (Pinocchio's model)"
        body = model.inertias[jid]
        mass = float(body.mass)
        if not 0.0 <= mass <= MAX_MASS * model.nframes:
            found.append(
                Finding(
                    "error",
                    element,
                    f"body mass {mass!r} kg: expected 0 to {MAX_MASS:g} kg per link",
                )
            )
        if not np.isfinite(body.lever).all() or float(np.abs(body.lever).max()) > reach:
            found.append(
                Finding(
                    "error",
                    element,
                    f"centre of mass {body.lever.tolist()} m: expected finite, within {reach:g} m",
                )
            )
        problem = _physical(np.asarray(body.inertia))
        if problem:
            found.append(Finding("error", element, f"body inertia {problem}"))
        placement = model.jointPlacements[jid].homogeneous
        if not np.isfinite(placement).all() or float(np.abs(placement[:3, 3]).max()) > reach:
            found.append(
                Finding(
                    "error",
                    element,
                    f"placement {placement[:3, 3].tolist()} m: expected finite, within {reach:g} m",
                )
            )
        joint = model.joints[jid]
        if joint.shortname() in _UNALIGNED:
            # The axis is the motion subspace's one column (the binding of the unbounded joint
            # exposes no ``axis``).
            data = joint.createData()
            joint.calc(data, pin.neutral(model))
            norm = float(np.linalg.norm(np.asarray(data.S)))
            if not abs(norm - 1.0) <= 1e-9:
                found.append(Finding("error", element, f"axis of norm {norm!r}: expected 1"))
        iq, nq, iv, nv = model.idx_qs[jid], model.nqs[jid], model.idx_vs[jid], model.nvs[jid]
        lower = model.lowerPositionLimit[iq : iq + nq]
        upper = model.upperPositionLimit[iq : iq + nq]
        if np.isnan(lower).any() or np.isnan(upper).any() or (lower > upper).any():
            found.append(
                Finding(
                    "error",
                    element,
                    f"position limits [{lower.tolist()}, "
                    f"{upper.tolist()}]: expected lower <= upper",
                )
            )
        for name in ("effortLimit", "velocityLimit"):
            values = getattr(model, name)[iv : iv + nv]
            if not (values >= 0.0).all():
                found.append(Finding("error", element, f"{name} {values.tolist()}: expected >= 0"))
    for frame in model.frames:
        placement = frame.placement.homogeneous
        if not np.isfinite(placement).all() or float(np.abs(placement[:3, 3]).max()) > reach:
            found.append(
                Finding(
                    "error",
                    f"frame {frame.name!r} (Pinocchio's model)",
                    f"placement {placement[:3, 3].tolist()} m: expected finite, within {reach:g} m",
                )
            )
    return found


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
