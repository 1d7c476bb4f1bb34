"""The tour: run every worked example, print a table (or JSON), write results to a folder.

With an output folder the tour is the package's main job: per example it writes the example's
own files (figures, trajectories) under ``out/KEY``, an HTML playback of every motion the
example declares (:class:`~pinarm.examples.report.Motion` in ``Report.motions``), standard
figures of those motions when the example draws none, and ``out/index.html``, the page that shows
the results tables with the printed numbers and the errata, the figures and the links to the
playbacks — every link relative, nothing fetched from the network.

How an example hands a motion to the tour: ``run(out=None)`` returns a Report with
``motions=(Motion(name, robot_name, trajectory, ...),)``; the trajectory is a
:class:`~pinarm.sim.Trajectory` (the tour saves it as ``out/KEY/NAME.npz``) or the path of the
``.npz`` the example saved itself. A trajectory ``.npz`` saved in ``out/KEY`` without a Motion is
played too, with the robot the example module names in ``ROBOT``, else the only robot it loads
by name (``pinarm.load("planar_2r")`` in its source), else the robot whose name starts the file
name (``planar_2r_point_mass_tracking.npz``); a Motion is the explicit way, and the only one
that adds overlays (desired tip path, slot, force) and the tracking-error figures.

:func:`play_command` is ``pinarm play EXAMPLE``: it runs the example, starts meshcat and plays
the motion live.
"""

from __future__ import annotations

import ast
import difflib
import importlib
import inspect
import json
import os
import pkgutil
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table

import pinarm
import pinarm.examples
from pinarm.errors import InputError, PinarmError, UnknownNameError
from pinarm.examples.report import Motion, Report
from pinarm.files import make_folder, write_bytes, write_text
from pinarm.sim import Trajectory

if TYPE_CHECKING:
    from pinarm.viz.site import Section

__all__ = [
    "ORDER",
    "Media",
    "examples",
    "play_command",
    "render",
    "run_example",
    "show_motion",
    "tour",
    "write_media",
]

# The sources' order (the notes, the exam, then MLS ch. 4); examples not listed here follow in
# alphabetical order.
ORDER = (
    "planar_2r_computed_torque",
    "planar_2r_tracking",
    "hanging_equilibrium",
    "prr_regressor",
    "redundant_task",
    "elastic_two_mass",
    "pendubot",
    "open_chain_models",
    "joint_space_control",
    "model_error",
    "workspace_vs_joint",
    "slot",
)


def examples() -> dict[str, ModuleType]:
    """The example modules by tour key, in tour order."""
    found = {}
    for info in pkgutil.iter_modules(pinarm.examples.__path__):
        if info.name in ("report", "tour") or info.name.startswith("_"):
            continue
        module = importlib.import_module(f"pinarm.examples.{info.name}")
        key = getattr(module, "KEY", None)
        if key is not None and callable(getattr(module, "run", None)):
            found[key] = module
    rank = {key: i for i, key in enumerate(ORDER)}
    return {k: found[k] for k in sorted(found, key=lambda k: (rank.get(k, len(ORDER)), k))}


def run_example(key: str, out: Path | None = None) -> Report:
    """Run one example by key; figures (if any) go to ``out / key``.

    ``out`` is made absolute first: an example returns the paths of the figures it wrote, and a
    relative path would later be read against another folder than the one it was written in.
    """
    available = examples()
    if key not in available:
        raise UnknownNameError(
            "example", key, list(available), difflib.get_close_matches(key, list(available))
        )
    module = available[key]
    if out is not None and "out" in inspect.signature(module.run).parameters:
        return module.run(out=_folder(Path(out).absolute() / key))
    return module.run()


def _folder(path: Path, probe: bool = False) -> Path:
    """The output folder ``path``, created; a symbolic link or a file there is refused. With
    ``probe``, a file is written there first (a new temporary file, deleted when closed)."""
    try:
        make_folder(path)
        if probe:
            tempfile.TemporaryFile(dir=path).close()
        return path
    except OSError as exc:
        raise InputError(
            "out", "a folder that can be created and written", str(path), str(exc)
        ) from None


