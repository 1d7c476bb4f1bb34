"""N copies of a robot simulated together: :func:`simulate_batch` and its :class:`BatchTrajectory`.

Every copy obeys the plant of :func:`pinarm.sim.simulate`, M(q) a + C(q, v) v + g(q) + f_e(q, v)
= S tau + d(t, q, v), from its own initial state, on the same time grid and under the same
controller. The N states live in (N, nq) and (N, nv) arrays, one copy per row, and every
evaluation of the closed loop is one call for the whole batch:

* the controller's batched form ``controller.batch(t, Q, V) -> TAU``, shape (N, nu)
  (:class:`pinarm.control.BatchController`: PD, PD + gravity, computed torque, StateFeedback,
  or a vectorized function wrapped by :func:`pinarm.control.vectorized`); a controller without
  one is called once per row, ``controller(t, q, v)`` (slower: one Python call per copy and
  evaluation);
* the force elements of all rows at once (:meth:`pinarm.force_elements.ForceElements.force_rows`),
  the actuation S tau row by row;
* Pinocchio's ``abaInParallel`` on the pool of the plant's
  :class:`~pinarm.parallel.ParallelDynamics` (``plant.parallel(threads)``, C++ threads);
* the integrator steps of :mod:`pinarm.sim.integrators` in batch form: the per-state arithmetic
  in the same order on all rows, written in place into preallocated arrays (q ⊕ δ is q + δ when
  nq = nv, ``pinocchio.integrate`` row by row otherwise). With ``record="all"`` the states are the
  record arrays themselves: ``abaInParallel`` writes each acceleration straight into its record
  row and each step writes the next row, so nothing is copied; otherwise the states live in a
  ring of two and the recorded samples are copied out.

Row i therefore follows ``simulate(robot, controller, Q0[i], V0[i], ...)`` to rounding: the
batched ABA uses Pinocchio's WORLD convention where ``pin.aba`` defaults to LOCAL (the last bits
of a differ), and a batched controller's matrix products may round differently from its
per-state ones; over a run the rows agree to about 1e-13 relative.

Failures. A copy whose acceleration stops being finite (divergence, singular M(q), non-finite
efforts), whose per-state controller raises SingularityError, or that exceeds a URDF limit with
``limits="stop"`` raises a :class:`~pinarm.errors.SimulationError` naming the copy
(``failure="raise"``, the default, like ``simulate``), or with ``failure="continue"`` leaves the
batch: its samples from then on are NaN (as in simulate's partial trajectory, the state of the
last sample it reached is kept), ``failed[i]`` is True and ``failures[i]`` says why and when; it
is parked at the neutral configuration at rest, so that it cannot disturb the others. Any other
exception of the controller or the disturbance (a wrong output, a bug) stops the whole batch
with a SimulationError chained to it, whatever ``failure`` says.

Limits (``limits=``, the policies of :mod:`pinarm.sim.limits`): ``"saturate"`` clips the efforts
to the URDF effort limits at every evaluation, ``"stop"`` tests every copy after every step,
``"ignore"`` checks nothing; ``"warn"`` (the default) and ``"saturate"`` compare the recorded
samples with the limits after the run (with ``record`` other than ``"all"`` only those samples
are seen) and emit one :class:`pinarm.LimitWarning` per kind summing up every copy. Each copy's
records are in :attr:`BatchTrajectory.limit_violations`, whatever the policy. Contacts
(``collisions=``, :mod:`pinarm.sim.collisions`) follow the same pattern; a copy in contact with
``collisions="stop"`` fails like one over a limit.
"""

from __future__ import annotations

import bisect
import functools
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import (
    CollisionWarning,
    InputError,
    LimitWarning,
    SimulationError,
    SingularityError,
)
from pinarm.parallel import check_normalized
from pinarm.robot import Robot
from pinarm.sim.collisions import Contact, contacts
from pinarm.sim.collisions import policy_named as collision_policy
from pinarm.sim.integrators import MAX_MEMORY, rk4, semi_implicit_euler, time_grid
from pinarm.sim.limits import KINDS, LimitViolation, hinted, plant_limits
from pinarm.sim.simulate import (
    RunSettings,
    _Bar,
    _diagnose,
    _effort,
    control_of,
    plant_of,
    raised,
    record_trajectory,
)
from pinarm.sim.trajectory import Trajectory
from pinarm.validation import FLOAT64, MAGNITUDE, describe, rows

if TYPE_CHECKING:
    from pinarm.control.base import BatchController, Controller

__all__ = ["FAILURE", "BatchTrajectory", "simulate_batch"]

