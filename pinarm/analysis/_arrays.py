"""Array conversion for the analysis functions: anything array-like to float64, or InputError."""

from __future__ import annotations

from typing import Any

import numpy as np

from pinarm.errors import InputError
from pinarm.validation import describe


def floats(x: Any, name: str, expected: str = "an array of numbers") -> np.ndarray:
    """``x`` as a float64 array (any shape); InputError naming ``name`` if it is not numeric."""
    if isinstance(x, str | bytes) or x is None:
        raise InputError(name, expected, describe(x))
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(name, expected, describe(x)) from None
    return arr


def finite(arr: np.ndarray, name: str) -> np.ndarray:
    """``arr`` if every entry is finite, else InputError naming ``name``."""
    if not np.isfinite(arr).all():
        raise InputError(name, "finite values", "an array with NaN or inf")
    return arr


def square(x: Any, name: str) -> np.ndarray:
    """``x`` as a finite float64 square matrix of shape (n, n), n >= 1."""
    arr = floats(x, name, "a square matrix of shape (n, n)")
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise InputError(name, "a square matrix of shape (n, n)", describe(x))
    return finite(arr, name)
