"""Playback of a :class:`~pinarm.sim.Trajectory` in meshcat: live (:func:`play`) or as one
self-contained HTML file (:func:`export_html`).

The robot is drawn by Pinocchio's ``pinocchio.visualize.MeshcatVisualizer`` from
``robot.model`` and ``robot.visual_model`` (URDF visuals, example-robot-data meshes included),
its mesh and texture files read and checked by pinarm itself (:func:`pinarm.meshes.read`),
with :class:`~pinarm.viz.overlays.Overlays` that explain the motion: the desired tip path, a
slot, a force arrow, the tip's trace. The view puts gravity downwards and faces a planar motion.

Both functions pick the frames shown from a uniform grid of playback time (``fps`` frames per
second of playback, ``speed`` × real time) and keep at most ``max_frames`` of them: a long
trajectory is shown at a lower frame rate, and the returned :class:`Playback` (and the log of
the ``pinarm.viz`` logger) says so.

:func:`export_html` records the scene and a meshcat animation (``meshcat.animation``) in this
process — the scene tree meshcat's server would hold — and writes the page meshcat's
``static_html`` writes: the viewer's JavaScript inlined and the drawing commands embedded, so the
file plays offline in any browser (it is checked to reference no network resource).
"""

from __future__ import annotations

import base64
import logging
import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pinarm.errors import InputError, PinarmError
from pinarm.files import write_text
from pinarm.robot import Robot
from pinarm.sim.trajectory import Trajectory
from pinarm.validation import describe, scalar
from pinarm.viz import _encoding, _scene, collision, server
from pinarm.viz.overlays import Overlays

__all__ = ["FRAME_BUDGET", "Playback", "export_html", "network_references", "play"]

log = logging.getLogger("pinarm.viz")
log.addHandler(logging.NullHandler())  # the application decides where the messages go

DEFAULT_FPS = 30.0
FRAME_BUDGET = 600
"""Default largest number of animation frames (20 s of playback at 30 fps)."""


@dataclass(frozen=True)
class Playback:
    """What :func:`play` or :func:`export_html` showed.

    Attributes:
        path: the HTML file written (:func:`export_html`), else None.
        url: the live viewer's address (:func:`play`), else None.
        robot: the robot's name.
        samples: number of trajectory samples.
        frames: number of animation frames shown.
        fps: frames per second of playback actually used [1/s].
        duration: the trajectory's duration [s] (playback lasts duration / speed).
        speed: playback speed (1 = real time).
        over_budget: True when the trajectory needed more than ``max_frames`` frames at the
            requested fps and was shown at the lower rate ``fps``.
        bytes: size of the HTML file [bytes] (0 for :func:`play`).
        message: one line saying all that, for logs and captions.
        viewer: the ``meshcat.Visualizer`` played into (:func:`play`), else None.
        embedded: the files whose content the page (:func:`export_html`) or the viewer
            (:func:`play`) received: the robot's meshes and the Collada textures, all from below
            its URDF's folder or package folders (``robot.visual_files``).
    """

    path: Path | None
    url: str | None
    robot: str
    samples: int
    frames: int
    fps: float
    duration: float
    speed: float
    over_budget: bool
    bytes: int
    message: str
    viewer: Any = field(default=None, compare=False, repr=False)
    embedded: tuple[Path, ...] = ()


def _overlays(overlays: Any) -> Overlays:
    if overlays is None:
        return Overlays()
    if isinstance(overlays, Overlays):
        return overlays
    if isinstance(overlays, dict):
        try:
            return Overlays(**overlays)
        except TypeError as exc:
            raise InputError("overlays", "an Overlays or a dict of its fields", str(exc)) from None
    raise InputError("overlays", "an Overlays, a dict of its fields or None", describe(overlays))


