"""The result of a simulation: sampled states, efforts, tip positions and energy."""

from __future__ import annotations

import math
import os
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from pinarm.errors import InputError
from pinarm.files import writer
from pinarm.validation import array, describe

FORMAT_VERSION = 1


def save_npz(path: str | os.PathLike[str], arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` to a ``.npz`` file (the suffix is added if missing); the path written.

    Raises InputError naming ``path`` when the file cannot be written.
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    try:
        with writer(path) as fh:
            np.savez(fh, **arrays)
    except OSError as exc:
        raise InputError("path", "a writable file path", str(path), str(exc)) from None
    return path


@dataclass(frozen=True)
class Trajectory:
    """N samples of a simulated motion; row k is the state at time t[k].

    a[k] and tau[k] are the acceleration and the applied (saturated) actuator efforts at the
    state (t[k], q[k], v[k]). The arrays are float64 and read-only. In the partial trajectory of
    a :class:`~pinarm.errors.SimulationError`, the last sample's a (and tau) are NaN when the
    failure happened at that state or in the step that followed it.

    Attributes:
        t: sample times [s], shape (N,), increasing.
        q: configurations [rad, m], shape (N, nq).
        v: velocities [rad/s, m/s], shape (N, nv).
        a: accelerations [rad/s², m/s²], shape (N, nv).
        tau: actuator efforts [N m, N], shape (N, nu).
        tip: tip-frame positions in the base frame [m], shape (N, 3), or None for a robot
            without a tip frame.
        energy: total mechanical energy T + V of the simulated robot (the plant) [J], shape (N,).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    tip: np.ndarray | None
    energy: np.ndarray

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name, ndim in (
            ("t", 1),
            ("q", 2),
            ("v", 2),
            ("a", 2),
            ("tau", 2),
            ("energy", 1),
        ):
            set_(self, name, array(getattr(self, name), ndim, name, read_only=True))
        if self.tip is not None:
            set_(self, "tip", array(self.tip, 2, "tip", read_only=True))
        n = self.t.shape[0]
        for name in ("q", "v", "a", "tau", "tip", "energy"):
            arr = getattr(self, name)
            if arr is not None and arr.shape[0] != n:
                raise InputError(name, f"{n} rows (one per sample time)", describe(arr))
        if self.a.shape[1] != self.v.shape[1]:
            raise InputError("a", f"{self.v.shape[1]} columns (nv)", describe(self.a))
        if self.tip is not None and self.tip.shape[1] != 3:
            raise InputError("tip", "shape (N, 3)", describe(self.tip))
        if n > 1 and not (np.diff(self.t) > 0).all():
            raise InputError("t", "increasing sample times", describe(self.t))

    def __len__(self) -> int:
        return self.t.shape[0]

    @property
    def nq(self) -> int:
        """Configuration size."""
        return self.q.shape[1]

    @property
    def nv(self) -> int:
        """Velocity size."""
        return self.v.shape[1]

    @property
    def nu(self) -> int:
        """Number of actuator efforts."""
        return self.tau.shape[1]

    @property
    def duration(self) -> float:
        """``t[-1] − t[0]`` [s]."""
        return float(self.t[-1] - self.t[0]) if len(self) else 0.0

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the trajectory to a ``.npz`` file (the suffix is added if missing).

        Returns:
            The path written.
        """
        arrays = {f.name: getattr(self, f.name) for f in fields(self)}
        if arrays["tip"] is None:
            del arrays["tip"]
        return save_npz(path, {"format_version": np.array(FORMAT_VERSION), **arrays})

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Trajectory:
        """Read a trajectory written by :meth:`save`."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as archive:
                contents = {key: archive[key] for key in archive.files}
        except (OSError, ValueError, zipfile.BadZipFile) as exc:
            raise InputError(
                "path", "a .npz file written by Trajectory.save", str(path), str(exc)
            ) from None
        required = ("t", "q", "v", "a", "tau", "energy")
        missing = [key for key in required if key not in contents]
        if missing:
            raise InputError(
                "path",
                "a .npz file written by Trajectory.save",
                f"{path} without the arrays {', '.join(missing)}",
            )
        return cls(
            t=contents["t"],
            q=contents["q"],
            v=contents["v"],
            a=contents["a"],
            tau=contents["tau"],
            tip=contents.get("tip"),
            energy=contents["energy"],
        )


def decay_rate(t: Any, signal: Any, start: float | None = None, stop: float | None = None) -> float:
    """Measured exponential rate λ [1/s] of a decaying signal, ‖x(t)‖ ≈ c e^{−λ t}.

    The least-squares slope of ln ‖x(t)‖ over the samples with start <= t <= stop and
    ‖x‖ > 1e-11 ‖x‖_max (below that, rounding errors dominate).

    Args:
        t: times [s], shape (N,).
        signal: values, shape (N,) or (N, k) (the norm of each row is used).
        start: first time of the fit [s] (default: the first sample).
        stop: last time of the fit [s] (default: the last sample).
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(signal, dtype=float)
    norm = np.abs(x) if x.ndim == 1 else np.linalg.norm(x, axis=1)
    if norm.shape != t.shape:
        raise InputError("signal", f"{t.shape[0]} rows (one per time)", describe(signal))
    mask = (t >= (t[0] if start is None else start)) & (t <= (t[-1] if stop is None else stop))
    mask &= norm > 1e-11 * norm.max()
    if mask.sum() < 2:
        raise InputError("signal", "at least two samples above the rounding floor", mask.sum())
    slope = np.polyfit(t[mask], np.log(norm[mask]), 1)[0]
    return float(-slope) if math.isfinite(slope) else math.nan
