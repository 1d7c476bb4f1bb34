"""Batched dynamics in C++ threads: Pinocchio's ``rneaInParallel`` / ``abaInParallel``.

One :class:`ParallelDynamics` owns a ``pin.ModelPool`` (one ``Data`` per thread) for one
``pin.Model``; a batch is N states, one per row::

    from pinarm.parallel import ParallelDynamics
    batch = ParallelDynamics(robot.model)        # threads: default_threads()
    TAU = batch.rnea(Q, V, A)                    # (N, nq), (N, nv), (N, nv) -> (N, nv)
    A = batch.aba(Q, V, F)                       # F: generalized force, (N, nv) -> (N, nv)
    TAU = batch.rnea_rows(Q, V, A)               # the same without the checks, for arrays
                                                 # a caller has checked (float64, C order)

Row i of the result is ``pin.rnea(model, data, Q[i], V[i], A[i])`` bit for bit, resp.
``pin.aba(model, data, Q[i], V[i], F[i], pin.Convention.WORLD)``: ``abaInParallel`` runs ABA in
Pinocchio's WORLD convention, which differs from ``pin.aba``'s LOCAL default by rounding
amplified by M's conditioning (up to ~1e-10 relative on the Panda); ``robot.aba`` uses WORLD
too. These
are the bare algorithms: no force elements, no actuation matrix (``robot.rnea`` / ``robot.aba``
on (N, ·) arrays add them). Inputs are checked like the single-state calls: float64 2-D arrays
of the right widths and the same number of rows, finite, every row of norm <= 1e100,
normalized quaternion parts (InputError naming the argument and the row); ``aba`` raises
SingularityError naming the first row where M(q) is singular. Pinocchio's threads take (nq, N)
column-major arrays: a C-ordered (N, nq) array's transpose is one, so nothing is copied, and
the result is written in place into a new C-ordered (N, nv) array.

The threads share the machine's cores with everything else in the process: after a large numpy
matrix product OpenBLAS's own threads keep spinning for a while, and a batch started then runs
as if on fewer cores (on the 2-core benchmark machine a 10⁴-state Panda rnea batch lost all its
2-thread speed-up that way; ``benchmarks/batch.py``). Where batches follow big products, limit
numpy's threads (``OPENBLAS_NUM_THREADS=1``, or ``threadpoolctl``).

A ParallelDynamics is not thread-safe itself (its pool's Data are shared by its calls); use one
per calling thread.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError, SingularityError
from pinarm.validation import describe, rows

__all__ = [
    "MAX_DEFAULT_THREADS",
    "ParallelDynamics",
    "check_normalized",
    "default_threads",
    "thread_count",
]

MAX_DEFAULT_THREADS = 8
"""The default number of threads is the machine's cores, at most this many."""


def default_threads() -> int:
    """The cores this process may run on, at most :data:`MAX_DEFAULT_THREADS` (at least 1)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_DEFAULT_THREADS))


def thread_count(threads: Any) -> int:
    """``threads`` checked (an int >= 1), or :func:`default_threads` for None."""
    if threads is None:
        return default_threads()
    if isinstance(threads, bool) or not isinstance(threads, int | np.integer) or threads < 1:
        raise InputError(
            "threads", "an integer >= 1 (or None for the machine's cores)", describe(threads)
        )
    return int(threads)


def check_normalized(model: pin.Model, Q: np.ndarray, name: str) -> None:
    """Raise InputError naming ``name`` and the first row of Q (N, nq) that is not normalized."""
    for i, q in enumerate(Q):
        if not pin.isNormalized(model, q, 1e-9):
            raise InputError(
                name,
                "configurations whose unit-complex and quaternion parts have norm 1",
                f"row {i}: {q.tolist()}",
                "use pinocchio.normalize on each row",
            )


class ParallelDynamics:
    """RNEA and ABA over batches of states for one model, on ``threads`` C++ threads.

    Args:
        model: the ``pin.Model`` (not copied; do not change it in place afterwards).
        threads: number of threads, >= 1; default :func:`default_threads`.
    """

    def __init__(self, model: pin.Model, threads: int | None = None) -> None:
        self.model = model
        self.threads = thread_count(threads)
        self.pool = pin.ModelPool(model, self.threads)
        self._nq = model.nq
        self._nv = model.nv
        self._check_normalized = model.nq != model.nv

    def __repr__(self) -> str:
        return f"ParallelDynamics({self.model.name!r}, nq={self._nq}, threads={self.threads})"

    def _states(self, Q: ArrayLike, V: ArrayLike, W: Any, third: str) -> tuple[np.ndarray, ...]:
        Q = rows(Q, self._nq, "Q")
        V = rows(V, self._nv, "V")
        W = rows(W, self._nv, third)
        n = Q.shape[0]
        for name, X in (("V", V), (third, W)):
            if X.shape[0] != n:
                raise InputError(name, f"{n} rows, as many as Q", describe(X))
        if self._check_normalized:
            check_normalized(self.model, Q, "Q")
        return Q, V, W

    def rnea(self, Q: ArrayLike, V: ArrayLike, A: ArrayLike) -> NDArray[np.float64]:
        """Inverse dynamics M(q) a + C(q, v) v + g(q) of every row [N, N m], shape (N, nv).

        Args:
            Q: configurations, shape (N, nq).
            V: velocities [m/s, rad/s], shape (N, nv).
            A: accelerations [m/s², rad/s²], shape (N, nv).
        """
        return self.rnea_rows(*self._states(Q, V, A, "A"))

    def rnea_rows(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        """:meth:`rnea` of arrays already checked (float64, (N, nq), (N, nv), (N, nv))."""
        out = np.empty((Q.shape[0], self._nv))
        if Q.shape[0]:
            pin.rneaInParallel(self.threads, self.pool, Q.T, V.T, A.T, out.T)
        return out

    def aba(self, Q: ArrayLike, V: ArrayLike, F: Any) -> NDArray[np.float64]:
        """Forward dynamics a = M(q)⁻¹ (f − C(q, v) v − g(q)) of every row, shape (N, nv).

        Args:
            Q: configurations, shape (N, nq).
            V: velocities [m/s, rad/s], shape (N, nv).
            F: generalized forces (one per velocity coordinate) [N, N m], shape (N, nv).

        Raises:
            SingularityError: M(q) is singular at some row (the acceleration is undefined).
        """
        return self.aba_rows(*self._states(Q, V, F, "F"))

    def aba_rows(self, Q: np.ndarray, V: np.ndarray, F: np.ndarray) -> np.ndarray:
        """:meth:`aba` of arrays already checked (float64, (N, nq), (N, nv), (N, nv)).

        Raises:
            SingularityError: M(q) is singular at some row.
        """
        out = np.empty((Q.shape[0], self._nv))
        if Q.shape[0]:
            pin.abaInParallel(self.threads, self.pool, Q.T, V.T, F.T, out.T)
            if not np.isfinite(out).all():
                i = int(np.flatnonzero(~np.isfinite(out).all(axis=1))[0])
                raise SingularityError(
                    "M(q)",
                    f"the articulated-body algorithm divided by zero at row {i}, "
                    f"q = {Q[i].tolist()}: the acceleration is undefined there",
                    Q[i].copy(),
                )
        return out
