"""Lyapunov's direct method, numerically: energy functions, V̇ along trajectories, LaSalle.

* :class:`EnergyFunction`: V(q, v) = T(q, v) + U(q) − U(q̄), the total energy relative to an
  equilibrium (notes §37), with U the gravity and spring potential; optionally plus a control
  potential (the exam's eq. (15) adds ½ K_P (θ_d − θ)² − M g0 (θ_d − θ)).
* :func:`power`: the exact power balance V̇ = vᵀ S tau − vᵀ D v − F_c·|v| of the energy (the
  skew property Ṁ − 2C of MLS Lemma 4.2 cancels the Coriolis term, notes §38): zero for a
  passive frictionless arm.
* :func:`lyapunov_trace`: V and V̇ along a simulated :class:`pinarm.sim.Trajectory`, V̇ both from
  a formula and from finite differences of V, with the measured energy drift.
* :class:`SkewedLyapunov`: MLS Example 4.5's skewed energy V = ½ q̇ᵀMq̇ + ½ qᵀKq + ε q̇ᵀMq for
  M q̈ + B q̇ + K q = 0, with V̇ = −xᵀ Q x and the range of ε for which both are definite.
* :func:`lasalle_check`: MLS Theorem 4.7 read on trajectories: V̇ ≤ 0 along them, and each one
  ends where V̇ = 0 *and* ẋ = 0 (in the largest invariant set inside {V̇ = 0} when that set is
  made of equilibria), at the expected equilibrium if one is given.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis._arrays import square
from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.validation import describe, floats, scalar, vector

__all__ = [
    "EnergyFunction",
    "LaSalleResult",
    "LyapunovTrace",
    "SkewedLyapunov",
    "energy_function",
    "lasalle_check",
    "lyapunov_trace",
    "power",
    "skewed_lyapunov",
]


@dataclass(frozen=True)
class EnergyFunction:
    """V(q, v) = ½ vᵀ M(q) v + U(q) − U(q_ref) + W(q): energy relative to q_ref [J].

    Attributes:
        robot: the robot whose energy it is.
        q_ref: the reference configuration (an equilibrium), shape (nq,).
        extra: an optional additional potential W(q) [J] (a controller's virtual spring); None
            for the plain mechanical energy.
    """

    robot: Robot
    q_ref: np.ndarray
    extra: Callable[[np.ndarray], float] | None = None

    def __call__(self, q: ArrayLike, v: ArrayLike) -> float:
        value = self.robot.energy(q, v) - self.robot.potential_energy(self.q_ref)
        if self.extra is not None:
            value += float(self.extra(np.asarray(q, dtype=float)))
        return value


def energy_function(
    robot: Robot, q_ref: ArrayLike, extra: Callable[[np.ndarray], float] | None = None
) -> EnergyFunction:
    """The notes' §37 candidate V = T + U − U(q_ref) (plus an optional potential ``extra``)."""
    return EnergyFunction(robot, np.array(vector(q_ref, robot.nq, "q_ref")), extra)


def power(robot: Robot, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> float:
    """d/dt (T + U) along the dynamics: vᵀ S tau − vᵀ D v − F_c·|v| [W].

    With tau = 0 and no friction this is the notes' §38 result V̇ = 0.
    """
    q = vector(q, robot.nq, "q")
    v = vector(v, robot.nv, "v")
    return float(v @ robot.generalized_force(tau)) - robot.dissipated_power(v)


@dataclass(frozen=True)
class LyapunovTrace:
    """V and V̇ along a trajectory.

    Attributes:
        t: sample times [s], shape (N,).
        V: V at the samples [J], shape (N,).
        Vdot: V̇ from the formula given (default :func:`power`) [W], shape (N,).
        Vdot_numeric: V̇ from finite differences of V (``numpy.gradient``) [W], shape (N,).
        drift: ``V[-1] − V[0]`` [J].
        relative_drift: max |V − V[0]| / max(|V[0]|, tiny) over the samples.
        vdot_max: max of ``Vdot`` [W] (≤ 0 for a Lyapunov function).
    """

    t: np.ndarray
    V: np.ndarray
    Vdot: np.ndarray
    Vdot_numeric: np.ndarray
    drift: float
    relative_drift: float
    vdot_max: float


def _samples(trajectory: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    try:
        t = np.asarray(trajectory.t, dtype=float)
        q = np.asarray(trajectory.q, dtype=float)
        v = np.asarray(trajectory.v, dtype=float)
        tau = np.asarray(trajectory.tau, dtype=float)
    except AttributeError:
        raise InputError(
            "trajectory", "a pinarm.sim.Trajectory (fields t, q, v, tau)", describe(trajectory)
        ) from None
    return t, q, v, tau


def lyapunov_trace(
    robot: Robot,
    trajectory: Any,
    V: Callable[[np.ndarray, np.ndarray], float] | None = None,
    Vdot: Callable[[np.ndarray, np.ndarray, np.ndarray], float] | None = None,
    q_ref: ArrayLike | None = None,
) -> LyapunovTrace:
    """Evaluate V and V̇ along ``trajectory`` (a :class:`pinarm.sim.Trajectory`).

    Args:
        V: V(q, v) [J]; default the energy relative to ``q_ref`` (default the final sample).
        Vdot: V̇(q, v, tau) [W]; default :func:`power` (exact for the default V).
    """
    t, q, v, tau = _samples(trajectory)
    if V is None:
        ref = q[-1] if q_ref is None else q_ref
        V = energy_function(robot, ref)
    if Vdot is None:

        def Vdot(qi: np.ndarray, vi: np.ndarray, ui: np.ndarray) -> float:
            return power(robot, qi, vi, ui)

    values = np.array([V(q[i], v[i]) for i in range(t.size)])
    rates = np.array([Vdot(q[i], v[i], tau[i]) for i in range(t.size)])
    numeric = np.gradient(values, t) if t.size > 1 else np.zeros_like(values)
    scale = max(abs(values[0]), np.finfo(float).tiny)
    return LyapunovTrace(
        t=t,
        V=values,
        Vdot=rates,
        Vdot_numeric=numeric,
        drift=float(values[-1] - values[0]),
        relative_drift=float(np.max(np.abs(values - values[0])) / scale),
        vdot_max=float(rates.max()),
    )


@dataclass(frozen=True)
class SkewedLyapunov:
    """MLS Example 4.5: V = xᵀ P x, V̇ = −xᵀ Q x for M q̈ + B q̇ + K q = 0, x = (q, q̇).

    P = ½ [[K, εM], [εM, M]],   Q = [[εK, ½εB], [½εB, B − εM]].

    Attributes:
        M, B, K: the system's matrices, shape (n, n) each (n = 1 for the book's oscillator).
        epsilon: the skew ε [1/s].
        epsilon_max: sup of the ε > 0 for which P > 0 and Q > 0:
            min(√λ_min(K, M), 1 / λ_max(M + ¼ B K⁻¹ B, B)) (generalized eigenvalues); for scalars
            min(√(K/M), 4KB / (4KM + B²)).
        P, Q: shape (2n, 2n).
        rate: λ_min(Q) / λ_max(P): V̇ ≤ −rate V, so V decays at least like e^(−rate t) [1/s].
    """

    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    epsilon: float
    epsilon_max: float
    P: np.ndarray
    Q: np.ndarray
    rate: float

    @property
    def A(self) -> NDArray[np.float64]:
        """The system matrix [[0, I], [−M⁻¹K, −M⁻¹B]], shape (2n, 2n)."""
        n = self.M.shape[0]
        minv = np.linalg.inv(self.M)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ self.K, -minv @ self.B]])

    def value(self, x: ArrayLike) -> float:
        """V(x) = xᵀ P x [J]."""
        x = vector(x, self.P.shape[0], "x")
        return float(x @ self.P @ x)

    def derivative(self, x: ArrayLike) -> float:
        """V̇(x) = −xᵀ Q x [W]."""
        x = vector(x, self.Q.shape[0], "x")
        return float(-x @ self.Q @ x)