FAILURE = ("raise", "continue")
"""What ``simulate_batch`` does when a copy fails."""

_SQUARED = MAGNITUDE**2  # a row of ‖a‖² beyond this (or NaN) has diverged, as in simulate


@dataclass(frozen=True)
class BatchTrajectory:
    """The recorded samples of N simulated copies; ``q[k, i]`` is copy i at time ``t[k]``.

    a[k, i] and tau[k, i] are the acceleration and the applied (saturated) efforts at that
    state, as in a :class:`~pinarm.sim.Trajectory`. The arrays are float64 and read-only. The
    samples of a failed copy after its last reached state are NaN (``failure="continue"``).

    Attributes:
        t: the recorded sample times [s], shape (n,), increasing; t[-1] = t_final.
        q: configurations [rad, m], shape (n, N, nq).
        v: velocities [rad/s, m/s], shape (n, N, nv).
        a: accelerations [rad/s², m/s²], shape (n, N, nv).
        tau: actuator efforts [N m, N], shape (n, N, nu).
        failed: whether each copy left the batch, shape (N,).
        failure_time: when each copy failed [s] (the failing evaluation's time, an RK4 stage
            time if it happened inside a step), NaN for the others, shape (N,).
        failures: why each copy failed, in words, or None, length N.
        plant: the simulated robot (tip positions and energies of :meth:`trajectory`).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    failed: np.ndarray
    failure_time: np.ndarray
    failures: tuple[str | None, ...]
    plant: Robot = field(repr=False, compare=False)

    def __repr__(self) -> str:
        return (
            f"BatchTrajectory(copies={self.n_copies}, samples={self.t.shape[0]}, "
            f"t=[{self.t[0]:g}, {self.t[-1]:g}] s, failed={int(self.failed.sum())})"
        )

    @functools.cached_property
    def limit_violations(self) -> tuple[tuple[LimitViolation, ...], ...]:
        """Per copy (length N), the :class:`~pinarm.sim.limits.LimitViolation` records of the
        URDF limits its recorded samples exceed, in order of first time (computed when first
        read: one vectorized test over all copies, then the records of those at fault)."""
        checks = plant_limits(self.plant)
        t, Q, V, TAU = self.t, self.q, self.v, self.tau
        hit = np.atleast_1d(np.asarray(checks.exceeded_rows(Q, V, TAU)).any(axis=0))
        return tuple(
            checks.violations(t, Q[:, i], V[:, i], TAU[:, i]) if hit[i] else ()
            for i in range(self.n_copies)
        )

    def collisions(self) -> tuple[tuple[Contact, ...], ...]:
        """Per copy (length N), the link pairs in contact at some recorded sample
        (:meth:`pinarm.sim.Trajectory.collisions`; the plant's obstacles as they are now; NaN
        samples of failed copies skipped). Tests every recorded sample of every copy."""
        return tuple(contacts(self.plant, self.t, self.q[:, i]) for i in range(self.n_copies))

    @property
    def n_copies(self) -> int:
        """N, the number of simulated copies."""
        return self.q.shape[1]

    @property
    def final_q(self) -> NDArray[np.float64]:
        """The configurations at t_final, shape (N, nq) (NaN rows for failed copies)."""
        return self.q[-1]

    @property
    def final_v(self) -> NDArray[np.float64]:
        """The velocities at t_final, shape (N, nv) (NaN rows for failed copies)."""
        return self.v[-1]

    def trajectory(self, i: int) -> Trajectory:
        """Copy i as a :class:`~pinarm.sim.Trajectory` of its recorded samples up to the last
        state it reached, with the plant's tip positions, energies and limit violations."""
        if isinstance(i, bool) or not isinstance(i, int | np.integer):
            raise InputError("i", f"a copy index in [0, {self.n_copies})", describe(i))
        if not -self.n_copies <= i < self.n_copies:
            raise InputError("i", f"a copy index in [0, {self.n_copies})", i)
        reached = np.isfinite(self.q[:, i]).all(axis=1)
        n = reached.shape[0] if reached.all() else int(np.argmin(reached))
        q, v, a, tau = (np.array(x[:n, i]) for x in (self.q, self.v, self.a, self.tau))
        return record_trajectory(self.plant, self.t[:n].tolist(), q, v, a, tau)


class _BatchFailureError(Exception):
    """Raised inside the loop: a copy failed at (t, q, v) with ``failure="raise"``, or the
    batch failed (q, v empty); its ``__cause__`` is the exception behind it, if any, and
    ``kind`` that of the SimulationError (None: derived from the cause)."""

    def __init__(
        self, t: float, q: ArrayLike, v: ArrayLike, reason: str, kind: str | None = None
    ) -> None:
        super().__init__(reason)
        self.t, self.q, self.v, self.reason, self.kind = t, q, v, reason, kind


