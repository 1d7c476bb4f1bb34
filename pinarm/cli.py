"""The ``pinarm`` command: ``robots``, ``info NAME``, ``check FILE.urdf|NAME``, ``tour``.

Every :class:`~pinarm.errors.PinarmError` is reported as ``pinarm: error: <message>`` on stderr
with exit status 2 (no traceback). ``pinarm check`` exits with 1 when it finds errors or failed
properties, 0 otherwise (warnings do not fail).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

import pinarm
from pinarm import catalog
from pinarm import urdf as urdf_module
from pinarm.certify import certify
from pinarm.check import check_urdf
from pinarm.errors import InputError, PinarmError

if TYPE_CHECKING:
    from pinarm.sim import Trajectory

__all__ = ["main"]

_UNITS = {
    "spring": "N/m or N m/rad",
    "damper": "N s/m or N m s/rad",
    "viscous": "N s/m or N m s/rad",
    "coulomb": "N or N m",
}


def _num(x: float | None) -> str:
    """A short rendering of a number: 2.0, 1.5, 0.0833333, inf."""
    if x is None:
        return "—"
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    return repr(float(f"{x:.6g}"))


def _finite(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _add_row(table: Table, *cells: str, style: str = "") -> None:
    """Add a row of plain text (square brackets in names and units are not rich markup)."""
    table.add_row(*(escape(c) for c in cells), style=style)


def _print_json(payload: Any) -> None:
    print(json.dumps(payload, ensure_ascii=False, indent=2))


# ------------------------------------------------------------------------------ robots
def _robots(args: argparse.Namespace, console: Console) -> int:
    rows = []
    for name in pinarm.robots():
        info = catalog.info(name)
        try:
            robot = pinarm.load(name)
            sizes: dict[str, Any] = {"nq": robot.nq, "nv": robot.nv, "nu": robot.nu}
            problem = None
        except PinarmError as exc:
            sizes, problem = {"nq": None, "nv": None, "nu": None}, str(exc)
        row = {"name": name, **sizes, "source": info.source, "title": info.title}
        if problem is not None:
            row["error"] = problem
        rows.append(row)
    if args.json:
        _print_json(rows)
        return 0
    table = Table(title="pinarm robots")
    table.add_column("name", no_wrap=True)
    for column in ("nq", "nv", "nu"):
        table.add_column(column, justify="right", no_wrap=True)
    table.add_column("source", overflow="fold")
    table.add_column("title")
    for row in rows:
        _add_row(
            table,
            row["name"],
            *("—" if row[k] is None else str(row[k]) for k in ("nq", "nv", "nu")),
            row["source"],
            row.get("error", row["title"]),
            style="red" if "error" in row else "",
        )
    console.print(table)
    return 0


_PACKAGE_HELP = "a folder where package:// mesh URIs resolve (repeatable)"


# ------------------------------------------------------------------------------ info
def _joint_rows(robot: pinarm.Robot) -> list[dict[str, Any]]:
    try:
        urdf_types = {j.name: j.type for j in urdf_module.read(robot.info.urdf).robot.joints}
    except PinarmError:
        urdf_types = {}
    model = robot.model
    masses = robot.masses
    actuated = set(robot.actuated_joints)
    rows = []
    for jid in range(1, model.njoints):
        name = model.names[jid]
        iq, iv = model.idx_qs[jid], model.idx_vs[jid]
        scalar = model.nqs[jid] == 1 and model.nvs[jid] == 1
        rows.append(
            {
                "name": name,
                "type": urdf_types.get(name, model.joints[jid].shortname()),
                "actuated": name in actuated,
                "lower": _finite(model.lowerPositionLimit[iq]) if scalar else None,
                "upper": _finite(model.upperPositionLimit[iq]) if scalar else None,
                "effort": _finite(model.effortLimit[iv]) if model.nvs[jid] == 1 else None,
                "velocity": _finite(model.velocityLimit[iv]) if model.nvs[jid] == 1 else None,
                "mass": float(masses[jid - 1]),
            }
        )
    return rows


def _info(args: argparse.Namespace, console: Console) -> int:
    robot = pinarm.load(args.name, package_dirs=args.package_dir)
    info = robot.info
    joints = _joint_rows(robot)
    payload = {
        "name": robot.name,
        "title": info.title,
        "source": info.source,
        "section": info.section,
        "urdf": str(info.urdf),
        "nq": robot.nq,
        "nv": robot.nv,
        "nu": robot.nu,
        "gravity": robot.gravity.tolist(),
        "tip": robot.tip,
        "frames": list(robot.frame_names),
        "joints": joints,
        "masses": robot.masses.tolist(),
        "total_mass": float(robot.masses.sum()),
        "force_elements": [
            {"kind": f.kind, "joints": list(f.joints), "coefficient": f.coefficient}
            for f in robot.force_elements.specs
        ],
        "parameters": dict(info.parameters),
        "configurations": {k: list(v) for k, v in info.configurations.items()},
        "notes": info.notes,
    }
    if args.json:
        _print_json(payload)
        return 0
    title = f"{robot.name}: {info.title}" if info.title else robot.name
    summary = Table(title=escape(title), show_header=False)
    summary.add_column("", no_wrap=True)
    summary.add_column("", overflow="fold")
    _add_row(summary, "source", info.source)
    if info.section:
        _add_row(summary, "section", info.section)
    _add_row(summary, "URDF", str(info.urdf))
    _add_row(summary, "nq, nv, nu", f"{robot.nq}, {robot.nv}, {robot.nu}")
    _add_row(summary, "gravity [m/s²]", "(" + ", ".join(_num(g) for g in robot.gravity) + ")")
    _add_row(summary, "tip frame", robot.tip or "—")
    _add_row(summary, "frames", ", ".join(robot.frame_names))
    _add_row(summary, "masses [kg]", ", ".join(_num(m) for m in robot.masses))
    _add_row(summary, "total mass [kg]", _num(payload["total_mass"]))
    if info.parameters:
        parameters = ", ".join(f"{k} = {_num(v)}" for k, v in info.parameters.items())
        _add_row(summary, "parameters", parameters)
    if info.configurations:
        _add_row(summary, "configurations", ", ".join(info.configurations))
    console.print(summary)
    table = Table(title="joints (limits in rad or m, N m or N, rad/s or m/s)")
    table.add_column("joint", overflow="fold")
    table.add_column("type", no_wrap=True)
    for column in ("actuated", "lower", "upper", "effort", "velocity"):
        table.add_column(column, justify="right", no_wrap=True)
    table.add_column(escape("body mass [kg]"), justify="right", no_wrap=True)
    for j in joints:
        _add_row(
            table,
            j["name"],
            j["type"],
            "yes" if j["actuated"] else "no",
            *(_num(j[k]) for k in ("lower", "upper", "effort", "velocity", "mass")),
        )
    console.print(table)
    if robot.force_elements.specs:
        elements = Table(title="force elements (added to the dynamics)")
        elements.add_column("kind", no_wrap=True)
        elements.add_column("joints")
        elements.add_column("coefficient", justify="right", no_wrap=True)
        elements.add_column("unit")
        for f in robot.force_elements.specs:
            _add_row(elements, f.kind, ", ".join(f.joints), _num(f.coefficient), _UNITS[f.kind])
        console.print(elements)
    else:
        console.print("force elements: none")
    if info.notes:
        console.print("notes: " + escape(info.notes))
    return 0


# ------------------------------------------------------------------------------ check
def _check(args: argparse.Namespace, console: Console) -> int:
    target = args.target
    as_path = target.endswith(".urdf") or Path(target).is_file()
    certificate = None
    load_error = None
    if as_path:
        report = check_urdf(target, seed=args.seed, package_dirs=args.package_dir)
    else:
        info = catalog.info(target)  # UnknownNameError lists the close matches
        report = check_urdf(info.urdf, seed=args.seed, package_dirs=info.package_dirs)
        try:
            robot = pinarm.load(target)
        except PinarmError as exc:
            load_error = str(exc)
        else:
            certificate = certify(robot, n_states=args.states, seed=args.seed)
    ok = report.ok and load_error is None and (certificate is None or certificate.ok)
    if args.json:
        _print_json(
            {
                "target": target,
                "ok": ok,
                "urdf": report.to_json(),
                "certificate": None if certificate is None else certificate.to_json(),
                "load_error": load_error,
            }
        )
    else:
        console.print(report.table())
        if load_error is not None:
            console.print("[bold red]cannot load the robot:[/] " + escape(load_error))
        if certificate is not None:
            console.print(certificate.table())
        console.print("[green]OK[/]" if ok else "[bold red]FAILED[/]")
    return 0 if ok else 1


# ------------------------------------------------------------------------------ tour
def _tour(args: argparse.Namespace, console: Console) -> int:
    from pinarm.examples.tour import tour

    return tour(args.examples or None, args.json, args.out)


# ------------------------------------------------------------------------------ play
def _play(args: argparse.Namespace, console: Console) -> int:
    from pinarm.examples.tour import play_command, show_motion

    if args.file is not None:
        if args.motion is not None:
            raise InputError("--motion", "no --motion with --file", repr(args.motion))
        robot = pinarm.load(args.example, package_dirs=args.package_dir)
        trajectory = _motion_file(Path(args.file), robot)
        return show_motion(
            robot,
            trajectory,
            f"{args.file} on {robot.name}",
            speed=args.speed,
            open_browser=args.open,
            html=args.html,
            host=args.host,
            console=console,
            meshes=not args.no_meshes,
        )
    if args.package_dir is not None:
        raise InputError("--package-dir", "--package-dir with --file ROBOT", repr(args.package_dir))
    return play_command(
        args.example,
        motion=args.motion,
        speed=args.speed,
        open_browser=args.open,
        html=args.html,
        host=args.host,
        console=console,
        meshes=not args.no_meshes,
    )


def _motion_file(path: Path, robot: pinarm.Robot) -> Trajectory:
    """The motion of a ``.npz`` (:meth:`Trajectory.save`) or ``.csv`` (:meth:`Trajectory.to_csv`,
    or logged samples with a header) file, for ``robot``."""
    from pinarm.sim import Trajectory

    if path.suffix == ".npz":
        return Trajectory.load(path, robot=robot)
    if path.suffix == ".csv":
        return Trajectory.read_csv(path, robot=robot)
    raise InputError("--file", "a .npz or .csv motion file", str(path))


# ------------------------------------------------------------------------------ bench
def _benchmarks_folder() -> Path:
    """The ``benchmarks/`` folder of the source checkout pinarm runs from; PinarmError when
    pinarm is installed from a wheel (which carries no benchmarks)."""
    root = Path(pinarm.__file__).resolve().parent.parent
    folder = root / "benchmarks"
    if not (folder / "run.py").is_file():
        raise PinarmError(
            "pinarm bench needs a source checkout of pinarm (an installed wheel carries no "
            f"benchmarks): there is no benchmarks/run.py beside {root / 'pinarm'}; clone the "
            "repository, `pip install -e .` there and run `pinarm bench` (or `make bench`)"
        )
    return folder


def _bench(args: argparse.Namespace, console: Console) -> int:
    folder = _benchmarks_folder()
    argv = ["--quick"] if args.quick else []
    for name in args.only or []:
        argv += ["--only", name]
    if args.out is not None:
        argv += ["--out", str(args.out)]
    if args.update_results:
        argv.append("--update-results")
    # The checkout's benchmarks package in a process of its own (-P: not a `benchmarks` folder
    # of the current directory), so that this process's import path stays as it is.
    path = os.pathsep.join(filter(None, [str(folder.parent), os.environ.get("PYTHONPATH")]))
    command = [sys.executable, "-P", "-m", "benchmarks.run", *argv]
    return subprocess.run(command, env={**os.environ, "PYTHONPATH": path}, check=False).returncode


# ------------------------------------------------------------------------------ derive
def _derive(args: argparse.Namespace, console: Console) -> int:
    from pinarm.symbolic import derive_command

    print(derive_command(args.name, latex=args.latex), end="")
    return 0


# ------------------------------------------------------------------------------ main
def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


MAX_STATES = 100_000
"""Most random states of ``pinarm check --states`` (about 1 ms each for a 7-joint arm: 100 s)."""


def _state_count(text: str) -> int:
    value = _positive_int(text)
    if value > MAX_STATES:
        raise argparse.ArgumentTypeError(
            f"expected at most {MAX_STATES} states (about {value * 1e-3:.3g} s at 1 ms a state), "
            f"got {value}"
        )
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pinarm",
        description="Robot arm models and controllers on Pinocchio, checked against their "
        "textbooks.",
    )
    parser.add_argument("--version", action="version", version=f"pinarm {pinarm.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    robots = sub.add_parser("robots", help="list the robots pinarm loads by name")
    robots.add_argument("--json", action="store_true", help="print JSON instead of a table")
    robots.set_defaults(run=_robots)

    info = sub.add_parser("info", help="joints, sizes, masses, gravity and metadata of a robot")
    info.add_argument("name", help="a robot name (see `pinarm robots`) or a URDF path")
    info.add_argument("--json", action="store_true", help="print JSON instead of tables")
    info.add_argument("--package-dir", action="append", metavar="DIR", help=_PACKAGE_HELP)
    info.set_defaults(run=_info)

    check = sub.add_parser(
        "check",
        help="check a URDF file; for a robot name, also certify its dynamics",
        description="A URDF path: parse errors, inertia, masses, joint limits and forward "
        "kinematics of yourdfpy against Pinocchio. A robot name: the same on its URDF, and a "
        "certificate of its dynamics (M SPD, Ṁ − 2C skew, identities, energy balance). Exit "
        "status 1 when there are errors or failed properties.",
    )
    check.add_argument("target", metavar="FILE.urdf|NAME")
    check.add_argument(
        "--states",
        type=_state_count,
        default=100,
        help=f"random states for the certificate (at most {MAX_STATES})",
    )
    check.add_argument("--seed", type=int, default=0, help="seed of the random states")
    check.add_argument("--json", action="store_true", help="print JSON instead of tables")
    check.add_argument("--package-dir", action="append", metavar="DIR", help=_PACKAGE_HELP)
    check.set_defaults(run=_check)

    tour = sub.add_parser("tour", help="run the worked examples of the sources")
    tour.add_argument("--json", action="store_true", help="print one JSON object")
    tour.add_argument("--out", metavar="DIR", help="also write results.json and figures there")
    tour.add_argument("examples", nargs="*", metavar="EXAMPLE", help="example keys (default: all)")
    tour.set_defaults(run=_tour)

    play = sub.add_parser(
        "play",
        help="play a worked example's motion in meshcat (prints the viewer's URL)",
    )
    play.add_argument(
        "example",
        metavar="EXAMPLE|ROBOT",
        help="an example key (see `pinarm tour`); with --file, the robot (a name or a URDF)",
    )
    play.add_argument(
        "--file", metavar="FILE", help="play a saved motion (.npz or .csv) of ROBOT instead"
    )
    play.add_argument("--motion", help="which of the example's motions (default: the first)")
    play.add_argument("--speed", type=float, default=1.0, help="playback speed factor")
    play.add_argument("--open", action="store_true", help="open the viewer in a browser")
    play.add_argument("--html", metavar="FILE", help="write a self-contained HTML file instead")
    play.add_argument(
        "--host",
        default="127.0.0.1",
        help="address the viewer listens on (default 127.0.0.1: this machine only)",
    )
    play.add_argument(
        "--package-dir",
        action="append",
        metavar="DIR",
        help=_PACKAGE_HELP + "; with --file",
    )
    play.add_argument(
        "--no-meshes",
        action="store_true",
        help="draw the robot without its meshes (joints and links as lines)",
    )
    play.set_defaults(run=_play)

    bench = sub.add_parser(
        "bench",
        help="time Pinocchio, pinarm, the closed forms and the peers; write the results and "
        "RESULTS.md into --out DIR (default: a new folder here); needs a source checkout "
        "(not in an installed wheel)",
        description="Run the benchmarks of a source checkout of pinarm (its benchmarks/ "
        "folder; an installed wheel carries none).",
    )
    bench.add_argument("--quick", action="store_true", help="a short run (under a minute)")
    bench.add_argument("--only", action="append", metavar="NAME", help="run only this benchmark")
    where = bench.add_mutually_exclusive_group()
    where.add_argument(
        "--out", type=Path, help="results folder (default: ./pinarm-bench-<time>, created)"
    )
    where.add_argument(
        "--update-results",
        action="store_true",
        help="rewrite the tracked benchmarks/results/ and benchmarks/RESULTS.md",
    )
    bench.set_defaults(run=_bench)

    derive = sub.add_parser(
        "derive",
        help="derive M, C, g and the Euler–Lagrange equations symbolically (sympy)",
        description="Lagrange's equations of a robot with revolute and prismatic joints "
        "(up to 6), with its link parameters as symbols and their values listed.",
    )
    derive.add_argument("name", help="a robot name (see `pinarm robots`) or a URDF path")
    derive.add_argument("--latex", action="store_true", help="print LaTeX instead of text")
    derive.set_defaults(run=_derive)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``pinarm`` command with ``argv`` (default: ``sys.argv[1:]``); return the status."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors (status 2)
        return exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 2
    console = Console(highlight=False)
    if not console.is_terminal:  # piped or captured: do not squeeze tables into 80 columns
        console.width = max(console.width, 120)
    try:
        return args.run(args, console)
    except PinarmError as exc:
        print(f"pinarm: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
