"""Optimized periodic excitation trajectories (Swevers et al. 1997).

**The trajectory.** Every joint follows a finite Fourier series of fundamental ω_f = 2π / T,

    q_i(t) = q0_i + Σ_l  a_il / (ω_f l) sin(ω_f l t) − b_il / (ω_f l) cos(ω_f l t)
    v_i(t) = Σ_l  a_il cos(ω_f l t) + b_il sin(ω_f l t)
    a_i(t) = Σ_l −a_il ω_f l sin(ω_f l t) + b_il ω_f l cos(ω_f l t),      l = 1 … L

(J. Swevers, C. Ganseman, D. B. Tükel, J. De Schutter, H. Van Brussel, "Optimal robot
excitation and identification", IEEE Trans. Robot. Autom. 13(5), 1997, eq. (9)). It is periodic,
so that a log of whole periods can be averaged and its spectrum holds only the harmonics. It
starts at rest: v(0) = Σ_l a_il = 0 and a(0) = ω_f Σ_l l b_il = 0 are linear equalities, so
the coefficients are written c_i = N z_i with N an orthonormal basis of their null space and
the optimizer works on the free z_i and q0_i.

**The objective** is the 2-norm condition number of the column-scaled base regressor with
friction columns, :func:`pinarm.identification.columns.condition_number` of W_b stacked on a time
grid (the measure Gaz et al., IEEE RA-L 4(4) 2019, report as 121.88 for their Panda excitation).
Its gradient is exact: q, v and a are linear in the coefficients; the derivative of each
inertial base column Y_j(q, v, a) in (q, v, a) is Pinocchio's ``computeRNEADerivatives`` of a
model whose parameters are the robot's plus the unit vector e_j, minus the robot's own (RNEA is
linear in the parameters); the derivative of log(σ_1/σ_r) in the scaled matrix is
u_1 v_1ᵀ/σ_1 − u_r v_rᵀ/σ_r, and the column scaling is differentiated too. The Coulomb columns
sign(v) are smoothed to tanh(v / ε) during the optimization (ε = ``smoothing``); every reported
condition number uses sign(v).

**Constraints** hold on a sampled time grid (``constraint_samples`` per period) and are linear
in the coefficients: the URDF position limits shrunk by ``margin`` of their range at both ends,
|v_i| within (1 − margin) times the URDF velocity limits, |a_i| within ``acceleration``
(default :data:`ACCELERATION` = 7.5 rad/s² on every joint: the smallest of Franka's published
Panda joint acceleration limits, 15, 7.5, 10, 12.5, 15, 20, 20 rad/s², so within them on every
joint; give the robot's own values for another arm). After the optimization each joint's
oscillation is scaled about its mean q0_i so that the limits, tightened by what a trigonometric
polynomial can do between grid points (Bernstein's inequality), hold on :data:`FINE_SAMPLES`
points per period: they then hold at every t. Self-collisions are not checked.

The optimizer is SciPy's SLSQP with those linear inequalities (analytic Jacobians), from a
random start (``rng``) scaled into the limits.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
import scipy.linalg
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from pinarm.control.references import Reference
from pinarm.errors import InputError
from pinarm.identification.blas import one_blas_thread
from pinarm.identification.columns import (
    FRICTION,
    BaseColumns,
    base_columns,
    condition_number,
    friction_joints,
    friction_kinds,
)
from pinarm.robot import Robot
from pinarm.validation import describe, floats, frozen, scalar, vector

__all__ = [
    "ACCELERATION",
    "FINE_SAMPLES",
    "OMEGA",
    "REPORT_SAMPLES",
    "Excitation",
    "excitation",
    "scaled_condition_number",
]

#: Default acceleration bound [rad/s²] on every joint (module docstring).
ACCELERATION = 7.5

#: Default fundamental frequency ω_f [rad/s] (Gaz et al. 2019: 0.15 π), so T = 13.3 s.
OMEGA = 0.15 * math.pi

#: Samples per period of the reported condition number.
REPORT_SAMPLES = 2000

#: Samples per period of the final check of the limits (module docstring).
FINE_SAMPLES = 4000


def _basis(t: np.ndarray, omega: float, harmonics: int) -> tuple[np.ndarray, ...]:
    """Φ_q, Φ_v, Φ_a at times t, each (K, 2L): q − q0 = Φ_q c, v = Φ_v c, a = Φ_a c for one
    joint's coefficients c = (a_1 … a_L, b_1 … b_L)."""
    wl = omega * np.arange(1, harmonics + 1)
    s, c = np.sin(np.outer(t, wl)), np.cos(np.outer(t, wl))
    return (
        np.hstack([s / wl, -c / wl]),
        np.hstack([c, s]),
        np.hstack([-s * wl, c * wl]),
    )