def _integrate_rows(model: pin.Model, Q: np.ndarray, D: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Q ⊕ D row by row with ``pinocchio.integrate`` (nq ≠ nv), written into ``out``."""
    integrate = pin.integrate
    for i, (q, d) in enumerate(zip(Q, D, strict=True)):
        out[i] = integrate(model, q, d)
    return out


# The batch forms of the steps of pinarm.sim.integrators: the same arithmetic in the same order
# on all rows, written into preallocated arrays. ``dynamics(t, Q, V, TAU, A)`` writes the closed
# loop's efforts and accelerations; ``advance(Q, D, out=)`` is Q ⊕ D; ``step(t, now, after)``
# writes TAU, A of the step's initial state now = (Q, V, TAU, A) and the next one, after =
# (Q_next, V_next). sizes = (N, nq, nv, nu).
BatchDynamics = Callable[[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray], None]
Advance = Callable[..., np.ndarray]
InPlaceStep = Callable[[float, tuple[np.ndarray, ...], tuple[np.ndarray, ...]], None]


def _euler_rows(h: float, dynamics: BatchDynamics, advance: Advance, sizes: tuple) -> InPlaceStep:
    """Semi-implicit Euler of length h [s]: v⁺ = v + h a, q⁺ = q ⊕ h v⁺."""
    N, _, nv, _ = sizes
    D = np.empty((N, nv))

    def step(t: float, now: tuple[np.ndarray, ...], after: tuple[np.ndarray, ...]) -> None:
        Q, V, TAU, A = now
        Q_next, V_next = after
        dynamics(t, Q, V, TAU, A)
        np.add(V, np.multiply(h, A, out=D), out=V_next)
        advance(Q, np.multiply(h, V_next, out=D), out=Q_next)

    return step


def _rk4_rows(h: float, dynamics: BatchDynamics, advance: Advance, sizes: tuple) -> InPlaceStep:
    """The classical Runge–Kutta step of length h [s], the controller at every stage."""
    N, nq, nv, nu = sizes
    half = 0.5 * h
    sixth = h / 6.0
    D = np.empty((N, nv))
    Q_stage = np.empty((N, nq))
    TAU_stage = np.empty((N, nu))
    V2, V3, V4, A2, A3, A4 = (np.empty((N, nv)) for _ in range(6))

    def combine(x: np.ndarray, x2: np.ndarray, x3: np.ndarray, x4: np.ndarray) -> np.ndarray:
        """D = h/6 (x + 2 (x2 + x3) + x4)."""
        np.add(x2, x3, out=D)
        np.multiply(2.0, D, out=D)
        np.add(x, D, out=D)
        np.add(D, x4, out=D)
        return np.multiply(sixth, D, out=D)

    def step(t: float, now: tuple[np.ndarray, ...], after: tuple[np.ndarray, ...]) -> None:
        Q, V, TAU, A = now
        Q_next, V_next = after
        dynamics(t, Q, V, TAU, A)
        np.add(V, np.multiply(half, A, out=D), out=V2)
        Q2 = advance(Q, np.multiply(half, V, out=D), out=Q_stage)
        dynamics(t + half, Q2, V2, TAU_stage, A2)
        np.add(V, np.multiply(half, A2, out=D), out=V3)
        Q3 = advance(Q, np.multiply(half, V2, out=D), out=Q_stage)
        dynamics(t + half, Q3, V3, TAU_stage, A3)
        np.add(V, np.multiply(h, A3, out=D), out=V4)
        Q4 = advance(Q, np.multiply(h, V3, out=D), out=Q_stage)
        dynamics(t + h, Q4, V4, TAU_stage, A4)
        advance(Q, combine(V, V2, V3, V4), out=Q_next)
        np.add(V, combine(A, A2, A3, A4), out=V_next)

    return step


_IN_PLACE = {semi_implicit_euler: _euler_rows, rk4: _rk4_rows}
"""The batch step of each integrator factory of :data:`pinarm.sim.integrators.INTEGRATORS`."""


def _record_slots(record: Any, n: int) -> list[int]:
    """The recorded sample indices of a ``record`` choice on a grid of n samples."""
    if isinstance(record, str) and record == "all":
        return list(range(n))
    if isinstance(record, str) and record == "final":
        return [n - 1]
    if isinstance(record, int | np.integer) and not isinstance(record, bool) and record >= 1:
        slots = list(range(0, n, int(record)))
        if slots[-1] != n - 1:
            slots.append(n - 1)
        return slots
    raise InputError(
        "record", '"all", "final" or an integer k >= 1 (every k-th sample)', describe(record)
    )


def _initial(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    arr = rows(x, n, name)
    if arr.shape[0] == 0:
        raise InputError(name, f"an array of shape (N, {n}) with N >= 1", describe(x))
    return np.array(arr, order="C")


def simulate_batch(
    robot: Robot,
    controller: BatchController | Controller | Callable[..., Any] | None,
    Q0: ArrayLike,
    V0: ArrayLike,
    t_final: float,
    dt: float,
    integrator: str = "rk4",
    record: str | int = "all",
    *,
    limits: str = "warn",
    torque_limits: float | str | Any | None = None,
    disturbance: Callable[[float, np.ndarray, np.ndarray], Any] | None = None,
    plant: Robot | None = None,
    threads: int | None = None,
    failure: str = "raise",
    progress: bool = False,
    max_memory: float = MAX_MEMORY,
    collisions: str | None = None,
) -> BatchTrajectory:
    """Simulate N copies of ``robot`` (or ``plant``) under ``controller`` over [0, t_final].

    Row i of the result is ``simulate(robot, controller, Q0[i], V0[i], t_final, dt,
    integrator, limits, torque_limits, ...)`` to rounding (see the module docstring).

    Args:
        robot: the robot; the controller's model when ``plant`` is given.
        controller: a batched controller (``controller.batch(t, Q, V) -> TAU`` [N m, N], shape
            (N, nu)), a per-state one ``controller(t, q, v) -> tau`` (called once per row:
            slower), or None for zero torque.
        Q0: initial configurations [rad, m], shape (N, nq), N >= 1.
        V0: initial velocities [rad/s, m/s], shape (N, nv).
        t_final: duration [s], >= 0; dt: step [s], > 0 (the last step ends at t_final).
        integrator: ``"rk4"`` or ``"semi_implicit_euler"`` (alias ``"symplectic_euler"``), as
            in :func:`pinarm.sim.simulate`.
        record: which samples are kept: ``"all"`` (0, dt, ..., t_final), an integer k (every
            k-th sample, 0, k dt, 2k dt, ..., and t_final) or ``"final"`` (t_final only).
        limits: ``"warn"``, ``"saturate"``, ``"stop"`` or ``"ignore"`` (module docstring).
        collisions: ``"warn"``, ``"stop"``, ``"ignore"`` or None, as :func:`pinarm.sim.simulate`
            (:mod:`pinarm.sim.collisions`): "stop" tests every live copy after every step
            (a copy in contact fails, as with ``failure``); "warn" tests the recorded samples
            after the run (one :class:`pinarm.CollisionWarning` over all copies).
        torque_limits: symmetric saturation |tau_i| <= limit_i [N m, N]: a scalar, shape (nu,),
            or ``"urdf"``; the recorded tau is the saturated one.
        disturbance: ``disturbance(t, Q, V)`` -> external generalized forces [N m, N], shape
            (N, nv), added to S tau (batched, like the controller's ``batch``).
        plant: the robot that is integrated (a model error); default ``robot``.
        threads: C++ threads of the batched ABA, >= 1 (default: the cores, up to 8). A batched
            controller's own Pinocchio calls use the default.
        failure: ``"raise"`` (a SimulationError at the first failing copy) or ``"continue"``
            (the copy leaves the batch; see :class:`BatchTrajectory`).
        progress: show a progress bar (rich).
        max_memory: budget of the recorded arrays [bytes] (default 1 GiB), checked before
            anything is allocated.

    Returns:
        The :class:`BatchTrajectory` of the recorded samples.

    Raises:
        InputError: a wrong argument (naming it; records beyond ``max_memory`` name ``record``
            or ``dt``), or a controller (disturbance) returning a wrong shape, naming
            ``controller`` (``disturbance``).
        UnknownNameError: an unknown integrator or limits policy.
        SimulationError: a copy failed (``failure="raise"``; its reason names the copy), or the
            controller or the disturbance raised (chained to it); ``trajectory`` is the partial
            :class:`BatchTrajectory` up to the last sample reached.
    """
    plant = plant_of(robot, plant)
    nq, nv, nu = plant.nq, plant.nv, plant.nu
    model = plant.model
    Q = _initial(Q0, nq, "Q0")
    V = _initial(V0, nv, "V0")
    N = Q.shape[0]
    if V.shape[0] != N:
        raise InputError("V0", f"{N} rows, as many as Q0", describe(V0))
    euclidean = nq == nv
    if not euclidean:
        check_normalized(model, Q, "Q0")
    run = RunSettings.checked(
        plant,
        t_final,
        dt,
        integrator,
        limits,
        torque_limits,
        disturbance,
        progress,
        max_memory,
        "disturbance(t, Q, V) -> forces of shape (N, nv)",
    )
    t_final, dt, make_step, policy, bounds, max_memory = run
    if not (isinstance(failure, str) and failure in FAILURE):
        raise InputError("failure", '"raise" or "continue"', describe(failure))
    per_record = 8 * N * (nq + 2 * nv + nu)
    times = time_grid(t_final, dt, 0, max_memory)
    slots = _record_slots(record, len(times))
    if len(slots) * per_record > max_memory:
        raise InputError(
            "record",
            f"at most {max_memory / per_record:.4g} recorded samples of the {N} copies "
            f"({per_record} bytes each within max_memory = {max_memory:.4g} bytes)",
            f"{len(slots)} samples, about {len(slots) * per_record:.4g} bytes",
            'record every k-th sample or "final", or raise max_memory',
        )
    parallel = plant.parallel(threads)
    law = _batched(controller, nu, N, plant.actuated_joints)
    checks = plant_limits(plant)

    keep_going = failure == "continue"
    St = np.array(plant.S.T)
    fully_actuated = plant.fully_actuated
    fe = None if plant.force_elements.empty else plant.force_elements.force_rows
    lower = -np.inf if bounds is None else -bounds
    aba, n_threads, pool = pin.abaInParallel, parallel.threads, parallel.pool
    shape_v = (N, nv)
    # copies that failed in the current step (row -> (t, reason, tau or None)), and those that
    # exceeded a limit at its end (limits="stop"): they leave after their next sample
    pending: dict[int, tuple[float, str, np.ndarray | None]] = {}
    stopping: dict[int, tuple[float, str, np.ndarray | None]] = {}
    dead = np.zeros(N, dtype=bool)
    # copies that left the batch at sample k: their records from then on become NaN in the
    # result (row -> (k, whether the efforts recorded at sample k stay))
    masked: dict[int, tuple[int, bool]] = {}

    def fail(
        row: int, t: float, q: np.ndarray, v: np.ndarray, reason: str, tau: Any, cause: Any
    ) -> None:
        """Copy ``row`` failed at (t, q, v): raise, or take it out after this step."""
        if not keep_going:
            error = _BatchFailureError(t, np.array(q), np.array(v), f"copy {row}: {reason}")
            raise error from cause
        if row not in pending and not dead[row]:
            pending[row] = (t, reason, tau)

    forces = np.empty(shape_v)  # the generalized forces of the current evaluation

    def dynamics(t: float, Q: np.ndarray, V: np.ndarray, TAU: np.ndarray, A: np.ndarray) -> None:
        """The closed loop of every row at time t, written into TAU (N, nu) and A (N, nv)."""
        # copies over immutable bytes: a controller's setflags(write=True) cannot reach the state
        Q = np.frombuffer(Q.tobytes()).reshape(Q.shape)
        V = np.frombuffer(V.tobytes()).reshape(V.shape)
        out = law(t, Q, V, fail)
        if bounds is None:
            np.copyto(TAU, out)
        else:
            np.minimum(np.maximum(out, lower, out=TAU), bounds, out=TAU)
        F = TAU
        if not fully_actuated:
            F = np.matmul(TAU, St, out=forces)
        if fe is not None:
            F = np.subtract(F, fe(Q, V), out=forces)
        if disturbance is not None:
            try:
                D = disturbance(t, Q, V)
            except Exception as exc:
                reason = raised("disturbance", exc)
                raise _BatchFailureError(t, np.zeros(0), np.zeros(0), reason) from exc
            if type(D) is not np.ndarray or D.dtype is not FLOAT64 or D.shape != shape_v:
                D = _forces(D, N, nv, t)
            F = np.add(F, D, out=forces)
        aba(n_threads, pool, Q.T, V.T, F.T, A.T)
        flat = A.ravel()
        if not flat.dot(flat) <= _SQUARED:
            bad = np.flatnonzero(~(np.einsum("ij,ij->i", A, A) <= _SQUARED))
            for i in bad.tolist():
                if not dead[i]:
                    why = _diagnose(t, Q[i], V[i], TAU[i], F[i])
                    fail(i, t, Q[i], V[i], why.reason, np.array(TAU[i]), why.__cause__)
            A[bad] = 0.0  # the failed rows leave the batch after this step

    n = len(times)
    n_slots = len(slots)
    slot_of = [-1] * n
    for s, k in enumerate(slots):
        slot_of[k] = s
    rec_t = np.array([times[k] for k in slots])
    # NaN until written (every slot reached is written, or set to NaN on a failure); filling
    # them now also touches every page before the loop, where a first touch (a page fault in
    # one of the batched ABA's threads stalls the others) costs twice as much
    rec_q, rec_v, rec_a, rec_tau = (np.full((n_slots, N, w), np.nan) for w in (nq, nv, nv, nu))
    # the states: with record="all" sample k lives in the records' row k (the steps write into
    # them, nothing is copied); otherwise in a ring of two, copied into the recorded slots
    every = n_slots == n
    sq, sv, stau, sa = (
        (rec_q, rec_v, rec_tau, rec_a)
        if every
        else (np.empty((2, N, width)) for width in (nq, nv, nu, nv))
    )
    sq[0] = Q
    sv[0] = V
    failure_time = np.full(N, np.nan)
    failures: list[str | None] = [None] * N
    neutral = pin.neutral(model)
    monitor = checks.exceeded_rows if policy == "stop" else None
    contact_policy = collision_policy(collisions, plant)
    touching = plant.collision_model.in_collision if contact_policy == "stop" else None

    def result(upto: int) -> BatchTrajectory:
        """The batch trajectory of the recorded samples up to sample index ``upto``."""
        m = bisect.bisect_right(slots, upto)
        for row, (k, keeps_effort) in masked.items():
            after = bisect.bisect_right(slots, k)  # the first slot after sample k
            rec_q[after:m, row] = rec_v[after:m, row] = np.nan
            at_k = bisect.bisect_left(slots, k)
            rec_a[at_k:m, row] = np.nan
            rec_tau[after if keeps_effort else at_k : m, row] = np.nan
        t, q, v, a, tau = (x[:m] for x in (rec_t, rec_q, rec_v, rec_a, rec_tau))
        flags, when = dead.copy(), failure_time.copy()
        for x in (t, q, v, a, tau, flags, when):
            x.flags.writeable = False
        return BatchTrajectory(t, q, v, a, tau, flags, when, tuple(failures), plant)

    def settle(k: int, Q_next: np.ndarray | None, V_next: np.ndarray | None) -> None:
        """Take the copies that failed from sample k out of the batch (park them)."""
        for row, (t, reason, tau) in pending.items():
            dead[row] = True
            failure_time[row] = t
            failures[row] = f"at t = {t:.6g} s: {reason}"
            # the efforts of sample k stay when the failure was its own ABA (RK4: first stage)
            masked[row] = (k, tau is not None and t == times[k])
            if Q_next is not None and V_next is not None:
                Q_next[row] = neutral
                V_next[row] = 0.0
        pending.clear()

    def record_sample(k: int, i: int) -> None:
        """Copy sample k (ring index i) into its recorded slot, if it has one."""
        s = slot_of[k]
        if not every and s >= 0:
            rec_q[s], rec_v[s], rec_tau[s], rec_a[s] = sq[i], sv[i], stau[i], sa[i]

    def stop_exceeding(
        k: int, Q: np.ndarray, V: np.ndarray, TAU: np.ndarray, before: tuple | None = None
    ) -> None:
        """limits="stop": the copies whose sample k (Q, V, with TAU, the efforts of the sample
        ``before`` = (Q, V) of k − 1, or of sample k itself when None) exceeds a limit stop at
        the first violation: raise, or leave the batch after sample k is recorded."""
        hit = monitor(Q, V, TAU) & ~dead  # type: ignore[misc]
        for row in np.flatnonzero(hit).tolist():
            if before is None:
                t = np.array([times[k]])
                Qs, Vs, TAUs = Q[row : row + 1], V[row : row + 1], TAU[row : row + 1]
            else:  # the efforts belong to sample k − 1, whose state was within its limits
                t = np.array([times[k - 1], times[k]])
                Qs, Vs = np.stack([before[0][row], Q[row]]), np.stack([before[1][row], V[row]])
                TAUs = np.stack([TAU[row], np.full(nu, np.nan)])
            first = checks.violations(t, Qs, Vs, TAUs)[0]
            reason = f"limits='stop': the URDF {first.kind} limit was exceeded by {first}"
            if not keep_going:
                j = int(np.searchsorted(t, first.time))
                error = _BatchFailureError(
                    first.time, np.array(Qs[j]), np.array(Vs[j]), f"copy {row}: {reason}", "limit"
                )
                raise error
            stopping.setdefault(row, (first.time, reason, None))

    def stop_touching(k: int, Q: np.ndarray, V: np.ndarray) -> None:
        """collisions="stop": the live copies in contact at sample k (Q, V) stop there: raise,
        or leave the batch after sample k is recorded."""
        for row in range(N):
            if dead[row] or row in stopping or not touching(Q[row]):  # type: ignore[misc]
                continue
            found = contacts(plant, np.array([times[k]]), Q[row : row + 1])
            reason = "collisions='stop': contact of " + ", ".join(str(c) for c in found)
            if not keep_going:
                where = (np.array(Q[row]), np.array(V[row]))
                raise _BatchFailureError(times[k], *where, f"copy {row}: {reason}", "collision")
            stopping.setdefault(row, (times[k], reason, None))

    n_steps = n - 1
    chunk = max(1, n_steps // 200) if progress else max(1, n_steps)
    bar = _Bar(n_steps) if progress else None
    advance = np.add if euclidean else functools.partial(_integrate_rows, model)
    make = _IN_PLACE[make_step]
    sizes = (N, nq, nv, nu)
    step = make(dt, dynamics, advance, sizes)
    final = n_steps - 1
    k = 0
    at = 0  # the sample whose state the states hold
    try:
        if monitor is not None:
            stop_exceeding(0, sq[0], sv[0], np.full((N, nu), np.nan))
        if touching is not None:
            stop_touching(0, sq[0], sv[0])
        for start in range(0, n_steps, chunk):
            stop = min(start + chunk, n_steps)
            for k in range(start, stop):
                if k == final:
                    step = make(times[-1] - times[-2], dynamics, advance, sizes)
                i, j = (k, k + 1) if every else (k & 1, (k + 1) & 1)
                step(times[k], (sq[i], sv[i], stau[i], sa[i]), (sq[j], sv[j]))
                record_sample(k, i)
                if stopping:
                    pending.update(stopping)
                    stopping.clear()
                if pending:
                    settle(k, sq[j], sv[j])
                at = k + 1
                if monitor is not None:
                    stop_exceeding(k + 1, sq[j], sv[j], stau[i], (sq[i], sv[i]))
                if touching is not None:
                    stop_touching(k + 1, sq[j], sv[j])
            if bar is not None:
                bar.advance(stop - start)
        k = n_steps
        i = k if every else k & 1
        dynamics(times[k], sq[i], sv[i], stau[i], sa[i])
        record_sample(k, i)
        pending.update(stopping)
        stopping.clear()
        if pending:
            settle(k, None, None)
        if monitor is not None:
            stop_exceeding(k, sq[i], sv[i], stau[i])
        if touching is not None:
            stop_touching(k, sq[i], sv[i])
        if monitor is not None or touching is not None:
            for row, (t, reason, _) in stopping.items():  # at t_final: their samples stay
                dead[row] = True
                failure_time[row] = t
                failures[row] = f"at t = {t:.6g} s: {reason}"
    except _BatchFailureError as exc:
        s = slot_of[at]
        if s >= 0:  # the last sample reached; its step (or evaluation) failed
            i = at if every else at & 1
            rec_q[s], rec_v[s] = sq[i], sv[i]
            rec_a[s] = rec_tau[s] = np.nan
        partial = result(at)
        raise SimulationError(exc.reason, exc.t, exc.q, exc.v, partial, exc.kind) from exc.__cause__
    finally:
        if bar is not None:
            bar.stop()
    trajectory = result(n - 1)
    if policy != "ignore":
        _warn(trajectory.limit_violations)
    if contact_policy == "warn":
        _warn_contacts(trajectory.collisions())
    return trajectory


def _warn_contacts(per_copy: tuple[tuple[Contact, ...], ...]) -> None:
    """One :class:`~pinarm.CollisionWarning` over all copies: per link pair the number of
    copies, the first contact time and the deepest penetration among them."""
    pairs: dict[tuple[str, str], list[Contact]] = {}
    for found in per_copy:
        for contact in found:
            pairs.setdefault(contact.links, []).append(contact)
    if not pairs:
        return
    parts = [
        f"{a}–{b} in {len(hits)} of {len(per_copy)} copies (first at t = "
        f"{min(c.time for c in hits):.6g} s, deepest {max(c.depth for c in hits):.3g} m)"
        for (a, b), hits in pairs.items()
    ]
    warnings.warn(
        CollisionWarning(
            "the motions brought into contact " + ", ".join(parts),
            tuple(c for found in per_copy for c in found),
        ),
        stacklevel=3,
    )


def _warn(per_copy: tuple[tuple[LimitViolation, ...], ...]) -> None:
    """One :class:`~pinarm.LimitWarning` per kind of limit, over all copies: per joint the
    number of copies, the first time and the worst value among them."""
    for kind in KINDS:
        records = [(i, r) for i, rs in enumerate(per_copy) for r in rs if r.kind == kind]
        if not records:
            continue
        joints: dict[str, list[tuple[int, LimitViolation]]] = {}
        for i, r in records:
            joints.setdefault(r.joint, []).append((i, r))
        parts = []
        for joint, hits in joints.items():
            first = min(r.time for _, r in hits)
            i, worst = max(hits, key=lambda h: abs(h[1].value - h[1].limit))
            parts.append(
                f"{joint} in {_copies(len(hits))} (first at t = {first:.6g} s, worst "
                f"{worst.value:.6g} {worst.unit} in copy {i} against the limit "
                f"{worst.limit:.6g} {worst.unit})"
            )
        copies = _copies(len({i for i, _ in records}))
        message = hinted(kind, f"{copies} exceeded the URDF {kind} limit: " + ", ".join(parts))
        warnings.warn(LimitWarning(message, kind, tuple(r for _, r in records)), stacklevel=3)


def _copies(n: int) -> str:
    return "1 copy" if n == 1 else f"{n} copies"


def _forces(D: Any, N: int, nv: int, t: float) -> NDArray[np.float64]:
    """A batched disturbance's output as float64 of shape (N, nv), or InputError."""
    expected = f"generalized forces of shape ({N}, {nv}), one row per copy"
    try:
        arr = np.asarray(D, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("disturbance", expected, f"{describe(D)} at t = {t:g} s") from None
    if arr.shape != (N, nv):
        raise InputError("disturbance", expected, f"{describe(D)} at t = {t:g} s")
    return arr


Law = Callable[[float, np.ndarray, np.ndarray, Callable[..., None]], np.ndarray]


def _batched(controller: Any, nu: int, N: int, joints: tuple[str, ...]) -> Law:
    """The controller as ``law(t, Q, V, fail) -> TAU`` of shape (N, nu), float64.

    ``fail(row, t, q, v, reason, tau, cause)`` is told of a copy whose per-state controller
    raised SingularityError (its efforts are then zero); any other exception, and any exception
    of a batched controller, ends the run. None is zero torque, one read-only (N, nu) array.
    """
    shape = (N, nu)
    if controller is None:
        zero = np.zeros(shape)
        zero.flags.writeable = False

        def passive(t: float, Q: np.ndarray, V: np.ndarray, fail: Callable[..., None]) -> Any:
            return zero

        return passive
    nowhere = np.zeros(0)
    expected = f"efforts of shape ({N}, {nu}), one row per copy ({', '.join(joints)})"
    # the states of the batch are checked float64 rows, finite: the unchecked entry, if offered
    batch = getattr(controller, "unchecked_batch", None)
    if not callable(batch):
        batch = getattr(controller, "batch", None)
    if callable(batch):

        def batched(t: float, Q: np.ndarray, V: np.ndarray, fail: Callable[..., None]) -> Any:
            try:
                TAU = batch(t, Q, V)
            except Exception as exc:
                reason = raised("batched controller", exc)
                raise _BatchFailureError(t, nowhere, nowhere, reason) from exc
            if type(TAU) is not np.ndarray or TAU.dtype is not FLOAT64 or TAU.shape != shape:
                received = f"{describe(TAU)} at t = {t:g} s"
                try:
                    given = np.asarray(TAU)
                    if given.dtype.kind not in "iuf":  # complex, text: never coerced
                        raise InputError("controller", f"real {expected}", received)
                    TAU = np.asarray(given, dtype=np.float64)
                except (TypeError, ValueError) as exc:
                    if isinstance(exc, InputError):
                        raise
                    raise InputError("controller", expected, received) from None
                if TAU.shape != shape:
                    raise InputError("controller", expected, received)
            return TAU

        return batched

    control = control_of(controller, nu)
    shape_u = (nu,)

    def looped(
        t: float, Q: np.ndarray, V: np.ndarray, fail: Callable[..., None]
    ) -> NDArray[np.float64]:
        TAU = np.empty(shape)
        for i in range(N):
            q, v = Q[i], V[i]
            try:
                tau = control(t, q, v)
            except SingularityError as exc:
                fail(i, t, q, v, raised("controller", exc), None, exc)
                TAU[i] = 0.0
                continue
            except Exception as exc:
                reason = f"copy {i}: {raised('controller', exc)}"
                raise _BatchFailureError(t, np.array(q), np.array(v), reason) from exc
            if type(tau) is not np.ndarray or tau.dtype is not FLOAT64 or tau.shape != shape_u:
                tau = _effort(tau, nu, t, joints)
            TAU[i] = tau
        return TAU

    return looped
