"""Internals of :mod:`pinarm.viz.meshcat`: frame selection, the view, the scene and its animation.

The scene layout in the viewer (meshcat paths, under ``/meshcat``):

- ``pinarm``: the view transform (robot base frame -> viewer: gravity points down, the motion is
  centred on the orbit camera's target, the origin);
- ``pinarm/robot/visuals/<geometry>``: the robot, loaded by Pinocchio's ``MeshcatVisualizer``;
- ``pinarm/overlays/{desired,slot,trace/<k>,tip,force,force_head,contacts/<k>}``: the overlays;
- ``pinarm/obstacles/<name>``: the robot's obstacles (:mod:`pinarm.viz.collision`).

:class:`SceneRecorder` is a meshcat window kept in this process: it stores the commands in the
scene tree meshcat's server keeps (``meshcat.servers.tree``) and writes the same self-contained
page as the server's ``static_html`` (the viewer's JavaScript inlined, the commands embedded),
without starting a server.
"""

from __future__ import annotations

import html
import itertools
import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from pinarm.errors import DependencyError
from pinarm.robot import Robot
from pinarm.viz import _encoding, collision
from pinarm.viz.overlays import Overlays

ROOT = "pinarm"
ROBOT = f"{ROOT}/robot"
OVERLAYS = f"{ROOT}/overlays"
FOV = math.radians(75.0)  # meshcat's default perspective camera

COLORS = {
    "desired": 0x2CA02C,
    "trace": 0xFF7F0E,
    "tip": 0xFF7F0E,
    "slot": 0x444444,
    "force": 0xD62728,
    "obstacles": 0x8C564B,
    "contacts": 0xD62728,
    "collision": 0x1F77B4,
}
LEGEND = {
    "desired": "desired tip path",
    "trace": "tip trace",
    "slot": "slot",
    "force": "force at the tip",
    "obstacles": "obstacles",
    "contacts": "first contacts",
    "collision": "collision geometry",
}


def require_meshcat() -> Any:
    """Import meshcat (and its msgpack) or raise DependencyError saying how to install it."""
    try:
        with warnings.catch_warnings():
            # meshcat's server module imports zmq.eventloop.ioloop, deprecated since pyzmq 17.
            warnings.filterwarnings("ignore", category=DeprecationWarning, module="meshcat")
            import meshcat
            import meshcat.animation
            import meshcat.geometry
            import meshcat.servers.tree
            import umsgpack  # noqa: F401
    except ImportError as exc:  # pragma: no cover - meshcat is a dependency of pinarm
        raise DependencyError(
            f"playback needs meshcat ({exc}); install it with `pip install meshcat`"
        ) from exc
    return meshcat


# ------------------------------------------------------------------------------ frames
@dataclass(frozen=True)
class Frames:
    """The trajectory samples shown as animation frames.

    Attributes:
        indices: sample indices, shape (K,), increasing.
        times: playback times of those samples [s] ((t − t0) / speed), shape (K,).
        fps: the frame rate the frames were chosen for [1/s].
        over_budget: True when ``fps`` was lowered to keep K within the frame budget.
    """

    indices: np.ndarray
    times: np.ndarray
    fps: float
    over_budget: bool


def select_frames(t: np.ndarray, speed: float, fps: float, max_frames: int) -> Frames:
    """Samples nearest to a uniform ``fps`` grid of playback time, at most ``max_frames``."""
    tau = (t - t[0]) / speed
    total = float(tau[-1])
    if len(t) == 1 or total == 0.0:
        return Frames(np.array([0]), np.array([0.0]), fps, False)
    wanted = math.floor(total * fps + 1e-9) + 1
    over = wanted > max_frames
    count = max_frames if over else wanted
    used_fps = (count - 1) / total if over else fps
    targets = np.linspace(0.0, total, max(count, 2))
    right = np.clip(np.searchsorted(tau, targets), 1, len(tau) - 1)
    left = right - 1
    nearest = np.where(targets - tau[left] <= tau[right] - targets, left, right)
    indices = np.unique(np.concatenate(([0], nearest, [len(tau) - 1])))
    return Frames(indices, tau[indices], used_fps, over)