def _checked(
    robot: Any, trajectory: Any, speed: Any, fps: Any, max_frames: Any, overlays: Any, hold: Any
) -> tuple[float, float, int, Overlays, float]:
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (pinarm.load(name))", describe(robot))
    if not isinstance(trajectory, Trajectory):
        raise InputError("trajectory", "a pinarm.sim.Trajectory", describe(trajectory))
    if len(trajectory) == 0:
        raise InputError("trajectory", "at least one sample", "an empty trajectory")
    if trajectory.nq != robot.nq:
        raise InputError(
            "trajectory",
            f"configurations of {robot.name} (nq = {robot.nq})",
            f"a trajectory with nq = {trajectory.nq}",
            "play a trajectory with the robot that produced it",
        )
    if not np.isfinite(trajectory.q).all():
        raise InputError("trajectory", "finite configurations q", "q with NaN or inf")
    speed = scalar(speed, "speed", positive=True)
    fps = scalar(fps, "fps", positive=True)
    if isinstance(max_frames, bool) or not isinstance(max_frames, int | np.integer):
        raise InputError("max_frames", "an integer >= 2", describe(max_frames))
    if max_frames < 2:
        raise InputError("max_frames", "an integer >= 2", int(max_frames))
    checked = _overlays(overlays)
    checked.check(len(trajectory))
    hold = scalar(hold, "hold", nonnegative=True)
    return speed, fps, int(max_frames), checked, hold


def _flag(value: Any, name: str) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise InputError(name, "True or False", describe(value))
    return bool(value)


def _message(
    robot: Robot,
    trajectory: Trajectory,
    frames: _scene.Frames,
    speed: float,
    fps: float,
    max_frames: int,
) -> tuple[str, str]:
    """(what is shown, why it was subsampled or "")."""
    text = (
        f"{robot.name}: {trajectory.duration:.3g} s, {len(trajectory)} samples shown as "
        f"{len(frames.indices)} frames at {frames.fps:.3g} fps"
    )
    if speed != 1.0:
        text += f", speed ×{speed:g}"
    budget = ""
    if frames.over_budget:
        wanted = math.floor(trajectory.duration / speed * fps + 1e-9) + 1
        budget = (
            f"subsampled: {wanted} frames at {fps:g} fps exceed the budget of {max_frames} frames"
        )
    return text, budget


def _joined(text: str, budget: str) -> str:
    return f"{text} ({budget})" if budget else text


def _animate(viewer: Any, scene: _scene.Scene, hold: float, loop: bool) -> None:
    """Send the scene's frames to ``viewer`` as a meshcat animation (when there are two or more),
    the final pose held ``hold`` seconds, repeated forever or played once."""
    if len(scene.frames.indices) > 1:
        viewer.set_animation(scene.animation(hold), play=True, repetitions=math.inf if loop else 1)


def _playback(
    robot: Robot,
    trajectory: Trajectory,
    scene: _scene.Scene,
    speed: float,
    message: str,
    where: str,
    *,
    path: Path | None = None,
    url: str | None = None,
    size: int = 0,
    viewer: Any = None,
    meshes: bool = True,
) -> Playback:
    """The :class:`Playback` of a shown scene, logged as ``where: message`` (a warning when the
    frames were subsampled); ``size``: the HTML file's size [bytes]."""
    frames = scene.frames
    (log.warning if frames.over_budget else log.info)("%s: %s", where, message)
    return Playback(
        robot=robot.name,
        samples=len(trajectory),
        frames=len(frames.indices),
        fps=frames.fps,
        duration=trajectory.duration,
        speed=speed,
        over_budget=frames.over_budget,
        bytes=size,
        message=message,
        path=path,
        url=url,
        viewer=viewer,
        embedded=robot.visual_files if meshes else (),
    )


def _scene_for(
    viewer: Any,
    robot: Robot,
    trajectory: Trajectory,
    speed: float,
    fps: float,
    max_frames: int,
    overlays: Overlays,
    meshes: bool = True,
) -> _scene.Scene:
    frames = _scene.select_frames(trajectory.t, speed, fps, max_frames)
    marks = collision.contact_marks(robot, trajectory) if overlays.collisions else ()
    try:
        return _scene.build_scene(
            viewer,
            robot,
            trajectory.q,
            trajectory.tip,
            frames,
            overlays,
            overlays.force,
            marks,
            meshes,
        )
    except PinarmError:
        raise
    except (RuntimeError, ValueError) as exc:
        raise PinarmError(f"{robot.name}: cannot build the meshcat scene: {exc}") from None


