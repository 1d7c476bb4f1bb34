"""Figures of motions and of their analysis, saved as PNG files.

Every function takes arrays (or a :class:`~pinarm.sim.Trajectory`), writes one PNG and returns
a :class:`SavedFigure` ``(path, figure)``: the path written and the matplotlib ``Figure`` (for
tests to inspect its labels). Figures are drawn on matplotlib's Agg canvas without pyplot: no
window opens, no global state changes and nothing needs closing.

Units follow the package: angles [rad], lengths [m], time [s], efforts [N m] (revolute) or [N]
(prismatic), energy [J], power [W]; eigenvalues and poles [1/s] (their imaginary parts [rad/s]);
ratios [-].
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import DependencyError, InputError
from pinarm.files import writer
from pinarm.robot import Robot
from pinarm.sim.trajectory import Trajectory
from pinarm.validation import array, describe

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "SavedFigure",
    "eigenvalues",
    "energy",
    "joint_positions",
    "joint_tracking",
    "lyapunov",
    "phase_portrait",
    "root_locus",
    "singular_values",
    "task_tracking",
    "tip_path",
    "torques",
]

DPI = 100
SIZE = (6.4, 4.2)  # [in]: 640 × 420 px


class SavedFigure(NamedTuple):
    """A figure written to disk.

    Attributes:
        path: the PNG file.
        figure: the matplotlib ``Figure`` (``figure.axes[i].get_xlabel()``...).
    """

    path: Path
    figure: Figure


def _figure(rows: int = 1, columns: int = 1, size: tuple[float, float] = SIZE) -> Figure:
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - matplotlib is a dependency of pinarm
        raise DependencyError(
            f"figures need matplotlib ({exc}); install it with `pip install matplotlib`"
        ) from exc
    figure = Figure(figsize=size, dpi=DPI, layout="constrained")
    figure.subplots(rows, columns, squeeze=False)
    return figure


def _save(figure: Figure, path: str | Path) -> SavedFigure:
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise InputError("path", "a file name ending in .png", str(path))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with writer(path) as fh:
            figure.savefig(fh, format="png", dpi=DPI)
    except OSError as exc:
        raise InputError("path", "a writable file path", str(path), str(exc)) from None
    return SavedFigure(path, figure)


def _array(x: ArrayLike, name: str, ndim: int) -> NDArray[np.float64]:
    arr = array(x, ndim, name)
    if arr.size == 0:
        raise InputError(name, "a non-empty array", describe(x))
    if not np.isfinite(arr).all():
        raise InputError(name, "finite values", "an array with NaN or inf")
    return arr


def _trajectory(trajectory: Any) -> Trajectory:
    if not isinstance(trajectory, Trajectory):
        raise InputError("trajectory", "a pinarm.sim.Trajectory", describe(trajectory))
    if len(trajectory) == 0:
        raise InputError("trajectory", "at least one sample", "an empty trajectory")
    return trajectory


def _coordinates(robot: Robot | None, n: int, kind: str) -> list[tuple[str, str]]:
    """(label, unit) of each coordinate: joint names and rad or m; efforts N m or N."""
    if robot is None:
        unit = {"q": "rad", "tau": "N m"}[kind]
        return [(f"{kind}{i + 1}", unit) for i in range(n)]
    model = robot.model
    labels = []
    names = robot.actuated_joints if kind == "tau" else robot.joint_names
    for name in names:
        jid = model.getJointId(name)
        short = model.joints[jid].shortname()
        prismatic = re.fullmatch(r"JointModel(P[XYZ]|Prismatic\w*)", short) is not None
        units = ("N", "N m") if kind == "tau" else ("m", "rad")
        unit = units[0] if prismatic else units[1]
        for i in range(model.nvs[jid]):
            suffix = f"[{i}]" if model.nvs[jid] > 1 else ""
            labels.append((f"{name}{suffix}", unit))
    if len(labels) != n:
        return _coordinates(None, n, kind)
    return labels


def _units(labels: list[tuple[str, str]]) -> str:
    units = sorted({u for _, u in labels}, key=["rad", "m", "N m", "N"].index)
    return ", ".join(units)


def _title(figure: Figure, title: str | None) -> None:
    if title:
        figure.suptitle(title, fontsize=11)


def _log_norm(ax: Axes, t: np.ndarray, values: np.ndarray, label: str) -> None:
    norm = np.linalg.norm(values, axis=1)
    positive = norm > 0
    if positive.any():
        ax.semilogy(t[positive], norm[positive], color="black", lw=1.2)
    else:
        ax.plot(t, norm, color="black", lw=1.2)
    ax.set_ylabel(label)
    ax.set_xlabel("t [s]")
    ax.grid(True, which="both", alpha=0.3)


# ------------------------------------------------------------------------- motions
def joint_tracking(
    trajectory: Trajectory,
    q_desired: ArrayLike,
    path: str | Path,
    *,
    robot: Robot | None = None,
    title: str | None = "Joint tracking error",
) -> SavedFigure:
    """Joint error e = q_d − q against time, per joint and its norm on a log scale.

    Args:
        trajectory: the motion (t [s], q).
        q_desired: desired configurations at the trajectory's times [rad, m], shape (N, nq)
            (a vector space: e = q_d − q row by row).
        path: the PNG to write.
        robot: names the joints and gives their units (rad or m).
    """
    trajectory = _trajectory(trajectory)
    q_desired = _array(q_desired, "q_desired", 2)
    if q_desired.shape != trajectory.q.shape:
        raise InputError(
            "q_desired", f"shape {trajectory.q.shape} (one row per sample)", describe(q_desired)
        )
    error = q_desired - trajectory.q
    labels = _coordinates(robot, error.shape[1], "q")
    figure = _figure(2, 1, (6.4, 5.2))
    top, bottom = figure.axes
    for i, (name, unit) in enumerate(labels):
        top.plot(trajectory.t, error[:, i], label=f"{name} [{unit}]")
    top.axhline(0.0, color="gray", lw=0.6)
    top.set_xlabel("t [s]")
    top.set_ylabel(f"e = q_d − q [{_units(labels)}]")
    top.legend(fontsize=8)
    top.grid(True, alpha=0.3)
    _log_norm(bottom, trajectory.t, error, f"‖e‖ [{_units(labels)}]")
    _title(figure, title)
    return _save(figure, path)


def joint_positions(
    trajectories: Trajectory | Mapping[str, Trajectory],
    path: str | Path,
    *,
    desired: ArrayLike | None = None,
    robot: Robot | None = None,
    joints: Sequence[int] | None = None,
    ylim: tuple[float, float] | None = None,
    title: str | None = "Joint positions",
) -> SavedFigure:
    """Joint coordinates q(t) against the desired q_d(t), and |q_d − q| on a log scale.

    Args:
        trajectories: the motion, or several by label (``{"τ_d derived": a, "printed": b}``).
        desired: desired configurations [rad, m], shape (N, nq) at the trajectories' times (all
            then have N samples), or shape (nq,) for a set-point; drawn dashed. Without it, one
            panel of q(t).
        robot: names the joints and gives their units (rad or m).
        joints: indices of the coordinates drawn (default: all).
        ylim: the q window [rad, m] (default: all of every motion), for a motion that diverges:
            each q(t) is drawn until it leaves the window (the error panel shows all of it).
    """
    if ylim is not None and not (
        len(ylim) == 2 and np.all(np.isfinite(ylim)) and ylim[0] < ylim[1]
    ):
        raise InputError("ylim", "an increasing (low, high) pair", describe(ylim))
    runs = (
        {"": _trajectory(trajectories)}
        if isinstance(trajectories, Trajectory)
        else {str(k): _trajectory(v) for k, v in dict(trajectories).items()}
    )
    if not runs:
        raise InputError("trajectories", "a Trajectory or a mapping of them", "an empty mapping")
    nq = {traj.nq for traj in runs.values()}
    if len(nq) != 1:
        raise InputError("trajectories", "motions of the same robot (one nq)", describe(nq))
    n = nq.pop()
    labels = _coordinates(robot, n, "q")
    chosen = list(range(n)) if joints is None else [int(j) for j in joints]
    if not chosen or any(not 0 <= j < n for j in chosen):
        raise InputError("joints", f"indices in 0…{n - 1}", describe(joints))
    targets: dict[str, np.ndarray] = {}
    if desired is not None:
        d = _array(desired, "desired", 1 if np.ndim(desired) == 1 else 2)
        for name, traj in runs.items():
            if d.shape == (n,):
                targets[name] = np.tile(d, (len(traj), 1))
            elif d.shape == traj.q.shape:
                targets[name] = d
            else:
                raise InputError(
                    "desired",
                    f"shape {traj.q.shape} (one row per sample) or ({n},)",
                    describe(desired),
                )
    units = _units([labels[j] for j in chosen])
    figure = _figure(2, 1, (6.4, 5.2)) if targets else _figure()
    top = figure.axes[0]
    k = 0
    for name, traj in runs.items():
        for j in chosen:
            joint, unit = labels[j]
            color = f"C{k % 10}"
            k += 1
            label = f"{name}: {joint} [{unit}]" if name else f"{joint} [{unit}]"
            shown = len(traj)
            if ylim is not None:  # up to (and with) the first sample outside the window
                outside = (traj.q[:, j] < ylim[0]) | (traj.q[:, j] > ylim[1])
                shown = int(np.argmax(outside)) + 1 if outside.any() else shown
            top.plot(traj.t[:shown], traj.q[:shown, j], color=color, lw=1.3, label=label)
            if targets:
                error = np.abs(targets[name][:, j] - traj.q[:, j])
                positive = error > 0
                figure.axes[1].semilogy(
                    traj.t[positive], error[positive], color=color, lw=1.2, label=label
                )
    if targets:
        # The desired coordinates, once per joint (a set-point, or the shared time series).
        longest = max(runs, key=lambda name: runs[name].t[-1])
        for j in chosen:
            joint, unit = labels[j]
            top.plot(
                runs[longest].t,
                targets[longest][:, j],
                "--",
                color="black",
                lw=1.0,
                label=f"desired {joint} [{unit}]",
            )
    if ylim is not None:
        top.set_ylim(*ylim)
    top.set_xlabel("t [s]")
    top.set_ylabel(f"q [{units}]")
    top.legend(fontsize=8)
    top.grid(True, alpha=0.3)
    if targets:
        bottom = figure.axes[1]
        bottom.set_xlabel("t [s]")
        bottom.set_ylabel(f"|q_d − q| [{units}]")
        bottom.grid(True, which="both", alpha=0.3)
        if bottom.get_legend_handles_labels()[0] and len(runs) * len(chosen) > 1:
            bottom.legend(fontsize=8)
    _title(figure, title)
    return _save(figure, path)


def lyapunov(
    runs: Mapping[str, Any],
    path: str | Path,
    *,
    log: bool = False,
    ylabel: str = "V [J]",
    title: str | None = "Lyapunov function along the motion",
) -> SavedFigure:
    """V(t) [J] along simulated motions and, below, V̇(t) [W] (the direct method: V̇ ≤ 0).

    Args:
        runs: by label, a :class:`~pinarm.analysis.LyapunovTrace` (fields t, V, Vdot) or a tuple
            ``(t, V)`` or ``(t, V, Vdot)`` of arrays of shape (N,).
        log: V on a log scale (its positive samples; for V relative to its minimum), and the
            dissipated power −V̇ on a log scale (its positive samples; the legend gives max V̇,
            which is ≤ 0 for a Lyapunov function).
        ylabel: the V axis's label with its unit (``"V − V(x_e) [J]"``).
    """
    series: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray | None]] = {}
    for name, run in dict(runs).items():
        if hasattr(run, "t") and hasattr(run, "V"):
            parts = (run.t, run.V, getattr(run, "Vdot", None))
        elif isinstance(run, tuple | list) and len(run) in (2, 3):
            parts = (run[0], run[1], run[2] if len(run) == 3 else None)
        else:
            raise InputError(
                f"runs[{name!r}]", "a LyapunovTrace or a tuple (t, V[, Vdot])", describe(run)
            )
        t = _array(parts[0], f"runs[{name!r}].t", 1)
        V = _array(parts[1], f"runs[{name!r}].V", 1)
        Vdot = None if parts[2] is None else _array(parts[2], f"runs[{name!r}].Vdot", 1)
        if V.shape != t.shape or (Vdot is not None and Vdot.shape != t.shape):
            raise InputError(f"runs[{name!r}]", f"V and V̇ of shape {t.shape}", describe(V))
        series[str(name)] = (t, V, Vdot)
    if not series:
        raise InputError("runs", "at least one motion", "an empty mapping")
    with_rate = any(vd is not None for _, _, vd in series.values())
    figure = _figure(2, 1, (6.4, 5.2)) if with_rate else _figure()
    top = figure.axes[0]
    for k, (name, (t, V, Vdot)) in enumerate(series.items()):
        color = f"C{k % 10}"
        if log:
            positive = V > 0
            top.semilogy(t[positive], V[positive], color=color, lw=1.3, label=name)
        else:
            top.plot(t, V, color=color, lw=1.3, label=name)
        if Vdot is not None:
            top_rate = float(Vdot.max()) + 0.0  # no "-0"
            label = f"{name}: max V̇ = {top_rate:.2g} W"
            if log:
                dissipating = Vdot < 0
                figure.axes[1].semilogy(
                    t[dissipating], -Vdot[dissipating], color=color, lw=0.8, label=label
                )
            else:
                figure.axes[1].plot(t, Vdot, color=color, lw=1.1, label=label)
    top.set_xlabel("t [s]")
    top.set_ylabel(ylabel)
    top.grid(True, which="both", alpha=0.3)
    if len(series) > 1:
        top.legend(fontsize=8)
    if with_rate:
        bottom = figure.axes[1]
        if not log:
            bottom.axhline(0.0, color="gray", lw=0.6)
        bottom.set_xlabel("t [s]")
        bottom.set_ylabel("−V̇ [W]" if log else "V̇ [W]")
        bottom.grid(True, which="both" if log else "major", alpha=0.3)
        bottom.legend(fontsize=8)
    _title(figure, title)
    return _save(figure, path)


def task_tracking(
    t: Any,
    tip: ArrayLike,
    tip_desired: ArrayLike,
    path: str | Path,
    *,
    title: str | None = "Task (tip) tracking error",
) -> SavedFigure:
    """Tip position error e = p_d − p [m] against time, per axis and its norm (log scale).

    Args:
        t: times [s], shape (N,).
        tip: tip positions [m], shape (N, 3).
        tip_desired: desired tip positions at the same times [m], shape (N, 3).
    """
    t = _array(t, "t", 1)
    tip = _array(tip, "tip", 2)
    tip_desired = _array(tip_desired, "tip_desired", 2)
    if tip.shape != (len(t), 3):
        raise InputError("tip", f"shape ({len(t)}, 3)", describe(tip))
    if tip_desired.shape != tip.shape:
        raise InputError("tip_desired", f"shape {tip.shape}", describe(tip_desired))
    error = tip_desired - tip
    figure = _figure(2, 1, (6.4, 5.2))
    top, bottom = figure.axes
    for i, axis in enumerate("xyz"):
        if np.ptp(error[:, i]) > 0 or abs(error[0, i]) > 0:
            top.plot(t, error[:, i], label=f"e_{axis}")
    top.axhline(0.0, color="gray", lw=0.6)
    top.set_xlabel("t [s]")
    top.set_ylabel("e = p_d − p [m]")
    if top.get_legend_handles_labels()[0]:
        top.legend(fontsize=8)
    top.grid(True, alpha=0.3)
    _log_norm(bottom, t, error, "‖e‖ [m]")
    _title(figure, title)
    return _save(figure, path)


def torques(
    trajectory: Trajectory,
    path: str | Path,
    *,
    robot: Robot | None = None,
    title: str | None = "Actuator efforts",
) -> SavedFigure:
    """Actuator efforts τ against time [N m] (revolute) or [N] (prismatic)."""
    trajectory = _trajectory(trajectory)
    labels = _coordinates(robot, trajectory.nu, "tau")
    figure = _figure()
    (ax,) = figure.axes
    for i, (name, unit) in enumerate(labels):
        ax.plot(trajectory.t, trajectory.tau[:, i], label=f"{name} [{unit}]")
    ax.axhline(0.0, color="gray", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"τ [{_units(labels)}]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    _title(figure, title)
    return _save(figure, path)


def energy(
    trajectory: Trajectory,
    path: str | Path,
    *,
    title: str | None = "Mechanical energy",
) -> SavedFigure:
    """Total energy E = T + V against time [J], and its change E − E(0) [J]."""
    trajectory = _trajectory(trajectory)
    t, e = trajectory.t, trajectory.energy
    if e is None:
        raise InputError("trajectory", "a trajectory with energies", "energy=None")
    figure = _figure(2, 1, (6.4, 5.0))
    top, bottom = figure.axes
    top.plot(t, e, color="tab:blue")
    # A conserved energy: no offset notation ("1e−11 − 4.5e1") and a readable window around
    # it; the lower panel shows the drift.
    top.ticklabel_format(axis="y", useOffset=False)
    scale = max(float(np.abs(e).max()), 1.0)
    if np.ptp(e) <= 1e-6 * scale:
        middle, pad = float(np.mean(e)), 0.05 * scale
        top.set_ylim(middle - pad, middle + pad)
    top.set_xlabel("t [s]")
    top.set_ylabel("E = T + V [J]")
    top.grid(True, alpha=0.3)
    bottom.plot(t, e - e[0], color="tab:red")
    bottom.axhline(0.0, color="gray", lw=0.6)
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel("E − E(0) [J]")
    bottom.grid(True, alpha=0.3)
    _title(figure, title)
    return _save(figure, path)


def _plane(points: np.ndarray) -> tuple[int, int]:
    spread = np.ptp(points, axis=0)
    first, second = sorted(np.argsort(spread)[::-1][:2].tolist())
    return first, second


def tip_path(
    tip: ArrayLike,
    path: str | Path,
    *,
    desired: ArrayLike | None = None,
    slot: Any = None,
    plane: str | None = None,
    title: str | None = "Tip path",
) -> SavedFigure:
    """The tip's path against the desired one, projected on a coordinate plane [m].

    Args:
        tip: tip positions [m], shape (N, 3).
        desired: the desired path [m], shape (M, 3), drawn dashed.
        slot: two end points of a slot or guide [m], shape (2, 3).
        plane: ``"xy"``, ``"xz"`` or ``"yz"``; default: the two axes along which the paths
            extend most.
    """
    tip = _array(tip, "tip", 2)
    if tip.shape[1] != 3:
        raise InputError("tip", "shape (N, 3)", describe(tip))
    everything = [tip]
    if desired is not None:
        desired = _array(desired, "desired", 2)
        if desired.shape[1] != 3:
            raise InputError("desired", "shape (M, 3)", describe(desired))
        everything.append(desired)
    if slot is not None:
        slot = _array(slot, "slot", 2)
        if slot.shape != (2, 3):
            raise InputError("slot", "shape (2, 3)", describe(slot))
        everything.append(slot)
    if plane is None:
        i, j = _plane(np.concatenate(everything))
    elif plane in ("xy", "xz", "yz"):
        i, j = "xyz".index(plane[0]), "xyz".index(plane[1])
    else:
        raise InputError("plane", "'xy', 'xz', 'yz' or None", describe(plane))
    figure = _figure(size=(5.6, 5.0))
    (ax,) = figure.axes
    if slot is not None:
        ax.plot(slot[:, i], slot[:, j], color="0.3", lw=4, alpha=0.35, label="slot")
    if desired is not None:
        ax.plot(desired[:, i], desired[:, j], "--", color="tab:green", lw=1.5, label="desired")
    ax.plot(tip[:, i], tip[:, j], color="tab:orange", lw=1.5, label="tip")
    ax.plot(tip[0, i], tip[0, j], "o", color="tab:orange", ms=5, label="start")
    ax.plot(tip[-1, i], tip[-1, j], "s", color="tab:orange", ms=5, label="end")
    ax.set_xlabel(f"{'xyz'[i]} [m]")
    ax.set_ylabel(f"{'xyz'[j]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    _title(figure, title)
    return _save(figure, path)


# ------------------------------------------------------------------------ analysis
def _complex(x: ArrayLike, name: str) -> NDArray[np.complex128]:
    try:
        arr = np.atleast_1d(np.array(x, dtype=np.complex128)).ravel()
    except (TypeError, ValueError):
        raise InputError(name, "complex numbers", describe(x)) from None
    if arr.size == 0 or not np.isfinite(arr).all():
        raise InputError(name, "finite complex numbers", describe(x))
    return arr


def _complex_plane(
    ax: Axes,
    points: np.ndarray,
    variable: str,
    xlim: tuple[float, float] | None = None,
    ylim: tuple[float, float] | None = None,
) -> None:
    """Axes of the complex plane around ``points`` (and the origin), or the window given; the
    right half shaded."""
    re = np.concatenate([points.real, [0.0]])
    im = np.concatenate([points.imag, [0.0]])
    span_re, span_im = float(np.ptp(re)), float(np.ptp(im))
    span = max(span_re, span_im, 1e-3)
    pad_re = 0.15 * max(span_re, 0.25 * span)
    pad_im = 0.15 * max(span_im, 0.25 * span)
    ax.set_xlim(*(xlim or (re.min() - pad_re, re.max() + pad_re)))
    ax.set_ylim(*(ylim or (im.min() - pad_im, im.max() + pad_im)))
    right = ax.get_xlim()[1]
    if right > 0:
        ax.axvspan(0, right, color="tab:red", alpha=0.06, lw=0)
    ax.axhline(0.0, color="gray", lw=0.6)
    ax.axvline(0.0, color="gray", lw=0.8)
    ax.set_xlabel(f"Re {variable} [1/s]")
    ax.set_ylabel(f"Im {variable} [rad/s]")
    ax.grid(True, alpha=0.3)


def eigenvalues(
    values: ArrayLike | None,
    path: str | Path,
    *,
    labels: Mapping[str, Any] | None = None,
    title: str | None = "Eigenvalues",
) -> SavedFigure:
    """Eigenvalues λ in the complex plane (the right half-plane, unstable, shaded).

    Args:
        values: eigenvalues [1/s], any shape of complex numbers; or None with ``labels``.
        labels: several sets drawn with a legend, ``{"undamped": λ1, "damped": λ2}``.
    """
    sets: dict[str, np.ndarray] = {}
    if values is not None:
        sets["λ"] = _complex(values, "values")
    for name, vals in (labels or {}).items():
        sets[str(name)] = _complex(vals, f"labels[{name!r}]")
    if not sets:
        raise InputError("values", "eigenvalues (or labels with sets of them)", "nothing")
    figure = _figure(size=(5.6, 4.6))
    (ax,) = figure.axes
    markers = "xo+sd^v"
    for k, (name, vals) in enumerate(sets.items()):
        ax.plot(
            vals.real,
            vals.imag,
            markers[k % len(markers)],
            ms=8,
            mew=2,
            label=name,
            fillstyle="none",
        )
    _complex_plane(ax, np.concatenate(list(sets.values())), "λ")
    if len(sets) > 1:
        ax.legend(fontsize=8)
    _title(figure, title)
    return _save(figure, path)


def _polynomial(x: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = _array(x, name, 1)
    nonzero = np.flatnonzero(arr)
    if nonzero.size == 0:
        raise InputError(name, "a non-zero polynomial (coefficients, highest power first)", "0")
    return arr[nonzero[0] :]


def _branches(roots: list[np.ndarray]) -> NDArray[np.float64]:
    """Order the roots of successive gains so that each column follows one branch."""
    out = [np.sort_complex(roots[0])]
    for r in roots[1:]:
        previous = out[-1]
        remaining = list(r)
        ordered = np.empty_like(previous)
        for i, p in enumerate(previous):
            j = int(np.argmin([abs(p - c) for c in remaining]))
            ordered[i] = remaining.pop(j)
        out.append(ordered)
    return np.array(out)


def root_locus(
    numerator: ArrayLike,
    denominator: ArrayLike,
    path: str | Path,
    *,
    gains: ArrayLike | None = None,
    gain: str = "K",
    unit: str = "",
    marks: Sequence[float] | Mapping[str, float] = (),
    xlim: tuple[float, float] | None = None,
    ylim: tuple[float, float] | None = None,
    title: str | None = "Root locus",
) -> SavedFigure:
    """Closed-loop poles of den(s) + K num(s) = 0 for K >= 0 (the loop gain K num/den).

    Args:
        numerator: open-loop numerator coefficients, highest power first (``numpy.polyval``
            order).
        denominator: open-loop denominator coefficients, the same order, deg num <= deg den.
        gains: the gains swept (default: 0 and 600 values from 1e-3 to 1e5, log-spaced, scaled
            by the ratio of the polynomials' leading coefficients).
        gain: the gain's name in the legend (``"K_P"``).
        unit: the gain's unit in the legend (``"N/m"``).
        marks: gains whose poles are marked (a critical gain, the gain used), or
            ``{"critical": k1, ...}`` to name them in the legend.
        xlim: the window's real-axis range [1/s] (default: the open-loop poles and zeros, the
            marked poles and the branches near them), to zoom on a crossing when a pole or zero
            lies far away.
        ylim: the window's imaginary-axis range [rad/s] (default: as for ``xlim``).

    Open-loop poles are drawn as ×, zeros as ○.
    """
    num = _polynomial(numerator, "numerator")
    den = _polynomial(denominator, "denominator")
    if len(num) > len(den):
        raise InputError(
            "numerator", f"degree <= {len(den) - 1} (the denominator's)", f"degree {len(num) - 1}"
        )
    if gains is None:
        scale = abs(den[0] / num[0])
        gains = np.concatenate([[0.0], scale * np.logspace(-3, 5, 600)])
    gains = _array(gains, "gains", 1)
    if (gains < 0).any():
        raise InputError("gains", "gains >= 0", describe(gains))
    gains = np.sort(gains)
    for name, window in (("xlim", xlim), ("ylim", ylim)):
        if window is not None and not (
            len(window) == 2 and np.all(np.isfinite(window)) and window[0] < window[1]
        ):
            raise InputError(name, "an increasing (low, high) pair", describe(window))
    padded = np.concatenate([np.zeros(len(den) - len(num)), num])
    roots = [np.roots(den + k * padded) for k in gains]
    loci = _branches(roots)
    figure = _figure(size=(6.0, 4.8))
    (ax,) = figure.axes
    for b in range(loci.shape[1]):
        ax.plot(
            loci[:, b].real,
            loci[:, b].imag,
            color="tab:blue",
            lw=1.3,
            label="closed-loop poles" if b == 0 else None,
        )
    poles, zeros = np.roots(den), np.roots(num)
    ax.plot(poles.real, poles.imag, "x", color="black", ms=9, mew=2, label="open-loop poles")
    if zeros.size:
        ax.plot(
            zeros.real,
            zeros.imag,
            "o",
            color="black",
            ms=8,
            fillstyle="none",
            mew=1.5,
            label="open-loop zeros",
        )
    marked = []
    named: Iterable[tuple[str | None, float]] = (
        marks.items() if isinstance(marks, Mapping) else ((None, k) for k in marks)
    )
    suffix = f" {unit}" if unit else ""
    for mark, k in named:
        r = np.roots(den + float(k) * padded)
        label = f"{gain} = {float(k):.4g}{suffix}" + (f" ({mark})" if mark else "")
        ax.plot(r.real, r.imag, "D", ms=6, label=label)
        marked.append(r)
    # The window: the open-loop poles and zeros, the marked poles, and the branches as far
    # as twice that box (the asymptotes run off to infinity).
    core = np.concatenate([poles, zeros, *marked])
    centre = complex(np.mean(core.real), np.mean(core.imag))
    reach = 2.0 * max(float(np.ptp(core.real)), float(np.ptp(core.imag)), 1.0)
    near = loci.ravel()
    near = near[np.isfinite(near) & (np.abs(near - centre) <= reach)]
    _complex_plane(ax, np.concatenate([core, near]), "s", xlim, ylim)
    ax.legend(fontsize=8, loc="best")
    _title(figure, title)
    return _save(figure, path)


def singular_values(
    sets: Mapping[str, Any],
    path: str | Path,
    *,
    tol: float | None = None,
    ylabel: str = "σ_i / σ_1 [-]",
    title: str | None = "Singular values",
) -> SavedFigure:
    """Singular values (or any rank-revealing diagonal) relative to the largest, on a log scale.

    Each set is sorted in descending order, divided by its largest value and drawn against its
    index i = 1, 2, …; zeros are drawn at 1e-3 of the smallest positive value shown. With
    ``tol``, the rank tolerance is a dashed line and each set's legend gives how many values
    lie above it (the numerical rank).

    Args:
        sets: by label, non-negative values, shape (n,) each (``{"W": σ}``).
        tol: the relative rank tolerance [-].
        ylabel: the value axis's label with its unit.
    """
    values: dict[str, np.ndarray] = {}
    for name, vals in dict(sets).items():
        arr = _array(vals, f"sets[{name!r}]", 1)
        if (arr < 0).any() or arr.max() <= 0:
            raise InputError(f"sets[{name!r}]", "non-negative values, not all zero", describe(vals))
        values[str(name)] = np.sort(arr)[::-1] / arr.max()
    if not values:
        raise InputError("sets", "at least one set of values", "an empty mapping")
    if tol is not None and not (np.isfinite(tol) and tol > 0):
        raise InputError("tol", "a tolerance > 0", describe(tol))
    positive = np.concatenate([v[v > 0] for v in values.values()])
    floor = 1e-3 * float(positive.min())
    figure = _figure(size=(6.4, 4.6 + 0.2 * (len(values) + (tol is not None))))
    (ax,) = figure.axes
    markers = "os^vdP"
    for k, (name, rel) in enumerate(values.items()):
        index = np.arange(1, rel.size + 1)
        label = name if tol is None else f"{name}: {int(np.sum(rel > tol))} above"
        ax.semilogy(
            index,
            np.where(rel > 0, rel, floor),
            marker=markers[k % len(markers)],
            color=f"C{k % 10}",
            lw=1.0,
            ms=6,
            fillstyle="none" if k % 2 else "full",
            label=label,
        )
    if tol is not None:
        ax.axhline(tol, color="tab:red", ls="--", lw=1.2, label=f"rank tolerance {tol:g}")
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("index i [-]")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="major", alpha=0.3)
    # Below the axes: the values fill the panel from the top left to the bottom right.
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16))
    _title(figure, title)
    return _save(figure, path)


def phase_portrait(
    flow: Callable[[np.ndarray], Any],
    path: str | Path,
    *,
    xlim: tuple[float, float],
    ylim: tuple[float, float],
    levels: Mapping[str, Callable[[np.ndarray], float]] | None = None,
    trajectories: Sequence[Any] = (),
    labels: tuple[str, str] = ("q [rad]", "q̇ [rad/s]"),
    density: float = 1.2,
    title: str | None = "Phase portrait",
) -> SavedFigure:
    """The flow of a planar system ẋ = f(x) with level sets of Lyapunov functions (MLS Fig. 4.9).

    One panel per entry of ``levels`` (its key is the panel's title: MLS's (a) energy and (b)
    skewed energy), or one panel without level sets.

    Args:
        flow: f(x) -> ẋ for x = (x1, x2), shape (2,) -> (2,).
        xlim: the window in x1 [units of ``labels``].
        ylim: the window in x2 [units of ``labels``].
        levels: Lyapunov functions V(x) -> float, drawn as dashed level sets.
        trajectories: simulated solutions, each an array of shape (N, 2), drawn on top.
        labels: axis labels with units.
    """
    if not callable(flow):
        raise InputError("flow", "a function f(x) -> ẋ of x with shape (2,)", describe(flow))
    (x0, x1), (y0, y1) = (float(v) for v in xlim), (float(v) for v in ylim)
    if not (x0 < x1 and y0 < y1):
        raise InputError("xlim, ylim", "increasing (low, high) pairs", f"{xlim}, {ylim}")
    xs, ys = np.linspace(x0, x1, 25), np.linspace(y0, y1, 25)
    X, Y = np.meshgrid(xs, ys)
    U, V = np.empty_like(X), np.empty_like(X)
    for idx in np.ndindex(X.shape):
        value = np.asarray(flow(np.array([X[idx], Y[idx]])), dtype=float)
        if value.shape != (2,):
            raise InputError("flow", "f(x) of shape (2,)", describe(value))
        U[idx], V[idx] = value
    paths = [_array(p, "trajectories", 2) for p in trajectories]
    panels: list[tuple[str | None, Callable[[np.ndarray], float] | None]] = (
        list(levels.items()) if levels else [(None, None)]
    )
    figure = _figure(1, len(panels), (4.6 * len(panels) + 0.6, 4.4))
    for ax, (name, lyapunov) in zip(figure.axes, panels, strict=True):
        ax.streamplot(X, Y, U, V, density=density, color="tab:blue", linewidth=0.7, arrowsize=0.9)
        if lyapunov is not None:
            fine_x, fine_y = np.linspace(x0, x1, 121), np.linspace(y0, y1, 121)
            FX, FY = np.meshgrid(fine_x, fine_y)
            L = np.vectorize(lambda a, b, f=lyapunov: float(f(np.array([a, b]))))(FX, FY)
            ax.contour(FX, FY, L, levels=8, colors="black", linestyles="dashed", linewidths=0.8)
            ax.set_title(str(name), fontsize=10)
        for p in paths:
            if p.shape[1] != 2:
                raise InputError("trajectories", "arrays of shape (N, 2)", describe(p))
            ax.plot(p[:, 0], p[:, 1], color="tab:red", lw=1.3)
            ax.plot(p[0, 0], p[0, 1], "o", color="tab:red", ms=4)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
    _title(figure, title)
    return _save(figure, path)
