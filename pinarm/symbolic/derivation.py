"""The record of a symbolic derivation: :class:`Derivation` (M, C, Christoffel symbols, g, T, V,
the Euler–Lagrange equations and the parameter values), with the exact rationals its numbers
become and its nonzero Christoffel symbols.

:mod:`.derive` produces it; :mod:`.printing` (text, LaTeX) and :mod:`.codegen` (Python source)
read it. It imports none of them, so the imports of :mod:`pinarm.symbolic` point one way:
``derivation <- derive <- codegen`` and ``derivation <- printing``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from pinarm.errors import InputError, UnknownNameError

__all__ = ["Derivation", "exact_rational", "nonzero_christoffel"]


def exact_rational(x: float) -> sp.Rational:
    """The exact rational that ``x`` stands for.

    The simplest fraction with denominator at most 10⁶ within 1e-13 (relative) of ``x`` if
    there is one (0.8 -> 4/5, 0.08333333333333333 -> 1/12, and 0.0040000000000000036, a value
    that went through Pinocchio's inertia arithmetic, -> 1/250), else the exact value of the
    shortest decimal representation (``Rational(repr(x))``).
    """
    x = float(x)
    if x == 0.0:
        return sp.Integer(0)
    if not math.isfinite(x):
        raise InputError("robot", "finite link parameters", x)
    simple = Fraction(x).limit_denominator(10**6)
    if abs(float(simple) - x) <= 1e-13 * abs(x):
        return sp.Rational(simple.numerator, simple.denominator)
    return sp.Rational(repr(x))


@dataclass(frozen=True)
class Derivation:
    """The symbolic dynamics of a robot: M(q) q̈ + C(q, q̇) q̇ + g(q) = τ.

    All matrices are ``sympy.ImmutableMatrix``; indices are 0-based in Python, the symbols are
    1-based (``q1`` is ``q[0]``, Pinocchio's first coordinate).

    Attributes:
        robot: the robot's name.
        joints: joint names in q order.
        kinds: ``"revolute"`` or ``"prismatic"`` per coordinate.
        q, qd, qdd, tau: the coordinate, velocity, acceleration and effort symbols
            (``q1``, ``qd1``, ``qdd1``, ``tau1``...).
        M: inertia matrix, n × n.
        C: Coriolis matrix of the Christoffel symbols (MLS eq. (4.23)), n × n.
        christoffel: Γ_ijk as a ``sympy.ImmutableDenseNDimArray`` of shape (n, n, n),
            ``christoffel[i, j, k]`` = Γ_ijk of MLS eq. (4.22).
        g: generalized gravity ∂V/∂q, n × 1.
        T: kinetic energy ½ q̇ᵀ M q̇ [J].
        V: gravitational potential energy [J] (zero at q = 0 is not enforced: V = −Σ m gᵀ p_c).
        equations: the Euler–Lagrange equations, ``sympy.Eq(d/dt ∂L/∂q̇_i − ∂L/∂q_i, tau_i)``.
        parameters: parameter symbol -> the robot's value, for every nonzero link parameter
            in joint order (empty when ``numeric``); :attr:`unused_parameters` lists those
            that do not appear in the dynamics.
        numeric: whether the link numbers were substituted.
        gravity: the gravity vector used [m/s²].
        seconds: wall time of the derivation [s] (simplification included).
        simplified: whether the display simplification ran on every entry (False with
            ``simplify=False`` or when ``simplify_budget`` ran out).
    """

    robot: str
    joints: tuple[str, ...]
    kinds: tuple[str, ...]
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    qdd: tuple[sp.Symbol, ...]
    tau: tuple[sp.Symbol, ...]
    M: sp.ImmutableMatrix
    C: sp.ImmutableMatrix
    christoffel: sp.ImmutableDenseNDimArray
    g: sp.ImmutableMatrix
    T: sp.Expr
    V: sp.Expr
    equations: tuple[sp.Eq, ...]
    parameters: dict[sp.Symbol, float] = field(default_factory=dict)
    numeric: bool = True
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seconds: float = 0.0
    simplified: bool = True

    @property
    def n(self) -> int:
        """Number of coordinates."""
        return len(self.q)

    @property
    def derivation_time(self) -> float:
        """Same as :attr:`seconds`."""
        return self.seconds

    @property
    def unused_parameters(self) -> tuple[sp.Symbol, ...]:
        """The parameter symbols that appear in neither M nor g: they never act on the motion
        (e.g. the inertias about axes a joint cannot rotate about)."""
        used = self.M.free_symbols | self.g.free_symbols
        return tuple(s for s in self.parameters if s not in used)

    def symbol(self, name: str) -> sp.Symbol:
        """The symbol called ``name`` (``"q1"``, ``"m2"``, ``"g0"``...)."""
        for s in (*self.q, *self.qd, *self.qdd, *self.tau, *self.parameters):
            if s.name == name:
                return s
        valid = [s.name for s in (*self.q, *self.qd, *self.qdd, *self.tau, *self.parameters)]
        raise UnknownNameError("name", name, valid, [])

    def inverse_dynamics(self) -> sp.ImmutableMatrix:
        """τ = M q̈ + C q̇ + g as an n × 1 matrix in q, qd, qdd."""
        qd = sp.Matrix(self.qd)
        qdd = sp.Matrix(self.qdd)
        return sp.ImmutableMatrix(self.M * qdd + self.C * qd + self.g)

    def substitute(self, expr: Any) -> Any:
        """``expr`` with the parameter symbols replaced by the robot's values (exact rationals)."""
        if not self.parameters:
            return expr
        values = {s: exact_rational(v) for s, v in self.parameters.items()}
        return expr.xreplace(values)

    def evaluate(
        self,
        expr: Any,
        q: ArrayLike,
        qd: ArrayLike | None = None,
        qdd: ArrayLike | None = None,
    ) -> Any:
        """``expr`` evaluated in floats at (q, qd, qdd) with the robot's parameter values.

        A matrix or array gives a float64 array of its shape, a scalar a float. For checks,
        not speed: :mod:`pinarm.symbolic.codegen` makes fast functions.
        """
        values: dict[sp.Symbol, Any] = {s: float(v) for s, v in self.parameters.items()}
        for symbols, numbers in ((self.q, q), (self.qd, qd), (self.qdd, qdd)):
            if numbers is not None:
                entries = np.asarray(numbers, dtype=float).ravel()
                values.update({s: float(x) for s, x in zip(symbols, entries, strict=True)})
        if isinstance(expr, sp.MatrixBase | sp.NDimArray):
            flat = sp.flatten(expr.tolist())
            numbers = [float(sp.N(sp.sympify(e).xreplace(values))) for e in flat]
            return np.array(numbers, dtype=float).reshape(expr.shape)
        return float(sp.N(sp.sympify(expr).xreplace(values)))


def nonzero_christoffel(derivation: Derivation) -> dict[tuple[int, int, int], sp.Expr]:
    """The nonzero Γ_ijk, keyed by 1-based (i, j, k) as MLS prints them (Γ_112...)."""
    n = derivation.n
    out = {}
    for i in range(n):
        for j in range(n):
            for k in range(n):
                value = derivation.christoffel[i, j, k]
                if value != 0:
                    out[(i + 1, j + 1, k + 1)] = value
    return out