def _rest_basis(harmonics: int) -> NDArray[np.float64]:
    """N (2L, 2L − 2): orthonormal basis of the coefficients with v(0) = a(0) = 0."""
    L = harmonics
    constraints = np.zeros((2, 2 * L))
    constraints[0, :L] = 1.0  # v(0) = Σ a_l
    constraints[1, L:] = np.arange(1, L + 1)  # a(0) / ω_f = Σ l b_l
    return np.asarray(scipy.linalg.null_space(constraints))


@dataclass(frozen=True, eq=False)
class Excitation(Reference):
    """A periodic Fourier-series trajectory; called at t it gives (q, v, a).

    A :class:`~pinarm.control.references.Reference`: controllers (``ComputedTorque(robot,
    excitation, Kp, Kv)``) track it as they track any other.

    Attributes:
        a: cosine-velocity coefficients a_il [rad/s], shape (n, L).
        b: sine-velocity coefficients b_il [rad/s], shape (n, L).
        q0: the mean position q0_i [rad], shape (n,).
        period: T = 2π / ω_f [s].
        condition_number: of the column-scaled base regressor with friction columns (sign(v)
            Coulomb columns) on :data:`REPORT_SAMPLES` samples of one period.
        initial_condition_number: the same for the random start.
        iterations: optimizer iterations.
        seconds: wall time of the optimization [s].
        message: the optimizer's message.
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    q0: NDArray[np.float64]
    period: float
    condition_number: float
    initial_condition_number: float
    iterations: int
    seconds: float
    message: str
    _fast: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    @property
    def nq(self) -> int:  # type: ignore[override]
        """Number of positions."""
        return int(self.q0.shape[0])

    @property
    def nv(self) -> int:  # type: ignore[override]
        """Number of rates."""
        return int(self.q0.shape[0])

    @property
    def harmonics(self) -> int:
        """L, the number of harmonics."""
        return int(self.a.shape[1])

    @property
    def omega(self) -> float:
        """ω_f = 2π / T [rad/s]."""
        return 2.0 * math.pi / self.period

    def __post_init__(self) -> None:
        wl = self.omega * np.arange(1, self.harmonics + 1)
        # q = q0 + S sin(ω l t) + Cc cos(ω l t) etc., for the scalar fast path
        fast = (wl, self.a / wl, -self.b / wl, self.b, -self.a * wl, self.b * wl)
        object.__setattr__(self, "_fast", fast)

    def __call__(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, v, a) at t [s]: shapes (n,) for a scalar t, (K, n) each for times of shape (K,)."""
        if isinstance(t, float) and math.isfinite(t):
            wl, qs, qc, vs, as_, ac = self._fast
            s, c = np.sin(wl * t), np.cos(wl * t)
            return self.q0 + qs @ s + qc @ c, self.a @ c + vs @ s, as_ @ s + ac @ c
        times = floats(t, "t")
        if times.ndim > 1 or not np.isfinite(times).all():
            raise InputError("t", "a finite time [s] or a 1-D array of them", describe(t))
        Pq, Pv, Pa = _basis(np.atleast_1d(times), self.omega, self.harmonics)
        C = np.hstack([self.a, self.b]).T  # (2L, n)
        q, v, a = self.q0 + Pq @ C, Pv @ C, Pa @ C
        if times.ndim == 0:
            return q[0], v[0], a[0]
        return q, v, a

    def samples(self, dt: float, periods: float = 1.0) -> tuple[np.ndarray, ...]:
        """(t, q, v, a) on the grid k dt over ``periods`` periods (end excluded)."""
        dt = scalar(dt, "dt", positive=True)
        periods = scalar(periods, "periods", positive=True)
        t = np.arange(round(periods * self.period / dt)) * dt
        return (t, *self(t))


