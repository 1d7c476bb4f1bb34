"""Fixed-step integrators of the closed loop q̇ = v, v̇ = a(t, q, v).

An integrator is a factory ``integrator(model, h) -> step`` that fixes the step length h [s]
(its coefficients are precomputed as arrays, since numpy's Python-float-times-array costs more
than an array product) and returns ``step(dynamics, t, q, v) -> (q_next, v_next, tau, a)``.
``dynamics(t, q, v) -> (tau, a)`` is the closed loop: the controller's effort [N m, N], shape
(nu,), and the plant's acceleration [rad/s², m/s²], shape (nv,); the returned tau and a are
those of the step's initial state. Configurations are advanced with ``pinocchio.integrate``
(q ⊕ δ), so robots whose configuration is not a vector space (nq ≠ nv: unbounded revolute
joints, quaternions) stay on their manifold.

The same steps advance a batch of N states (:func:`pinarm.sim.simulate_batch`): q, v, tau and a
are then arrays of N rows, every coefficient multiplies row by row, and the factory's
``integrate`` argument replaces ``pinocchio.integrate`` by the row-wise q ⊕ δ
(``integrate(model, Q, D)``), so the batch takes exactly the per-state arithmetic.

- ``semi_implicit_euler`` (symplectic Euler): v⁺ = v + h a(t, q, v), q⁺ = q ⊕ h v⁺. First
  order, one evaluation per step; for a passive conservative system its energy error stays
  bounded instead of drifting.
- ``rk4``: the classical fourth-order Runge–Kutta scheme, four evaluations per step, the
  controller evaluated at every stage (a continuous-time control law, not a sample-and-hold).
  Stage configurations are q ⊕ (c h v_i); on vector-space and commutative joints this is the
  textbook scheme, of order 4.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from pinarm.errors import InputError, UnknownNameError
from pinarm.validation import describe

__all__ = [
    "ALIASES",
    "INTEGRATORS",
    "MAX_MEMORY",
    "ONE_EVALUATION",
    "integrator_named",
    "rk4",
    "semi_implicit_euler",
    "time_grid",
]

Dynamics = Callable[[float, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
StepResult = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
Step = Callable[[Dynamics, float, np.ndarray, np.ndarray], StepResult]
Integrate = Callable[[pin.Model, np.ndarray, np.ndarray], np.ndarray]


def semi_implicit_euler(model: pin.Model, h: float, integrate: Integrate = pin.integrate) -> Step:
    """The semi-implicit Euler step of length h [s] for ``model`` (q ⊕ δ by ``integrate``)."""
    hv = np.full(model.nv, h)

    def step(dynamics: Dynamics, t: float, q: np.ndarray, v: np.ndarray) -> StepResult:
        tau, a = dynamics(t, q, v)
        v_next = hv * a
        v_next += v  # v + h a, bitwise, without a second temporary
        return integrate(model, q, hv * v_next), v_next, tau, a

    return step


def rk4(model: pin.Model, h: float, integrate: Integrate = pin.integrate) -> Step:
    """The classical Runge–Kutta step of length h [s] for ``model`` (q ⊕ δ by ``integrate``)."""
    n = model.nv
    half_h = 0.5 * h
    half = np.full(n, half_h)
    full = np.full(n, h)
    sixth = np.full(n, h / 6.0)
    two = np.full(n, 2.0)

    def step(dynamics: Dynamics, t: float, q: np.ndarray, v: np.ndarray) -> StepResult:
        # x += y on a fresh temporary is bitwise y + x: the textbook sums, fewer temporaries
        tau, a1 = dynamics(t, q, v)
        v2 = half * a1
        v2 += v
        _, a2 = dynamics(t + half_h, integrate(model, q, half * v), v2)
        v3 = half * a2
        v3 += v
        _, a3 = dynamics(t + half_h, integrate(model, q, half * v2), v3)
        v4 = full * a3
        v4 += v
        _, a4 = dynamics(t + h, integrate(model, q, full * v3), v4)
        dv = v2 + v3
        dv *= two
        dv += v
        dv += v4
        dv *= sixth
        q_next = integrate(model, q, dv)
        da = a2 + a3
        da *= two
        da += a1
        da += a4
        da *= sixth
        da += v
        return q_next, da, tau, a1

    return step


INTEGRATORS: dict[str, Callable[..., Step]] = {
    "rk4": rk4,
    "semi_implicit_euler": semi_implicit_euler,
}
"""The integrators by name (``simulate(..., integrator=name)``)."""

ALIASES = {"symplectic_euler": "semi_implicit_euler"}

ONE_EVALUATION = frozenset({semi_implicit_euler})
"""The integrators whose step evaluates the dynamics once, at its initial state: the returned
acceleration of every step is then every acceleration the step used."""


def integrator_named(integrator: Any) -> Callable[..., Step]:
    """The integrator factory of a name of :data:`INTEGRATORS` or :data:`ALIASES`.

    Raises InputError for a non-string and UnknownNameError (with close matches) for an unknown
    name, both naming ``integrator``.
    """
    if not isinstance(integrator, str):
        raise InputError("integrator", "a name", describe(integrator))
    name = ALIASES.get(integrator, integrator)
    if name not in INTEGRATORS:
        names = [*INTEGRATORS, *ALIASES]
        raise UnknownNameError(
            "integrator", integrator, names, difflib.get_close_matches(integrator, names)
        )
    return INTEGRATORS[name]


MAX_MEMORY = 2**30
"""Default memory budget of a simulation's sample arrays [bytes] (1 GiB; ``max_memory=``)."""


def time_grid(
    t_final: float, dt: float, bytes_per_sample: int, max_memory: float = MAX_MEMORY
) -> list[float]:
    """Sample times 0, dt, 2 dt, ..., t_final [s] (the last step shortened to land on t_final).

    Every step of the simulators but the last has length dt; the last, ``times[-1] - times[-2]``,
    ends exactly at t_final. t_final = 0 gives [0.0] (the initial sample only).

    Args:
        t_final: duration [s], >= 0, finite.
        dt: step [s], > 0, finite.
        bytes_per_sample: what the caller stores per sample [bytes] (the times list adds 32).
        max_memory: the budget of all samples [bytes].

    Raises:
        InputError: naming ``dt``, with the estimate and the budget, when the samples would
            not fit in ``max_memory`` (also when t_final / dt overflows), before any is made.
    """
    ratio = t_final / dt
    per_sample = bytes_per_sample + 32
    if not ratio + 2 <= max_memory / per_sample:
        raise InputError(
            "dt",
            f"a step giving at most {max_memory / per_sample:.4g} samples "
            f"({per_sample} bytes each within the memory budget max_memory = "
            f"{max_memory:.4g} bytes)",
            f"dt = {dt:.6g} s for t_final = {t_final:.6g} s: {ratio + 1:.4g} samples, "
            f"about {(ratio + 1) * per_sample:.4g} bytes",
            "use a longer dt, a shorter t_final, or raise max_memory",
        )
    n_steps = math.ceil(ratio - 1e-9) if t_final > 0 else 0
    times = (np.arange(n_steps) * dt).tolist()  # k * dt, bitwise, at a tenth of the cost
    times.append(t_final)
    return times
