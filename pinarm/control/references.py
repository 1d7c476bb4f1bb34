"""Desired trajectories: a reference gives (q_d, v_d, a_d) at time t.

A reference is a callable ``reference(t) -> (q_d, v_d, a_d)``: position [rad, m], shape (nq,),
velocity [rad/s, m/s] and acceleration [rad/s², m/s²], shape (nv,). For the workspace controller
the same objects give tip coordinates x_d [m], ẋ_d, ẍ_d, shape (p,).

The classes here return read-only float64 arrays and are trusted by the controllers;
:func:`as_reference` wraps any other callable so that a wrong shape is refused with an
:class:`~pinarm.errors.InputError` naming ``reference``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from pinarm.errors import InputError
from pinarm.validation import describe, frozen, scalar, vector

Triple = tuple[np.ndarray, np.ndarray, np.ndarray]


def _points(value: Any, name: str, n: int | None = None) -> np.ndarray:
    """A position vector; its length fixes n unless n is given."""
    if n is None:
        shape = np.shape(value) if isinstance(value, np.ndarray | list | tuple) else ()
        if len(shape) != 1 or shape[0] == 0:
            raise InputError(name, "a non-empty 1-D vector of positions", describe(value))
        n = shape[0]
    return vector(value, n, name)


class Reference(ABC):
    """Base class of the references: sizes ``nq`` (positions) and ``nv`` (rates)."""

    nq: int
    nv: int

    @abstractmethod
    def __call__(self, t: float) -> Triple:
        """(q_d, v_d, a_d) at time t [s]: shapes (nq,), (nv,), (nv,)."""


class Constant(Reference):
    """A set-point: q_d = ``position``, v_d = a_d = 0 (MLS Prop. 4.9's θ̇_d ≡ 0).

    Args:
        position: the set-point [rad, m], shape (nq,).
        nv: number of rates (default nq; fewer for robots whose configuration is not a vector
            space, e.g. unbounded revolute joints stored as (cos, sin)).
    """

    def __init__(self, position: Sequence[float] | np.ndarray, nv: int | None = None) -> None:
        q = _points(position, "position")
        self.nq = q.shape[0]
        self.nv = self.nq if nv is None else int(nv)
        self._triple = (frozen(q), frozen(np.zeros(self.nv)), frozen(np.zeros(self.nv)))

    @property
    def position(self) -> np.ndarray:
        """The constant q_d [rad, m], shape (n,)."""
        return self._triple[0]

    def __call__(self, t: float) -> Triple:
        return self._triple


class Step(Reference):
    """A step of the set-point at time ``at``: q_d = ``before`` for t < at, ``after`` from then on.

    The derivatives are zero on both sides (MLS Example 4.8's step response).

    Args:
        before: the set-point before the step, shape (nq,).
        after: the set-point from ``at`` on, shape (nq,).
        at: time of the step [s].
        nv: number of rates (default nq).
    """

    def __init__(
        self,
        before: Sequence[float] | np.ndarray,
        after: Sequence[float] | np.ndarray,
        at: float = 0.0,
        nv: int | None = None,
    ) -> None:
        q0 = _points(before, "before")
        q1 = _points(after, "after", q0.shape[0])
        self.at = scalar(at, "at")
        self.nq = q0.shape[0]
        self.nv = self.nq if nv is None else int(nv)
        zero = frozen(np.zeros(self.nv))
        self._before = (frozen(q0), zero, zero)
        self._after = (frozen(q1), zero, zero)

    def __call__(self, t: float) -> Triple:
        return self._before if t < self.at else self._after


class Quintic(Reference):
    """Point-to-point motion with zero velocity and acceleration at both ends.

    q_d = start + (goal − start) s(τ), τ = (t − t0) / duration clipped to [0, 1],
    s = 10τ³ − 15τ⁴ + 6τ⁵ (the minimum-jerk quintic); before t0 it holds ``start``, after
    t0 + duration it holds ``goal``.

    Args:
        start: initial position, shape (n,).
        goal: final position, shape (n,).
        duration: motion time [s], > 0.
        t0: start time [s].
    """

    def __init__(
        self,
        start: Sequence[float] | np.ndarray,
        goal: Sequence[float] | np.ndarray,
        duration: float,
        t0: float = 0.0,
    ) -> None:
        self._start = frozen(_points(start, "start"))
        self._goal = frozen(_points(goal, "goal", self._start.shape[0]))
        self.duration = scalar(duration, "duration", positive=True)
        self.t0 = scalar(t0, "t0")
        self.nq = self.nv = self._start.shape[0]
        self._delta = self._goal - self._start
        zero = frozen(np.zeros(self.nv))
        self._before = (self._start, zero, zero)
        self._after = (self._goal, zero, zero)

    def __call__(self, t: float) -> Triple:
        T = self.duration
        tau = (t - self.t0) / T
        if tau <= 0.0:
            return self._before
        if tau >= 1.0:
            return self._after
        tau2 = tau * tau
        s = tau2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
        ds = 30.0 * tau2 * (1.0 - tau) ** 2 / T
        dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T)
        d = self._delta
        return self._start + s * d, ds * d, dds * d


class Sinusoid(Reference):
    """q_d = offset + amplitude · sin(ω t + phase), each entry with its own parameters.

    Args:
        amplitude: [rad, m], shape (n,).
        frequency: ω [rad/s], scalar or shape (n,).
        phase: [rad], scalar or shape (n,).
        offset: [rad, m], scalar or shape (n,).
    """

    def __init__(
        self,
        amplitude: Sequence[float] | np.ndarray,
        frequency: float | Sequence[float] | np.ndarray = 1.0,
        phase: float | Sequence[float] | np.ndarray = 0.0,
        offset: float | Sequence[float] | np.ndarray = 0.0,
    ) -> None:
        A = frozen(_points(amplitude, "amplitude"))
        n = A.shape[0]
        w = frozen(self._broadcast(frequency, n, "frequency"))
        self._A = A
        self._w = w
        self._phase = frozen(self._broadcast(phase, n, "phase"))
        self._offset = frozen(self._broadcast(offset, n, "offset"))
        self._Aw = A * w
        self._Aw2 = -A * w * w
        # one frequency for all: ω t is a Python float, one numpy operation fewer per call
        self._omega = float(w[0]) if (w == w[0]).all() else None
        self._hot = (self._omega, self._w, self._phase, self._offset, A, self._Aw, self._Aw2)
        self.nq = self.nv = n

    @staticmethod
    def _broadcast(value: Any, n: int, name: str) -> np.ndarray:
        if isinstance(value, int | float | np.floating) and not isinstance(value, bool):
            return np.full(n, scalar(value, name))
        return vector(value, n, name)

    def __call__(self, t: float) -> Triple:
        omega, w, phase, offset, A, Aw, Aw2 = self._hot
        angle = phase + omega * t if omega is not None else w * t + phase
        s = np.sin(angle)
        return offset + A * s, Aw * np.cos(angle), Aw2 * s


class Analytic(Reference):
    """A reference from three functions of time: position, velocity and acceleration.

    The outputs are checked at every call (shape and finiteness) and refused with an
    :class:`~pinarm.errors.InputError` naming ``reference``.

    Args:
        position: t -> q_d [rad, m], shape (nq,).
        velocity: t -> v_d [rad/s, m/s], shape (nv,).
        acceleration: t -> a_d [rad/s², m/s²], shape (nv,).
        nq: number of positions.
        nv: number of rates (default nq).
    """

    def __init__(
        self,
        position: Callable[[float], Any],
        velocity: Callable[[float], Any],
        acceleration: Callable[[float], Any],
        nq: int,
        nv: int | None = None,
    ) -> None:
        for name, f in (
            ("position", position),
            ("velocity", velocity),
            ("acceleration", acceleration),
        ):
            if not callable(f):
                raise InputError(name, "a function of time t [s]", describe(f))
        self._f = (position, velocity, acceleration)
        self.nq = int(nq)
        self.nv = self.nq if nv is None else int(nv)

    def __call__(self, t: float) -> Triple:
        position, velocity, acceleration = self._f
        return (
            vector(position(t), self.nq, "reference"),
            vector(velocity(t), self.nv, "reference"),
            vector(acceleration(t), self.nv, "reference"),
        )


def _notes_position(t: float) -> np.ndarray:
    return np.array([math.sin(t), 0.5 * math.cos(t)])


def _notes_velocity(t: float) -> np.ndarray:
    return np.array([math.cos(t), -0.5 * math.sin(t)])


def _notes_acceleration(t: float) -> np.ndarray:
    return np.array([-math.sin(t), -0.5 * math.cos(t)])


def notes_reference() -> Analytic:
    """The notes' eq. (6): θ_d(t) = (sin t, 0.5 cos t) [rad], with its two derivatives."""
    return Analytic(_notes_position, _notes_velocity, _notes_acceleration, 2)


class _Checked(Reference):
    """Any callable t -> (q_d, v_d, a_d), its outputs checked at every call."""

    def __init__(self, function: Callable[[float], Any], nq: int, nv: int) -> None:
        self._function = function
        self.nq = nq
        self.nv = nv

    def __call__(self, t: float) -> Triple:
        out = self._function(t)
        if not isinstance(out, tuple | list) or len(out) != 3:
            raise InputError(
                "reference",
                "a function returning a tuple (q_d, v_d, a_d)",
                f"{describe(out)} at t = {t}",
            )
        q_d, v_d, a_d = out
        return (
            vector(q_d, self.nq, "reference"),
            vector(v_d, self.nv, "reference"),
            vector(a_d, self.nv, "reference"),
        )


def as_reference(reference: Any, nq: int, nv: int | None = None) -> Reference:
    """Turn a set-point, a :class:`Reference` or a callable into a checked reference.

    Args:
        reference: a position (shape (nq,): a :class:`Constant` set-point), a
            :class:`Reference`, or any callable ``t -> (q_d, v_d, a_d)``.
        nq: the number of positions the controller needs.
        nv: the number of rates (default nq).

    Returns:
        A :class:`Reference` of the right sizes; it has been evaluated once at t = 0.

    Raises:
        InputError: naming ``reference``, when its sizes are wrong or it returns wrong shapes.
    """
    nv = nq if nv is None else nv
    if isinstance(reference, Reference):
        if (reference.nq, reference.nv) != (nq, nv):
            raise InputError(
                "reference",
                f"a reference of {nq} positions and {nv} rates",
                f"{type(reference).__name__} of {reference.nq} positions and {reference.nv} rates",
            )
        out = reference
    elif callable(reference):
        out = _Checked(reference, nq, nv)
    elif isinstance(reference, np.ndarray | list | tuple):
        if np.shape(reference) != (nq,):
            raise InputError("reference", f"a set-point of shape ({nq},)", describe(reference))
        out = Constant(vector(reference, nq, "reference"), nv)
    else:
        raise InputError(
            "reference",
            "a set-point array, a pinarm.control Reference or a callable t -> (q_d, v_d, a_d)",
            describe(reference),
        )
    q_d, v_d, a_d = out(0.0)
    if (q_d.shape, v_d.shape, a_d.shape) != ((nq,), (nv,), (nv,)):
        raise InputError(
            "reference",
            f"shapes ({nq},), ({nv},), ({nv},)",
            f"{q_d.shape}, {v_d.shape}, {a_d.shape}",
        )
    return out
