"""The canonical URDF: a strict reading of a URDF file and the document Pinocchio builds from.

Pinocchio's URDF parser (urdfdom, on TinyXML) and pinarm's readers (ElementTree, yourdfpy)
disagree on what a file says: urdfdom ignores XML namespaces (``<inertial xmlns="urn:x">`` is an
inertial to it and nothing to ElementTree), keeps the first of duplicated elements, reads numbers
with C's grammar (Python's ``float`` also takes ``1_0`` and Arabic-Indic digits) and ignores
unknown names (``rpz=``, ``<orign>``). So pinarm checks what is used: :func:`canonical` reads the
file once (at most :data:`MAX_URDF_BYTES`), parses it with expat without namespace processing
(the names urdfdom sees), refuses a DTD or entity, any namespace declaration or prefixed name,
unknown elements and attributes (with the close match), duplicated elements, numbers outside C's
decimal grammar or not finite; then writes a canonical document holding only the elements and
attributes the model and its geometry need, each number re-printed with ``repr`` (which reads
back to the same double). Pinocchio, yourdfpy and the geometry builders all read that text.
Its joints are counted (:attr:`CanonicalURDF.n_joints`, ``n_dofs``, ``depth``) so that
:func:`pinarm.urdf.joint_count_guard` refuses, before Pinocchio is called, trees beyond
:data:`MAX_URDF_JOINTS` joints or :data:`MAX_TREE_DEPTH` levels.

Elements real URDFs carry for other tools (``<gazebo>``, ``<transmission>``, ``<ros2_control>``,
``<sensor>``, PyBullet's ``<contact>``...) and a few attributes urdfdom ignores are accepted and
left out of the canonical document, unchecked: they never reach the model builder.
"""

from __future__ import annotations

import difflib
import math
import re
import xml.parsers.expat
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

from pinarm.errors import ResourceLimitError, URDFError

__all__ = [
    "JOINT_DOFS",
    "MAX_ELEMENTS",
    "MAX_TREE_DEPTH",
    "MAX_URDF_BYTES",
    "MAX_URDF_JOINTS",
    "CanonicalURDF",
    "Refusal",
    "canonical",
    "read_bytes",
    "refusals",
]

#: Largest URDF file read [bytes] (the largest of example-robot-data's, TIAGo dual, is 0.2 MB).
MAX_URDF_BYTES = 16 * 2**20
#: Largest number of joints of any type, fixed ones included. urdfdom's time grows
#: quadratically with it (50 000 fixed joints off one link: 43 s) and Pinocchio's tree recursion
#: with the depth; the largest of example-robot-data's robots has 220.
MAX_URDF_JOINTS = 1000
#: Deepest joint chain. Pinocchio's URDF parser recurses once per level and kills the process
#: with a stack overflow (SIGSEGV): measured with pin 4.1, a chain of 3770 fixed joints on the
#: main thread's 8 MiB stack, under 500 on a thread with a 1 MiB stack.
MAX_TREE_DEPTH = 250
#: Largest number of elements kept (outside the ignored extension elements).
MAX_ELEMENTS = 200_000

# A decimal floating-point number as C's strtod reads it, without its extensions (hexadecimal,
# inf, nan): ASCII digits only, no digit separators.
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_SPACE = re.compile(r"[ \t\n\r]+")

#: Joint types and the velocity coordinates each adds.
JOINT_DOFS: Mapping[str, int] = {
    "revolute": 1,
    "continuous": 1,
    "prismatic": 1,
    "fixed": 0,
    "floating": 6,
    "planar": 3,
}


@dataclass(frozen=True)
class _Spec:
    """What one URDF element may hold.

    ``keep``: attribute -> how many numbers it holds (0: a string), written to the canonical
    document. ``ignore``: attributes accepted and dropped. ``children``: child tag -> the spec's
    key. ``once``: children allowed at most once (urdfdom keeps the first). ``required``:
    attributes and children that must be present. ``drop``: child elements accepted and
    dropped, subtree unchecked. ``write``: whether the element goes to the canonical document.
    """

    keep: Mapping[str, int] = field(default_factory=dict)
    ignore: frozenset[str] = frozenset()
    children: Mapping[str, str] = field(default_factory=dict)
    once: frozenset[str] = frozenset()
    required: frozenset[str] = frozenset()
    drop: frozenset[str] = frozenset()
    write: bool = True


