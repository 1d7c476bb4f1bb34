"""Region of attraction of a closed-loop equilibrium, estimated by simulation.

Each initial state of a grid or a random sample is simulated for ``t_final`` seconds (the
states of a task stepped together by :func:`pinarm.sim.simulate_batch`, each row following
:func:`pinarm.sim.simulate` to rounding); it counts as attracted when its final state lies within
``tol`` of the equilibrium (‖x(t_final) − x̄‖∞, angle errors wrapped to [−π, π) where ``wrap``
says so), and as not attracted when it ends farther or its motion diverges (non-finite or
overflowing state, acceleration or efforts, a singular M(q)). Every other failure is an error
of the set-up and reaches the caller: a wrong argument or integrator name, a controller that
returns a wrong shape or raises (the :class:`~pinarm.errors.SimulationError` chained to its
exception).

The simulations run on an executor, in chunks of initial states (:mod:`pinarm.analysis.sweep`):
``"serial"``, a ``concurrent.futures`` executor, a ``distributed.Client`` or its executor, or
by default a process pool of ``min(2, os.cpu_count())`` workers. Each task simulates its chunk on
its own copy of the robot and of the controller; for executors that leave the process the
controller must pickle (pinarm's controllers and :class:`pinarm.analysis.StateFeedback` do; a
lambda does not). The result does not depend on the executor; another chunking (``batch_size``)
changes the final errors by rounding only.

A rich progress bar is shown only with ``progress=True``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis.sweep import CONTROLLER_FAILURE, diverged, private_copy, run_chunks
from pinarm.errors import InputError, SimulationError
from pinarm.robot import Robot
from pinarm.sim.integrators import integrator_named
from pinarm.validation import describe, floats, scalar, vector

__all__ = [
    "AttractionJob",
    "RegionOfAttraction",
    "final_errors",
    "grid_samples",
    "random_samples",
    "region_of_attraction",
]


@dataclass(frozen=True)
class AttractionJob:
    """What every task of :func:`region_of_attraction` simulates (it pickles, for executors
    that leave the process).

    Attributes:
        robot: the robot.
        controller: the closed loop's law ``controller(t, q, v) -> tau``.
        x_eq: the equilibrium state (q, v), shape (nq + nv,).
        wrap: which of the first entries of the error are angles wrapped to [−π, π), shape (n,).
        t_final: simulated time of each state [s].
        dt: time step [s].
        integrator: the integrator's name (``"rk4"``...).
    """

    robot: Robot
    controller: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    x_eq: np.ndarray
    wrap: np.ndarray
    t_final: float
    dt: float
    integrator: str


def _error(job: AttractionJob, x: np.ndarray) -> float:
    d = x - job.x_eq
    n = job.wrap.size
    if n:
        d[:n] = np.where(job.wrap, (d[:n] + np.pi) % (2 * np.pi) - np.pi, d[:n])
    return float(np.max(np.abs(d)))


def _run_one(job: AttractionJob, robot: Robot, controller: Any, x0: np.ndarray) -> float:
    """One state with :func:`pinarm.sim.simulate`: its final error, inf if its motion diverged;
    a failure of the controller is raised (chained to the controller's exception)."""
    from pinarm.sim import simulate

    nq = robot.nq
    try:
        with np.errstate(all="ignore"):
            traj = simulate(
                robot, controller, x0[:nq], x0[nq:], job.t_final, job.dt, job.integrator
            )
    except SimulationError as exc:
        if diverged(exc):
            return float("inf")
        raise
    return _error(job, np.concatenate([traj.q[-1], traj.v[-1]]))


def final_errors(job: AttractionJob, states: np.ndarray) -> list[float]:
    """One task of :func:`region_of_attraction`: the final errors ‖x(t_final) − x̄‖∞ of the
    states of a chunk, shape (n, nq + nv) (inf where the motion diverged), stepped together by
    :func:`pinarm.sim.simulate_batch` on one thread (the executor gives the parallelism), only
    the final state kept. A copy that the batch took out because its controller raised is
    simulated alone, which raises that error with its cause."""
    from pinarm.sim import simulate_batch

    if states.shape[0] == 0:
        return []
    robot, controller = private_copy(job.robot, job.controller)
    nq = robot.nq
    try:
        with np.errstate(all="ignore"):  # diverging copies overflow before they are caught
            run = simulate_batch(
                robot,
                controller,
                states[:, :nq],
                states[:, nq:],
                job.t_final,
                job.dt,
                job.integrator,
                record="final",
                threads=1,
                failure="continue",
            )
    except SimulationError as exc:
        if diverged(exc):  # a failure of the whole batch that is no controller's error
            return [float("inf")] * states.shape[0]
        raise
    out = []
    finals = np.hstack([run.final_q, run.final_v])
    for x0, x_end, failed, why in zip(states, finals, run.failed, run.failures, strict=True):
        if failed and why is not None and CONTROLLER_FAILURE in why:
            err = _run_one(job, robot, controller, x0)
        else:
            err = float("inf") if failed else _error(job, x_end)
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
    x_eq: ArrayLike, axes: Sequence[int], spans: Sequence[float], n: int | Sequence[int]
) -> NDArray[np.float64]:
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
    x_eq: ArrayLike, radius: ArrayLike, k: int, rng: np.random.Generator | int | None = 0
) -> NDArray[np.float64]:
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
    x_eq: ArrayLike,
    samples: ArrayLike,
    *,
    t_final: float = 10.0,
    dt: float = 5e-3,
    tol: float = 1e-3,
    wrap: ArrayLike | None = None,
    scale: ArrayLike | None = None,
    integrator: str = "rk4",
    executor: Any = None,
    batch_size: int | None = None,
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
        executor: where to run: ``"serial"``, a ``concurrent.futures.Executor``, a
            ``distributed.Client`` (or its ``get_executor()``); default None: a process pool of
            min(2, cpu) workers, shut down at the end.
        batch_size: initial states per task; None: ⌈k / 8⌉, at most 256
            (:mod:`pinarm.analysis.sweep`).
        progress: show a rich progress bar.

    Raises:
        InputError: a wrong argument, a controller that cannot travel to the tasks, or one
            returning a wrong shape.
        UnknownNameError: an unknown integrator.
        SimulationError: a simulation that stopped on an error of the controller (chained to it).
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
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
    integrator_named(integrator)
    if not callable(controller):
        raise InputError(
            "controller", "a callable controller(t, q, v) -> tau", describe(controller)
        )
    w = np.zeros(0, dtype=bool) if wrap is None else np.asarray(wrap, dtype=bool)
    if w.size not in (0, robot.nq):
        raise InputError("wrap", f"a mask of length {robot.nq}", describe(wrap))
    sc = np.ones(n) if scale is None else np.array(vector(scale, n, "scale"))
    job = AttractionJob(robot, controller, x_eq, w, t_final, dt, integrator)
    errors = run_chunks(
        final_errors,
        job,
        states,
        travelling={"controller": controller},
        executor=executor,
        batch_size=batch_size,
        progress=progress,
        label="region of attraction",
    )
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