# -------------------------------------------------------------------------------- view
@dataclass(frozen=True)
class View:
    """Where the robot sits in the viewer and where the camera looks from.

    Attributes:
        root: homogeneous transform robot base frame -> viewer world, shape (4, 4).
        camera: camera position in the viewer world [m], shape (3,) (target: the origin).
        floor: height of the grid in the viewer world [m].
        radius: radius of the sphere around the motion [m].
        planar: the motion stays in a plane (the camera faces it).
    """

    root: np.ndarray
    camera: np.ndarray
    floor: float
    radius: float
    planar: bool


def _rotation_to_z(up: np.ndarray) -> np.ndarray:
    up = up / np.linalg.norm(up)
    if up[2] < -1 + 1e-9:
        return np.diag([1.0, -1.0, -1.0])
    return pin.Quaternion.FromTwoVectors(up, np.array([0.0, 0.0, 1.0])).toRotationMatrix()


def _oriented(n: np.ndarray) -> np.ndarray:
    """A plane normal with the sign that gives the textbook view (+z, −y, +x)."""
    k = int(np.argmax(np.abs(n)))
    sign = -1.0 if k == 1 else 1.0
    return n if n[k] * sign > 0 else -n


def compute_view(robot: Robot, points: np.ndarray) -> View:
    """The view of a motion whose geometry occupies ``points`` (robot base frame, shape (P, 3))."""
    centred = points - points.mean(axis=0)
    _, s, vt = np.linalg.svd(centred, full_matrices=False)
    extent = max(float(s[0]), 1e-9)
    planar = len(s) == 3 and float(s[2]) < 0.15 * extent
    normal = _oriented(vt[2]) if planar else None
    gravity = robot.gravity
    if np.linalg.norm(gravity) > 0:
        up = -gravity
    elif normal is not None and abs(normal[2]) > 0.9:
        up = np.array([0.0, 1.0, 0.0])  # a planar arm without gravity: its plane faces us
    else:
        up = np.array([0.0, 0.0, 1.0])
    R = _rotation_to_z(up)
    world = points @ R.T
    centre = 0.5 * (world.min(axis=0) + world.max(axis=0))
    radius = max(float(np.linalg.norm(world - centre, axis=1).max()), 0.05)
    if normal is not None and abs((R @ normal)[2]) < 0.9:
        w = R @ normal
        direction = w + np.array([0.0, 0.0, 0.2])
    elif normal is not None:
        direction = np.array([0.45, -0.75, 1.0])
    else:
        direction = np.array([1.0, 0.8, 0.55])
    direction = direction / np.linalg.norm(direction)
    # Fit the motion's box seen from ``direction`` (a 4:3 or wider window), plus its depth.
    side = np.cross(direction, [0.0, 0.0, 1.0])
    side = side / np.linalg.norm(side) if np.linalg.norm(side) > 1e-9 else np.array([1.0, 0, 0])
    upward = np.cross(side, direction)
    offsets = world - centre
    half_width = float(np.abs(offsets @ side).max())
    half_height = float(np.abs(offsets @ upward).max())
    depth = float(np.abs(offsets @ direction).max())
    # Visible half-height H at the motion: the motion fills the band from 0.95 H below the
    # camera's target to 0.72 H above it (the top left holds the page's caption), and 92 % of
    # the half-width of a 4:3 or wider window.
    H = max(2 * half_height / 1.67, half_width / (0.92 * 1.33), 0.05)
    distance = H / math.tan(FOV / 2) + depth
    centre = centre + np.array([0.0, 0.0, 0.115 * H])
    root = np.eye(4)
    root[:3, :3] = R
    root[:3, 3] = -centre
    floor = float(world[:, 2].min() - centre[2])
    return View(root, direction * distance, floor, radius, planar)


def floor_grid(view: View) -> np.ndarray:
    """End points of a square grid on the floor, lines through the robot's base [m], (2L, 3)."""
    half = 1.6 * view.radius
    steps = (0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0)
    step = next((s for s in steps if half / s <= 8), half / 8)
    base = view.root[:3, 3]
    ends = []
    for axis in (0, 1):
        other = 1 - axis
        first = math.ceil((-half - base[axis]) / step)
        last = math.floor((half - base[axis]) / step)
        for k in range(first, last + 1):
            a, b = np.zeros(3), np.zeros(3)
            a[axis] = b[axis] = base[axis] + k * step
            a[other], b[other] = -half, half
            a[2] = b[2] = view.floor
            ends += [a, b]
    return np.array(ends)