class _Objective:
    """log cond(W_b D) on a time grid and its exact gradient in x = (z, q0) (module docstring)."""

    def __init__(
        self,
        robot: Robot,
        base: BaseColumns,
        times: np.ndarray,
        omega: float,
        harmonics: int,
        smoothing: float,
    ) -> None:
        self.robot = robot
        self.n = robot.nv
        self.harmonics = harmonics
        self.N = _rest_basis(harmonics)
        self.basis = _basis(times, omega, harmonics)
        self.smoothing = smoothing
        model = robot.model
        n_inertial = 10 * (model.njoints - 1)
        independent = [int(i) for i in base.independent]
        self.inertial = [i for i in independent if i < n_inertial]
        # friction base columns: (their column in W, after the inertial ones; kind; joint)
        slot = {name: iv for name, iv in friction_joints(robot)}
        suffix = {"f_v": "viscous", "f_c": "coulomb", "f_o": "offset"}
        self.friction: list[tuple[int, str, int]] = []
        for i in independent:
            if i >= n_inertial:
                position = len(self.inertial) + len(self.friction)
                joint, kind = base.names[i].rsplit(".", 1)
                if kind not in suffix:
                    raise InputError("armature", "False for an excitation", "armature columns")
                self.friction.append((position, suffix[kind], slot[joint]))
        self.n_base = len(independent)
        # one model per inertial base column: the robot's parameters plus e_j (RNEA is linear)
        self.models = [(model, model.createData())]
        pi = [np.array(model.inertias[j].toDynamicParameters()) for j in range(1, model.njoints)]
        for i in self.inertial:
            body, k = divmod(i, 10)
            shifted = pin.Model(model)
            theta = pi[body].copy()
            theta[k] += 1.0
            shifted.inertias[body + 1] = pin.Inertia.FromDynamicParameters(theta)
            self.models.append((shifted, shifted.createData()))
        self.model = model
        self.data = model.createData()
        self.last = math.inf  # log cond at the latest evaluation

    def unpack(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """x -> (C (2L, n) coefficients per joint, q0 (n,))."""
        n, m = self.n, self.N.shape[1]
        Z = x[: n * m].reshape(n, m)
        return self.N @ Z.T, x[n * m :]

    def states(self, x: NDArray[np.float64]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        C, q0 = self.unpack(x)
        Pq, Pv, Pa = self.basis
        return q0 + Pq @ C, Pv @ C, Pa @ C

    def __call__(self, x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        Q, V, A = self.states(x)
        K, n = Q.shape
        model, data = self.model, self.data
        W = np.zeros((K, n, self.n_base))
        # D[0]: the robot's RNEA derivatives; D[1 + j]: those of the model shifted by e_j
        # (Pinocchio returns views of its data: copied into D)
        D = np.empty((1 + len(self.inertial), 3, K, n, n))
        inertial = self.inertial
        derivatives = pin.computeRNEADerivatives
        for k in range(K):
            q, v, a = Q[k], V[k], A[k]
            Y = pin.computeJointTorqueRegressor(model, data, q, v, a)
            W[k, :, : len(inertial)] = Y[:, inertial]
            for j, (mj, dj) in enumerate(self.models):
                out = D[j, :, k]
                out[0], out[1], out[2] = derivatives(mj, dj, q, v, a)
        D[1:] -= D[0]
        dq, dv, da = D[1:, 0], D[1:, 1], D[1:, 2]
        eps = self.smoothing
        smooth = np.tanh(V / eps)
        for position, kind, iv in self.friction:
            W[:, iv, position] = {"viscous": V[:, iv], "coulomb": smooth[:, iv], "offset": 1.0}[
                kind
            ]
        Wf = W.reshape(K * n, -1)
        norms = np.linalg.norm(Wf, axis=0)
        U, s, Vt = np.linalg.svd(Wf / norms, full_matrices=False)
        f = float(np.log(s[0] / s[-1]))
        self.last = f
        GA = np.outer(U[:, 0], Vt[0]) / s[0] - np.outer(U[:, -1], Vt[-1]) / s[-1]
        G = GA / norms - Wf * (np.einsum("ij,ij->j", Wf, GA) / norms**3)
        G = G.reshape(K, n, -1)
        # H[k, l]: ∂f/∂q_l(t_k), ∂f/∂v_l(t_k), ∂f/∂a_l(t_k)
        Gi = G[:, :, : len(inertial)]
        Hq = np.einsum("kij,jkil->kl", Gi, dq)
        Hv = np.einsum("kij,jkil->kl", Gi, dv)
        Ha = np.einsum("kij,jkil->kl", Gi, da)
        for position, kind, iv in self.friction:
            if kind == "viscous":
                Hv[:, iv] += G[:, iv, position]
            elif kind == "coulomb":
                Hv[:, iv] += G[:, iv, position] * (1.0 - smooth[:, iv] ** 2) / eps
        Pq, Pv, Pa = self.basis
        gC = Pq.T @ Hq + Pv.T @ Hv + Pa.T @ Ha  # (2L, n)
        gZ = (self.N.T @ gC).T  # (n, 2L − 2)
        return f, np.concatenate([gZ.ravel(), Hq.sum(axis=0)])


def _limits(
    robot: Robot, margin: float, acceleration: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(lower, upper, velocity, acceleration) bounds, with the margin applied."""
    limits = robot.limits
    if robot.nq != robot.nv or not limits.position_declared.all():
        raise InputError(
            "robot",
            "a robot whose every joint has one coordinate and declared URDF position limits",
            f"{robot.name} (declared: {limits.position_declared.tolist()})",
        )
    if not limits.velocity_declared.all():
        raise InputError(
            "robot", "declared URDF velocity limits on every joint", limits.velocity.tolist()
        )
    if isinstance(acceleration, int | float) and not isinstance(acceleration, bool):
        bound = np.full(robot.nv, scalar(acceleration, "acceleration", positive=True))
    else:
        bound = vector(acceleration, robot.nv, "acceleration")
        if not (bound > 0).all():
            raise InputError("acceleration", "positive bounds [rad/s²]", bound.tolist())
    span = limits.upper - limits.lower
    return (
        limits.lower + margin * span,
        limits.upper - margin * span,
        (1.0 - margin) * limits.velocity,
        bound,
    )


def _fit(
    C: np.ndarray, q0: np.ndarray, basis: tuple[np.ndarray, ...], bounds: tuple[np.ndarray, ...]
) -> NDArray[np.float64]:
    """Per joint, the factor s <= 1 by which to scale C so that q0 + s Φ_q c, s Φ_v c and
    s Φ_a c respect the bounds on the basis' grid (q0 inside the position bounds)."""
    lower, upper, velocity, acceleration = bounds
    Pq, Pv, Pa = basis
    dq, v, a = Pq @ C, Pv @ C, Pa @ C
    tiny = 1e-300
    s = np.minimum.reduce(
        [
            np.ones_like(q0),
            (upper - q0) / np.maximum(dq.max(axis=0), tiny),
            (q0 - lower) / np.maximum(-dq.min(axis=0), tiny),
            velocity / np.maximum(np.abs(v).max(axis=0), tiny),
            acceleration / np.maximum(np.abs(a).max(axis=0), tiny),
        ]
    )
    return np.asarray(s)


def _between(bounds: tuple[np.ndarray, ...], h: float, top: float) -> tuple[np.ndarray, ...]:
    """The bounds tightened so that holding them on a grid of step h [s] holds them everywhere.

    Near an extremum, f exceeds its nearest grid value by at most h²/8 max|f''|; |a| <= A and
    Bernstein's inequality for trigonometric polynomials of top frequency ω_f L give
    max|ȧ| <= ω_f L A and max|ä| <= (ω_f L)² A.
    """
    lower, upper, velocity, acceleration = bounds
    k = h * h / 8.0
    return (
        lower + k * acceleration,
        upper - k * acceleration,
        velocity - k * top * acceleration,
        acceleration * (1.0 - k * top * top),
    )


def scaled_condition_number(
    robot: Robot, q: ArrayLike, v: ArrayLike, a: ArrayLike, base: BaseColumns | None = None
) -> float:
    """cond of the column-scaled base regressor with friction columns on the states (q, v, a),
    shapes (K, n): :func:`~pinarm.identification.columns.condition_number` of W_b."""
    base = base_columns(robot) if base is None else base
    return condition_number(base.regressor(robot, q, v, a))


def excitation(
    robot: Robot,
    *,
    harmonics: int = 5,
    period: float | None = None,
    rng: np.random.Generator | int | None = 0,
    friction: Sequence[str] = FRICTION,
    acceleration: float | ArrayLike = ACCELERATION,
    margin: float = 0.05,
    samples: int = 100,
    constraint_samples: int = 200,
    iterations: int = 200,
    smoothing: float = 0.05,
    tolerance: float = 1e-6,
    progress: bool = False,
) -> Excitation:
    """A periodic excitation optimized for the condition number of the base regressor.

    Args:
        robot: a robot with declared position and velocity limits, one coordinate per joint.
        harmonics: L >= 2, the number of harmonics per joint.
        period: T [s] (default 2π / :data:`OMEGA` = 13.3 s).
        rng: a generator or seed for the random start (default 0: reproducible).
        friction: the friction kinds of the regressor's columns (:data:`FRICTION`).
        acceleration: the acceleration bound [rad/s²], scalar or shape (n,).
        margin: fraction of each position range kept free at both ends, and of each velocity
            limit, in [0, 0.5).
        samples: time samples per period of the optimized objective (at least rank / n).
        constraint_samples: time samples per period where the limits are imposed.
        iterations: most SLSQP iterations (0: the scaled random start).
        smoothing: ε [rad/s] of tanh(v / ε), the Coulomb columns' smooth stand-in.
        tolerance: SLSQP's ``ftol`` on log cond.
        progress: show a rich progress bar.

    Returns:
        The :class:`Excitation`, with its condition number on :data:`REPORT_SAMPLES` samples.

    Raises:
        InputError: a robot without limits, a bad argument, too few samples for the rank.
    """
    with one_blas_thread():
        return _excitation(
            robot,
            harmonics,
            period,
            rng,
            friction,
            acceleration,
            margin,
            samples,
            constraint_samples,
            iterations,
            smoothing,
            tolerance,
            progress,
        )


def _excitation(
    robot: Robot,
    harmonics: int,
    period: float | None,
    rng: np.random.Generator | int | None,
    friction: Sequence[str],
    acceleration: float | ArrayLike,
    margin: float,
    samples: int,
    constraint_samples: int,
    iterations: int,
    smoothing: float,
    tolerance: float,
    progress: bool,
) -> Excitation:
    kinds = friction_kinds(friction)
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or harmonics < 2:
        raise InputError("harmonics", "an integer >= 2", describe(harmonics))
    for name, value, least in (
        ("samples", samples, 1),
        ("constraint_samples", constraint_samples, 2 * harmonics + 1),
        ("iterations", iterations, 0),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise InputError(name, f"an integer >= {least}", describe(value))
    T = 2.0 * math.pi / OMEGA if period is None else scalar(period, "period", positive=True)
    margin = scalar(margin, "margin", nonnegative=True)
    if margin >= 0.5:
        raise InputError("margin", "a fraction in [0, 0.5)", margin)
    smoothing = scalar(smoothing, "smoothing", positive=True)
    if not isinstance(progress, bool):
        raise InputError("progress", "True or False", describe(progress))
    tolerance = scalar(tolerance, "tolerance", positive=True)
    bounds = _limits(robot, margin, acceleration)
    base = base_columns(robot, friction=kinds)
    n, L = robot.nv, harmonics
    if samples * n < base.rank:
        raise InputError(
            "samples",
            f"at least {math.ceil(base.rank / n)} samples per period ({base.rank} base "
            f"parameters, {n} rows per sample)",
            samples,
        )
    omega = 2.0 * math.pi / T
    generator = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)

    objective = _Objective(robot, base, np.arange(samples) * (T / samples), omega, L, smoothing)
    N = objective.N
    m = N.shape[1]
    grid = _basis(np.arange(constraint_samples) * (T / constraint_samples), omega, L)
    fine = _basis(np.arange(FINE_SAMPLES) * (T / FINE_SAMPLES), omega, L)
    lower, upper, velocity, accel = bounds

    # random start: coefficients with the rest constraints, scaled into the limits
    q0 = (lower + upper) / 2
    Z = generator.standard_normal((n, m))
    s = _fit(N @ Z.T, q0, grid, bounds)
    x0 = np.concatenate([(Z * s[:, None]).ravel(), q0])

    # linear inequalities G x <= h on the grid, one block per joint and quantity
    Pq, Pv, Pa = (P @ N for P in grid)
    K = constraint_samples
    rows_, rhs = [], []
    for i in range(n):
        for P, lo, hi, qcol in (
            (Pq, lower[i], upper[i], True),
            (Pv, -velocity[i], velocity[i], False),
            (Pa, -accel[i], accel[i], False),
        ):
            for sign, bound in ((1.0, hi), (-1.0, -lo)):
                block = np.zeros((K, n * m + n))
                block[:, i * m : (i + 1) * m] = sign * P
                if qcol:
                    block[:, n * m + i] = sign
                rows_.append(block)
                rhs.append(np.full(K, bound))
    G, h = np.vstack(rows_), np.concatenate(rhs)

    def initial_condition(x: np.ndarray) -> float:
        C, q = objective.unpack(x)
        return _report(robot, base, C, q, omega, L)

    start = time.perf_counter()
    bar: Any = None
    task: Any = None
    if progress:
        from rich.progress import Progress

        bar = Progress(transient=True)
        task = bar.add_task("excitation: cond", total=max(iterations, 1))
        bar.start()
    count = [0]

    def callback(xk: np.ndarray) -> None:
        count[0] += 1
        if bar is not None:
            cond = math.exp(objective.last)
            bar.update(task, advance=1, description=f"excitation: cond {cond:.3g}")

    try:
        if iterations > 0:
            result = scipy.optimize.minimize(
                objective,
                x0,
                jac=True,
                method="SLSQP",
                constraints=[{"type": "ineq", "fun": lambda x: h - G @ x, "jac": lambda x: -G}],
                options={"maxiter": iterations, "ftol": tolerance},
                callback=callback,
            )
            x, message = np.asarray(result.x), str(result.message)
        else:
            x, message = x0, "no iterations: the scaled random start"
    finally:
        if bar is not None:
            bar.stop()
    seconds = time.perf_counter() - start
    C, q0 = objective.unpack(x)
    q0 = np.clip(q0, lower, upper)
    C = C * _fit(C, q0, fine, _between(bounds, T / FINE_SAMPLES, L * omega))
    return Excitation(
        a=frozen(C[:L].T.copy()),
        b=frozen(C[L:].T.copy()),
        q0=frozen(q0),
        period=T,
        condition_number=_report(robot, base, C, q0, omega, L),
        initial_condition_number=initial_condition(x0),
        iterations=count[0],
        seconds=seconds,
        message=message,
    )


def _report(
    robot: Robot, base: BaseColumns, C: np.ndarray, q0: np.ndarray, omega: float, L: int
) -> float:
    """The condition number on REPORT_SAMPLES samples of one period."""
    t = np.arange(REPORT_SAMPLES) * (2.0 * math.pi / omega / REPORT_SAMPLES)
    Pq, Pv, Pa = _basis(t, omega, L)
    return scaled_condition_number(robot, q0 + Pq @ C, Pv @ C, Pa @ C, base)
