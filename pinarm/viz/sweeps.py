"""Figures of sweeps: quantile bands over many simulations, attraction maps on a grid slice.

Same conventions as :mod:`pinarm.viz.plots` (PNG files, a :class:`~pinarm.viz.plots.SavedFigure`
back, Agg canvas without pyplot, units on every axis); the functions take arrays, not the
analysis results, so that ``viz`` stays below ``analysis``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pinarm.errors import InputError
from pinarm.validation import array, describe
from pinarm.viz.plots import SavedFigure, _figure, _save, _title

__all__ = ["attraction_map", "quantile_bands"]


def quantile_bands(
    t: Any,
    quantiles: Mapping[str, Any],
    levels: Any,
    path: str | Path,
    *,
    title: str | None = None,
) -> SavedFigure:
    """One panel per quantity: its median against time and the bands between symmetric levels.

    Args:
        t: times [s], shape (r,).
        quantiles: ``{axis label with unit: quantiles}``, each shape (m, r), rows at ``levels``
            (inf where samples diverged: not drawn).
        levels: quantile levels in [0, 1], shape (m,), increasing; pairs (l, 1 − l) are shaded,
            the level nearest 0.5 is the line.
        path: the PNG to write.
    """
    t = array(t, 1, "t")
    lv = array(levels, 1, "levels")
    if not quantiles:
        raise InputError("quantiles", "at least one quantity", "an empty mapping")
    if (np.diff(lv) <= 0).any() or lv.min() < 0 or lv.max() > 1:
        raise InputError("levels", "increasing levels in [0, 1]", describe(levels))
    figure = _figure(len(quantiles), 1, (6.4, 2.4 + 2.2 * len(quantiles)))
    middle = int(np.argmin(np.abs(lv - 0.5)))
    for ax, (label, values) in zip(figure.axes, quantiles.items(), strict=True):
        q = array(values, 2, "quantiles")
        if q.shape != (lv.shape[0], t.shape[0]):
            raise InputError(
                "quantiles", f"arrays of shape ({lv.shape[0]}, {t.shape[0]})", describe(values)
            )
        q = np.where(np.isfinite(q), q, np.nan)
        for i in range(middle):
            j = lv.shape[0] - 1 - i
            ax.fill_between(
                t,
                q[i],
                q[j],
                color="tab:blue",
                alpha=0.15 + 0.15 * i,
                lw=0,
                label=f"{lv[i]:.0%}–{lv[j]:.0%}",
            )
        ax.plot(t, q[middle], color="tab:blue", lw=1.4, label=f"{lv[middle]:.0%} (median)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    _title(figure, title)
    return _save(figure, path)


def attraction_map(
    x: Any,
    y: Any,
    attracted: Any,
    path: str | Path,
    *,
    xlabel: str,
    ylabel: str,
    title: str | None = None,
) -> SavedFigure:
    """Which initial states of a grid slice were attracted, as a two-colour map.

    Args:
        x: the grid's first coordinate (with its unit in ``xlabel``), shape (nx,).
        y: the second coordinate, shape (ny,).
        attracted: shape (nx, ny), True where the state was attracted.
        path: the PNG to write.
        xlabel: the x axis label with its unit (``"Δq1 [rad]"``).
        ylabel: the y axis label with its unit.
    """
    x = array(x, 1, "x")
    y = array(y, 1, "y")
    mask = np.asarray(attracted, dtype=bool)
    if mask.shape != (x.shape[0], y.shape[0]):
        raise InputError("attracted", f"shape ({x.shape[0]}, {y.shape[0]})", describe(attracted))
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    figure = _figure(1, 1, (5.0, 4.6))
    (ax,) = figure.axes
    colours = ListedColormap(["tab:red", "tab:green"])
    ax.pcolormesh(x, y, mask.T.astype(float), cmap=colours, vmin=0, vmax=1, shading="nearest")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(
        handles=[
            Patch(color="tab:green", label=f"attracted ({mask.mean():.0%})"),
            Patch(color="tab:red", label="not attracted"),
        ],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.14),
        ncol=2,
        fontsize=8,
    )
    _title(figure, title)
    return _save(figure, path)