# ------------------------------------------------------------------------- kinematics
@dataclass(frozen=True)
class Poses:
    """Geometry placements at the frames.

    Attributes:
        names: viewer node names of the geometries (under ``pinarm/robot/visuals``).
        placements: world placements of each geometry, shape (K, G, 4, 4) (no mesh scale).
        tip: tip positions, shape (K, 3), or None for a robot without a tip frame.
        points: geometry bounding-box corners and joint origins over the frames, shape (P, 3).
    """

    names: tuple[str, ...]
    placements: np.ndarray
    tip: np.ndarray | None
    points: np.ndarray


def _local_corners(geometry_object: Any) -> np.ndarray:
    geometry = geometry_object.geometry
    try:
        geometry.computeLocalAABB()
        lo, hi = np.array(geometry.aabb_local.min_), np.array(geometry.aabb_local.max_)
    except (AttributeError, RuntimeError):
        return np.zeros((1, 3))
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()) or (hi - lo).max() > 100:
        return np.zeros((1, 3))
    scale = np.array(geometry_object.meshScale)
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    return corners * scale


SKELETON_COLOR = np.array([0.25, 0.35, 0.55, 1.0])


def skeleton(robot: Robot) -> pin.GeometryModel:
    """The robot drawn without meshes: a sphere at each joint and at the tip frame, a thin
    cylinder from each joint to its children's joints and to the tip (sizes from the arm's
    extent at the neutral configuration)."""
    import coal

    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    origins = np.array([oMi.translation for oMi in data.oMi])
    extent = float(np.linalg.norm(origins - origins[0], axis=1).max())
    radius = max(0.004, 0.012 * extent)
    # (name, parent joint, segment end in the parent joint's frame)
    ends = [
        (f"link_{model.names[c]}", int(model.parents[c]), model.jointPlacements[c].translation)
        for c in range(1, model.njoints)
        if model.parents[c] > 0
    ]
    if robot.tip is not None:
        frame = model.frames[model.getFrameId(robot.tip)]
        if frame.parentJoint > 0:
            ends.append(("link_tip", int(frame.parentJoint), frame.placement.translation))
    geometry = pin.GeometryModel()

    def add(name: str, joint: int, placement: pin.SE3, shape: Any) -> None:
        obj = pin.GeometryObject(name, joint, placement, shape)
        obj.meshColor = SKELETON_COLOR
        geometry.addGeometryObject(obj)

    for j in range(1, model.njoints):
        add(f"joint_{model.names[j]}", j, pin.SE3.Identity(), coal.Sphere(2.0 * radius))
    for name, joint, end in ends:
        length = float(np.linalg.norm(end))
        if length < 1e-9:
            continue
        R = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), end / length)
        placement = pin.SE3(R.toRotationMatrix(), 0.5 * np.asarray(end))
        add(name, joint, placement, coal.Cylinder(radius, length))
    return geometry


def compute_poses(
    robot: Robot, q: np.ndarray, tip: np.ndarray | None, visual: pin.GeometryModel | None = None
) -> Poses:
    """Placements of the visual geometries (default ``robot.visual_model``) at the
    configurations ``q`` (shape (K, nq))."""
    model = robot.model
    data = model.createData()
    visual = robot.visual_model if visual is None else visual
    geometry_data = visual.createData()
    objects = list(visual.geometryObjects)
    corners = [_local_corners(g) for g in objects]
    placements = np.empty((len(q), len(objects), 4, 4))
    samples = set(np.linspace(0, len(q) - 1, min(len(q), 60)).astype(int).tolist())
    points = []
    tips = np.empty((len(q), 3)) if tip is None and robot.tip is not None else None
    tip_id = robot.model.getFrameId(robot.tip) if tips is not None else None
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, qk)
        pin.updateGeometryPlacements(model, data, visual, geometry_data)
        for g in range(len(objects)):
            placements[k, g] = geometry_data.oMg[g].homogeneous
        if tips is not None:
            tips[k] = pin.updateFramePlacement(model, data, tip_id).translation
        if k in samples:
            for g, c in enumerate(corners):
                M = placements[k, g]
                points.append(c @ M[:3, :3].T + M[:3, 3])
            points.append(np.array([oMi.translation for oMi in data.oMi]))
    if tips is not None:
        tip = tips
    if tip is not None:
        points.append(tip)
    return Poses(
        tuple(g.name for g in objects),
        placements,
        tip,
        np.concatenate(points) if points else np.zeros((1, 3)),
    )


