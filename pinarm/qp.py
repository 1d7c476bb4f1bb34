"""The one place where pinarm builds proxsuite dense QPs.

A QP here is

    minimize    ½ xᵀ H x + g_vecᵀ x
    subject to  A x = b,   l <= C x <= u

(proxsuite's ``H, g, A, b, C, l, u``; the linear term is called ``g_vec`` because ``g`` is
gravity in pinarm). Its Lagrangian is ½ xᵀHx + g_vecᵀx + yᵀ(Ax − b) + zᵀ(Cx − ·), so that at the
solution H x + g_vec + Aᵀ y + Cᵀ z = 0, with z_i > 0 on an active upper bound and z_i < 0 on an
active lower bound.

:class:`DenseQP` builds the proxsuite object once, with every setting fixed *before* ``init``
(proxsuite 0.8 segfaults when ``initial_guess = WARM_START_WITH_PREVIOUS_RESULT`` is set between
``init`` and the first ``solve``), calls ``init`` on the first solve and ``update`` + ``solve``,
warm-started from the previous result, on every later one. Its defaults differ from proxsuite's:

- ``eps_abs = 1e-10`` (proxsuite: 1e-5), so that a QP agrees with a closed form to 1e-9;
- ``check_duality_gap = True``: without it a warm-started solve after an update that
  deactivates an active inequality stops at iteration 0 and returns the previous, now wrong,
  solution (its primal and dual residuals are both zero; only the duality gap, and
  complementarity, show the error);
- a warm-started solve that does not succeed is retried once from x = y = z = 0: from a distant
  previous solution proxsuite may declare a feasible QP primal infeasible after a few
  iterations; and after a failure the next solve starts from zero too (the failed result is no
  starting point: warm-started from it, a solve took 1500 iterations instead of 3);
- ``eps_primal_inf = eps_dual_inf = 1e-6`` (proxsuite: 1e-4): with 1e-4 a feasible QP with a
  task slack of weight 1e6 was declared primal infeasible after 8 iterations, even cold; with
  1e-8 an infeasible one ran to max_iter instead of being detected in 8 iterations;
- ``max_iter = 1000`` (proxsuite: 10 000): these QPs converge in tens of iterations, and a
  QP with contradictory bounds ran its 10 000 iterations in 26 s instead of failing fast.

All measured with proxsuite 0.8.0.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from proxsuite import proxqp

from pinarm.errors import InputError, QPError
from pinarm.validation import FLOAT64, describe, floats, frozen

__all__ = [
    "STATUSES",
    "DenseQP",
    "KKTResiduals",
    "QPData",
    "QPResult",
    "Residuals",
    "kkt_residuals",
    "parse_bounds",
    "raise_for_status",
    "solve_qp",
]

# proxsuite's status names without their PROXQP_ prefix, lower case.
STATUSES: dict[Any, str] = {
    proxqp.QPSolverOutput.PROXQP_SOLVED: "solved",
    proxqp.QPSolverOutput.PROXQP_MAX_ITER_REACHED: "max_iter_reached",
    proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE: "primal_infeasible",
    proxqp.QPSolverOutput.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE: "solved_closest_primal_feasible",
    proxqp.QPSolverOutput.PROXQP_DUAL_INFEASIBLE: "dual_infeasible",
    proxqp.QPSolverOutput.PROXQP_NOT_RUN: "not_run",
}
_SOLVED = proxqp.QPSolverOutput.PROXQP_SOLVED
# Tolerance of proxsuite's infeasibility certificates (module docstring).
_INFEASIBLE = 1e-6
_NAMES = {"H": "H", "g": "g_vec", "A": "A", "b": "b", "C": "C", "l": "l", "u": "u"}


@dataclass(frozen=True)
class QPData:
    """The data of a dense QP (see the module docstring for the problem it states).

    Attributes:
        H: Hessian, shape (n, n), symmetric positive semi-definite.
        g_vec: linear term, shape (n,).
        A: equality matrix, shape (n_eq, n), or None when n_eq = 0.
        b: equality right-hand side, shape (n_eq,), or None.
        C: inequality matrix, shape (n_in, n), or None when n_in = 0.
        l: lower bounds of C x, shape (n_in,) (−inf allowed), or None.
        u: upper bounds of C x, shape (n_in,) (+inf allowed), or None.
    """

    H: np.ndarray
    g_vec: np.ndarray
    A: np.ndarray | None = None
    b: np.ndarray | None = None
    C: np.ndarray | None = None
    l: np.ndarray | None = None  # noqa: E741 (proxsuite's name)
    u: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of variables."""
        return self.H.shape[0]

    @property
    def n_eq(self) -> int:
        """Number of equality constraints."""
        return 0 if self.A is None else self.A.shape[0]

    @property
    def n_in(self) -> int:
        """Number of inequality constraints."""
        return 0 if self.C is None else self.C.shape[0]


