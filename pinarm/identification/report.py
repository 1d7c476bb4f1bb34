"""Figures and a text report of an identification.

- :func:`torque_figure`: measured torque beside the identified model's prediction (and other
  predictions given, e.g. the nominal URDF's), one panel per joint;
- :func:`residual_figure`: measured − predicted torque per joint, with its RMS;
- :func:`parameter_figure`: the relative standard deviation %σ of every base parameter
  (Gautier's measure of how well the data determine it) and the friction coefficients per
  joint with their ±3σ;
- :func:`markdown`: the base parameters (estimate, nominal value, %σ), the friction per joint
  and the torque RMS per joint, as Markdown tables;
- :func:`write_report`: all of them into one folder.

Figures are drawn like :mod:`pinarm.viz.plots` (matplotlib's Agg canvas, PNG written through
:mod:`pinarm.files`) and return its :class:`~pinarm.viz.plots.SavedFigure`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from pinarm.errors import InputError
from pinarm.files import make_folder, write_text
from pinarm.identification.measurements import Measurements
from pinarm.identification.result import Identification
from pinarm.validation import describe, rows
from pinarm.viz.plots import SavedFigure, _coordinates, _figure, _save, _title

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "WrittenReport",
    "markdown",
    "parameter_figure",
    "residual_figure",
    "torque_figure",
    "write_report",
]

_COLORS = ("tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive")
_KIND_UNITS = {"viscous": "N m s/rad", "coulomb": "N m", "offset": "N m", "armature": "kg m²"}


def _checked(identification: Identification, data: Measurements) -> None:
    if not isinstance(identification, Identification):
        raise InputError(
            "identification", "a pinarm.identification.Identification", describe(identification)
        )
    if not isinstance(data, Measurements):
        raise InputError("data", "a pinarm.identification.Measurements", describe(data))
    if data.q.shape[1] != identification.nominal.nq:
        raise InputError(
            "data", f"a log of {identification.nominal.nq} positions", describe(data.q)
        )


def _joint_panels(n: int, title: str | None) -> tuple[Figure, list[Axes]]:
    figure = _figure(n, 1, (6.4, 1.1 + 1.15 * n))
    _title(figure, title)
    return figure, list(figure.axes)


def torque_figure(
    identification: Identification,
    data: Measurements,
    path: str | os.PathLike[str],
    *,
    compare: Mapping[str, ArrayLike] | None = None,
    title: str | None = "Measured and predicted joint torques",
) -> SavedFigure:
    """Measured torque and the identified prediction on ``data``, one panel per joint.

    Args:
        identification: the identified model.
        data: a log (its processed t, q, v, a, tau).
        path: the PNG to write.
        compare: other predictions on the same samples by label, each shape (N, nv) [N m, N]
            (e.g. ``{"nominal URDF": robot.rnea(data.q, data.v, data.a)}``).
        title: the figure's title.
    """
    _checked(identification, data)
    nv = identification.nominal.nv
    others = {
        str(label): rows(np.asarray(values, dtype=float), nv, f"compare[{label!r}]")
        for label, values in (compare or {}).items()
    }
    if len(others) > len(_COLORS):
        raise InputError("compare", f"at most {len(_COLORS)} predictions", len(others))
    for label, values in others.items():
        if values.shape[0] != len(data.t):
            raise InputError(f"compare[{label!r}]", f"{len(data.t)} rows", describe(values))
    predicted = identification.predict(data.q, data.v, data.a)
    labels = _coordinates(identification.nominal, nv, "tau")
    figure, axes = _joint_panels(nv, title)
    for i, (ax, (name, unit)) in enumerate(zip(axes, labels, strict=True)):
        ax.plot(data.t, data.tau[:, i], color="black", lw=1.0, label="measured")
        ax.plot(data.t, predicted[:, i], color="tab:blue", lw=0.9, ls="--", label="identified")
        for color, (label, values) in zip(_COLORS, others.items(), strict=False):
            ax.plot(data.t, values[:, i], color=color, lw=0.8, alpha=0.8, label=label)
        ax.set_ylabel(f"{name.replace('panda_', '')} [{unit}]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("t [s]" if i == nv - 1 else "", fontsize=8)
    axes[0].legend(fontsize=7, ncol=2 + len(others), loc="upper right")
    return _save(figure, Path(path))


def residual_figure(
    identification: Identification,
    data: Measurements,
    path: str | os.PathLike[str],
    *,
    title: str | None = "Torque residuals: measured − identified",
) -> SavedFigure:
    """Measured − predicted torque on ``data`` per joint, each panel labelled with its RMS."""
    _checked(identification, data)
    nv = identification.nominal.nv
    residual = data.tau - identification.predict(data.q, data.v, data.a)
    rms = np.sqrt(np.mean(residual**2, axis=0))
    labels = _coordinates(identification.nominal, nv, "tau")
    figure, axes = _joint_panels(nv, title)
    for i, (ax, (name, unit)) in enumerate(zip(axes, labels, strict=True)):
        ax.plot(data.t, residual[:, i], color="tab:red", lw=0.7)
        ax.axhline(0.0, color="gray", lw=0.6)
        ax.text(
            0.99,
            0.9,
            f"RMS {rms[i]:.3g} {unit}",
            transform=ax.transAxes,
            ha="right",
            va="top",
            fontsize=7,
        )
        ax.set_ylabel(f"{name.replace('panda_', '')} [{unit}]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("t [s]" if i == nv - 1 else "", fontsize=8)
    return _save(figure, Path(path))


def _friction_sigma(identification: Identification) -> dict[str, dict[str, float]]:
    """σ of each friction coefficient that is a base parameter of its own, by joint and kind."""
    sigma = np.sqrt(np.clip(np.diag(identification.covariance), 0.0, None))
    index = {name: i for i, name in enumerate(identification.base_names)}
    suffix = {"viscous": "f_v", "coulomb": "f_c", "offset": "f_o", "armature": "I_a"}
    out: dict[str, dict[str, float]] = {}
    for joint, values in identification.friction.items():
        out[joint] = {
            kind: float(sigma[index[f"{joint}.{suffix[kind]}"]])
            for kind in values
            if f"{joint}.{suffix[kind]}" in index
        }
    return out


def parameter_figure(
    identification: Identification,
    path: str | os.PathLike[str],
    *,
    title: str | None = "Identified parameters",
) -> SavedFigure:
    """Top: %σ of every base parameter (log scale, by name). Bottom: viscous, Coulomb and
    offset friction per joint with ±3σ error bars."""
    if not isinstance(identification, Identification):
        raise InputError(
            "identification", "a pinarm.identification.Identification", describe(identification)
        )
    figure = _figure(2, 1, (12.0, 7.5))
    _title(figure, title)
    top, bottom = figure.axes
    names = identification.base_names
    std = np.asarray(identification.std_percent, dtype=float)
    shown = np.where(np.isfinite(std) & (std > 0), std, np.nan)
    x = np.arange(len(names))
    top.bar(x, shown, color="tab:blue")
    top.set_yscale("log")
    top.axhline(10.0, color="tab:red", lw=0.8, ls="--", label="10 %")
    top.set_xticks(x, [n.replace("panda_", "") for n in names], rotation=90, fontsize=5)
    top.set_xlabel(f"base parameter ({len(names)}) [-]", fontsize=8)
    top.set_ylabel("σ / |β̂| [%]")
    top.legend(fontsize=7)
    top.grid(True, axis="y", which="both", alpha=0.3)

    friction = identification.friction
    sigma = _friction_sigma(identification)
    joints = list(friction)
    kinds = [k for k in ("viscous", "coulomb", "offset") if any(k in friction[j] for j in joints)]
    width = 0.8 / max(len(kinds), 1)
    for m, kind in enumerate(kinds):
        values = [friction[j].get(kind, np.nan) for j in joints]
        errors = [3.0 * sigma[j].get(kind, 0.0) for j in joints]
        bottom.bar(
            np.arange(len(joints)) + (m - (len(kinds) - 1) / 2) * width,
            values,
            width,
            yerr=errors,
            capsize=2,
            label=f"{kind} [{_KIND_UNITS[kind]}]",
        )
    bottom.set_xticks(np.arange(len(joints)), [j.replace("panda_", "") for j in joints], fontsize=8)
    bottom.axhline(0.0, color="gray", lw=0.6)
    bottom.set_xlabel("joint [-]", fontsize=8)
    bottom.set_ylabel("friction [N m s/rad, N m]")
    bottom.legend(fontsize=7)
    bottom.grid(True, axis="y", alpha=0.3)
    return _save(figure, Path(path))


def _table(header: Sequence[str], body: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return lines


def markdown(
    identification: Identification,
    *,
    validation: Measurements | None = None,
    title: str = "Identification",
) -> str:
    """The identification as Markdown: base parameters (β̂, nominal β₀ = E π₀, %σ), friction per
    joint, torque RMS per joint on the identification data (and on ``validation``)."""
    if not isinstance(identification, Identification):
        raise InputError(
            "identification", "a pinarm.identification.Identification", describe(identification)
        )
    if validation is not None and not isinstance(validation, Measurements):
        raise InputError("validation", "a pinarm.identification.Measurements", describe(validation))
    ident = identification
    nominal = ident.base.base(ident.prior)
    lines = [
        f"# {title}",
        "",
        f"Method `{ident.method}`, {ident.samples} samples, {len(ident.base_names)} base "
        "parameters (each named by its pivot column; %σ = 100 σ / |β̂|).",
        "",
        "## Base parameters",
        "",
    ]
    lines += _table(
        ("#", "base parameter", "identified", "nominal", "%σ"),
        [
            (str(i + 1), name, f"{value:.6g}", f"{prior:.6g}", f"{std:.3g}")
            for i, (name, value, prior, std) in enumerate(
                zip(
                    ident.base_names, ident.base_parameters, nominal, ident.std_percent, strict=True
                )
            )
        ],
    )
    kinds = [k for k in _KIND_UNITS if any(k in f for f in ident.friction.values())]
    lines += ["", "## Friction", ""]
    lines += _table(
        ("joint", *[f"{k} [{_KIND_UNITS[k]}]" for k in kinds]),
        [
            (joint, *[f"{values[k]:.4g}" if k in values else "" for k in kinds])
            for joint, values in ident.friction.items()
        ],
    )
    labels = _coordinates(ident.nominal, ident.nominal.nv, "tau")
    columns = ["identification data"]
    rms = [ident.residual_rms]
    if validation is not None:
        columns.append("validation data")
        rms.append(ident.rms(validation))
    lines += ["", "## Torque residual RMS", ""]
    lines += _table(
        ("joint", *columns),
        [
            (f"{name} [{unit}]", *[f"{r[i]:.4g}" for r in rms])
            for i, (name, unit) in enumerate(labels)
        ],
    )
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class WrittenReport:
    """The files :func:`write_report` wrote.

    Attributes:
        markdown: the Markdown report.
        saved: the figures (path and matplotlib Figure): torques, residuals, parameters, and
            the validation torques and residuals when a validation log is given.
    """

    markdown: Path
    saved: tuple[SavedFigure, ...]

    @property
    def figures(self) -> tuple[Path, ...]:
        """The PNG files, in the order of :attr:`saved`."""
        return tuple(s.path for s in self.saved)


def write_report(
    identification: Identification,
    data: Measurements,
    folder: str | os.PathLike[str],
    *,
    validation: Measurements | None = None,
    compare: Mapping[str, ArrayLike] | None = None,
    validation_compare: Mapping[str, ArrayLike] | None = None,
) -> WrittenReport:
    """``identification.md`` and the figures (``torques.png``, ``residuals.png``,
    ``parameters.png``; ``validation_torques.png``, ``validation_residuals.png``) in ``folder``.

    ``compare`` and ``validation_compare``: other predictions drawn beside the identified one
    (see :func:`torque_figure`).
    """
    out = Path(folder)
    try:
        make_folder(out)
    except OSError as exc:
        raise InputError("folder", "a folder that can be created", str(out), str(exc)) from None
    saved = [
        torque_figure(identification, data, out / "torques.png", compare=compare),
        residual_figure(identification, data, out / "residuals.png"),
        parameter_figure(identification, out / "parameters.png"),
    ]
    if validation is not None:
        saved += [
            torque_figure(
                identification,
                validation,
                out / "validation_torques.png",
                compare=validation_compare,
                title="Validation log: measured and predicted joint torques",
            ),
            residual_figure(
                identification,
                validation,
                out / "validation_residuals.png",
                title="Validation log: measured − identified",
            ),
        ]
    text = markdown(identification, validation=validation)
    return WrittenReport(
        markdown=write_text(out / "identification.md", text),
        saved=tuple(saved),
    )
