"""Input checks at pinarm's public boundary, cheap on the hot path.

A float64 numpy vector of the right shape costs one type test, one dtype test, one shape test and
one range test, ``math.hypot(*x.tolist()) <= 1e100`` (about 0.15 µs where
``np.isfinite(x).all()`` costs 1 µs; hypot scales internally, so it never overflows): NaN fails
every comparison, ±inf exceeds the bound, and so does a vector of norm beyond ``MAGNITUDE`` =
1e100, whose products would overflow inside the dynamics and come back as inf without an error.
Anything else (lists, integer arrays, scalars) takes the slow path, which converts or raises an
:class:`~pinarm.errors.InputError` naming the argument.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError

__all__ = [
    "FLOAT64",
    "MAGNITUDE",
    "array",
    "describe",
    "fast_path",
    "floats",
    "frozen",
    "matrix",
    "rows",
    "scalar",
    "vector",
]

FLOAT64 = np.dtype(np.float64)
"""The float64 dtype, for the fast paths' ``x.dtype is FLOAT64`` tests."""
MAGNITUDE = 1e100
_hypot = math.hypot


def describe(x: Any) -> str:
    """A short description of a received value for error messages."""
    if isinstance(x, np.ndarray):
        return f"array of shape {x.shape} and dtype {x.dtype}"
    if isinstance(x, list | tuple):
        return f"{type(x).__name__} of length {len(x)}"
    text = repr(x)
    return text if len(text) <= 60 else text[:57] + "..."


def floats(x: ArrayLike, name: str, expected: str = "an array of numbers") -> NDArray[np.float64]:
    """``x`` as a float64 array (any shape, any values; no copy when it is one already).

    Raises InputError naming ``name`` (with ``expected``) for strings, None and anything numpy
    cannot convert to numbers.
    """
    if isinstance(x, str | bytes) or x is None:
        raise InputError(name, expected, describe(x))
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(name, expected, describe(x)) from None
    return arr


