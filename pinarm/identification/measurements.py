"""Joint logs prepared for identification: merged, resampled, filtered, differentiated, decimated.

A real log has jittered sample times, repeated rows, noisy q, v and tau and no acceleration.
:class:`Measurements` turns it into samples (q, v, a, tau) on a uniform grid, in this order:

1. **Repeats.** Rows with the same sample time are merged into one (their mean); the times must
   then increase strictly (an InputError naming ``t`` otherwise, as for NaN anywhere).
2. **Resampling** to the uniform grid t_0 + k dt (``dt``: the median sample spacing unless
   given) by cubic-spline interpolation of q, tau and the v and a given (skipped when the times
   are already on that grid). A log whose grid would hold more than twice its samples has
   gaps and is refused (split it into several logs).
3. **Low-pass**: a zero-phase Butterworth filter of order :data:`ORDER` (``scipy.signal.butter``
   applied forward and backward, ``sosfiltfilt``: magnitude |H|², no delay) with cutoff
   ``cutoff`` [Hz] (default :data:`CUTOFF` = 10 Hz, well above the 0.4 Hz of a Gaz et al.
   excitation and below most sensor noise), on q, tau and the v and a given. The torque goes
   through the same filter as the motion ("parallel filtering", Gautier), so the regression
   tau_f = Y(q_f, v_f, a_f) π stays consistent for motions well inside the pass band.
4. **Derivatives** where v or a are missing: second-order central differences
   (``numpy.gradient``) of the filtered q (for v) and of the filtered or differentiated v (for
   a). The filter has removed the noise the differences would amplify.
5. **Edges**: the first and last ``edge`` = ceil(:data:`EDGE_PERIODS` / (cutoff dt)) samples
   (three periods of the cutoff), where the filter's start-up transients live, are dropped.
   The filter runs on the signal extended by its odd reflection over ``edge`` samples at each
   end (``sosfiltfilt``'s ``padlen``): on sinusoids at 0.3-0.5 Hz through the 10 Hz default,
   the acceleration differentiated from q is then off by at most 2.2e-4 of its amplitude
   near the first and last kept samples and by 4e-7 inside (scipy's default padding, 27
   samples, left 5 % at two periods).
6. **Decimation** by ``decimate`` (default the largest factor keeping a rate of at least
   :data:`RATE` × cutoff): the filtered signals carry nothing above the cutoff, so fewer rows
   keep the information, make the least-squares problem smaller and its residuals closer to
   uncorrelated (honest standard deviations).

With ``cutoff=None`` nothing of this happens: the samples are used as given (after the merge
of repeats), and a missing v or a comes from ``numpy.gradient`` on the given times; so exact
data (v and a given) gives exact identification.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.interpolate
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.sim.trajectory import MAX_CSV_BYTES, MAX_ROWS, Trajectory, read_csv_columns
from pinarm.validation import describe, floats, frozen, rows, scalar

__all__ = [
    "CUTOFF",
    "EDGE_PERIODS",
    "ORDER",
    "RATE",
    "Measurements",
    "RawLog",
    "as_logs",
    "raw_log",
]

#: Default low-pass cutoff [Hz].
CUTOFF = 10.0
#: Order of the Butterworth filter (applied twice by ``sosfiltfilt``).
ORDER = 4
#: Samples dropped at each end, in periods of the cutoff.
EDGE_PERIODS = 3.0
#: The default decimation keeps a sample rate of at least RATE × cutoff.
RATE = 4.0


@dataclass(frozen=True)
class RawLog:
    """A log as given, its repeated times merged: times strictly increasing.

    Attributes:
        t: sample times [s], shape (N,).
        q: configurations [rad, m], shape (N, nq).
        tau: joint efforts [N m, N], shape (N, nv).
        v: velocities [rad/s, m/s], shape (N, nv), or None.
        a: accelerations [rad/s², m/s²], shape (N, nv), or None.
        merged: number of rows merged into others (repeated times).
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    tau: NDArray[np.float64]
    v: NDArray[np.float64] | None
    a: NDArray[np.float64] | None
    merged: int


def _block(x: ArrayLike, name: str, n: int, width: int | None) -> NDArray[np.float64]:
    arr = floats(x, name, "a 2-D array of numbers")
    if arr.ndim != 2:
        raise InputError(name, "a 2-D array (one row per sample)", describe(x))
    arr = rows(arr, arr.shape[1] if width is None else width, name)
    if arr.shape[0] != n:
        raise InputError(name, f"{n} rows (one per sample time)", describe(x))
    return arr