def _format(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return "[" + ", ".join(_format(v) for v in value) + "]"
    return str(value)


def render(reports: Sequence[Report], console: Console) -> None:
    """Print one table per example: quantity, pinarm, printed, verdict."""
    for report in reports:
        table = Table(title=escape(f"{report.key}: {report.title}"), caption=escape(report.source))
        table.add_column("quantity")
        table.add_column("pinarm")
        table.add_column("printed")
        table.add_column("verdict")
        for row in report.rows:
            style = {"erratum": "bold yellow", "agrees": "green"}.get(row.verdict, "")
            printed = "" if row.printed is None else _format(row.printed)
            verdict = row.verdict + (
                f" — {row.note}" if row.note and row.verdict == "erratum" else ""
            )
            cells = (row.quantity, _format(row.value), printed, verdict)
            table.add_row(*(escape(c) for c in cells), style=style)
        console.print(table)
        failed = [name for name, ok in report.checks.items() if not ok]
        summary = f"checks: {len(report.checks) - len(failed)}/{len(report.checks)} passed"
        if failed:
            summary += " — FAILED: " + ", ".join(failed)
        console.print(escape(summary + f"; errata: {len(report.errata)}"), end="\n\n")


# ------------------------------------------------------------------------------ media
@dataclass
class Media:
    """What the tour wrote for one example (paths relative to the output folder)."""

    playbacks: list[tuple[str, str, str]] = field(default_factory=list)  # path, label, detail
    figures: list[tuple[str, str]] = field(default_factory=list)  # path, label
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class _Resolved:
    """A motion with its robot and trajectory loaded."""

    motion: Motion
    robot: pinarm.Robot
    trajectory: Trajectory
    npz: Path | None


def _relative(path: Path, root: Path) -> str:
    return Path(os.path.relpath(path.resolve(), root.resolve())).as_posix()


def _robot_prefix(stem: str) -> str | None:
    names = sorted(pinarm.robots(), key=len, reverse=True)
    return next((n for n in names if stem == n or stem.startswith(n + "_")), None)


def _module_robot(key: str) -> str | None:
    """The robot an example module works with: its ``ROBOT``, or its only ``load("name")``."""
    module = examples().get(key)
    if module is None:
        return None
    robot = getattr(module, "ROBOT", None)
    if isinstance(robot, str):
        return robot
    try:
        tree = ast.parse(inspect.getsource(module))
    except (OSError, TypeError, SyntaxError):
        return None
    loaded = {
        node.args[0].value
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and (
            (isinstance(node.func, ast.Attribute) and node.func.attr == "load")
            or (isinstance(node.func, ast.Name) and node.func.id == "load")
        )
        and node.args
        and isinstance(node.args[0], ast.Constant)
        and isinstance(node.args[0].value, str)
    }
    return loaded.pop() if len(loaded) == 1 else None


def _declared(report: Report, folder: Path | None) -> tuple[list[Motion], list[str]]:
    """The report's motions, plus the other trajectories saved in ``folder``.

    An undeclared ``.npz`` is played with the example module's ``ROBOT``, else the only robot
    the module loads by name, else the robot whose name starts the file name.
    """
    motions = list(report.motions)
    notes: list[str] = []
    if folder is None or not folder.is_dir():
        return motions, notes
    claimed = set()
    for m in motions:
        if isinstance(m.trajectory, str | os.PathLike):
            p = Path(m.trajectory)
            claimed.add((p if p.is_absolute() else folder / p).resolve())
    taken = {m.name for m in motions}
    for npz in sorted(folder.glob("*.npz")):
        if npz.resolve() in claimed or npz.stem in taken:
            continue
        try:
            Trajectory.load(npz)
        except PinarmError:
            continue  # not a trajectory (other arrays the example saved)
        robot = _module_robot(report.key) or _robot_prefix(npz.stem)
        if robot is None:
            notes.append(
                f"{npz.name}: a trajectory without a robot; declare it as a Motion in the "
                "Report to play it"
            )
            continue
        motions.append(Motion(npz.stem, robot, npz.name))
    return motions, notes


def _resolve(motion: Motion, folder: Path | None) -> _Resolved:
    trajectory = motion.trajectory
    # a simulated robot with obstacles is played as it is (the playback draws them)
    simulated = getattr(trajectory, "robot", None)
    if isinstance(simulated, pinarm.Robot) and simulated.has_obstacles:
        robot = simulated
    else:
        robot = pinarm.load(motion.robot)
    npz = None
    if isinstance(trajectory, str | os.PathLike):
        npz = Path(trajectory)
        if not npz.is_absolute() and folder is not None:
            npz = folder / npz
        trajectory = Trajectory.load(npz)
    elif not isinstance(trajectory, Trajectory):
        raise InputError(
            "motion.trajectory", "a Trajectory or the path of its .npz file", type(trajectory)
        )
    return _Resolved(motion, robot, trajectory, npz)


def _overlays(motion: Motion) -> dict:
    return {
        "desired_tip": motion.desired_tip,
        "slot": motion.slot,
        "force": motion.force,
    }


def _standard_figures(item: _Resolved, folder: Path) -> list[tuple[Path, str]]:
    """Tracking errors, tip path, torques and energy of a motion (what applies)."""
    from pinarm.viz import plots

    m, robot, traj = item.motion, item.robot, item.trajectory
    made: list[tuple[Path, str]] = []
    label = m.title or m.name
    if m.desired_q is not None:
        saved = plots.joint_tracking(
            traj,
            m.desired_q,
            folder / f"{m.name}_joint_error.png",
            robot=robot,
            title=f"{label}: joint error",
        )
        made.append((saved.path, f"{m.name}: joint tracking error"))
    desired = None if m.desired_tip is None else np.asarray(m.desired_tip, dtype=float)
    if traj.tip is not None:
        if desired is not None and desired.shape == traj.tip.shape:
            saved = plots.task_tracking(
                traj.t,
                traj.tip,
                desired,
                folder / f"{m.name}_task_error.png",
                title=f"{label}: tip error",
            )
            made.append((saved.path, f"{m.name}: task (tip) tracking error"))
        saved = plots.tip_path(
            traj.tip,
            folder / f"{m.name}_tip_path.png",
            desired=desired,
            slot=m.slot,
            title=f"{label}: tip path",
        )
        made.append((saved.path, f"{m.name}: tip path"))
    saved = plots.torques(
        traj, folder / f"{m.name}_torques.png", robot=robot, title=f"{label}: efforts"
    )
    made.append((saved.path, f"{m.name}: actuator efforts"))
    saved = plots.energy(traj, folder / f"{m.name}_energy.png", title=f"{label}: energy")
    made.append((saved.path, f"{m.name}: energy"))
    return made


def write_media(report: Report, out_dir: Path, playbacks: bool = True) -> Media:
    """Playbacks and figures of one example in ``out_dir / report.key`` (see the module doc)."""
    from pinarm.viz import export_html

    out_dir = Path(out_dir).absolute()
    folder = _folder(out_dir / report.key)
    media = Media()
    for figure in report.figures:
        path = Path(figure)
        path = path if path.is_absolute() else folder / path
        if not path.is_file():
            media.notes.append(f"figure {figure}: not found")
            continue
        if out_dir.resolve() not in path.resolve().parents:
            path = write_bytes(folder / path.name, path.read_bytes())
        media.figures.append((_relative(path, out_dir), path.stem.replace("_", " ")))
    motions, notes = _declared(report, folder)
    media.notes.extend(notes)
    for motion in motions:
        try:
            item = _resolve(motion, folder)
            if item.npz is None:
                item.trajectory.save(folder / f"{motion.name}.npz")
            if playbacks:
                title = motion.title or f"{report.key}: {motion.name}"
                playback = export_html(
                    item.robot,
                    item.trajectory,
                    folder / f"{motion.name}.html",
                    overlays=_overlays(motion),
                    title=title,
                )
                assert playback.path is not None  # export_html writes a file
                size = f"{playback.bytes / 1e6:.1f} MB"
                media.playbacks.append(
                    (_relative(playback.path, out_dir), title, f"{playback.message}; {size}")
                )
            if not report.figures:
                for path, label in _standard_figures(item, folder):
                    media.figures.append((_relative(path, out_dir), label))
        except PinarmError as exc:
            media.notes.append(f"motion {motion.name!r}: not shown: {exc}")
    return media


def _section(report: Report, media: Media, seconds: float) -> Section:
    from pinarm.viz.site import Link, Section, TableRow

    rows = [
        TableRow(
            r.quantity,
            _format(r.value),
            "" if r.printed is None else _format(r.printed),
            r.verdict,
            r.note,
        )
        for r in report.rows
    ]
    return Section(
        key=report.key,
        title=report.title,
        source=report.source,
        rows=rows,
        checks=dict(report.checks),
        figures=[Link(p, label) for p, label in media.figures],
        playbacks=[Link(p, label, detail) for p, label, detail in media.playbacks],
        notes=list(media.notes),
        seconds=seconds,
    )


@contextmanager
def _progress(enabled: bool) -> Iterator[Progress | None]:
    """A transient progress bar on stderr (stdout stays a table or pure JSON)."""
    if not enabled:
        yield None
        return
    progress = Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
    )
    with progress:
        yield progress