class Residuals(NamedTuple):
    """Optimality residuals of a solution, in the QP's own units (∞-norms).

    Attributes:
        primal: max(|A x − b|, violation of l <= C x <= u).
        dual: |H x + g_vec + Aᵀ y + Cᵀ z|.
        duality_gap: proxsuite's duality gap.
    """

    primal: float
    dual: float
    duality_gap: float


class QPResult(NamedTuple):
    """The answer of one solve (a NamedTuple: immutable, and built in 0.2 µs where a frozen
    dataclass takes 0.7 µs, on the control loop's hot path).

    Attributes:
        x: primal solution, shape (n,).
        y: multipliers of A x = b, shape (n_eq,) (H x + g_vec + Aᵀ y + Cᵀ z = 0).
        z: multipliers of l <= C x <= u, shape (n_in,) (> 0 at an active upper bound).
        status: the solver's status, one of :data:`STATUSES`' values (``"solved"``...), or
            ``"non_finite"`` when x came out NaN or inf (non-finite data after the first solve).
        found: True when the status is ``"solved"`` and x is finite.
        solve_time: wall time of the update and the solve [s].
        residuals: the primal and dual residuals and the duality gap at x.
        iterations: the solver's iteration count.
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    status: str
    found: bool
    solve_time: float
    residuals: Residuals
    iterations: int


class DenseQP:
    """A proxsuite dense QP of fixed sizes, built once and re-solved warm-started.

    Args:
        n: number of variables.
        n_eq: number of equality constraints.
        n_in: number of inequality constraints.
        eps_abs: absolute tolerance on the primal and dual residuals (and on the duality gap).
        eps_rel: relative tolerance (proxsuite's: times the norms of the residual's terms), for
            QPs whose terms are large (a heavily weighted slack): their rounding floor is
            about 1e-15 times those norms, which an absolute 1e-10 may never reach.
        max_iter: iteration limit per solve.
        warm_start: start each solve from the previous solution (``False``: every solve is
            cold, from proxsuite's equality-constrained initial guess).
        problem: what the QP is for, used in error messages.

    Not thread-safe: one DenseQP per thread.
    """

    def __init__(
        self,
        n: int,
        n_eq: int = 0,
        n_in: int = 0,
        *,
        eps_abs: float = 1e-10,
        eps_rel: float = 0.0,
        max_iter: int = 1_000,
        warm_start: bool = True,
        problem: str = "QP",
    ) -> None:
        for name, size, minimum in (("n", n, 1), ("n_eq", n_eq, 0), ("n_in", n_in, 0)):
            if isinstance(size, bool) or not isinstance(size, int) or size < minimum:
                raise InputError(name, f"an integer >= {minimum}", describe(size))
        if not (isinstance(eps_abs, float | int) and 0 < eps_abs < 1):
            raise InputError("eps_abs", "a tolerance in (0, 1)", describe(eps_abs))
        self.n, self.n_eq, self.n_in = n, n_eq, n_in
        self.problem = problem
        self.warm_start = warm_start
        self._qp = proxqp.dense.QP(n, n_eq, n_in)
        settings = self._qp.settings
        # Every setting before init (see the module docstring).
        settings.initial_guess = (
            proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            if warm_start
            else proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
        )
        settings.eps_abs = float(eps_abs)
        if not (isinstance(eps_rel, float | int) and 0 <= eps_rel < 1):
            raise InputError("eps_rel", "a tolerance in [0, 1)", describe(eps_rel))
        settings.eps_rel = float(eps_rel)
        settings.check_duality_gap = True
        settings.eps_duality_gap_abs = float(eps_abs)
        settings.eps_duality_gap_rel = float(eps_rel)
        settings.eps_primal_inf = _INFEASIBLE
        settings.eps_dual_inf = _INFEASIBLE
        settings.max_iter = int(max_iter)
        settings.verbose = False
        self._initialized = False
        self._shapes = {
            "H": (n, n),
            "g": (n,),
            "A": (n_eq, n),
            "b": (n_eq,),
            "C": (n_in, n),
            "l": (n_in,),
            "u": (n_in,),
        }
        self._restart = False
        self._zero_x, self._zero_y, self._zero_z = np.zeros(n), np.zeros(n_eq), np.zeros(n_in)

    @property
    def initialized(self) -> bool:
        """True once the first solve has called proxsuite's ``init``."""
        return self._initialized

    def solve_data(self, data: QPData) -> QPResult:
        """Solve the QP of ``data`` (every term replaced); see :meth:`solve`."""
        return self.solve(
            H=data.H, g_vec=data.g_vec, A=data.A, b=data.b, C=data.C, l=data.l, u=data.u
        )

    def solve(
        self,
        *,
        H: np.ndarray | None = None,
        g_vec: np.ndarray | None = None,
        A: np.ndarray | None = None,
        b: np.ndarray | None = None,
        C: np.ndarray | None = None,
        l: np.ndarray | None = None,  # noqa: E741
        u: np.ndarray | None = None,
    ) -> QPResult:
        """Update the given terms (None: unchanged since the last solve) and solve.

        The first call must give every term the sizes require (H and g_vec; A and b when
        n_eq > 0; C, l and u when n_in > 0). Infinite bounds in l and u are allowed. The first
        call checks every term (shape, dtype, finite values); later calls leave the size check
        to proxsuite (which refuses a wrong size with a ValueError, turned into an InputError
        naming the term), and a NaN or inf that reaches the solver gives a non-finite x,
        reported as status ``"non_finite"``: no check on the hot path (about 0.3 µs per term).

        Returns:
            the :class:`QPResult`; it does not raise when the QP is infeasible: look at
            ``found`` and ``status``, or call :func:`raise_for_status`.

        Raises:
            InputError: a term of the wrong shape or dtype, a missing term on the first call,
                non-finite H, g_vec, A, b or C on the first call, or l > u on the first
                call (later, l > u makes the QP primal infeasible: a status, not an error).
        """
        start = time.perf_counter_ns()
        if self._initialized:
            try:  # proxsuite checks the sizes itself (ValueError): no check on the hot path
                self._qp.update(H=H, g=g_vec, A=A, b=b, C=C, l=l, u=u)
            except (TypeError, ValueError) as exc:
                self._refuse(exc, H=H, g=g_vec, A=A, b=b, C=C, l=l, u=u)
        else:
            shapes = self._shapes
            self._init(
                _term(H, shapes["H"], "H"),
                _term(g_vec, shapes["g"], "g_vec"),
                _term(A, shapes["A"], "A"),
                _term(b, shapes["b"], "b"),
                _term(C, shapes["C"], "C"),
                _term(l, shapes["l"], "l"),
                _term(u, shapes["u"], "u"),
            )
        qp = self._qp
        if self._restart:
            qp.solve(self._zero_x, self._zero_y, self._zero_z)
        else:
            qp.solve()
        info = self._info
        raw_status = info.status
        iterations = info.iter
        if raw_status != _SOLVED and self.warm_start and not self._restart:
            # A warm start from a distant previous solution can make proxsuite declare a
            # feasible QP infeasible (its certificate uses the dual steps): retry from zero.
            qp.solve(self._zero_x, self._zero_y, self._zero_z)
            raw_status = info.status
            iterations += info.iter
        # After a failure the previous result is no starting point: restart from zero.
        self._restart = self.warm_start and raw_status != _SOLVED
        elapsed = (time.perf_counter_ns() - start) * 1e-9
        x = self._x.copy()
        if math.isfinite(sum(x.tolist())):
            status = STATUSES.get(raw_status, str(raw_status))
            found = raw_status == _SOLVED
        else:
            status, found = "non_finite", False
        return QPResult(
            x,
            self._y.copy(),
            self._z.copy(),
            status,
            found,
            elapsed,
            Residuals(info.pri_res, info.dua_res, info.duality_gap),
            iterations,
        )

    def _refuse(self, exc: Exception, **terms: Any) -> None:
        """Turn proxsuite's refusal of an update into an InputError naming the term."""
        for key, value in terms.items():
            if value is not None:
                _term(value, self._shapes[key], _NAMES[key])  # raises for the culprit
        raise InputError("solve", "terms proxsuite accepts", str(exc).strip().splitlines()[-1])

    def _init(self, H, g_vec, A, b, C, l, u) -> None:  # noqa: E741
        required = {"H": H, "g_vec": g_vec}
        if self.n_eq:
            required.update(A=A, b=b)
        if self.n_in:
            required.update(C=C, l=l, u=u)
        missing = [name for name, value in required.items() if value is None]
        if missing:
            raise InputError(
                "solve",
                f"every term on the first call of a QP with n_eq={self.n_eq}, n_in={self.n_in}",
                f"none for {', '.join(missing)}",
            )
        for name, value in required.items():
            if name not in ("l", "u") and not np.isfinite(value).all():
                raise InputError(name, "finite values", "NaN or inf entries")
            if name in ("l", "u") and np.isnan(value).any():
                raise InputError(name, "numbers or ±inf", "NaN entries")
        if self.n_in and (l > u).any():
            i = int(np.flatnonzero(l > u)[0])
            raise InputError("l, u", "l <= u", f"l[{i}] = {l[i]:g} > u[{i}] = {u[i]:g}")
        self._qp.init(H, g_vec, A, b, C, l, u)
        self._initialized = True
        # Live views of proxsuite's results (the sizes are fixed: no reallocation).
        results = self._qp.results
        self._info = results.info
        self._x, self._y, self._z = results.x, results.y, results.z


def _term(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray | None:
    if value is None:
        return None
    if type(value) is np.ndarray and value.shape == shape and value.dtype is FLOAT64:
        return value
    arr = floats(value, name, f"an array of shape {shape}")
    if arr.shape != shape:
        raise InputError(name, f"an array of shape {shape}", describe(value))
    return arr


def parse_bounds(value: Any, n: int, name: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(lower, upper) from None, a tuple (lower, upper), or a symmetric limit |x| <= value.

    A tuple is always a pair (each entry a number or shape (n,), ±inf allowed); a number, a
    list or an array is a symmetric limit (>= 0). Both are returned as read-only float64 copies.
    """
    if value is None:
        return None
    if isinstance(value, tuple):
        if len(value) != 2:
            raise InputError(name, "a pair (lower, upper) or a symmetric limit", describe(value))
        lower = _limit(value[0], n, f"{name}[0]")
        upper = _limit(value[1], n, f"{name}[1]")
    else:
        upper = _limit(value, n, name)
        if (upper < 0).any():
            raise InputError(name, "a symmetric limit >= 0 (or a tuple (lower, upper))", upper)
        lower = -upper
    if (lower > upper).any():
        i = int(np.flatnonzero(lower > upper)[0])
        raise InputError(
            name, "lower <= upper", f"lower[{i}] = {lower[i]} > upper[{i}] = {upper[i]}"
        )
    return frozen(lower), frozen(upper)


def _limit(value: Any, n: int, name: str) -> np.ndarray:
    if isinstance(value, int | float) and not isinstance(value, bool):
        arr = np.full(n, float(value))
    else:
        arr = floats(value, name, f"a number or a vector of length {n}")
        if arr.shape != (n,):
            raise InputError(name, f"a number or a vector of length {n}", describe(value))
    if np.isnan(arr).any():
        raise InputError(name, "numbers (±inf allowed)", "NaN")
    return arr


def raise_for_status(result: QPResult, problem: str, detail: str = "") -> QPResult:
    """``result`` if it was found, else raise :class:`~pinarm.errors.QPError` with its status."""
    if not result.found:
        raise QPError(problem, result.status, detail, result)
    return result


def solve_qp(data: QPData, *, eps_abs: float = 1e-10, problem: str = "QP") -> QPResult:
    """Solve one QP cold (build, init, solve); raise QPError when it is not solved.

    For a QP solved at every control tick, keep a :class:`DenseQP` instead.
    """
    qp = DenseQP(data.n, data.n_eq, data.n_in, eps_abs=eps_abs, warm_start=False, problem=problem)
    return raise_for_status(qp.solve_data(data), problem)


@dataclass(frozen=True)
class KKTResiduals:
    """The KKT conditions of a QP at a candidate solution, recomputed in numpy (∞-norms).

    Attributes:
        primal: max(|A x − b|, violation of l <= C x <= u).
        stationarity: |H x + g_vec + Aᵀ y + Cᵀ z|.
        complementarity: max_i |z_i| × the distance of C_i x to the bound z_i's sign points at
            (upper for z_i > 0, lower for z_i < 0), plus any z_i of the wrong sign for an
            infinite bound.
    """

    primal: float
    stationarity: float
    complementarity: float

    def max(self) -> float:
        """The largest of the three residuals."""
        return max(self.primal, self.stationarity, self.complementarity)


def kkt_residuals(data: QPData, result: QPResult) -> KKTResiduals:
    """The KKT residuals of ``data`` at ``result``'s (x, y, z), computed independently."""
    x, y, z = result.x, result.y, result.z
    stationarity = data.H @ x + data.g_vec
    primal = 0.0
    complementarity = 0.0
    A, b, C, l, u = data.A, data.b, data.C, data.l, data.u  # noqa: E741
    if data.n_eq and A is not None and b is not None:
        stationarity = stationarity + A.T @ y
        primal = float(np.max(np.abs(A @ x - b)))
    if data.n_in and C is not None and l is not None and u is not None:
        stationarity = stationarity + C.T @ z
        cx = C @ x
        violation = np.maximum(np.maximum(cx - u, l - cx), 0.0)
        primal = max(primal, float(violation.max()))
        with np.errstate(invalid="ignore"):
            upper_gap = np.where(np.isfinite(u), np.abs(u - cx), 0.0)
            lower_gap = np.where(np.isfinite(l), np.abs(cx - l), 0.0)
        terms = np.where(z > 0, z * upper_gap, -z * lower_gap)
        wrong_sign = np.where(np.isfinite(u), 0.0, np.maximum(z, 0.0)) + np.where(
            np.isfinite(l), 0.0, np.maximum(-z, 0.0)
        )
        complementarity = float(np.max(np.abs(terms) + wrong_sign))
    return KKTResiduals(primal, float(np.max(np.abs(stationarity))), complementarity)
