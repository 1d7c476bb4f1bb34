"""one_blas_thread: numpy's OpenBLAS runs on one thread inside the block, as before after it."""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np
import pytest

from pinarm.identification.blas import one_blas_thread


def _numpy_threads() -> int:
    libs = sorted((Path(np.__file__).parent.parent / "numpy.libs").glob("*openblas*"))
    if not libs:
        pytest.skip("numpy without a bundled OpenBLAS")
    lib = ctypes.CDLL(str(libs[0]))
    for name in ("scipy_openblas_get_num_threads64_", "openblas_get_num_threads"):
        getter = getattr(lib, name, None)
        if getter is not None:
            return int(getter())
    pytest.skip("no OpenBLAS thread getter")


def test_one_thread_inside_and_restored_after() -> None:
    before = _numpy_threads()
    A = np.random.default_rng(0).standard_normal((300, 40))
    outside = np.linalg.svd(A, compute_uv=False)
    with one_blas_thread():
        assert _numpy_threads() == 1
        inside = np.linalg.svd(A, compute_uv=False)
    assert _numpy_threads() == before
    assert np.allclose(inside, outside, rtol=1e-12)
    with pytest.raises(ZeroDivisionError), one_blas_thread():
        _ = 1 / 0
    assert _numpy_threads() == before
