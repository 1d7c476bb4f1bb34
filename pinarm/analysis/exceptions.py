"""Errors and warnings of :mod:`pinarm.analysis` (all errors are :class:`~pinarm.PinarmError`).

They subclass :class:`~pinarm.errors.InputError`, so each names the offending argument, what
was expected and what was received.
"""

from __future__ import annotations

from typing import Any

from pinarm.errors import InputError


class NotAnEquilibriumError(InputError):
    """A state-input pair that should be an equilibrium is not one (and the caller asked to refuse).

    Attributes:
        residual: ‖ẋ‖∞ = max(‖v‖∞, ‖a‖∞) at the pair [SI units of velocity and acceleration].
    """

    def __init__(self, argument: str, residual: float, detail: str = "") -> None:
        self.residual = residual
        super().__init__(
            argument,
            "an equilibrium (v = 0 and aba(q, 0, tau) = 0)",
            f"a state with ‖ẋ‖∞ = {residual:.3g}",
            detail,
        )


class UncontrollableError(InputError):
    """A pair (A, B) that is not controllable was given where controllability is required.

    Attributes:
        rank: numerical rank of the controllability matrix.
        n: the state dimension.
    """

    def __init__(self, argument: str, rank: int, n: int, hint: str = "") -> None:
        self.rank = rank
        self.n = n
        super().__init__(
            argument,
            f"a controllable pair (controllability matrix of rank n = {n})",
            f"a pair whose controllability matrix has rank {rank}",
            hint or "its uncontrollable modes cannot be moved by state feedback",
        )


class NotAnEquilibriumWarning(UserWarning):
    """Linearization away from an equilibrium: A and B are still the Jacobians of f, but the
    drift f(x0, u0) ≠ 0 is not zero, so ẋ ≈ f0 + A δx + B δu is affine, not linear, and the
    eigenvalues of A say nothing about the stability of x0."""

    def __init__(self, message: str, residual: Any = None) -> None:
        super().__init__(message)
        self.residual = residual
