"""The result container of a worked example: rows of (quantity, pinarm's value, printed value).

Every row that has a printed value is judged: ``agrees`` when pinarm's value rounds to the
printed one (within the printed precision), otherwise ``erratum`` — the source's number is wrong
and pinarm's, computed by two independent routes, replaces it. Rows without a printed value are
``computed``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pinarm.errors import InputError

if TYPE_CHECKING:
    from pinarm.sim import Trajectory

__all__ = [
    "Motion",
    "Report",
    "Row",
    "compare",
    "computed",
    "matches_printed",
    "save_trajectories",
    "tip_positions",
]


@dataclass(frozen=True)
class Row:
    """One quantity of a worked example.

    Attributes:
        quantity: what it is, with its unit (``"τ [N m]"``).
        value: pinarm's value (float, list or nested list).
        printed: the source's printed value, or None when the source prints none.
        verdict: ``"agrees"``, ``"erratum"`` or ``"computed"``.
        note: how the value was obtained or why the printed one is wrong.
    """

    quantity: str
    value: Any
    printed: Any = None
    verdict: str = "computed"
    note: str = ""


@dataclass(frozen=True)
class Motion:
    """A simulated motion a worked example shows; the tour plays it and plots it.

    Attributes:
        name: a short file-name-safe label (``"tracking"``); the tour writes ``KEY/NAME.html``
            (the playback) and ``KEY/NAME_*.png`` (standard figures).
        robot: the robot's name for :func:`pinarm.load` (or a URDF path); only its kinematics
            and visuals are used.
        trajectory: the :class:`pinarm.sim.Trajectory`, or the path of the ``.npz`` file that
            :meth:`~pinarm.sim.Trajectory.save` wrote (relative paths: to the example's folder).
        title: one line shown over the playback.
        desired_q: desired configurations at the trajectory's times [rad, m], shape (N, nq):
            the joint tracking error figure.
        desired_tip: the desired tip path [m], shape (M, 3): drawn in the playback and the tip
            path figure; with M = N (the trajectory's times) also the task error figure.
        slot: two end points of a slot or guide [m], shape (2, 3).
        force: a force at the tip [N], shape (N, 3), one row per trajectory sample: drawn as an
            arrow.
    """

    name: str
    robot: str
    trajectory: Any
    title: str = ""
    desired_q: Any = None
    desired_tip: Any = None
    slot: Any = None
    force: Any = None

    def to_json(self) -> dict[str, Any]:
        """The motion's name, robot, title and trajectory file (None when held in memory)."""
        trajectory = self.trajectory
        where = str(trajectory) if isinstance(trajectory, str | os.PathLike) else None
        return {
            "name": self.name,
            "robot": str(self.robot),
            "title": self.title,
            "trajectory": where,
        }


@dataclass(frozen=True)
class Report:
    """A worked example's result.

    Attributes:
        key: the tour key (``"planar_2r_computed_torque"``).
        title: one line.
        source: document and section.
        rows: the quantities.
        checks: named boolean checks the example asserts about itself (two routes agree...).
        figures: paths of figures written, if any (absolute, or relative to the example's
            folder).
        motions: simulated motions to play and plot (:class:`Motion`), if any.
    """

    key: str
    title: str
    source: str
    rows: tuple[Row, ...]
    checks: dict[str, bool] = field(default_factory=dict)
    figures: tuple[str, ...] = ()
    motions: tuple[Motion, ...] = ()

    @property
    def errata(self) -> tuple[Row, ...]:
        """The rows whose printed value is wrong."""
        return tuple(r for r in self.rows if r.verdict == "erratum")

    @property
    def ok(self) -> bool:
        """All self-checks passed."""
        return all(self.checks.values())

    def to_json(self) -> dict[str, Any]:
        """The report as plain JSON types: what ``pinarm tour --json`` prints per example."""
        return {
            "title": self.title,
            "source": self.source,
            "rows": [
                {
                    "quantity": r.quantity,
                    "value": _plain(r.value),
                    "printed": _plain(r.printed),
                    "verdict": r.verdict,
                    "note": r.note,
                }
                for r in self.rows
            ],
            "errata": len(self.errata),
            "checks": {name: bool(ok) for name, ok in self.checks.items()},
            "ok": self.ok,
            "figures": [str(f) for f in self.figures],
            "motions": [m.to_json() for m in self.motions],
        }


def save_trajectories(out: str | os.PathLike[str] | None, **trajectories: Any) -> None:
    """Write each trajectory to ``out/NAME.npz`` with its ``save`` method (nothing when ``out`` is
    None): the files a :class:`Motion` may name, e.g. ``save_trajectories(out, tracking=t)``."""
    if out is None:
        return
    folder = Path(out)
    for name, trajectory in trajectories.items():
        trajectory.save(folder / f"{name}.npz")


def tip_positions(trajectory: Trajectory) -> np.ndarray:
    """The trajectory's tip positions [m], shape (N, 3), for the examples' arms (which have a
    tip frame): a robot without one is a mistake of the example, not of its user."""
    if trajectory.tip is None:
        raise InputError("trajectory", "a motion of a robot with a tip frame", "no tip positions")
    return trajectory.tip


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _decimals(text: str) -> int:
    return len(text.split(".")[1]) if "." in text else 0


def matches_printed(value: Any, printed: Any) -> bool:
    """True when every entry of ``value`` rounds to the printed entry at its printed precision.

    Printed entries are strings (``"231.96"``) so that their precision is known; a value agrees
    when it lies within half a unit of the last printed digit (plus a 1e-9 relative slack).
    """
    values = np.atleast_1d(np.asarray(value, dtype=float)).ravel()
    printed_flat = np.atleast_1d(np.asarray(printed, dtype=object)).ravel()
    if values.size != printed_flat.size:
        return False
    for v, p in zip(values, printed_flat, strict=True):
        text = str(p)
        target = float(text)
        half_unit = 0.5 * 10.0 ** (-_decimals(text))
        if not math.isclose(v, target, rel_tol=1e-9, abs_tol=half_unit * (1 + 1e-9)):
            return False
    return True


def compare(quantity: str, value: Any, printed: Any, note: str = "") -> Row:
    """A row judged against the printed value (strings, to keep the printed precision)."""
    verdict = "agrees" if matches_printed(value, printed) else "erratum"
    return Row(quantity, _plain(np.asarray(value)), _plain(printed), verdict, note)


def computed(quantity: str, value: Any, note: str = "") -> Row:
    """A row with no printed counterpart."""
    if isinstance(value, np.ndarray | list | tuple):
        value = _plain(np.asarray(value))
    return Row(quantity, _plain(value), None, "computed", note)