def tour(
    names: Sequence[str] | None = None,
    as_json: bool = False,
    out: str | Path | None = None,
    console: Console | None = None,
    *,
    playbacks: bool = True,
    progress: bool = True,
) -> int:
    """Run the examples (all, or ``names``); print a table or one JSON object; 0 if all checks pass.

    With ``out``, also write ``out/results.json``, each example's files, playbacks (unless
    ``playbacks=False``) and figures under ``out/KEY``, and ``out/index.html``.
    """
    console = console or Console()
    out_dir = None
    if out is not None:
        # Absolute from here on, so that every path an example returns means one file.
        out_dir = _folder(Path(out).absolute(), probe=True)
    keys = list(names) if names else list(examples())
    available = examples()
    for key in keys:
        if key not in available:
            raise UnknownNameError(
                "example", key, list(available), difflib.get_close_matches(key, list(available))
            )
    reports: list[Report] = []
    sections = []
    extras: dict[str, dict] = {}
    with _progress(progress) as bar:
        task = bar.add_task("tour", total=len(keys)) if bar is not None else None
        for key in keys:
            if bar is not None and task is not None:
                bar.update(task, description=f"running {key}")
            start = time.perf_counter()
            report = run_example(key, out_dir)
            seconds = time.perf_counter() - start
            if out_dir is not None:
                if bar is not None and task is not None:
                    bar.update(task, description=f"{key}: playbacks and figures")
                media = write_media(report, out_dir, playbacks=playbacks)
                sections.append(_section(report, media, seconds))
                extras[key] = {
                    "playbacks": [p for p, _, _ in media.playbacks],
                    "shown_figures": [p for p, _ in media.figures],
                    "notes": media.notes,
                }
            reports.append(report)
            if bar is not None and task is not None:
                bar.advance(task)
    payload = {r.key: r.to_json() for r in reports}
    if out_dir is not None:
        for key, extra in extras.items():
            payload[key].update(extra)
        write_text(out_dir / "results.json", json.dumps(payload, indent=2, ensure_ascii=False))
        from pinarm.viz.site import write_index

        write_index(
            out_dir / "index.html",
            sections,
            title="pinarm tour",
            intro=(
                "The worked examples of the sources, recomputed by pinarm: each value beside the "
                "number the source prints, errata marked; figures and 3-D playbacks of the "
                f"simulated motions. pinarm {pinarm.__version__}."
            ),
        )
    if as_json:
        print(json.dumps(payload, ensure_ascii=False))
    else:
        render(reports, console)
        if out_dir is not None:
            console.print(escape(f"wrote {out_dir / 'index.html'}"))
    return 0 if all(r.ok for r in reports) else 1


