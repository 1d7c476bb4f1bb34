"""Dense linear algebra on one OpenBLAS thread.

The identification's matrices are small and tall (a stacked Panda regressor: thousands of rows,
64 columns); OpenBLAS's threads, which spin while they wait, slow them down on a busy machine
instead of speeding them up: an SVD of a 700 × 64 matrix took 2.4 ms on one thread and 290 ms on
OpenBLAS's default two at a load average of 6 on a 2-core machine. :func:`one_blas_thread` runs a
block on one thread and restores the previous count after it.
"""

from __future__ import annotations

import ctypes
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import scipy

__all__ = [
    "one_blas_thread",
]


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run numpy's and SciPy's OpenBLAS on one thread inside the block (restored after).

    What threadpoolctl does, for the OpenBLAS builds numpy and SciPy ship (found beside the
    packages, set through their C entry points); a no-op when none is found.
    """
    handles = []
    for package, pattern in ((np, "numpy.libs"), (scipy, "scipy.libs")):
        for path in sorted(Path(str(package.__file__)).parent.parent.glob(f"{pattern}/*openblas*")):
            try:
                lib = ctypes.CDLL(str(path))
            except OSError:  # pragma: no cover - a build without a loadable OpenBLAS
                continue
            for stem in ("scipy_openblas", "openblas"):
                for suffix in ("64_", ""):  # the C entry points, not Fortran's
                    setter = getattr(lib, f"{stem}_set_num_threads{suffix}", None)
                    getter = getattr(lib, f"{stem}_get_num_threads{suffix}", None)
                    if setter is not None and getter is not None:
                        handles.append((setter, int(getter())))
                        break
                else:
                    continue
                break
    for setter, _ in handles:
        setter(1)
    try:
        yield
    finally:
        for setter, threads in handles:
            setter(threads)