def raw_log(
    t: ArrayLike, q: ArrayLike, tau: ArrayLike, v: ArrayLike | None, a: ArrayLike | None
) -> RawLog:
    """The checked log with its repeated times merged (module docstring, step 1)."""
    times = floats(t, "t", "a 1-D array of sample times")
    if times.ndim != 1 or times.shape[0] < 2:
        raise InputError("t", "a 1-D array of at least 2 sample times [s]", describe(t))
    bad = np.flatnonzero(~np.isfinite(times))
    if bad.size:
        raise InputError("t", "finite sample times", f"{times[bad[0]]} at index {bad[0]}")
    n = times.shape[0]
    Q = _block(q, "q", n, None)
    TAU = _block(tau, "tau", n, None)
    nv = TAU.shape[1]
    V = None if v is None else _block(v, "v", n, nv)
    A = None if a is None else _block(a, "a", n, nv)
    if V is None and Q.shape[1] != nv:
        raise InputError(
            "v",
            f"velocities (N, {nv}): q has {Q.shape[1]} columns, not one per tau column, so v "
            "cannot be its derivative",
            None,
        )
    step = np.diff(times)
    if (step < 0).any():
        k = int(np.flatnonzero(step < 0)[0]) + 1
        raise InputError(
            "t",
            "non-decreasing sample times (rows of equal time are merged)",
            f"t[{k}] = {times[k]:.9g} s after t[{k - 1}] = {times[k - 1]:.9g} s",
        )
    starts = np.flatnonzero(np.concatenate([[True], step > 0]))
    merged = n - starts.shape[0]
    if merged:
        counts = np.diff(np.append(starts, n))[:, None]

        def mean(X: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.add.reduceat(X, starts, axis=0) / counts

        times = times[starts]
        Q, TAU = mean(Q), mean(TAU)
        V = None if V is None else mean(V)
        A = None if A is None else mean(A)
        if times.shape[0] < 2:
            raise InputError("t", "at least 2 distinct sample times", describe(t))
    return RawLog(
        frozen(times),
        frozen(Q),
        frozen(TAU),
        None if V is None else frozen(V),
        None if A is None else frozen(A),
        merged,
    )


def _gradient(x: NDArray[np.float64], spacing: Any) -> NDArray[np.float64]:
    return np.gradient(x, spacing, axis=0, edge_order=2 if x.shape[0] >= 3 else 1)


@dataclass(frozen=True, init=False, eq=False)
class Measurements:
    """Samples of a joint log ready for identification (module docstring).

    ``Measurements(t, q, tau, v=None, a=None, *, cutoff=CUTOFF, dt=None, decimate=None)``.

    Args (of the constructor):
        t: sample times [s], shape (N,): non-decreasing, repeats merged.
        q: configurations [rad, m], shape (N, nq).
        tau: joint efforts [N m, N], shape (N, nv) (every joint's, the passive ones' zero).
        v: velocities [rad/s, m/s], shape (N, nv), or None (differentiated from q).
        a: accelerations [rad/s², m/s²], shape (N, nv), or None (differentiated from v).
        cutoff: low-pass cutoff [Hz], below the Nyquist frequency 1 / (2 dt); None: no
            preprocessing at all.
        dt: the uniform grid's step [s] (default: the median sample spacing).
        decimate: keep every ``decimate``-th sample (an integer >= 1; default: module docstring).

    Attributes:
        t: sample times [s], shape (M,).
        q: configurations [rad, m], shape (M, nq).
        v: velocities [rad/s, m/s], shape (M, nv).
        a: accelerations [rad/s², m/s²], shape (M, nv).
        tau: joint efforts [N m, N], shape (M, nv).
        cutoff: the cutoff used [Hz], or None.
        dt: the grid step before decimation [s], or None (``cutoff=None``: the given times).
        decimate: the decimation factor used (1 without preprocessing).
        edge: samples dropped at each end (0 without preprocessing).
        raw: the log as given, repeats merged (:class:`RawLog`).

    Raises:
        InputError: naming the argument: NaN or inf anywhere, times that decrease, shapes that
            do not agree, a cutoff at or above the Nyquist frequency, a log too short for the
            filter's edges.
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    tau: NDArray[np.float64]
    cutoff: float | None
    dt: float | None
    decimate: int
    edge: int
    raw: RawLog = field(repr=False)
    _options: tuple[float | None, int | None] = field(repr=False, compare=False)

    def __init__(
        self,
        t: ArrayLike,
        q: ArrayLike,
        tau: ArrayLike,
        v: ArrayLike | None = None,
        a: ArrayLike | None = None,
        *,
        cutoff: float | None = CUTOFF,
        dt: float | None = None,
        decimate: int | None = None,
    ) -> None:
        self._build(raw_log(t, q, tau, v, a), cutoff, dt, decimate)

    def _build(
        self, raw: RawLog, cutoff: float | None, dt: float | None, decimate: int | None
    ) -> None:
        set_ = object.__setattr__
        set_(self, "raw", raw)
        set_(self, "_options", (dt, decimate))
        if decimate is not None and (
            isinstance(decimate, bool) or not isinstance(decimate, int | np.integer) or decimate < 1
        ):
            raise InputError("decimate", "an integer >= 1 or None", describe(decimate))
        if cutoff is None:
            v = raw.v if raw.v is not None else frozen(_gradient(raw.q, raw.t))
            a = raw.a if raw.a is not None else frozen(_gradient(v, raw.t))
            arrays = {"t": raw.t, "q": raw.q, "v": v, "a": a, "tau": raw.tau}
            options: dict[str, Any] = {"cutoff": None, "dt": None, "decimate": 1, "edge": 0}
        else:
            arrays, options = _process(raw, cutoff, dt, decimate)
        for name, value in {**arrays, **options}.items():
            set_(self, name, value)

    @classmethod
    def _from_raw(
        cls, raw: RawLog, cutoff: float | None, dt: float | None, decimate: int | None
    ) -> Measurements:
        self = cls.__new__(cls)
        self._build(raw, cutoff, dt, decimate)
        return self

    def __len__(self) -> int:
        return self.t.shape[0]

    @property
    def nq(self) -> int:
        """Configuration size."""
        return self.q.shape[1]

    @property
    def nv(self) -> int:
        """Velocity size (the number of torque columns)."""
        return self.tau.shape[1]

    def with_cutoff(self, cutoff: float | None) -> Measurements:
        """The same log prepared again with another cutoff [Hz] (or None), same dt and decimate."""
        dt, decimate = self._options
        return Measurements._from_raw(self.raw, cutoff, dt, decimate)

    @classmethod
    def from_trajectory(
        cls,
        trajectory: Trajectory,
        *,
        cutoff: float | None = CUTOFF,
        dt: float | None = None,
        decimate: int | None = None,
    ) -> Measurements:
        """A simulated or recorded :class:`pinarm.sim.Trajectory`: its t, q, v, a and tau.

        An underactuated robot's efforts (N, nu) become joint efforts S tau (N, nv), through
        the trajectory's robot.
        """
        if not isinstance(trajectory, Trajectory):
            raise InputError("trajectory", "a pinarm.sim.Trajectory", describe(trajectory))
        tau = _joint_efforts(trajectory.tau, trajectory.nv, trajectory.robot, "trajectory")
        return cls(
            trajectory.t,
            trajectory.q,
            tau,
            trajectory.v,
            trajectory.a,
            cutoff=cutoff,
            dt=dt,
            decimate=decimate,
        )

    @classmethod
    def read_csv(
        cls,
        path: str | os.PathLike[str],
        robot: Robot | None = None,
        *,
        cutoff: float | None = CUTOFF,
        dt: float | None = None,
        decimate: int | None = None,
        max_bytes: int = MAX_CSV_BYTES,
        max_rows: int = MAX_ROWS,
    ) -> Measurements:
        """A log in :meth:`pinarm.sim.Trajectory.to_csv`'s columns (``t``, ``q_*``, ``tau_*``,
        optionally ``v_*``, ``a_*``), read by the same reader with the same file checks
        (:func:`pinarm.sim.trajectory.read_csv_columns`); repeated times are merged here.

        Args:
            path: the CSV file.
            robot: names the columns after its joints (and maps nu efforts to nv); None: read
                in the file's order.
            cutoff: as the constructor's.
            dt: as the constructor's.
            decimate: as the constructor's.
            max_bytes: as :meth:`pinarm.sim.Trajectory.read_csv`'s.
            max_rows: as :meth:`pinarm.sim.Trajectory.read_csv`'s.
        """
        columns = read_csv_columns(path, robot, max_bytes, max_rows)
        if columns.tau is None:
            raise InputError("path", "a log with tau_* columns (the joint efforts)", str(path))
        nv = columns.v.shape[1] if columns.v is not None else columns.q.shape[1]
        if robot is not None:
            nv = robot.nv
        tau = _joint_efforts(columns.tau, nv, robot, "path")
        return cls(
            columns.t,
            columns.q,
            tau,
            columns.v,
            columns.a,
            cutoff=cutoff,
            dt=dt,
            decimate=decimate,
        )


def _joint_efforts(
    tau: NDArray[np.float64], nv: int, robot: Robot | None, argument: str
) -> NDArray[np.float64]:
    if tau.shape[1] == nv:
        return tau
    if robot is None or robot.nu != tau.shape[1]:
        raise InputError(
            argument,
            f"efforts of every joint ({nv} columns), or a robot mapping its actuators to them",
            f"{tau.shape[1]} effort columns",
        )
    return tau @ np.asarray(robot.S).T


def _process(
    raw: RawLog, cutoff: float, dt: float | None, decimate: int | None
) -> tuple[dict[str, NDArray[np.float64]], dict[str, Any]]:
    """Steps 2-6 of the module docstring."""
    t = raw.t
    if raw.q.shape[1] != raw.tau.shape[1]:
        raise InputError(
            "cutoff",
            f"None for configurations that are not vectors (nq = {raw.q.shape[1]} ≠ nv = "
            f"{raw.tau.shape[1]}: interpolated and filtered unit quaternions or complex numbers "
            "would leave their manifold)",
            cutoff,
        )
    step = float(np.median(np.diff(t))) if dt is None else scalar(dt, "dt", positive=True)
    cutoff = scalar(cutoff, "cutoff", positive=True)
    nyquist = 0.5 / step
    if cutoff >= nyquist:
        raise InputError(
            "cutoff",
            f"a frequency below the Nyquist frequency 1 / (2 dt) = {nyquist:.6g} Hz",
            f"{cutoff:.6g} Hz",
        )
    ratio = (t[-1] - t[0]) / step
    if not ratio < 2 * t.shape[0] + 10:
        gap = int(np.argmax(np.diff(t)))
        raise InputError(
            "t",
            f"sample times without long gaps (the uniform grid of step dt = {step:.6g} s holds "
            f"at most twice the {t.shape[0]} samples given)",
            f"{ratio + 1:.4g} grid samples; the longest gap is {t[gap + 1] - t[gap]:.6g} s "
            f"after t[{gap}] = {t[gap]:.9g} s",
            "split the log at its gaps into several Measurements",
        )
    n = math.floor(ratio + 1e-9) + 1
    grid = t[0] + step * np.arange(n)
    edge = math.ceil(EDGE_PERIODS / (cutoff * step))
    if n < 2 * edge + 1:
        raise InputError(
            "t",
            f"a log of at least {2 * edge + 1} samples of {step:.6g} s "
            f"({(2 * edge + 1) * step:.6g} s: {EDGE_PERIODS:g} periods of the {cutoff:g} Hz "
            "cutoff are dropped at each end)",
            f"{t[-1] - t[0]:.6g} s ({n} samples)",
        )
    on_grid = t.shape[0] == n and np.abs(t - grid).max() <= 1e-9 * step

    def resample(X: NDArray[np.float64]) -> NDArray[np.float64]:
        return X if on_grid else scipy.interpolate.CubicSpline(t, X, axis=0)(grid)

    sos = scipy.signal.butter(ORDER, cutoff, btype="low", fs=1.0 / step, output="sos")

    def low_pass(X: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(scipy.signal.sosfiltfilt(sos, resample(X), axis=0, padlen=edge))

    q = low_pass(raw.q)
    tau = low_pass(raw.tau)
    v = low_pass(raw.v) if raw.v is not None else _gradient(q, step)
    a = low_pass(raw.a) if raw.a is not None else _gradient(v, step)
    factor = decimate if decimate is not None else max(1, int(1.0 / (RATE * cutoff * step)))
    keep = slice(edge, n - edge, int(factor))
    arrays = {"t": grid, "q": q, "v": v, "a": a, "tau": tau}
    return (
        {name: frozen(x[keep]) for name, x in arrays.items()},
        {"cutoff": cutoff, "dt": step, "decimate": int(factor), "edge": edge},
    )


def as_logs(
    data: Measurements | Sequence[Measurements], argument: str = "data"
) -> list[Measurements]:
    """One log or several as a non-empty list; InputError naming ``argument`` otherwise."""
    logs = [data] if isinstance(data, Measurements) else data
    if isinstance(logs, str) or not isinstance(logs, Sequence) or not logs:
        raise InputError(argument, "a Measurements or a non-empty sequence of them", describe(data))
    for k, log in enumerate(logs):
        if not isinstance(log, Measurements):
            raise InputError(f"{argument}[{k}]", "a Measurements", describe(log))
    return list(logs)