# ------------------------------------------------------------------------------- play
def play_command(
    example: str,
    *,
    motion: str | None = None,
    speed: float = 1.0,
    open_browser: bool = False,
    html: str | Path | None = None,
    wait: bool = True,
    host: str = "127.0.0.1",
    console: Console | None = None,
    meshes: bool = True,
) -> int:
    """``pinarm play EXAMPLE``: run the example and play its motion in a live meshcat viewer.

    Args:
        example: the example's tour key.
        motion: which of its motions (default: the first).
        speed: playback speed (1 = real time).
        open_browser: open the viewer's URL in the default browser.
        html: write a self-contained HTML playback there instead of starting a viewer.
        wait: keep the viewer running until Ctrl-C (the server stops with the process).
        host: the address the viewer listens on (``127.0.0.1``: this machine only).
        meshes: False draws the robot without its meshes (joints and links as lines).

    Returns:
        0 (errors raise a PinarmError).
    """
    with tempfile.TemporaryDirectory(prefix="pinarm-play-") as tmp:
        report = run_example(example, Path(tmp))
        folder = Path(tmp) / example
        motions, _ = _declared(report, folder)
        if not motions:
            raise InputError(
                "example", "an example that simulates a motion", f"{example!r}, which has none"
            )
        names = [m.name for m in motions]
        if motion is None:
            chosen = motions[0]
        elif motion in names:
            chosen = motions[names.index(motion)]
        else:
            raise UnknownNameError(
                "motion", motion, names, difflib.get_close_matches(motion, names)
            )
        item = _resolve(chosen, folder)
    title = chosen.title or f"{example}: {chosen.name}"
    others = f"other motions (--motion): {', '.join(names)}" if len(motions) > 1 else None
    return show_motion(
        item.robot,
        item.trajectory,
        title,
        overlays=_overlays(chosen),
        speed=speed,
        open_browser=open_browser,
        html=html,
        wait=wait,
        host=host,
        console=console,
        note=others,
        meshes=meshes,
    )


