"""Variants of a case and their verification against the reference before any timing."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

RTOL = 1e-10


class VerificationError(RuntimeError):
    """A variant disagrees with the reference: the benchmark stops before timing anything."""


@dataclass(frozen=True)
class Variant:
    """One way of computing a case's quantity.

    Attributes:
        name: label in tables (``"pin.rnea"``, ``"robot.rnea"``...).
        fn: the callable that is timed.
        bind: state -> the argument tuple of ``fn`` (called once per state, outside timing).
        read: (return value, arguments) -> the output to verify; default: the return value
            (use ``lambda ret, args: args[-1]`` for a function that fills an ``out`` argument).
        note: what the variant does, for the report.
        timed: False for a variant that only checks the others (an independent but slow way
            of computing the quantity, used as the reference): verified, never timed.
    """

    name: str
    fn: Callable[..., Any]
    bind: Callable[[Any], tuple] = lambda state: tuple(state)
    read: Callable[[Any, tuple], Any] | None = None
    note: str = ""
    timed: bool = True

    def output(self, state: Any) -> np.ndarray:
        args = self.bind(state)
        ret = self.fn(*args)
        out = ret if self.read is None else self.read(ret, args)
        return np.array(out, dtype=np.float64, copy=True)


def _relative_error(x: np.ndarray, ref: np.ndarray) -> float:
    if x.shape != ref.shape:
        return math.inf
    if ref.size == 0:
        return 0.0
    diff = np.abs(x - ref)
    if not np.isfinite(diff).all():
        return math.inf
    return float(diff.max() / max(float(np.abs(ref).max()), 1.0))


def verify(
    variants: Sequence[Variant],
    states: Sequence[Any],
    reference: int = 0,
    rtol: float = RTOL,
    what: str = "",
) -> dict[str, float]:
    """Check that every variant gives the reference's numbers on every state.

    The error of a variant on a state is ``max|x − ref| / max(max|ref|, 1)`` (relative, with
    an absolute floor of ``rtol`` for outputs near zero); shapes must match.

    Returns:
        variant name -> largest error over the states.

    Raises:
        VerificationError: a variant's error exceeds ``rtol`` (or its shape differs, or it
            returns NaN/inf, or it raises). The message names the case, the variant, the
            state and both outputs.
    """
    if not states:
        raise ValueError("verify needs at least one state")
    ref_variant = variants[reference]
    worst = {v.name: 0.0 for v in variants}
    for index, state in enumerate(states):
        ref = ref_variant.output(state)
        if not np.isfinite(ref).all():
            raise VerificationError(f"{what}: the reference {ref_variant.name} gives {ref}")
        for variant in variants:
            if variant is ref_variant:
                continue
            try:
                out = variant.output(state)
            except Exception as exc:
                raise VerificationError(
                    f"{what}: variant {variant.name!r} raised {type(exc).__name__}: {exc} "
                    f"on state {index}"
                ) from exc
            error = _relative_error(out, ref)
            if not error <= rtol:
                raise VerificationError(
                    f"{what}: variant {variant.name!r} disagrees with {ref_variant.name!r} on "
                    f"state {index} (relative error {error:.3g} > {rtol:g}):\n"
                    f"  state: {_short(state)}\n  {variant.name}: {_short(out)}\n"
                    f"  {ref_variant.name}: {_short(ref)}"
                )
            worst[variant.name] = max(worst[variant.name], error)
    return worst


def _short(x: Any) -> str:
    if isinstance(x, tuple | list):
        return "(" + ", ".join(_short(e) for e in x) + ")"
    if isinstance(x, np.ndarray):
        return np.array2string(x, precision=12, threshold=20)
    return repr(x)
