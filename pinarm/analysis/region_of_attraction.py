"""Region of attraction of a closed-loop equilibrium, estimated by simulation.

Each initial state of a grid or a random sample is simulated with :func:`pinarm.sim.simulate`
for ``t_final`` seconds; it counts as attracted when its final state lies within ``tol`` of the
equilibrium (‖x(t_final) − x̄‖∞, angle errors wrapped to [−π, π) where ``wrap`` says so), and
as not attracted when it ends farther or the simulation fails (divergence, a singular M).

The simulations run on any :class:`concurrent.futures.Executor`: by default a
``ProcessPoolExecutor`` with ``min(2, os.cpu_count())`` workers, created and shut down here;
a ``ThreadPoolExecutor``, Dask's ``Client.get_executor()`` or another executor with
``submit(fn, *args) -> future`` (``future.result()``) may be passed instead, and is left open.
Work is sent in batches (``batch_size`` initial states per task). For process-based executors
the robot and the controller are pickled: the robot travels as its Pinocchio model, metadata
and force elements and is rebuilt in the worker; the controller must be picklable (a
module-level class such as :class:`pinarm.analysis.StateFeedback`, not a lambda). Every batch
builds its own Robot, so threads never share a ``pin.Data``; the controller object itself is
shared by threads and must not keep per-call state.

A rich progress bar is shown only with ``progress=True``.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import os
import pickle
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from pinarm.catalog import RobotInfo
from pinarm.errors import InputError, PinarmError
from pinarm.force_elements import ForceElements
from pinarm.robot import Robot
from pinarm.validation import describe, floats, scalar, vector


@dataclass(frozen=True)
class _PortableRobot:
    """What rebuilds a Robot in another process (Robot's metadata holds unpicklable proxies)."""

    model: pin.Model
    info: RobotInfo
    force_elements: ForceElements

    @classmethod
    def of(cls, robot: Robot) -> _PortableRobot:
        info = dataclasses.replace(
            robot.info,
            parameters=dict(robot.info.parameters),
            configurations={k: tuple(v) for k, v in robot.info.configurations.items()},
        )
        return cls(robot.model, info, robot.force_elements)

    def build(self) -> Robot:
        return Robot(self.model.copy(), self.info, self.force_elements)


@dataclass(frozen=True)
class _Job:
    robot: _PortableRobot
    controller: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    x_eq: np.ndarray
    wrap: np.ndarray
    t_final: float
    dt: float
    integrator: str


def _error(job: _Job, x: np.ndarray) -> float:
    d = x - job.x_eq
    n = job.wrap.size
    if n:
        d[:n] = np.where(job.wrap, (d[:n] + np.pi) % (2 * np.pi) - np.pi, d[:n])
    return float(np.max(np.abs(d)))


def _run_batch(job: _Job, states: np.ndarray) -> list[float]:
    """Final errors ‖x(t_final) − x̄‖∞ of a batch (inf where the simulation failed)."""
    from pinarm.sim import simulate

    robot = job.robot.build()
    nq = robot.nq
    out = []
    for x0 in states:
        try:
            with np.errstate(all="ignore"):  # diverging samples overflow before they are caught
                traj = simulate(
                    robot,
                    job.controller,
                    x0[:nq],
                    x0[nq:],
                    job.t_final,
                    job.dt,
                    integrator=job.integrator,
                )
        except PinarmError:
            out.append(float("inf"))
            continue
        x_end = np.concatenate([traj.q[-1], traj.v[-1]])
        err = _error(job, x_end)
        out.append(err if np.isfinite(err) else float("inf"))
    return out


@dataclass(frozen=True)
class RegionOfAttraction:
    """Which sampled initial states the closed loop brings to the equilibrium.

    Attributes:
        samples: the initial states x0 = (q0, v0), shape (k, 2 nv).
        attracted: whether each ended within ``tol``, shape (k,).
        final_error: ‖x(t_final) − x̄‖∞ of each (inf: the simulation failed), shape (k,).
        x_eq: the equilibrium state, shape (2 nv,).
        tol: the attraction tolerance.
        t_final: the simulated horizon [s].
        fraction: share of attracted samples.
        radius: the largest r such that every sample with ‖(x0 − x̄) / scale‖∞ < r was
            attracted (a conservative inner estimate along the sampled directions).
        scale: per-coordinate scale of that norm, shape (2 nv,).
    """

    samples: np.ndarray
    attracted: np.ndarray
    final_error: np.ndarray
    x_eq: np.ndarray
    tol: float
    t_final: float
    fraction: float
    radius: float
    scale: np.ndarray


def grid_samples(
    x_eq: Any, axes: Sequence[int], spans: Sequence[float], n: int | Sequence[int]
) -> np.ndarray:
    """States x̄ + δ with δ on a regular grid over the coordinates ``axes`` (others zero).

    Args:
        x_eq: the equilibrium state, shape (2 nv,).
        axes: indices into x of the varied coordinates.
        spans: half-widths of the grid along each axis [rad, m, rad/s, m/s].
        n: points per axis (one number or one per axis).

    Returns:
        Shape (Π n_i, 2 nv).
    """
    x_eq = np.asarray(x_eq, dtype=float)
    counts = [n] * len(axes) if isinstance(n, int) else list(n)
    if len(spans) != len(axes) or len(counts) != len(axes):
        raise InputError("spans, n", f"one per axis ({len(axes)})", f"{len(spans)}, {len(counts)}")
    lines = [np.linspace(-s, s, c) for s, c in zip(spans, counts, strict=True)]
    mesh = np.meshgrid(*lines, indexing="ij")
    out = np.tile(x_eq, (mesh[0].size, 1))
    for axis, m in zip(axes, mesh, strict=True):
        out[:, axis] += m.ravel()
    return out


def random_samples(
    x_eq: Any, radius: Any, k: int, rng: np.random.Generator | int | None = 0
) -> np.ndarray:
    """k states x̄ + δ, δ uniform in the box |δ_i| ≤ radius_i, shape (k, 2 nv)."""
    x_eq = np.asarray(x_eq, dtype=float)
    r = np.broadcast_to(np.asarray(radius, dtype=float), x_eq.shape)
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    return x_eq + gen.uniform(-1.0, 1.0, size=(k, x_eq.size)) * r


def _inner_radius(deltas: np.ndarray, attracted: np.ndarray) -> float:
    norms = np.max(np.abs(deltas), axis=1)
    failed = norms[~attracted]
    if failed.size == 0:
        return float(norms.max()) if norms.size else 0.0
    return float(failed.min())


def region_of_attraction(
    robot: Robot,
    controller: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    x_eq: Any,
    samples: Any,
    *,
    t_final: float = 10.0,
    dt: float = 5e-3,
    tol: float = 1e-3,
    wrap: Any = None,
    scale: Any = None,
    integrator: str = "rk4",
    executor: concurrent.futures.Executor | None = None,
    batch_size: int = 8,
    progress: bool = False,
) -> RegionOfAttraction:
    """Simulate every initial state in ``samples`` and report which ones reach ``x_eq``.

    Args:
        robot: the plant.
        controller: ``controller(t, q, v) -> tau`` (picklable for process pools).
        x_eq: the equilibrium state (q̄, 0), shape (2 nv,) (nq = nv robots).
        samples: initial states, shape (k, 2 nv) (see :func:`grid_samples`,
            :func:`random_samples`).
        t_final: horizon [s]; dt: step [s]; integrator: ``"rk4"`` or another of pinarm.sim's.
        tol: attraction tolerance on ‖x(t_final) − x̄‖∞.
        wrap: mask of length nq: angle coordinates whose error is wrapped (default none).
        scale: per-coordinate scale for ``radius`` (default ones).
        executor: where to run (default: a process pool of min(2, cpu) workers).
        batch_size: initial states per submitted task.
        progress: show a rich progress bar.
    """
    if robot.nq != robot.nv:
        raise InputError("robot", "a robot with nq = nv", f"nq = {robot.nq}, nv = {robot.nv}")
    n = 2 * robot.nv
    x_eq = np.array(vector(x_eq, n, "x_eq"))
    states = floats(samples, "samples", f"an array of shape (k, {n})")
    if states.ndim != 2 or states.shape[1] != n or states.shape[0] == 0:
        raise InputError("samples", f"an array of shape (k, {n}), k >= 1", describe(samples))
    if not np.isfinite(states).all():
        raise InputError("samples", "finite values", "an array with NaN or inf")
    t_final = scalar(t_final, "t_final", positive=True)
    dt = scalar(dt, "dt", positive=True)
    tol = scalar(tol, "tol", positive=True)
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise InputError("batch_size", "an integer >= 1", describe(batch_size))
    if not callable(controller):
        raise InputError(
            "controller", "a callable controller(t, q, v) -> tau", describe(controller)
        )
    w = np.zeros(0, dtype=bool) if wrap is None else np.asarray(wrap, dtype=bool)
    if w.size not in (0, robot.nq):
        raise InputError("wrap", f"a mask of length {robot.nq}", describe(wrap))
    sc = np.ones(n) if scale is None else np.array(vector(scale, n, "scale"))
    job = _Job(_PortableRobot.of(robot), controller, x_eq, w, t_final, dt, integrator)
    owned = executor is None
    if owned:
        executor = concurrent.futures.ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1))
    if isinstance(executor, concurrent.futures.ProcessPoolExecutor):
        try:
            pickle.dumps(controller)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            if owned:
                executor.shutdown()
            raise InputError(
                "controller",
                "a picklable controller for a process pool",
                describe(controller),
                f"{exc}; use a module-level class (e.g. pinarm.analysis.StateFeedback) or pass "
                "executor=concurrent.futures.ThreadPoolExecutor()",
            ) from None
    batches = [states[i : i + batch_size] for i in range(0, states.shape[0], batch_size)]
    errors: list[float] = []
    try:
        futures = [executor.submit(_run_batch, job, batch) for batch in batches]
        if progress:
            from rich.progress import Progress

            with Progress(transient=True) as bar:
                task = bar.add_task("region of attraction", total=states.shape[0])
                for future, batch in zip(futures, batches, strict=True):
                    errors.extend(future.result())
                    bar.advance(task, batch.shape[0])
        else:
            for future in futures:
                errors.extend(future.result())
    finally:
        if owned:
            executor.shutdown()
    final = np.array(errors)
    attracted = final <= tol
    return RegionOfAttraction(
        samples=states,
        attracted=attracted,
        final_error=final,
        x_eq=x_eq,
        tol=tol,
        t_final=t_final,
        fraction=float(attracted.mean()),
        radius=_inner_radius((states - x_eq) / sc, attracted),
        scale=sc,
    )