def show_motion(
    robot: pinarm.Robot,
    trajectory: Trajectory,
    title: str,
    *,
    overlays: dict | None = None,
    speed: float = 1.0,
    open_browser: bool = False,
    html: str | Path | None = None,
    wait: bool = True,
    host: str = "127.0.0.1",
    console: Console | None = None,
    note: str | None = None,
    meshes: bool = True,
) -> int:
    """Play ``trajectory`` in a live meshcat viewer (printing its URL, then waiting for
    Ctrl-C when ``wait``), or with ``html`` write a self-contained HTML playback there (the
    robot without its meshes when not ``meshes``); the shared end of ``pinarm play EXAMPLE``
    and ``pinarm play --file FILE ROBOT``. Returns 0."""
    from pinarm.viz import export_html, play

    console = console or Console()
    if html is not None:
        playback = export_html(
            robot, trajectory, html, overlays=overlays, title=title, speed=speed, meshes=meshes
        )
        console.print(escape(f"wrote {playback.path} ({playback.message})"))
        return 0
    playback = play(robot, trajectory, speed=speed, overlays=overlays, host=host, meshes=meshes)
    console.print(escape(f"{title}: {playback.message}"))
    console.print(escape(f"meshcat viewer: {playback.url}"))
    if note:
        console.print(escape(note))
    if open_browser and playback.url:
        import webbrowser

        webbrowser.open(playback.url)
    if wait:
        console.print("Ctrl-C to stop.")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0
