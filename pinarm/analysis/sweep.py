"""Many closed-loop simulations on an executor: what travels to the workers, how work is split.

The sweeps of :mod:`pinarm.analysis` (:func:`~pinarm.analysis.region_of_attraction`,
:func:`~pinarm.analysis.monte_carlo`) cut their samples into chunks and run one task per chunk on
an executor:

* ``"serial"``: in this process, one chunk after the other;
* any :class:`concurrent.futures.Executor` (``ProcessPoolExecutor``, ``ThreadPoolExecutor``,
  Dask's ``Client.get_executor()``), or anything with ``submit(fn, *args) -> future``;
* a ``distributed.Client`` (the ``dask`` extra): its executor, tasks not deduplicated by hash;
* None: a ``ProcessPoolExecutor`` of ``min(2, os.cpu_count())`` workers, created and shut down
  here (an executor that is passed in is left open).

What travels with each task is the chunk's samples and one job description: the robot as its
Pinocchio model, metadata and force elements (``Robot.__reduce__``; the worker builds a Robot with
its own ``Data``), the controller (pickled: pinarm's controllers pickle as their constructor
call, see :class:`pinarm.control.base.Rebuilt`) and the sweep's settings. Every task works on its
own copy of the robot and of the controller, so threads never share a ``pin.Data``, a solver or a
controller's state.

The default chunking depends on the number of samples only, never on the executor, so that
every executor computes the same chunks and gives the same numbers to the bit: at least
:data:`MIN_TASKS` tasks (work for every worker of a small pool), of at most :data:`MAX_CHUNK`
samples (many tasks for a large cluster). A task of a region of attraction steps its chunk
together (:func:`pinarm.sim.simulate_batch`), so the per-task cost (pickling the job,
scheduling, rebuilding the robot and the controller: about a millisecond, a few with Dask) stays
far below its simulations (``benchmarks/sweeps.py`` measures it). Another chunking changes a
result only by rounding (the batched matrix products), about 1e-15.
"""

from __future__ import annotations

import concurrent.futures
import copy
import math
import os
import pickle
from collections.abc import Callable
from typing import Any

import numpy as np

from pinarm.errors import InputError, SimulationError
from pinarm.robot import Robot
from pinarm.validation import describe

__all__ = [
    "CONTROLLER_FAILURE",
    "MAX_CHUNK",
    "MIN_TASKS",
    "check_travelling",
    "chunk_size",
    "diverged",
    "private_copy",
    "resolve_executor",
    "run_chunks",
]

#: simulate_batch's reason for a copy whose controller raised says "the controller raised
#: <Error>: ..." (pinarm.sim.simulate.raised).
CONTROLLER_FAILURE = "the controller raised "
#: The default chunking: at least this many tasks...
MIN_TASKS = 8
#: ... of at most this many samples each.
MAX_CHUNK = 256


def private_copy(robot: Robot, controller: Any) -> tuple[Robot, Any]:
    """A Robot with its own ``Data`` and a copy of ``controller`` (deep: its own robot and Data;
    a plain function is its own copy)."""
    return Robot(robot.model.copy(), robot.info, robot.force_elements), copy.deepcopy(controller)


def diverged(exc: SimulationError) -> bool:
    """True when the simulation stopped because the motion diverged (non-finite or overflowing
    state, acceleration or efforts, or a singular M(q) met by the articulated-body algorithm),
    False when it stopped on an exception of the controller (or of a disturbance), chained to
    it, or at a limit: ``exc.diverged`` (:attr:`pinarm.errors.SimulationError.kind`)."""
    return exc.diverged


