"""Where a benchmark ran: the machine, the library versions, the optional peers."""

from __future__ import annotations

import importlib.metadata
import os
import platform
from pathlib import Path
from typing import Any


def machine() -> dict[str, Any]:
    """CPU model (from /proc/cpuinfo), logical cores, OS and Python build."""
    cpu = None
    mhz = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key == "model name" and cpu is None:
                cpu = value.strip()
            elif key == "cpu MHz" and mhz is None:
                mhz = float(value)
    except (OSError, ValueError):
        pass
    cpu = cpu or platform.processor() or platform.machine()
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        affinity = os.cpu_count()
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "cpu": cpu,
        "cpu_mhz": mhz,
        "cores": os.cpu_count(),
        "cores_available": affinity,
        "os": platform.platform(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "load_average": list(load) if load else None,
    }


VERSIONED = (
    "numpy",
    "pin",
    "numba",
    "llvmlite",
    "roboticstoolbox-python",
    "mujoco",
    "drake",
    "matplotlib",
    "pinarm",
)


def versions() -> dict[str, str | None]:
    """Versions of python and of the libraries timed (None where not installed)."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for dist in VERSIONED:
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = None
    try:  # pin's distribution version is also the library's; record what is imported
        import pinocchio

        out["pinocchio (imported)"] = pinocchio.__version__
    except ImportError:  # pragma: no cover - pin is a hard dependency
        out["pinocchio (imported)"] = None
    return out


def optional(module: str) -> tuple[Any, str | None]:
    """Import ``module``; return (module, None) or (None, the reason it is unavailable)."""
    try:
        return __import__(module), None
    except Exception as exc:  # ImportError, or a broken install raising anything
        return None, f"{module} is not available: {type(exc).__name__}: {exc}"
