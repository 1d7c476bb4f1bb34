"""Figures of motions and of their analysis, saved as PNG files.

Every function takes arrays (or a :class:`~pinarm.sim.Trajectory`), writes one PNG and returns
a :class:`SavedFigure` ``(path, figure)``: the path written and the matplotlib ``Figure`` (for
tests to inspect its labels). Figures are drawn on matplotlib's Agg canvas without pyplot: no
window opens, no global state changes and nothing needs closing.

Units follow the package: angles [rad], lengths [m], time [s], efforts [N m] (revolute) or [N]
(prismatic), energy [J]; eigenvalues and poles [1/s] (their imaginary parts [rad/s]).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from pinarm.errors import DependencyError, InputError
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
    "joint_tracking",
    "phase_portrait",
    "root_locus",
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
        figure.savefig(path, dpi=DPI)
    except OSError as exc:
        raise InputError("path", "a writable file path", str(path), str(exc)) from None
    return SavedFigure(path, figure)


def _array(x: Any, name: str, ndim: int) -> np.ndarray:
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
    q_desired: Any,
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


def task_tracking(
    t: Any,
    tip: Any,
    tip_desired: Any,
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
    figure = _figure(2, 1, (6.4, 5.0))
    top, bottom = figure.axes
    top.plot(t, e, color="tab:blue")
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
    tip: Any,
    path: str | Path,
    *,
    desired: Any = None,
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
def _complex(x: Any, name: str) -> np.ndarray:
    try:
        arr = np.atleast_1d(np.array(x, dtype=np.complex128)).ravel()
    except (TypeError, ValueError):
        raise InputError(name, "complex numbers", describe(x)) from None
    if arr.size == 0 or not np.isfinite(arr).all():
        raise InputError(name, "finite complex numbers", describe(x))
    return arr


def _complex_plane(ax: Axes, points: np.ndarray, variable: str) -> None:
    """Axes of the complex plane around ``points`` (and the origin), the right half shaded."""
    re = np.concatenate([points.real, [0.0]])
    im = np.concatenate([points.imag, [0.0]])
    span_re, span_im = float(np.ptp(re)), float(np.ptp(im))
    span = max(span_re, span_im, 1e-3)
    pad_re = 0.15 * max(span_re, 0.25 * span)
    pad_im = 0.15 * max(span_im, 0.25 * span)
    ax.set_xlim(re.min() - pad_re, re.max() + pad_re)
    ax.set_ylim(im.min() - pad_im, im.max() + pad_im)
    right = ax.get_xlim()[1]
    if right > 0:
        ax.axvspan(0, right, color="tab:red", alpha=0.06, lw=0)
    ax.axhline(0.0, color="gray", lw=0.6)
    ax.axvline(0.0, color="gray", lw=0.8)
    ax.set_xlabel(f"Re {variable} [1/s]")
    ax.set_ylabel(f"Im {variable} [rad/s]")
    ax.grid(True, alpha=0.3)


def eigenvalues(
    values: Any,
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


def _polynomial(x: Any, name: str) -> np.ndarray:
    arr = _array(x, name, 1)
    nonzero = np.flatnonzero(arr)
    if nonzero.size == 0:
        raise InputError(name, "a non-zero polynomial (coefficients, highest power first)", "0")
    return arr[nonzero[0] :]


def _branches(roots: list[np.ndarray]) -> np.ndarray:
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
    numerator: Any,
    denominator: Any,
    path: str | Path,
    *,
    gains: Any = None,
    gain: str = "K",
    marks: Sequence[float] = (),
    title: str | None = "Root locus",
) -> SavedFigure:
    """Closed-loop poles of den(s) + K num(s) = 0 for K >= 0 (the loop gain K num/den).

    Args:
        numerator, denominator: open-loop polynomial coefficients, highest power first
            (``numpy.polyval`` order), deg num <= deg den.
        gains: the gains swept (default: 0 and 600 values from 1e-3 to 1e5, log-spaced, scaled
            by the ratio of the polynomials' leading coefficients).
        gain: the gain's name in the legend (``"K_P"``).
        marks: gains whose poles are marked (a critical gain, the gain used).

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
    for k in marks:
        r = np.roots(den + float(k) * padded)
        ax.plot(r.real, r.imag, "D", ms=6, label=f"{gain} = {float(k):.4g}")
        marked.append(r)
    # The window: the open-loop poles and zeros, the marked poles, and the branches as far
    # as twice that box (the asymptotes run off to infinity).
    core = np.concatenate([poles, zeros, *marked])
    centre = complex(np.mean(core.real), np.mean(core.imag))
    reach = 2.0 * max(float(np.ptp(core.real)), float(np.ptp(core.imag)), 1.0)
    near = loci.ravel()
    near = near[np.isfinite(near) & (np.abs(near - centre) <= reach)]
    _complex_plane(ax, np.concatenate([core, near]), "s")
    ax.legend(fontsize=8, loc="best")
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
        xlim, ylim: the window in x1 and x2 [units of ``labels``].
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
    panels = list((levels or {None: None}).items())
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
