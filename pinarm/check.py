"""Check a URDF file: parse errors, physical inertia, joint limits, two forward kinematics.

:func:`check_urdf` reads a URDF and never raises for a bad file: it collects findings
(:class:`~pinarm.urdf.Finding`: every refusal of the strict reading, with the element's line
(:mod:`pinarm.urdf_canonical`), non-physical inertia, massless moving bodies, joint-limit
problems, the checks of the model Pinocchio built) and compares the forward kinematics of two
independent implementations, yourdfpy's and Pinocchio's (both reading the canonical document),
link by link at random configurations. :func:`pinarm.certify`
certifies a loaded robot's dynamics.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yourdfpy
from rich.markup import escape
from rich.table import Table

from pinarm import meshes, urdf_canonical
from pinarm import urdf as urdf_module
from pinarm.errors import ResourceLimitError, URDFError
from pinarm.urdf import Finding

__all__ = ["FK_TOLERANCE", "UrdfReport", "check_urdf"]

#: Largest acceptable disagreement of the two forward kinematics [m for positions, rad for
#: rotations].
FK_TOLERANCE = 1e-9
_SCALAR_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfReport:
    """The findings of :func:`check_urdf` on one file.

    Attributes:
        path: the URDF file.
        findings: errors and warnings, in the order they were found.
        fk_max_error: largest disagreement of yourdfpy's and Pinocchio's link placements over
            the random configurations [m or rad], or None when the comparison could not run.
        n_configurations: configurations compared (0 when the comparison could not run).
        n_links: links whose placements were compared.
        fk_tolerance: the largest acceptable ``fk_max_error``.
    """

    path: str
    findings: tuple[Finding, ...]
    fk_max_error: float | None
    n_configurations: int
    n_links: int = 0
    fk_tolerance: float = FK_TOLERANCE

    @property
    def errors(self) -> tuple[Finding, ...]:
        """The findings of severity ``"error"``."""
        return tuple(f for f in self.findings if f.severity == "error")

    @property
    def warnings(self) -> tuple[Finding, ...]:
        """The findings of severity ``"warning"``."""
        return tuple(f for f in self.findings if f.severity == "warning")

    @property
    def ok(self) -> bool:
        """No error (warnings allowed)."""
        return not self.errors

    def to_json(self) -> dict[str, Any]:
        """The report as plain JSON types."""
        return {
            "path": self.path,
            "ok": self.ok,
            "errors": len(self.errors),
            "warnings": len(self.warnings),
            "findings": [
                {
                    "severity": f.severity,
                    "element": f.element,
                    "message": f.message,
                    "line": f.line,
                }
                for f in self.findings
            ],
            "fk_max_error": self.fk_max_error,
            "fk_tolerance": self.fk_tolerance,
            "n_configurations": self.n_configurations,
            "n_links": self.n_links,
        }

    def table(self) -> Table:
        """The findings as a rich table (severity, element, message)."""
        table = Table(title=escape(f"URDF check: {self.path}"), min_width=80)
        table.add_column("severity", no_wrap=True)
        table.add_column("line", justify="right")
        table.add_column("element", overflow="fold")
        table.add_column("message")
        for f in self.findings:
            style = "bold red" if f.severity == "error" else "yellow"
            line = "" if f.line is None else str(f.line)
            table.add_row(f.severity, line, escape(f.element), escape(f.message), style=style)
        if not self.findings:
            table.add_row("ok", "", "robot", "no errors, no warnings", style="green")
        if self.fk_max_error is None:
            fk = "yourdfpy vs Pinocchio forward kinematics: not compared"
        else:
            verdict = "agree" if self.fk_max_error <= self.fk_tolerance else "DISAGREE"
            fk = (
                f"yourdfpy vs Pinocchio forward kinematics {verdict}: max error "
                f"{self.fk_max_error:.3g} (tolerance {self.fk_tolerance:g}) over "
                f"{self.n_links} links x {self.n_configurations} configurations"
            )
        table.caption = escape(
            f"{len(self.errors)} error(s), {len(self.warnings)} warning(s); {fk}"
        )
        return table


def _mass_findings(parsed: yourdfpy.URDF) -> list[Finding]:
    """Moving rigid bodies without mass (:func:`pinarm.urdf.massless_moving_links`)."""
    findings = []
    for body in urdf_module.massless_moving_links(parsed):
        moved_by = f"child of {body.joint_type} joint {body.joint!r}"
        if body.mass_downstream:
            message = (
                f"moving link without mass ({moved_by}); legitimate for an intermediate link of "
                f"a gimbal, as links further down carry mass, suspicious otherwise"
            )
        else:
            message = (
                f"moving link without mass ({moved_by}), and nothing downstream carries mass "
                f"either: joint {body.joint!r} moves no inertia, so M(q) is singular"
            )
        findings.append(Finding("warning", f"link {body.link!r}", message))
    return findings


def _build_pinocchio(
    document: urdf_canonical.CanonicalURDF,
) -> tuple[pin.Model | None, list[Finding]]:
    try:
        return urdf_module.build_model(document), []
    except URDFError as exc:
        return None, [Finding("error", exc.element or "robot", exc.problem)]


def _scene(parsed: yourdfpy.URDF) -> yourdfpy.URDF:
    return yourdfpy.URDF(
        robot=parsed.robot,
        build_scene_graph=True,
        build_collision_scene_graph=False,
        load_meshes=False,
        load_collision_meshes=False,
    )


def _tree_order(parsed: yourdfpy.URDF) -> list[Any]:
    """The joints, each after the joint of its parent link (breadth first, iteratively)."""
    children: dict[str, list[Any]] = {}
    for joint in parsed.robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    child_links = {joint.child for joint in parsed.robot.joints}
    queue = [link.name for link in parsed.robot.links if link.name not in child_links]
    order = []
    for link in queue:  # the list grows while it is walked
        for joint in children.get(link, []):
            order.append(joint)
            queue.append(joint.child)
    return order


def _placements(scene: yourdfpy.URDF, order: list[Any]) -> dict[str, np.ndarray]:
    """yourdfpy's link placements in the root link's frame at its current configuration,
    composed joint by joint (its scene graph's per-link lookup costs O(depth³))."""
    placements: dict[str, np.ndarray] = {}
    for joint in order:
        parent = placements.get(joint.parent, np.eye(4))
        placements.setdefault(joint.parent, parent)
        placements[joint.child] = parent @ scene._forward_kinematics_joint(joint)[0]
    for link in scene.robot.links:
        placements.setdefault(link.name, np.eye(4))
    return placements


def _fk_compare(
    parsed: yourdfpy.URDF, model: pin.Model, n: int, seed: int
) -> tuple[float | None, int, list[Finding]]:
    """Max link-placement disagreement of yourdfpy and Pinocchio over n random configurations."""
    findings: list[Finding] = []
    try:
        scene = _scene(parsed)
    except Exception as exc:  # yourdfpy's scene graph construction
        findings.append(Finding("error", "robot", f"yourdfpy cannot build its scene graph: {exc}"))
        return None, 0, findings
    joints = {j.name: j for j in parsed.robot.joints}
    free = [j for j in parsed.robot.joints if j.type in _SCALAR_TYPES and j.mimic is None]
    mimics = [j for j in parsed.robot.joints if j.type in _SCALAR_TYPES and j.mimic is not None]
    others = sorted(
        {j.type for j in parsed.robot.joints if j.type not in (*_SCALAR_TYPES, "fixed")}
    )
    if others:
        findings.append(
            Finding(
                "warning",
                "robot",
                f"joints of type {', '.join(others)} are held at their neutral configuration in "
                f"the forward-kinematics comparison (yourdfpy does not move them)",
            )
        )
    # Where each URDF joint's coordinates sit in Pinocchio's q (mapped by name).
    slots: dict[str, tuple[int, int]] = {}
    for joint in free + mimics:
        if not model.existJointName(joint.name):
            findings.append(
                Finding("error", f"joint {joint.name!r}", "missing from Pinocchio's model")
            )
            return None, 0, findings
        jid = model.getJointId(joint.name)
        slots[joint.name] = (model.idx_qs[jid], model.nqs[jid])
    for joint in mimics:
        leader = joints.get(joint.mimic.joint)
        if leader is None or leader.type not in _SCALAR_TYPES or leader.mimic is not None:
            findings.append(
                Finding(
                    "error",
                    f"joint {joint.name!r}",
                    f"mimics {joint.mimic.joint!r}, which is not a free revolute, continuous or "
                    f"prismatic joint",
                )
            )
            return None, 0, findings
        findings.append(
            Finding(
                "warning",
                f"joint {joint.name!r}",
                f"mimic joint ({joint.mimic.multiplier:g} x {joint.mimic.joint!r} + "
                f"{joint.mimic.offset:g}): Pinocchio's model (mimic=False) treats it as an "
                f"independent coordinate; the FK comparison sets it to the mimicked value",
            )
        )
    frame_ids = {}
    for link in parsed.robot.links:
        fid = model.getFrameId(link.name, pin.FrameType.BODY)
        if fid >= model.nframes:
            findings.append(
                Finding("error", f"link {link.name!r}", "has no BODY frame in Pinocchio's model")
            )
            continue
        frame_ids[link.name] = fid
    order = _tree_order(parsed)
    data = model.createData()
    rng = np.random.default_rng(seed)
    worst = 0.0
    worst_at = ""
    for _ in range(n):
        values: dict[str, float] = {}
        for joint in free:
            lo, hi = -math.pi, math.pi
            limit = joint.limit
            if joint.type != "continuous" and limit is not None:
                lower = limit.lower if limit.lower is not None else 0.0
                upper = limit.upper if limit.upper is not None else 0.0
                if math.isfinite(lower) and math.isfinite(upper) and lower < upper:
                    lo, hi = float(lower), float(upper)
            values[joint.name] = float(rng.uniform(lo, hi))
        all_values = dict(values)
        for joint in mimics:
            mimic = joint.mimic
            all_values[joint.name] = mimic.multiplier * values[mimic.joint] + mimic.offset
        q = pin.neutral(model)
        for name, value in all_values.items():
            iq, nq = slots[name]
            if nq == 1:
                q[iq] = value
            else:  # unbounded revolute: (cos, sin)
                q[iq], q[iq + 1] = math.cos(value), math.sin(value)
        scene.update_cfg(values)
        placements = _placements(scene, order)
        pin.framesForwardKinematics(model, data, q)
        for link, fid in frame_ids.items():
            T = placements[link]
            oMf = data.oMf[fid]
            position = float(np.linalg.norm(T[:3, 3] - oMf.translation))
            rotation = float(np.linalg.norm(pin.log3(T[:3, :3].T @ oMf.rotation)))
            error = max(position, rotation)
            if not error <= worst:  # also catches NaN
                worst = error if math.isfinite(error) else math.inf
                worst_at = link
    if worst > FK_TOLERANCE:
        findings.append(
            Finding(
                "error",
                f"link {worst_at!r}",
                f"yourdfpy's and Pinocchio's placements of the link differ by {worst:.3g} "
                f"(> {FK_TOLERANCE:g} m or rad)",
            )
        )
    return worst, len(frame_ids), findings


def check_urdf(
    path: str | Path,
    n_configurations: int = 20,
    seed: int = 0,
    *,
    package_dirs: str | Path | Sequence[str | Path] | None = None,
    max_joints: int = urdf_module.MAX_JOINTS,
) -> UrdfReport:
    """Check a URDF file: parse errors, inertia, masses, joint limits, FK of two libraries.

    Never raises for a bad file: every problem is a :class:`~pinarm.urdf.Finding` of the report.

    Args:
        path: the URDF file.
        n_configurations: random configurations at which yourdfpy's and Pinocchio's link
            placements are compared (uniform within the joint limits, [−π, π] where unlimited).
        seed: seed of those configurations.
        package_dirs: folders where ``package://`` mesh URIs resolve, besides the URDF's own
            (as for :func:`pinarm.load`).
        max_joints: the joint-count bound of :func:`pinarm.load` (above it, Pinocchio's model
            is neither built nor compared).

    Returns:
        The :class:`UrdfReport`; ``report.ok`` is False when there is any error.
    """
    path = Path(path)
    findings: list[Finding] = []
    try:
        document, refusals = urdf_canonical.refusals(urdf_canonical.read_bytes(path), path)
        if document is None:
            refused = tuple(Finding("error", r.element, r.message, r.line) for r in refusals)
            return UrdfReport(str(path), refused, None, 0)
        urdf_module.joint_count_guard(document, max_joints)
        parsed = urdf_module.parse(document)
    except (URDFError, ResourceLimitError) as exc:
        element = getattr(exc, "element", None) or "robot"
        problem = getattr(exc, "problem", None) or str(exc)
        return UrdfReport(str(path), (Finding("error", element, problem),), None, 0)
    geometric = urdf_module.geometry_findings(parsed, ET.fromstring(document.text))
    findings += urdf_module.inertia_findings(parsed)
    findings += geometric
    findings += _mass_findings(parsed)
    findings += urdf_module.limit_findings(parsed)
    dirs = (*meshes.package_folders(package_dirs), path.resolve().parent)
    findings += meshes.findings(parsed, path, dirs)
    model, build_findings = _build_pinocchio(document)
    findings += build_findings
    if model is not None and not any(f.severity == "error" for f in findings):
        # The second net: what pinarm's reading passed must hold in the model Pinocchio built.
        findings += urdf_module.model_findings(model)
    fk_max_error, n_links, n_done = None, 0, 0
    # A zero axis or a NaN origin makes the comparison meaningless: its error is named above.
    comparable = not any(f.severity == "error" for f in geometric)
    if model is not None and n_configurations > 0 and comparable:
        with urdf_module.quiet():  # yourdfpy logs through its logger while it updates the scene
            fk_max_error, n_links, fk_findings = _fk_compare(parsed, model, n_configurations, seed)
        findings += fk_findings
        n_done = n_configurations if fk_max_error is not None else 0
    findings = urdf_module.located(findings, document)
    return UrdfReport(str(path), tuple(findings), fk_max_error, n_done, n_links)