def _square(x: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = floats(x, name, "a number or a square matrix")
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    arr = square(arr, name)
    if not np.allclose(arr, arr.T) or np.linalg.eigvalsh(0.5 * (arr + arr.T)).min() <= 0:
        raise InputError(
            name, "a symmetric positive definite matrix (or a number > 0)", describe(x)
        )
    return 0.5 * (arr + arr.T)


def skewed_lyapunov(
    M: Any, B: ArrayLike, K: ArrayLike, epsilon: float | None = None
) -> SkewedLyapunov:
    """The skewed energy of MLS Example 4.5 for M q̈ + B q̇ + K q = 0 (scalars or matrices).

    Args:
        M: mass (> 0, or symmetric positive definite).
        B: damping (> 0, or symmetric positive definite).
        K: stiffness (> 0, or symmetric positive definite).
        epsilon: the skew ε; default half of ``epsilon_max``.

    Raises:
        InputError: ε outside (0, epsilon_max), where P or Q is not positive definite.
    """
    m = _square(M, "M")
    b = _square(B, "B")
    k = _square(K, "K")
    if not (m.shape == b.shape == k.shape):
        raise InputError("B, K", f"matrices of the shape of M {m.shape}", f"{b.shape}, {k.shape}")
    eps_p = float(np.sqrt(scipy.linalg.eigh(k, m, eigvals_only=True).min()))
    eps_q = float(
        1.0 / scipy.linalg.eigh(m + 0.25 * b @ np.linalg.solve(k, b), b, eigvals_only=True).max()
    )
    eps_max = min(eps_p, eps_q)
    eps = 0.5 * eps_max if epsilon is None else scalar(epsilon, "epsilon", positive=True)
    if eps >= eps_max:
        raise InputError(
            "epsilon", f"a skew in (0, {eps_max:.6g}) (P and Q positive definite)", eps
        )
    P = 0.5 * np.block([[k, eps * m], [eps * m, m]])
    Q = np.block([[eps * k, 0.5 * eps * b], [0.5 * eps * b, b - eps * m]])
    rate = float(np.linalg.eigvalsh(Q).min() / np.linalg.eigvalsh(P).max())
    return SkewedLyapunov(m, b, k, eps, eps_max, P, Q, rate)


@dataclass(frozen=True)
class LaSalleResult:
    """LaSalle's principle read on simulated trajectories.

    Attributes:
        vdot_max: per trajectory, max V̇ [W], shape (k,) (≤ ``vdot_tol`` required).
        vdot_tail: per trajectory, max |V̇| over the last ``tail`` of the samples [W], shape (k,).
        final_rate: per trajectory, ‖ẋ‖∞ = max(‖v‖∞, ‖a‖∞) at the end, shape (k,): ≈ 0 when
            the trajectory has come to rest in an invariant set of equilibria.
        final_distance: per trajectory, ‖x_end − expected‖∞, shape (k,) (NaN without
            ``expected``).
        final_states: x at the end of each trajectory, shape (k, 2 nv).
        nonincreasing: every vdot_max ≤ vdot_tol.
        converged: every vdot_tail ≤ vdot_tol, final_rate ≤ rate_tol and (with ``expected``)
            final_distance ≤ state_tol.
        holds: nonincreasing and converged.
    """

    vdot_max: np.ndarray
    vdot_tail: np.ndarray
    final_rate: np.ndarray
    final_distance: np.ndarray
    final_states: np.ndarray
    nonincreasing: bool
    converged: bool
    holds: bool


def lasalle_check(
    robot: Robot,
    trajectories: Sequence[Any],
    Vdot: Callable[[np.ndarray, np.ndarray, np.ndarray], float] | None = None,
    expected: Any | None = None,
    *,
    tail: float = 0.1,
    vdot_tol: float = 1e-6,
    rate_tol: float = 1e-4,
    state_tol: float = 1e-4,
) -> LaSalleResult:
    """Check V̇ ≤ 0 along trajectories and that each ends at rest in {V̇ = 0} (MLS Thm 4.7).

    Args:
        trajectories: :class:`pinarm.sim.Trajectory` objects (fields t, q, v, a, tau).
        Vdot: V̇(q, v, tau) [W]; default :func:`power` (the energy's).
        expected: the equilibrium state (q̄, 0) the invariant set reduces to, shape (2 nv,);
            None to check only that the trajectories come to rest.
        tail: fraction of the samples, at the end, where |V̇| must have vanished.
        vdot_tol: tolerance on V̇ [W]; rate_tol on ‖ẋ‖∞; state_tol on the final distance.
    """
    if not trajectories:
        raise InputError("trajectories", "at least one trajectory", "an empty sequence")
    if Vdot is None:

        def Vdot(qi: np.ndarray, vi: np.ndarray, ui: np.ndarray) -> float:
            return power(robot, qi, vi, ui)

    n = robot.nq + robot.nv
    target = None if expected is None else vector(expected, n, "expected")
    max_vdot, tail_vdot, rates, dists, finals = [], [], [], [], []
    for trajectory in trajectories:
        t, q, v, tau = _samples(trajectory)
        a = np.asarray(trajectory.a, dtype=float)
        rates_i = np.array([Vdot(q[i], v[i], tau[i]) for i in range(t.size)])
        start = min(int((1.0 - tail) * t.size), t.size - 1)
        max_vdot.append(float(rates_i.max()))
        tail_vdot.append(float(np.abs(rates_i[start:]).max()))
        rates.append(float(max(np.abs(v[-1]).max(), np.abs(a[-1]).max())))
        x_end = np.concatenate([q[-1], v[-1]])
        finals.append(x_end)
        dists.append(float(np.abs(x_end - target).max()) if target is not None else float("nan"))
    max_vdot_a = np.array(max_vdot)
    tail_a = np.array(tail_vdot)
    rates_a = np.array(rates)
    dists_a = np.array(dists)
    nonincreasing = bool((max_vdot_a <= vdot_tol).all())
    converged = bool((tail_a <= vdot_tol).all() and (rates_a <= rate_tol).all())
    if target is not None:
        converged = converged and bool((dists_a <= state_tol).all())
    return LaSalleResult(
        vdot_max=max_vdot_a,
        vdot_tail=tail_a,
        final_rate=rates_a,
        final_distance=dists_a,
        final_states=np.array(finals),
        nonincreasing=nonincreasing,
        converged=converged,
        holds=nonincreasing and converged,
    )