# --------------------------------------------------------------------------- recorder
class SceneRecorder:
    """A meshcat window kept in this process (see the module docstring).

    ``meshcat.Visualizer(window=SceneRecorder())`` accepts every drawing command; the scene is
    then written by :meth:`static_html`.
    """

    def __init__(self) -> None:
        require_meshcat()
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()
        self.animation: bytes | None = None
        self.zmq_url = None
        self.web_url = None
        self.server_proc = None

    def send(self, command: Any) -> None:
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = _encoding.compact_command(command.lower())
        kind = data["type"]
        path = [p for p in data["path"].split("/") if p]
        packed = umsgpack.packb(data)
        if kind == "set_animation":
            self.animation = packed
            return
        if kind == "delete":
            if not path:
                self.tree = SceneTree()
                self.animation = None
            else:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            return
        node = find_node(self.tree, path)
        if kind == "set_transform":
            node.transform = packed
        elif kind == "set_object":
            node.object = packed
            node.properties = []
        elif kind == "set_property":
            node.properties.append(packed)

    def commands(self) -> list[bytes]:
        """The msgpack-encoded commands that rebuild the scene, the animation last."""
        from meshcat.servers.tree import walk

        out: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
        if self.animation is not None:
            out.append(self.animation)
        return out

    def get_scene(self) -> str:
        return static_html(self.commands())

    def close(self) -> None:
        pass