def export_html(
    robot: Robot,
    trajectory: Trajectory,
    path: str | Path,
    *,
    speed: float = 1.0,
    overlays: Overlays | dict | None = None,
    title: str | None = None,
    fps: float = DEFAULT_FPS,
    max_frames: int = FRAME_BUDGET,
    loop: bool = True,
    hold: float = 1.0,
    meshes: bool = True,
) -> Playback:
    """Write one self-contained HTML file that plays the trajectory offline in a browser.

    Args:
        robot: the robot that moved (its kinematics and visuals are used).
        trajectory: the motion; ``trajectory.nq`` must be ``robot.nq``.
        path: the HTML file to write (its folder is created).
        speed: playback speed (1 = real time; 0.5 = slow motion).
        overlays: what to draw over the motion (:class:`Overlays` or a dict of its fields).
        title: the page's title and caption (default: the robot's name).
        fps: animation frames per second of playback [1/s].
        max_frames: the frame budget (the size guard): at most this many frames; a longer
            trajectory is shown at a lower frame rate (the result says so).
        loop: repeat the animation forever (else play it once).
        hold: seconds of playback the final pose is held before the animation restarts [s].
        meshes: False draws the robot without its meshes (spheres at the joints, thin
            cylinders between them; nothing embedded): for a robot whose meshes do not
            resolve.

    Returns:
        A :class:`Playback` with the path, the frames, the fps used and the file size.

    Raises:
        InputError: a trajectory whose nq differs from the robot's, bad overlays, or a path
            that cannot be written.
        URDFError: a mesh, or a file a mesh references, that is missing or lies outside the
            robot's URDF folder and package folders (nothing is embedded then).
    """
    speed, fps, max_frames, checked, hold = _checked(
        robot, trajectory, speed, fps, max_frames, overlays, hold
    )
    meshes = _flag(meshes, "meshes")
    path = Path(path)
    meshcat = _scene.require_meshcat()
    recorder = _scene.SceneRecorder()
    viewer = meshcat.Visualizer(window=recorder)
    scene = _scene_for(viewer, robot, trajectory, speed, fps, max_frames, checked, meshes)
    _animate(viewer, scene, hold, loop)
    summary, budget = _message(robot, trajectory, scene.frames, speed, fps, max_frames)
    message = _joined(summary, budget)
    title = title or robot.name
    note = f"Long trajectory, {budget}." if budget else ""
    help_line = "drag: orbit · scroll: zoom · Open Controls → Animations: pause, scrub, speed"
    meta = {
        "robot": robot.name,
        "samples": len(trajectory),
        "frames": len(scene.frames.indices),
        "fps": scene.frames.fps,
        "duration": float(scene.frames.times[-1]),
        "over_budget": scene.frames.over_budget,
        "embedded": [str(p) for p in robot.visual_files] if meshes else [],
        "meshes": meshes,
    }
    page = _scene.static_html(
        recorder.commands(),
        title=title,
        info=_scene.info_html(title, [summary], scene.legend, note, help_line),
        meta=meta,
    )
    references = network_references(page)
    if references:  # pragma: no cover - the page is built from local data only
        raise PinarmError(f"the exported page references the network: {references[:3]}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text(path, page)
    except OSError as exc:
        raise InputError("path", "a writable file path", str(path), str(exc)) from None
    size = path.stat().st_size
    return _playback(
        robot, trajectory, scene, speed, message, path.name, path=path, size=size, meshes=meshes
    )


def start_viewer(host: str = server.LOOPBACK) -> Any:
    """Start a meshcat server (a subprocess that ends with this process, see
    :mod:`pinarm.viz.server`) and return its ``meshcat.Visualizer``.

    Args:
        host: the address its web and websocket server listens on (default ``127.0.0.1``:
            this machine only).

    The server process is ``viewer.window.server_proc``; :func:`pinarm.viz.server.stop`
    stops it before this process ends.
    """
    meshcat = _scene.require_meshcat()
    started = server.start(host)
    try:
        viewer = meshcat.Visualizer(zmq_url=started.zmq_url)
    except (RuntimeError, OSError) as exc:
        server.stop(started.process)
        raise PinarmError(f"cannot connect to the meshcat server: {exc}") from None
    viewer.window.server_proc = started.process
    return viewer


def play(
    robot: Robot,
    trajectory: Trajectory,
    speed: float = 1.0,
    viewer: Any = None,
    overlays: Overlays | dict | None = None,
    *,
    mode: str = "animation",
    fps: float = DEFAULT_FPS,
    max_frames: int = FRAME_BUDGET,
    loop: bool = True,
    hold: float = 1.0,
    host: str = server.LOOPBACK,
    meshes: bool = True,
) -> Playback:
    """Play a trajectory in a live meshcat viewer.

    Args:
        robot: the robot that moved.
        trajectory: the motion; ``trajectory.nq`` must be ``robot.nq``.
        speed: playback speed (1 = real time).
        viewer: a ``meshcat.Visualizer``; default: start a server on 127.0.0.1 (its URL is in
            the result; open it in a browser).
        overlays: what to draw over the motion (:class:`Overlays` or a dict of its fields).
        mode: ``"animation"`` sends the motion as a meshcat animation (the browser plays it,
            with a time scrubber, also when it connects later) and returns at once;
            ``"stream"`` poses the robot frame by frame in real time / speed and returns when
            the motion is over.
        fps: the frame rate [1/s], as for :func:`export_html`.
        max_frames: the frame budget, as for :func:`export_html`.
        loop: repeat the animation (``"animation"`` mode).
        hold: seconds the final pose is held before the animation restarts [s].
        host: where the server started for ``viewer=None`` listens (:func:`start_viewer`).
        meshes: False draws the robot without its meshes, as for :func:`export_html`.

    Returns:
        A :class:`Playback` whose ``url`` is the viewer's address and ``viewer`` the
        visualizer (keep it: the server stops when the Python process exits).
    """
    speed, fps, max_frames, checked, hold = _checked(
        robot, trajectory, speed, fps, max_frames, overlays, hold
    )
    if mode not in ("animation", "stream"):
        raise InputError("mode", "'animation' or 'stream'", describe(mode))
    meshes = _flag(meshes, "meshes")
    if viewer is None:
        viewer = start_viewer(host)
    elif not hasattr(viewer, "window") or not callable(getattr(viewer, "set_object", None)):
        raise InputError("viewer", "a meshcat.Visualizer or None", describe(viewer))
    scene = _scene_for(viewer, robot, trajectory, speed, fps, max_frames, checked, meshes)
    if mode == "animation":
        _animate(viewer, scene, hold, loop)
    else:
        scene.hide_trace()
        start = time.perf_counter()
        for k, when in enumerate(scene.frames.times):
            delay = start + float(when) - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            scene.pose(k)
    message = _joined(*_message(robot, trajectory, scene.frames, speed, fps, max_frames))
    url = getattr(viewer.window, "web_url", None)
    return _playback(
        robot, trajectory, scene, speed, message, "meshcat", url=url, viewer=viewer, meshes=meshes
    )


# ------------------------------------------------------------------------------- checks
# XML namespaces name no resource that is fetched.
_NAMESPACES = ("www.w3.org/", "www.collada.org/")
_URL = re.compile(rb"https?://[^\s\"'<>)\\]+", re.IGNORECASE)
_RELATIVE = re.compile(rb"""(?:src|href)\s*=\s*["']?//[^\s"'<>]+""", re.IGNORECASE)
_PAYLOAD = re.compile(r'"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"')
_COMMANDS = re.compile(
    r'<script id="pinarm-commands" type="application/json">(.*?)</script>', re.DOTALL
)


def _payloads(page: str) -> list[bytes]:
    """The embedded drawing commands of a pinarm page or of meshcat's own static_html."""
    blobs = [base64.b64decode(m) for m in _PAYLOAD.findall(page)]
    for block in _COMMANDS.findall(page):
        blobs.extend(_encoding.decode(block))
    return blobs


def network_references(page: str) -> list[str]:
    """The network addresses a page (and the commands embedded in it) would load.

    Absolute ``http(s)://`` URLs other than XML namespaces and protocol-relative ``src`` or
    ``href`` attributes, in the page's text and in its embedded meshcat commands (meshes and
    textures). An empty list means that the page is self-contained.
    """
    found: list[str] = []
    for blob in [page.encode("utf-8"), *_payloads(page)]:
        for match in _URL.findall(blob) + _RELATIVE.findall(blob):
            text = match.decode("utf-8", "replace")
            if not any(ns in text for ns in _NAMESPACES):
                found.append(text)
    return sorted(set(found))