class _Serial(concurrent.futures.Executor):
    """Runs each task when it is submitted, in this process."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Any:
        future: concurrent.futures.Future = concurrent.futures.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:
            future.set_exception(exc)
        return future


def _is_dask_client(executor: Any) -> bool:
    return type(executor).__module__.startswith("distributed") and hasattr(executor, "get_executor")


def _remote(executor: Any) -> bool:
    """Whether tasks leave this process (their arguments are pickled)."""
    return not isinstance(executor, _Serial | concurrent.futures.ThreadPoolExecutor)


def check_travelling(name: str, value: Any, executor: Any) -> None:
    """InputError naming ``name`` when ``value`` cannot travel to (or be copied for) the tasks."""
    try:
        if _remote(executor):
            pickle.dumps(value)
        else:
            copy.deepcopy(value)
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        remote = _remote(executor)
        raise InputError(
            name,
            f"a picklable {name} (the tasks run in other processes)"
            if remote
            else f"a {name} copy.deepcopy takes (every task works on its own copy)",
            describe(value),
            f"{exc}; use a module-level class (pinarm's controllers, "
            "pinarm.analysis.StateFeedback), not a lambda or a closure"
            + (", or executor='serial' or a ThreadPoolExecutor" if remote else ""),
        ) from None


def chunk_size(batch_size: Any, k: int) -> int:
    """Samples per task: ``batch_size``, or when it is None ⌈k / MIN_TASKS⌉, at most MAX_CHUNK."""
    if batch_size is None:
        return max(1, min(MAX_CHUNK, math.ceil(k / MIN_TASKS)))
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise InputError("batch_size", "an integer >= 1, or None (automatic)", describe(batch_size))
    return batch_size


def run_chunks(
    task: Callable[[Any, np.ndarray], list[Any]],
    job: Any,
    samples: np.ndarray,
    *,
    travelling: dict[str, Any],
    executor: Any,
    batch_size: int | None,
    progress: bool,
    label: str,
) -> list[Any]:
    """``task(job, chunk)`` on every chunk of ``samples`` (rows), results concatenated in order.

    Args:
        task: a module-level function returning one result per row of its chunk.
        job: what every task needs besides its rows (pickled for remote executors).
        travelling: the job's user-given parts by argument name (the controller...), checked
            first (:func:`check_travelling`).
        samples: shape (k, ...), cut along the first axis.
        executor: see the module docstring.
        batch_size: rows per task, or None (:func:`chunk_size`).
        progress: show a rich progress bar, advanced as chunks complete.
        label: the bar's text.
    """
    if not isinstance(progress, bool):
        raise InputError("progress", "True or False", describe(progress))
    pool, owned = resolve_executor(executor)
    try:
        for name, value in travelling.items():
            check_travelling(name, value, pool)
        size = chunk_size(batch_size, samples.shape[0])
        chunks = [samples[i : i + size] for i in range(0, samples.shape[0], size)]
        starts = range(0, samples.shape[0], size)
        futures = [
            pool.submit(_tagged, task, job, start, chunk)
            for start, chunk in zip(starts, chunks, strict=True)
        ]
        results: list[Any] = []
        if not progress:
            for future, start, chunk in zip(futures, starts, chunks, strict=True):
                results.extend(_verified(future.result(), start, chunk.shape[0]))
            return results
        from rich.progress import Progress

        with Progress(transient=True) as bar:
            line = bar.add_task(label, total=samples.shape[0])
            for future, start, chunk in zip(futures, starts, chunks, strict=True):
                results.extend(_verified(future.result(), start, chunk.shape[0]))
                bar.advance(line, chunk.shape[0])
        return results
    finally:
        if owned:
            pool.shutdown(cancel_futures=True)


def _tagged(
    task: Callable[[Any, np.ndarray], list[Any]], job: Any, start: int, chunk: np.ndarray
) -> tuple[int, int, list[Any]]:
    """``task(job, chunk)`` with the chunk's first row and row count, so that the caller can
    tell which chunk a result belongs to."""
    return start, chunk.shape[0], list(task(job, chunk))


def _verified(result: Any, start: int, count: int) -> list[Any]:
    """The rows of a :func:`_tagged` result for the chunk of ``count`` rows from ``start``;
    InputError naming ``executor`` for a result that is another chunk's, or that has more or
    fewer rows (an executor that drops, repeats or mixes up results)."""
    expected = f"the {count} results of rows {start}..{start + count - 1}"
    if not (isinstance(result, tuple) and len(result) == 3):
        raise InputError("executor", expected, f"a task result {describe(result)}")
    got_start, got_count, rows = result
    if (got_start, got_count) != (start, count):
        raise InputError(
            "executor",
            expected,
            f"the result of rows {got_start}..{got_start + got_count - 1} in their place",
        )
    if not isinstance(rows, list) or len(rows) != count:
        got = len(rows) if isinstance(rows, list) else describe(rows)
        raise InputError("executor", expected, f"{got} results")
    return rows


def resolve_executor(executor: Any) -> tuple[Any, bool]:
    """The executor to submit to and whether it was created here (and is to be shut down)."""
    if executor is None:
        return concurrent.futures.ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1)), True
    if isinstance(executor, str):
        if executor != "serial":
            raise InputError(
                "executor", "'serial', an Executor, a distributed.Client or None", repr(executor)
            )
        return _Serial(), True
    if _is_dask_client(executor):
        return executor.get_executor(pure=False), False
    if not callable(getattr(executor, "submit", None)):
        raise InputError(
            "executor",
            "'serial', a concurrent.futures.Executor, a distributed.Client or None",
            describe(executor),
        )
    return executor, False