def viewer_javascript() -> str:
    """meshcat's viewer bundle (three.js, dat.gui, msgpack and the viewer) as one script."""
    meshcat = require_meshcat()
    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    try:
        return path.read_text(encoding="utf-8").replace("</script", "<\\/script")
    except OSError as exc:  # pragma: no cover - part of the meshcat wheel
        raise DependencyError(f"meshcat's viewer bundle is missing ({path}): {exc}") from None


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
body {{ margin: 0; font-family: system-ui, sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#pinarm-info {{ position: absolute; left: 0.6em; top: 0.5em; max-width: min(58vw, 520px);
  padding: 0.3em 0.6em; background: rgba(255, 255, 255, 0.6); border-radius: 4px;
  font-size: 12px; color: #222; pointer-events: none; }}
#pinarm-info h1 {{ font-size: 14px; margin: 0 0 0.15em 0; }}
@media (max-width: 760px) {{ #pinarm-info .help {{ display: none; }} }}
#pinarm-info .swatch {{ display: inline-block; width: 1.6em; height: 0.35em;
  margin: 0 0.3em 0.15em 0.6em; vertical-align: middle; }}
#pinarm-info .note {{ color: #8a5a00; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="pinarm-info">{info}</div>
<script>
{javascript}
</script>
<script id="pinarm-commands" type="application/json">{commands}</script>
<script>
{decoder}
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(async function () {{
  var items = JSON.parse(document.getElementById("pinarm-commands").textContent);
  var commands = await Promise.all(items.map(pinarmCommand));
  for (var i = 0; i < commands.length; i++) viewer.handle_command_bytearray(commands[i]);
  window.pinarm = {meta};
  document.body.setAttribute("data-pinarm-ready", "1");
}})();
</script>
</body>
</html>
"""


def static_html(
    commands: list[bytes], title: str = "MeshCat", info: str = "", meta: dict | None = None
) -> str:
    """A self-contained page: meshcat's viewer with the commands embedded (no network),
    compressed by :mod:`pinarm.viz._encoding`."""
    return _PAGE.format(
        title=html.escape(title),
        info=info,
        javascript=viewer_javascript(),
        decoder=_encoding.JAVASCRIPT,
        commands=_encoding.encode(commands),
        meta=json.dumps(meta or {}),
    )


def info_html(
    title: str, lines: list[str], legend: list[str], note: str = "", help_line: str = ""
) -> str:
    """The caption box of a playback page."""
    parts = [f"<h1>{html.escape(title)}</h1>"]
    parts += [f"<div>{html.escape(line)}</div>" for line in lines]
    if help_line:
        parts.append(f'<div class="help">{html.escape(help_line)}</div>')
    if legend:
        items = "".join(
            f'<span class="swatch" style="background:#{COLORS[key]:06x}"></span>'
            f"{html.escape(LEGEND[key])}"
            for key in legend
        )
        parts.append(f"<div>{items}</div>")
    if note:
        parts.append(f'<div class="note">{html.escape(note)}</div>')
    return "".join(parts)


# ------------------------------------------------------------------------------ scene
def _matrix(R: np.ndarray | None = None, p: np.ndarray | None = None) -> np.ndarray:
    M = np.eye(4)
    if R is not None:
        M[:3, :3] = R
    if p is not None:
        M[:3, 3] = p
    return M


def _y_to(direction: np.ndarray) -> np.ndarray:
    """A rotation taking +y (three.js's cylinder axis) to ``direction`` (unit)."""
    y = np.array([0.0, 1.0, 0.0])
    if direction @ y < -1 + 1e-9:
        return np.diag([1.0, -1.0, -1.0])
    return pin.Quaternion.FromTwoVectors(y, direction).toRotationMatrix()


@dataclass
class Scene:
    """A robot and its overlays loaded in a meshcat viewer, ready to be posed or animated."""

    viewer: Any
    visualizer: Any
    poses: Poses
    frames: Frames
    view: View
    overlays: Overlays
    force: np.ndarray | None  # force at the frames [N], shape (K, 3)
    force_scale: float
    trace_chunks: list[tuple[int, int]]  # frame ranges [start, end] of the trace pieces
    legend: list[str]
    contact_frames: list[int]  # the frame from which each contact marker shows
    shapes: collision.CollisionShapes | None  # the robot's collision shapes, if drawn

    def pose(self, k: int) -> None:
        """Pose the robot and the moving overlays at frame k (direct commands)."""
        for g, name in enumerate(self.poses.names):
            M = self.poses.placements[k, g]
            scale = self.visualizer.visual_model.geometryObjects[g].meshScale
            self.viewer[f"{ROBOT}/visuals/{name}"].set_transform(_scaled(M, scale))
        if self.poses.tip is not None and self.overlays.trace:
            self.viewer[f"{OVERLAYS}/tip"].set_transform(_matrix(p=self.poses.tip[k]))
        if self.force is not None:
            shaft, head = self._arrow(k)
            self.viewer[f"{OVERLAYS}/force"].set_transform(shaft)
            self.viewer[f"{OVERLAYS}/force_head"].set_transform(head)
        for j, (_, end) in enumerate(self.trace_chunks):
            if end == k:
                self.viewer[f"{OVERLAYS}/trace/{j}"].set_property("visible", True)
        for j, start in enumerate(self.contact_frames):
            if start == k:
                self.viewer[f"{OVERLAYS}/contacts/{j}"].set_property("visible", True)
        if self.shapes is not None:
            for name, M in zip(self.shapes.names, self.shapes.placements[k], strict=True):
                self.viewer[name].set_transform(M)

    def hide_trace(self) -> None:
        for j in range(len(self.trace_chunks)):
            self.viewer[f"{OVERLAYS}/trace/{j}"].set_property("visible", False)

    def _arrow(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        assert self.force is not None and self.poses.tip is not None  # only with a force
        f = self.force[k]
        norm = float(np.linalg.norm(f))
        length = self.force_scale * norm
        tip = self.poses.tip[k]
        if norm == 0.0 or length < 1e-6:
            tiny = np.diag([1e-6, 1e-6, 1e-6, 1.0])
            return _matrix(p=tip) @ tiny, _matrix(p=tip) @ tiny
        R = _y_to(f / norm)
        shaft = _matrix(R, tip) @ np.diag([1.0, length, 1.0, 1.0])
        head = _matrix(R, tip + R[:, 1] * length)
        return shaft, head

    def animation(self, hold: float) -> Any:
        """meshcat Animation of the frames (times in frames at ``frames.fps``), held at the end."""
        import meshcat.animation as ma

        fps = self.frames.fps
        anim = ma.Animation(default_framerate=fps)
        keys = [(k, float(self.frames.times[k]) * fps) for k in range(len(self.frames.times))]
        if hold > 0 and len(keys) > 1:
            keys.append((keys[-1][0], keys[-1][1] + hold * fps))
        tips = self.poses.tip if self.overlays.trace else None
        for k, time in keys:
            with anim.at_frame(self.viewer, time) as frame:
                for g, name in enumerate(self.poses.names):
                    frame[f"{ROBOT}/visuals/{name}"].set_transform(self.poses.placements[k, g])
                if self.shapes is not None:
                    for name, M in zip(self.shapes.names, self.shapes.placements[k], strict=True):
                        frame[name].set_transform(M)
                if tips is not None:
                    frame[f"{OVERLAYS}/tip"].set_transform(_matrix(p=tips[k]))
                if self.force is not None:
                    shaft, head = self._arrow(k)
                    frame[f"{OVERLAYS}/force"].set_transform(_unscaled(shaft))
                    frame[f"{OVERLAYS}/force"].set_property("scale", "vector3", _scale(shaft))
                    frame[f"{OVERLAYS}/force_head"].set_transform(_unscaled(head))
                    frame[f"{OVERLAYS}/force_head"].set_property("scale", "vector3", _scale(head))
        # Every clip must last as long as the others: meshcat loops each clip on its own length.
        last = keys[-1][1]
        for j, (_, end) in enumerate(self.trace_chunks):
            for time, visible in ((0.0, False), (float(self.frames.times[end]) * fps, True)):
                with anim.at_frame(self.viewer, time) as frame:
                    frame[f"{OVERLAYS}/trace/{j}"].set_property("visible", "boolean", visible)
            if float(self.frames.times[end]) * fps < last:
                with anim.at_frame(self.viewer, last) as frame:
                    frame[f"{OVERLAYS}/trace/{j}"].set_property("visible", "boolean", True)
        for j, start in enumerate(self.contact_frames):
            shown = float(self.frames.times[start]) * fps
            for time, visible in ((0.0, start == 0), (shown, True), (last, True)):
                with anim.at_frame(self.viewer, time) as frame:
                    frame[f"{OVERLAYS}/contacts/{j}"].set_property("visible", "boolean", visible)
        return anim


def _scaled(M: np.ndarray, scale: Any) -> np.ndarray:
    scale = np.asarray(scale, dtype=float)
    if np.all(scale == 1.0):
        return M
    S = M.copy()
    S[:3, :3] = M[:3, :3] * scale
    return S


def _scale(M: np.ndarray) -> list[float]:
    return np.linalg.norm(M[:3, :3], axis=0).tolist()


def _unscaled(M: np.ndarray) -> np.ndarray:
    scale = np.array(_scale(M))
    U = M.copy()
    U[:3, :3] = M[:3, :3] / np.where(scale > 0, scale, 1.0)
    return U


def build_scene(
    viewer: Any,
    robot: Robot,
    q: np.ndarray,
    tip: np.ndarray | None,
    frames: Frames,
    overlays: Overlays,
    force: np.ndarray | None,
    marks: tuple[collision.ContactMark, ...] = (),
    meshes: bool = True,
) -> Scene:
    """Load the robot, its obstacles and the overlays into ``viewer`` (``marks``: the contacts
    to highlight) and pose them at the first frame; the robot as its visual meshes, or with
    ``meshes=False`` as its :func:`skeleton`."""
    require_meshcat()
    import meshcat.geometry as mg

    from pinarm.viz._meshfiles import visualizer as checked_visualizer

    visual = robot.visual_model if meshes else skeleton(robot)
    poses = compute_poses(
        robot, q[frames.indices], None if tip is None else tip[frames.indices], visual
    )
    extra = [poses.points]
    if overlays.desired_tip is not None:
        extra.append(overlays.desired_tip)
    if overlays.slot is not None:
        extra.append(overlays.slot)
    show_obstacles = overlays.collisions and robot.has_obstacles
    if show_obstacles:
        extra.append(np.array([o.placement[:3, 3] for o in robot.obstacles.values()]))
    view = compute_view(robot, np.concatenate(extra))

    viewer[ROOT].delete()
    viewer[ROOT].set_transform(view.root)
    viewer["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    viewer["/Background"].set_property("bottom_color", [0.80, 0.84, 0.90])
    # meshcat's 20 m grid is replaced by one the size of the motion, on its floor (a planar
    # motion faces the camera: a floor would be seen edge-on).
    viewer["/Grid"].set_property("visible", False)
    viewer["floor"].delete()
    if not view.planar:
        viewer["floor"].set_object(
            mg.LineSegments(
                mg.PointsGeometry(floor_grid(view).T.astype(np.float32)),
                mg.LineBasicMaterial(color=0x9AA3AD),
            )
        )
    axes = max(0.1, 0.25 * view.radius) / 0.5
    viewer["/Axes"].set_transform(view.root @ np.diag([axes, axes, axes, 1.0]))
    x, y, z = view.camera
    viewer["/Cameras/default"].set_transform(np.eye(4))
    viewer["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])

    visualizer = checked_visualizer(robot, visual)  # meshes read by pinarm
    visualizer.initViewer(viewer=viewer)
    visualizer.loadViewerModel(rootNodeName=ROBOT)

    legend: list[str] = []
    thickness = max(0.004, 0.006 * view.radius)
    if overlays.desired_tip is not None:
        viewer[f"{OVERLAYS}/desired"].set_object(
            mg.Line(
                mg.PointsGeometry(overlays.desired_tip.T.astype(np.float32)),
                mg.LineBasicMaterial(color=COLORS["desired"], linewidth=2),
            )
        )
        legend.append("desired")
    if overlays.slot is not None:
        a, b = overlays.slot
        length = float(np.linalg.norm(b - a))
        viewer[f"{OVERLAYS}/slot"].set_object(
            mg.Cylinder(length, radius=thickness),
            mg.MeshLambertMaterial(color=COLORS["slot"], opacity=0.6, transparent=True),
        )
        viewer[f"{OVERLAYS}/slot"].set_transform(_matrix(_y_to((b - a) / length), 0.5 * (a + b)))
        legend.append("slot")
    chunks: list[tuple[int, int]] = []
    if overlays.trace and poses.tip is not None and len(frames.indices) > 1:
        count = len(frames.indices)
        pieces = min(60, count - 1)
        bounds = np.unique(np.linspace(0, count - 1, pieces + 1).astype(int))
        chunks = [(int(s), int(e)) for s, e in itertools.pairwise(bounds)]
        for j, (start, end) in enumerate(chunks):
            segment = poses.tip[start : end + 1].T.astype(np.float32)
            viewer[f"{OVERLAYS}/trace/{j}"].set_object(
                mg.Line(
                    mg.PointsGeometry(segment),
                    mg.LineBasicMaterial(color=COLORS["trace"], linewidth=2),
                )
            )
        viewer[f"{OVERLAYS}/tip"].set_object(
            mg.Sphere(2.5 * thickness), mg.MeshLambertMaterial(color=COLORS["tip"])
        )
        legend.append("trace")
    force_scale = 0.0
    if force is not None and poses.tip is not None:
        force = force[frames.indices]
        largest = float(np.linalg.norm(force, axis=1).max())
        if overlays.force_scale is not None:
            force_scale = overlays.force_scale
        else:
            force_scale = 0.5 * view.radius / largest if largest > 0 else 0.0
        head = 6 * thickness
        material = mg.MeshLambertMaterial(color=COLORS["force"])
        viewer[f"{OVERLAYS}/force/shaft"].set_object(mg.Cylinder(1.0, radius=thickness), material)
        viewer[f"{OVERLAYS}/force/shaft"].set_transform(_matrix(p=np.array([0.0, 0.5, 0.0])))
        viewer[f"{OVERLAYS}/force_head/cone"].set_object(
            mg.Cylinder(head, radiusTop=0.0, radiusBottom=2.2 * thickness), material
        )
        viewer[f"{OVERLAYS}/force_head/cone"].set_transform(
            _matrix(p=np.array([0.0, 0.5 * head, 0.0]))
        )
        legend.append("force")
    else:
        force = None
    contact_frames: list[int] = []
    if show_obstacles:
        collision.draw_obstacles(viewer, robot)
        legend.append("obstacles")
        if marks:
            collision.draw_contacts(viewer, marks, 3 * thickness)
            last = len(frames.indices) - 1
            contact_frames = [
                min(int(np.searchsorted(frames.indices, m.sample)), last) for m in marks
            ]
            legend.append("contacts")
    shapes = None
    if overlays.collision_geometry:
        shapes = collision.draw_collision_geometry(viewer, robot, q[frames.indices])
        legend.append("collision")
    scene = Scene(
        viewer,
        visualizer,
        poses,
        frames,
        view,
        overlays,
        force,
        force_scale,
        chunks,
        legend,
        contact_frames,
        shapes,
    )
    scene.pose(0)
    return scene