def array(x: ArrayLike, ndim: int, name: str, *, read_only: bool = False) -> NDArray[np.float64]:
    """A new float64 array of ``x`` with ``ndim`` dimensions (any shape, any values).

    With ``read_only`` the copy is frozen (``flags.writeable = False``). Raises InputError
    naming ``name`` for values that are not numbers or have another number of dimensions.
    """
    try:
        arr = np.array(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(name, f"a {ndim}-D array of numbers", describe(x)) from None
    if arr.ndim != ndim:
        raise InputError(name, f"a {ndim}-D array", describe(x))
    if read_only:
        arr.flags.writeable = False
    return arr


def frozen(x: ArrayLike) -> NDArray[np.float64]:
    """A read-only float64 copy of ``x`` (trusted values: no checks)."""
    arr = np.array(x, dtype=np.float64)
    arr.flags.writeable = False
    return arr


def _convert(x: ArrayLike, name: str) -> NDArray[np.float64]:
    if isinstance(x, np.ndarray):
        if x.dtype.kind not in "biuf":
            raise InputError(name, "a real numeric array", describe(x))
        return x.astype(np.float64)
    return floats(x, name)


def _in_range(arr: np.ndarray) -> bool:
    return _hypot(*arr.ravel().tolist()) <= MAGNITUDE  # False for NaN and inf too


def _out_of_range(arr: np.ndarray, name: str) -> InputError:
    expected = f"finite values of norm at most {MAGNITUDE:g}"
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        where = tuple(int(i) for i in np.unravel_index(bad[0], arr.shape))
        index = where[0] if len(where) == 1 else where
        return InputError(name, expected, f"{arr.ravel()[bad[0]]} at index {index}")
    return InputError(name, expected, f"norm {math.hypot(*arr.ravel().tolist()):.3g}")


def vector(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """``x`` as a finite float64 vector of shape (n,); raise InputError otherwise."""
    if type(x) is np.ndarray and x.dtype is FLOAT64 and x.shape == (n,):
        if _hypot(*x.tolist()) <= MAGNITUDE:
            return x
        raise _out_of_range(x, name)
    arr = _convert(x, name)
    if arr.shape != (n,):
        if arr.ndim != 1:
            raise InputError(name, f"a 1-D vector of length {n}", describe(x))
        raise InputError(name, f"a vector of length {n}", describe(x))
    if not _in_range(arr):
        raise _out_of_range(arr, name)
    return arr


def rows(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """``x`` as a float64 array of shape (N, n), every row finite and of norm <= ``MAGNITUDE``.

    The batch form of :func:`vector` (N >= 0 states, one per row). A float64 array is returned
    as is; the check is one max and one min over the array (no temporary; NaN propagates through
    both) and runs row by row only when they fail, to name the first bad row. Raises InputError
    naming ``name``. (A single pass, the sum of squares by ``np.vdot``, is twice as fast alone but
    runs on OpenBLAS's threads, which then compete with Pinocchio's batch threads on a loaded
    machine: a 10⁴-state Panda ``robot.rnea`` batch measured 1.5–2.2× slower.)
    """
    if not (type(x) is np.ndarray and x.dtype is FLOAT64):
        x = _convert(x, name)
    if x.ndim != 2 or x.shape[1] != n:
        raise InputError(name, f"a 2-D array of shape (N, {n})", describe(x))
    bound = MAGNITUDE / math.sqrt(max(n, 1))
    if x.size and not (-bound <= float(x.min()) and float(x.max()) <= bound):
        for i, row in enumerate(x):
            if not _in_range(row):
                error = _out_of_range(row, name)
                raise InputError(name, error.expected, f"row {i}: {error.received}")
    return x


def fast_path(*sizes: int) -> Callable[..., bool]:
    """A predicate for 1 to 3 arrays: all float64 vectors of these sizes, jointly in range.

    It is the fast path of :func:`vector` for several arguments at once (one range test over
    their concatenation); when it says False, check each argument with :func:`vector`, which
    names the one at fault (or passes them all: the joint norm may exceed the bound alone).
    """
    shapes = [(n,) for n in sizes]
    nd, f64, hypot, bound = np.ndarray, FLOAT64, _hypot, MAGNITUDE
    if len(shapes) == 1:
        (s1,) = shapes

        def ok1(x: ArrayLike) -> bool:
            return (
                type(x) is nd and x.dtype is f64 and x.shape == s1 and hypot(*x.tolist()) <= bound
            )

        return ok1
    if len(shapes) == 2:
        s1, s2 = shapes

        def ok2(x: ArrayLike, y: ArrayLike) -> bool:
            return (
                type(x) is nd
                and type(y) is nd
                and x.dtype is f64
                and y.dtype is f64
                and x.shape == s1
                and y.shape == s2
                and hypot(*x.tolist(), *y.tolist()) <= bound
            )

        return ok2
    if len(shapes) == 3:
        s1, s2, s3 = shapes

        def ok3(x: ArrayLike, y: ArrayLike, z: ArrayLike) -> bool:
            return (
                type(x) is nd
                and type(y) is nd
                and type(z) is nd
                and x.dtype is f64
                and y.dtype is f64
                and z.dtype is f64
                and x.shape == s1
                and y.shape == s2
                and z.shape == s3
                and hypot(*x.tolist(), *y.tolist(), *z.tolist()) <= bound
            )

        return ok3
    raise ValueError(f"fast_path takes 1 to 3 sizes, got {len(sizes)}")


def matrix(x: ArrayLike, shape: tuple[int, int], name: str) -> NDArray[np.float64]:
    """``x`` as a finite float64 array of the given 2-D shape."""
    arr = _convert(x, name)
    if arr.shape != shape:
        raise InputError(name, f"an array of shape {shape}", describe(x))
    if not _in_range(arr):
        raise _out_of_range(arr, name)
    return arr


def scalar(x: ArrayLike, name: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """``x`` as a finite float, optionally > 0 or >= 0."""
    if isinstance(x, bool) or not isinstance(x, int | float | np.integer | np.floating):
        raise InputError(name, "a real number", describe(x))
    value = float(x)
    if not math.isfinite(value):
        raise InputError(name, "a finite number", value)
    if positive and value <= 0:
        raise InputError(name, "a number > 0", value)
    if nonnegative and value < 0:
        raise InputError(name, "a number >= 0", value)
    return value