_ORIGIN = _Spec(keep={"xyz": 3, "rpy": 3})
_SPECS: dict[str, _Spec] = {
    "robot": _Spec(
        keep={"name": 0},
        ignore=frozenset({"version"}),
        required=frozenset({"name"}),
        children={"link": "link", "joint": "joint", "material": "material"},
        drop=frozenset({"gazebo", "transmission", "ros2_control", "sensor"}),
    ),
    "link": _Spec(
        keep={"name": 0},
        ignore=frozenset({"type"}),
        children={"inertial": "inertial", "visual": "visual", "collision": "collision"},
        once=frozenset({"inertial"}),
        required=frozenset({"name"}),
        # Extensions of other tools (PyBullet, HPP, the PR2's self filter, TIAGo's Gazebo
        # hints) and an <origin> that some exporters put in a link: urdfdom ignores them all.
        drop=frozenset(
            {
                "contact",
                "collision_checking",
                "self_filter",
                "surface",
                "gravity",
                "kinematic",
                "origin",
            }
        ),
    ),
    "inertial": _Spec(
        children={"origin": "origin", "mass": "mass", "inertia": "inertia"},
        once=frozenset({"origin", "mass", "inertia"}),
        required=frozenset({"mass", "inertia"}),
    ),
    "origin": _ORIGIN,
    "mass": _Spec(keep={"value": 1}, required=frozenset({"value"})),
    "inertia": _Spec(
        keep={k: 1 for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
        required=frozenset({"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}),
    ),
    "visual": _Spec(
        keep={"name": 0},
        children={"origin": "origin", "geometry": "geometry", "material": "material"},
        once=frozenset({"origin", "geometry", "material"}),
        required=frozenset({"geometry"}),
    ),
    "collision": _Spec(
        keep={"name": 0},
        children={"origin": "origin", "geometry": "geometry"},
        once=frozenset({"origin", "geometry"}),
        required=frozenset({"geometry"}),
        drop=frozenset({"material", "verbose"}),
    ),
    "geometry": _Spec(
        ignore=frozenset({"name"}),
        children={"box": "box", "cylinder": "cylinder", "sphere": "sphere", "mesh": "mesh"},
        once=frozenset({"box", "cylinder", "sphere", "mesh"}),
    ),
    "box": _Spec(keep={"size": 3}, required=frozenset({"size"})),
    "cylinder": _Spec(keep={"radius": 1, "length": 1}, required=frozenset({"radius", "length"})),
    "sphere": _Spec(keep={"radius": 1}, required=frozenset({"radius"})),
    "mesh": _Spec(keep={"filename": 0, "scale": 3}, required=frozenset({"filename"})),
    "material": _Spec(
        keep={"name": 0},
        children={"color": "color", "texture": "texture"},
        once=frozenset({"color", "texture"}),
    ),
    "color": _Spec(keep={"rgba": 4}, required=frozenset({"rgba"})),
    "texture": _Spec(keep={"filename": 0}),
    "joint": _Spec(
        keep={"name": 0, "type": 0},
        ignore=frozenset({"dont_collapse"}),
        children={
            "origin": "origin",
            "parent": "parent",
            "child": "child",
            "axis": "axis",
            "limit": "limit",
            "dynamics": "dynamics",
            "mimic": "mimic",
            "calibration": "calibration",
            "safety_controller": "safety_controller",
        },
        once=frozenset(
            {
                "origin",
                "parent",
                "child",
                "axis",
                "limit",
                "dynamics",
                "mimic",
                "calibration",
                "safety_controller",
            }
        ),
        required=frozenset({"name", "type", "parent", "child"}),
    ),
    "parent": _Spec(keep={"link": 0}, required=frozenset({"link"})),
    "child": _Spec(keep={"link": 0}, required=frozenset({"link"})),
    "axis": _Spec(keep={"xyz": 3}),
    "limit": _Spec(
        keep={"lower": 1, "upper": 1, "effort": 1, "velocity": 1},
        ignore=frozenset({"command_effort", "current", "gear_velocity"}),  # ANYmal's
    ),
    "dynamics": _Spec(
        keep={"damping": 1, "friction": 1},
        ignore=frozenset({"D", "K", "mu_coulomb", "mu_viscous"}),  # the Panda's
    ),
    "mimic": _Spec(keep={"joint": 0, "multiplier": 1, "offset": 1}, required=frozenset({"joint"})),
    # Checked (numbers) but not written: Pinocchio does not use them.
    "calibration": _Spec(keep={"rising": 1, "falling": 1, "reference_position": 1}, write=False),
    "safety_controller": _Spec(
        keep={k: 1 for k in ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity")},
        write=False,
    ),
}
_GEOMETRY_SHAPES = ("box", "cylinder", "sphere", "mesh")


@dataclass(frozen=True)
class Refusal:
    """One reason a URDF is refused.

    Attributes:
        element: the element at fault, e.g. ``"link 'arm' <inertial> <mass>"``.
        line: its line in the file (1-based), or None when the whole file is at fault.
        message: what was expected and what was received.
    """

    element: str
    line: int | None
    message: str

    def __str__(self) -> str:
        where = f"line {self.line}: " if self.line is not None else ""
        return f"{where}{self.element}: {self.message}"


@dataclass(frozen=True)
class CanonicalURDF:
    """A URDF read strictly, and the canonical document written from it.

    Attributes:
        path: the file it was read from.
        text: the canonical document: what Pinocchio (``buildModelFromXML``,
            ``buildGeomFromUrdfString``) and yourdfpy read.
        n_joints: joints of any type, fixed ones included.
        n_dofs: joint degrees of freedom (velocity coordinates) of the joints.
        depth: the longest chain of joints from a root link.
        lines: the line in the file of each link and joint (``"link 'arm'"`` -> 12), so that
            findings on the canonical document can name the line of the original.
    """

    path: str
    text: str
    n_joints: int
    n_dofs: int
    depth: int
    lines: Mapping[str, int] = field(default_factory=dict, repr=False, compare=False)


class _Node:
    __slots__ = ("attrib", "children", "line", "tag")

    def __init__(self, tag: str, attrib: dict[str, str], line: int) -> None:
        self.tag = tag
        self.attrib = attrib
        self.line = line
        self.children: list[_Node] = []


class _RefusedError(Exception):
    def __init__(self, refusal: Refusal) -> None:
        super().__init__(str(refusal))
        self.refusal = refusal


def read_bytes(path: str | Path, max_bytes: int | None = None) -> bytes:
    """The bytes of a URDF file (a regular file of at most ``max_bytes``, default
    :data:`MAX_URDF_BYTES`), read once.

    Raises:
        URDFError: no such file, not a regular file.
        ResourceLimitError: larger than ``max_bytes``.
    """
    path = Path(path)
    if max_bytes is None:
        max_bytes = MAX_URDF_BYTES
    if not path.is_file():
        raise URDFError(str(path), "no such file" if not path.exists() else "not a regular file")
    with path.open("rb") as fh:
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise ResourceLimitError(
            "bytes",
            f"{path}: the URDF file is larger than {max_bytes} bytes",
            float(len(data)),
            f"pinarm.urdf_canonical.MAX_URDF_BYTES = {max_bytes}",
        )
    return data


def _tree(data: bytes) -> _Node:
    """The element tree as urdfdom sees it (no namespace processing), with line numbers;
    the subtrees of ``<robot>``'s extension elements are skipped."""
    parser = xml.parsers.expat.ParserCreate()
    stack: list[_Node] = []
    root: list[_Node] = []
    skipping = [0]  # depth inside an extension element
    count = [0]
    drop = _SPECS["robot"].drop

    def doctype(name: str, *args: object) -> None:
        raise _RefusedError(
            Refusal(
                f"<!DOCTYPE {name}>",
                parser.CurrentLineNumber,
                "a URDF needs no document type declaration; DTDs and entities are refused",
            )
        )

    def start(tag: str, attrib: dict[str, str]) -> None:
        if skipping[0]:
            skipping[0] += 1
            return
        node = _Node(tag, attrib, parser.CurrentLineNumber)
        if not stack:
            root.append(node)
        else:
            if len(stack) == 1 and tag in drop and stack[0].tag == "robot":
                skipping[0] = 1
                return
            stack[-1].children.append(node)
        count[0] += 1
        if count[0] > MAX_ELEMENTS:
            raise _RefusedError(
                Refusal("robot", node.line, f"more than {MAX_ELEMENTS} elements: refused")
            )
        stack.append(node)

    def end(tag: str) -> None:
        if skipping[0]:
            skipping[0] -= 1
        else:
            stack.pop()

    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = doctype
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as exc:
        raise _RefusedError(
            Refusal(
                "file",
                exc.lineno,
                f"malformed XML: {xml.parsers.expat.errors.messages[exc.code]}"
                f" (line {exc.lineno}, column {exc.offset})",
            )
        ) from None
    return root[0]


def _close(name: str, candidates: list[str]) -> str:
    match = difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    return f"; did you mean {match[0]!r}?" if match else ""


def _numbers(text: str, count: int) -> list[float] | str:
    """The ``count`` numbers of an attribute, or what is wrong with it."""
    tokens = [t for t in _SPACE.split(text.strip(" \t\n\r")) if t]
    if len(tokens) != count:
        return f"{count} number{'s' if count > 1 else ''}, got {len(tokens)} in {text!r}"
    values = []
    for token in tokens:
        if not _NUMBER.fullmatch(token):
            return f"a decimal number (C's grammar: digits 0-9, '.', exponent), got {token!r}" + (
                f" in {text!r}" if count > 1 else ""
            )
        value = float(token)
        if not math.isfinite(value):
            return f"a finite number, got {token!r} (overflows a double)"
        values.append(value)
    return values


class _Writer:
    """Walks the tree against :data:`_SPECS`, collecting refusals and writing the canonical
    document."""

    def __init__(self) -> None:
        self.refusals: list[Refusal] = []

    def refuse(self, element: str, line: int | None, message: str) -> None:
        self.refusals.append(Refusal(element, line, message))

    def element(self, node: _Node, key: str, where: str) -> list[str]:
        """The canonical lines of ``node`` (refusals collected on the way)."""
        spec = _SPECS[key]
        out: list[str] = []
        for name, value in node.attrib.items():
            if name == "xmlns" or name.startswith("xmlns:"):
                if not (key == "robot" and name.startswith("xmlns:")):
                    self.refuse(
                        where,
                        node.line,
                        f"namespace declaration {name}={value!r}: URDF has no namespaces "
                        f"(urdfdom ignores them, so the element would count for Pinocchio and "
                        f"not for pinarm's checks)",
                    )
                continue
            if ":" in name:
                self.refuse(
                    where, node.line, f"namespaced attribute {name!r}: URDF has no namespaces"
                )
                continue
            if name in spec.keep:
                count = spec.keep[name]
                if count == 0:
                    out.append(f"{name}={quoteattr(value)}")
                    continue
                values = _numbers(value, count)
                if isinstance(values, str):
                    self.refuse(
                        where, node.line, f"<{node.tag} {name}={value!r}>: expected {values}"
                    )
                    continue
                out.append(f"{name}={quoteattr(' '.join(repr(v) for v in values))}")
            elif name not in spec.ignore:
                known = sorted(spec.keep) + sorted(spec.ignore)
                self.refuse(
                    where,
                    node.line,
                    f"unknown attribute {name}={value!r}; <{node.tag}> takes "
                    f"{', '.join(known) or 'no attributes'}{_close(name, known)}",
                )
        seen: dict[str, list[int]] = {}
        for child in node.children:
            seen.setdefault(child.tag, []).append(child.line)
        for name in sorted(spec.required):
            if name not in node.attrib and name not in seen:
                what = f"<{name}>" if name in spec.children else f"the attribute {name}"
                self.refuse(where, node.line, f"{what} is missing")
        for tag, lines in seen.items():
            if tag in spec.once and len(lines) > 1:
                self.refuse(
                    f"{where} <{tag}>",
                    lines[1],
                    f"<{tag}> appears {len(lines)} times (lines "
                    f"{', '.join(map(str, lines))}); urdfdom keeps only the first: expected one",
                )
        if key == "geometry":
            shapes = [c for c in node.children if c.tag in _GEOMETRY_SHAPES]
            if len(shapes) != 1:
                self.refuse(
                    where,
                    node.line,
                    f"expected exactly one of <box>, <cylinder>, <sphere>, <mesh>, got "
                    f"{len(shapes)}",
                )
        inner: list[str] = []
        for child in node.children:
            if ":" in child.tag:
                self.refuse(
                    where,
                    child.line,
                    f"namespaced element <{child.tag}>: URDF has no namespaces (expand xacro "
                    f"macros first: xacro FILE.xacro > FILE.urdf)",
                )
            elif child.tag in spec.children:
                inner += self.element(child, spec.children[child.tag], self._name(child, where))
            elif child.tag not in spec.drop:
                known = sorted(spec.children) + sorted(spec.drop)
                self.refuse(
                    where,
                    child.line,
                    f"unknown element <{child.tag}>; <{node.tag}> holds "
                    f"{', '.join(f'<{k}>' for k in known) or 'no elements'}"
                    f"{_close(child.tag, known)}",
                )
        if not spec.write:
            return []
        head = f"<{node.tag}{''.join(' ' + a for a in out)}"
        if not inner:
            return [head + "/>"]
        return [head + ">", *("  " + line for line in inner), f"</{node.tag}>"]

    @staticmethod
    def _name(node: _Node, where: str) -> str:
        if node.tag in ("link", "joint") and where == "robot":
            return f"{node.tag} {node.attrib.get('name')!r}"
        if node.tag == "material" and where == "robot":
            return f"material {node.attrib.get('name')!r}"
        return f"{where} <{node.tag}>"


def _topology(root: _Node, writer: _Writer) -> tuple[int, int, int]:
    """Joints, degrees of freedom and tree depth; refusals for names, references and cycles."""
    links: dict[str, int] = {}
    for node in root.children:
        if node.tag == "link" and "name" in node.attrib:
            name = node.attrib["name"]
            if name in links:
                writer.refuse(f"link {name!r}", node.line, "duplicate link name")
            links[name] = node.line
    if not links and not any(r.element == "robot" for r in writer.refusals):
        writer.refuse("robot", root.line, "the robot has no <link>")
    children: dict[str, list[str]] = {}
    parent_of: dict[str, str] = {}
    joints: set[str] = set()
    dofs = 0
    n_joints = 0
    for node in root.children:
        if node.tag != "joint":
            continue
        n_joints += 1
        joint = node.attrib.get("name")
        element = f"joint {joint!r}"
        if joint is not None:
            if joint in joints:
                writer.refuse(element, node.line, "duplicate joint name")
            joints.add(joint)
        kind = node.attrib.get("type")
        if kind is not None:
            if kind not in JOINT_DOFS:
                writer.refuse(
                    element,
                    node.line,
                    f"type={kind!r}: expected one of {', '.join(JOINT_DOFS)}"
                    f"{_close(kind, list(JOINT_DOFS))}",
                )
            dofs += JOINT_DOFS.get(kind, 0)
        ends = {}
        for tag in ("parent", "child"):
            found = [c for c in node.children if c.tag == tag]
            if found:
                target = found[0].attrib.get("link")
                if target not in links:
                    writer.refuse(
                        element,
                        found[0].line,
                        f"<{tag} link={target!r}> names no link" + _close(str(target), list(links)),
                    )
                ends[tag] = target
        parent, child = ends.get("parent"), ends.get("child")
        if parent in links and child in links:
            if child in parent_of:
                writer.refuse(element, node.line, f"link {child!r} is the child of a second joint")
            else:
                parent_of[str(child)] = str(parent)
                children.setdefault(str(parent), []).append(str(child))
    # Depth of the tree, iteratively (no recursion on untrusted depth); links on a cycle have a
    # parent but are reached from no root.
    depth = 0
    reached = set()
    stack = [(link, 0) for link in links if link not in parent_of]
    while stack:
        link, level = stack.pop()
        reached.add(link)
        depth = max(depth, level)
        stack += [(c, level + 1) for c in children.get(link, [])]
    cycle = [link for link in parent_of if link not in reached]
    if cycle:
        writer.refuse(f"link {cycle[0]!r}", links[cycle[0]], "the joints form a cycle")
    return n_joints, dofs, depth


def refusals(data: bytes, path: str | Path) -> tuple[CanonicalURDF | None, list[Refusal]]:
    """Read a URDF's bytes strictly: the canonical document, or every reason to refuse it.

    Returns:
        ``(canonical, [])``, or ``(None, refusals)`` (each naming the element and its line).
    """
    try:
        root = _tree(data)
    except _RefusedError as exc:
        return None, [exc.refusal]
    if root.tag != "robot":
        return None, [
            Refusal(
                f"<{root.tag}>", root.line, f"the root element is <{root.tag}>, expected <robot>"
            )
        ]
    writer = _Writer()
    lines = writer.element(root, "robot", "robot")
    n_joints, dofs, depth = _topology(root, writer)
    if writer.refusals:
        return None, writer.refusals
    text = "\n".join(['<?xml version="1.0"?>', *lines]) + "\n"
    located = {
        f"{node.tag} {node.attrib['name']!r}": node.line
        for node in root.children
        if node.tag in ("link", "joint") and "name" in node.attrib
    }
    return CanonicalURDF(str(path), text, n_joints, dofs, depth, located), []


def canonical(path: str | Path, data: bytes | None = None) -> CanonicalURDF:
    """The canonical document of a URDF file (read once, at most :data:`MAX_URDF_BYTES`).

    Args:
        path: the URDF file (named in messages; read unless ``data`` is given).
        data: the file's bytes, if already read.

    Raises:
        URDFError: every refusal of :func:`refusals`, the first one's element named.
        ResourceLimitError: a file larger than :data:`MAX_URDF_BYTES`.
    """
    if data is None:
        data = read_bytes(path)
    document, found = refusals(data, path)
    if document is None:
        first, *others = found
        where = f"line {first.line}: " if first.line is not None else ""
        text = "; ".join([where + first.message, *map(str, others)])
        raise URDFError(str(path), text, first.element)
    return document
