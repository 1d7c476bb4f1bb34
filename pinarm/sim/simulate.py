"""Fixed-step simulation of a robot under a controller: :func:`simulate`.

The plant obeys M(q) a + C(q, v) v + g(q) + f_e(q, v) = S tau + d(t, q, v): Pinocchio's
articulated-body algorithm with the robot's force elements f_e (springs, dampers, friction),
the actuation matrix S (nv × nu) and an optional external generalized force d. The controller is
any callable ``controller(t, q, v) -> tau`` (:class:`pinarm.control.base.Controller`); the
simulator knows nothing else about it.

The inner loop calls Pinocchio directly on the plant's model and data (``pin.aba`` in its WORLD
convention, as ``Robot.aba`` and ``abaInParallel``: simulate and simulate_batch agree bit for bit):
inputs are checked once before it. A controller with an ``unchecked`` entry
(:class:`pinarm.control.UncheckedController`, every joint-space controller of pinarm) is called
through it, since the loop's states are float64, finite and of the right shapes by construction; any
other callable gets read-only copies of q and v (it cannot change the simulated state) and its
output is tested for type, real dtype and shape. Divergence is one range test of each acceleration
(``math.hypot(*a.tolist()) <= MAGNITUDE``); under semi-implicit Euler with pinarm's own code only,
it is deferred to one product per block of recorded samples, and a block that fails is run again
with the per-evaluation test, so that the error is the same. Any exception the controller raises
stops the run with a SimulationError chained to it. The URDF limits are checked after the run in one
vectorised pass (or per step with ``limits="stop"``, :mod:`pinarm.sim.limits`), and the Trajectory
computes its tip positions and energies only when they are first read.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError, SimulationError, SingularityError
from pinarm.force_elements import force_function
from pinarm.robot import Robot
from pinarm.sim.collisions import contacts
from pinarm.sim.collisions import policy_named as collision_policy
from pinarm.sim.collisions import warn as warn_contacts
from pinarm.sim.integrators import (
    MAX_MEMORY,
    ONE_EVALUATION,
    Dynamics,
    Step,
    integrator_named,
    time_grid,
)
from pinarm.sim.limits import (
    GAIN_HINT,
    PlantLimits,
    effort_bounds,
    plant_limits,
    policy_named,
    warn,
)
from pinarm.sim.trajectory import Trajectory
from pinarm.validation import FLOAT64, MAGNITUDE, describe, scalar, vector

BLOCK = 256
"""Samples per block whose accelerations :func:`simulate` range-tests at once (when the
integrator evaluates once per step and the closed loop is pinarm's and Pinocchio's code)."""
SQUARED_MAGNITUDE = MAGNITUDE**2

if TYPE_CHECKING:
    from pinarm.control.base import Controller

__all__ = [
    "BLOCK",
    "SQUARED_MAGNITUDE",
    "RunSettings",
    "closed_loop",
    "control_of",
    "plant_of",
    "raised",
    "record_trajectory",
    "simulate",
]


class _DivergedError(Exception):
    """Raised inside the loop; :func:`simulate` turns it into a SimulationError of this
    ``kind`` (``"diverged"``, or ``"raised"`` for an exception of user code)."""

    def __init__(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray | None,
        reason: str,
        kind: str = "diverged",
    ) -> None:
        super().__init__(reason)
        self.t = t
        self.q = np.array(q)
        self.v = np.array(v)
        self.tau = tau
        self.reason = reason
        self.kind = kind
        self.sample = -1  # the sample whose step (or evaluation) failed, set by the loop


def _diagnose(
    t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray, force: np.ndarray
) -> _DivergedError:
    """Why the acceleration at (t, q, v) is not finite (called only when it is not)."""

    def bad(x: np.ndarray) -> bool:
        return not bool((np.abs(x) <= MAGNITUDE).all())

    if bad(tau):
        return _DivergedError(t, q, v, tau, f"the controller returned efforts tau = {tau.tolist()}")
    if bad(q) or bad(v):
        return _DivergedError(
            t, q, v, tau, "the motion diverged (the state is not finite); " + GAIN_HINT
        )
    if bad(force):
        return _DivergedError(
            t, q, v, tau, f"the generalized force is not finite: {force.tolist()}"
        )
    if np.abs(force).max() > 1e50 or np.abs(v).max() > 1e50:
        return _DivergedError(
            t, q, v, tau, "the motion diverged (the acceleration overflowed); " + GAIN_HINT
        )
    cause = SingularityError(
        "M(q)",
        f"the articulated-body algorithm divided by zero at q = {q.tolist()}: the acceleration "
        "is undefined there",
        np.array(q),
    )
    divergence = _DivergedError(t, q, v, tau, str(cause))
    divergence.__cause__ = cause
    return divergence


def _effort(tau: ArrayLike, nu: int, t: float, joints: tuple[str, ...]) -> NDArray[np.float64]:
    """A controller's output as float64 of shape (nu,), or InputError naming ``controller``."""
    expected = f"efforts tau of shape ({nu},), one per actuated joint ({', '.join(joints)})"
    if tau is None or isinstance(tau, str | bytes):
        raise InputError("controller", expected, f"{describe(tau)} at t = {t:g} s")
    try:
        given = np.asarray(tau)
        real = given.dtype.kind in "iuf" or (
            given.dtype.kind == "O"
            and all(isinstance(x, numbers.Real) and not isinstance(x, bool) for x in given.flat)
        )
        if not real:  # complex, text, booleans: never coerced
            received = describe(tau)  # an array's dtype is in it
            if not isinstance(tau, np.ndarray):
                received += f" of dtype {given.dtype}"
            raise InputError("controller", f"real {expected}", f"{received} at t = {t:g} s")
        arr = np.asarray(given, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError("controller", expected, f"{describe(tau)} at t = {t:g} s") from None
    if arr.shape != (nu,):
        raise InputError("controller", expected, f"{describe(tau)} at t = {t:g} s")
    return arr


def simulate(
    robot: Robot,
    controller: Controller | Callable[[float, np.ndarray, np.ndarray], Any] | None,
    q0: ArrayLike,
    v0: ArrayLike,
    t_final: float,
    dt: float,
    integrator: str = "rk4",
    limits: str = "warn",
    torque_limits: float | str | Any | None = None,
    disturbance: Callable[[float, np.ndarray, np.ndarray], Any] | None = None,
    plant: Robot | None = None,
    progress: bool = False,
    max_memory: float = MAX_MEMORY,
    collisions: str | None = None,
) -> Trajectory:
    """Simulate ``robot`` (or ``plant``) under ``controller`` from (q0, v0) over [0, t_final].

    Args:
        robot: the robot; the controller's model when ``plant`` is given.
        controller: ``controller(t, q, v) -> tau`` [N m, N], shape (nu,); None for zero torque.
            Called through its ``unchecked`` entry when it has one
            (:class:`pinarm.control.UncheckedController`); any other callable receives
            read-only copies of q and v, and efforts that are not real numbers (complex, text)
            are refused.
        q0: initial configuration [rad, m], shape (nq,).
        v0: initial velocity [rad/s, m/s], shape (nv,).
        t_final: duration [s], >= 0 (t_final = 0 gives the initial sample only).
        dt: step [s], > 0; the last step is shortened to end at t_final.
        integrator: ``"rk4"`` (controller evaluated at every stage) or
            ``"semi_implicit_euler"`` (alias ``"symplectic_euler"``); see
            :mod:`pinarm.sim.integrators`.
        limits: what to do about the plant's URDF position, velocity and effort limits
            (:mod:`pinarm.sim.limits`): ``"warn"`` (one :class:`pinarm.LimitWarning` per kind
            of violation), ``"saturate"`` (efforts clipped to the URDF effort limits; positions
            and velocities warned about), ``"stop"`` (SimulationError at the first violation)
            or ``"ignore"``. Undeclared limits are never checked; the trajectory's
            ``limit_violations`` lists what was exceeded whatever the policy.
        torque_limits: symmetric saturation |tau_i| <= limit_i [N m, N]: a scalar, shape
            (nu,), or ``"urdf"`` (the URDF effort limits); the recorded tau is the saturated one.
        disturbance: ``disturbance(t, q, v)`` -> external generalized force [N m, N], shape
            (nv,), added to S tau.
        plant: the robot that is integrated (for instance ``robot.with_scaled_inertias(1.1)``,
            a model error); default ``robot``. Same nq, nv and nu as ``robot``.
        progress: show a progress bar (rich); the library is silent otherwise.
        max_memory: budget of the sample arrays [bytes] (default 1 GiB): a t_final / dt whose
            samples would not fit is refused before anything is allocated.
        collisions: what to do about contacts of the plant's links with each other and with
            its obstacles (:mod:`pinarm.sim.collisions`): ``"warn"`` (the samples tested after
            the run, one :class:`pinarm.CollisionWarning`), ``"stop"`` (tested after every
            step; SimulationError at the first contact) or ``"ignore"``; None (default):
            ``"warn"`` when the plant has obstacles, else ``"ignore"`` (no cost).

    Returns:
        The :class:`Trajectory` of the samples at 0, dt, 2 dt, ..., t_final; its tip and
        energy (those of the plant) are computed when first read.

    Raises:
        InputError: a wrong argument (also a t_final / dt beyond the memory budget, naming
            ``dt``), or a controller (disturbance) returning a wrong shape, naming
            ``controller`` (``disturbance``).
        UnknownNameError: an unknown integrator or limits policy.
        SimulationError: the motion diverged (non-finite acceleration or efforts, singular
            M(q), then chained to a SingularityError), the controller or the disturbance
            raised an exception (chained to it), with ``limits="stop"`` a limit was
            exceeded, or with ``collisions="stop"`` links touched; it says when (t) and where
            (q, v) — an RK4 stage state if it happened inside a step —, why (``kind``:
            ``"diverged"``, ``"raised"``, ``"limit"`` or ``"collision"``) and carries the
            partial trajectory up to the last sample reached.
    """
    plant = plant_of(robot, plant)
    nq, nv, nu = plant.nq, plant.nv, plant.nu
    model = plant.model
    q = np.array(vector(q0, nq, "q0"))
    v = np.array(vector(v0, nv, "v0"))
    if nq != nv and not pin.isNormalized(model, q, 1e-9):
        raise InputError(
            "q0",
            "a configuration whose unit-complex and quaternion parts have norm 1",
            describe(q0),
            "use robot.normalize(q0)",
        )
    run = RunSettings.checked(
        plant, t_final, dt, integrator, limits, torque_limits, disturbance, progress, max_memory
    )
    t_final, dt, make_step, policy, bounds, max_memory = run
    control = None if controller is None else control_of(controller, nu)
    times = time_grid(t_final, dt, 8 * (nq + 2 * nv + nu + 5), max_memory)
    checks = plant_limits(plant)
    over_limit = checks.exceeded if policy == "stop" else None
    contact_policy = collision_policy(collisions, plant)
    monitor = over_limit
    if contact_policy == "stop":
        touching = plant.collision_model.in_collision
        if over_limit is None:
            monitor = lambda q, v, tau: touching(q)  # noqa: E731
        else:
            monitor = lambda q, v, tau: over_limit(q, v, tau) or touching(q)  # noqa: E731
    # One evaluation per step records every acceleration: their range test can wait for a
    # block of samples (one product for all), and a block that fails is run again tested.
    dynamics, deferred = closed_loop(
        plant, control, bounds, disturbance, defer=monitor is None and make_step in ONE_EVALUATION
    )
    exact = closed_loop(plant, control, bounds, disturbance)[0] if deferred else dynamics

    n = len(times)
    grid = np.array(times)  # the same times as an array, for the trajectory
    Q = np.empty((n, nq))
    V = np.empty((n, nv))
    A = np.full((n, nv), np.nan)
    TAU = np.full((n, nu), np.nan)
    # with no controller and no per-step monitor every effort is zero: written once, not per step
    store_tau = control is not None or monitor is not None
    q.flags.writeable = False
    v.flags.writeable = False
    Q[0] = q
    V[0] = v
    n_steps = n - 1
    chunk = max(1, n_steps // 200) if progress else max(1, n_steps)
    if deferred:
        chunk = min(chunk, BLOCK)
    bar = _Bar(n_steps) if progress else None
    # Every step but the last has length dt; the last one ends exactly at t_final.
    step = make_step(model, dt)
    last = make_step(model, times[-1] - times[-2]) if n_steps else step
    final = n_steps - 1

    def advance(
        dynamics: Dynamics, start: int, stop: int, q: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, int]:
        """Steps start..stop-1 from the state of sample start, recorded; returns the state
        reached and the sample at which a limit was exceeded (limits="stop"), or -1."""
        k = start
        try:
            for k in range(start, stop):
                q, v, tau, a = (last if k == final else step)(dynamics, times[k], q, v)
                if store_tau:
                    TAU[k] = tau
                A[k] = a
                Q[k + 1] = q
                V[k + 1] = v
                if monitor is not None and monitor(q, v, tau):
                    return q, v, k + 1
        except _DivergedError as exc:
            exc.sample = k
            raise
        return q, v, -1

    k = 0
    stopped = -1  # with limits="stop": the sample at which a limit was exceeded
    try:
        if monitor is not None and monitor(q, v, TAU[0]):
            stopped = 0
        else:
            if not store_tau:
                TAU[:] = 0.0
            for start in range(0, n_steps, chunk):
                stop = min(start + chunk, n_steps)
                if not deferred:
                    q, v, stopped = advance(dynamics, start, stop, q, v)
                else:
                    # past an undetected divergence the untested pass meets NaN and inf:
                    # silently, the tested run again says what happened
                    with np.errstate(all="ignore"):
                        try:
                            q, v, stopped = advance(dynamics, start, stop, q, v)
                            tested = A[start:stop].ravel()
                        except _DivergedError as exc:  # the controller raised: on a bad state?
                            tested = A[start : exc.sample].ravel()
                            if tested.dot(tested) <= SQUARED_MAGNITUDE:
                                raise
                        in_range = tested.dot(tested) <= SQUARED_MAGNITUDE
                    if not in_range:  # run the block again, tested
                        q, v = np.array(Q[start]), np.array(V[start])
                        q, v, stopped = advance(exact, start, stop, q, v)
                if bar is not None:
                    bar.advance(stop - start)
                if stopped >= 0:
                    break
            if stopped < 0:
                k = n_steps
                TAU[k], A[k] = exact(times[k], q, v)
                if monitor is not None and monitor(q, v, TAU[k]):
                    stopped = k
    except _DivergedError as exc:
        if exc.sample >= 0:
            k = exc.sample
        # the failed sample's efforts: known if it failed at its own state, not in a stage
        TAU[k] = exc.tau if exc.tau is not None and exc.t == times[k] else np.nan
        A[k] = np.nan
        partial = record_trajectory(plant, grid[: k + 1], Q, V, A, TAU, checks)
        raise SimulationError(exc.reason, exc.t, exc.q, exc.v, partial, exc.kind) from exc.__cause__
    finally:
        if bar is not None:
            bar.stop()
    if stopped >= 0:
        partial = record_trajectory(plant, grid[: stopped + 1], Q, V, A, TAU, checks)
        # with limits="stop" any violation stopped the run at once
        if over_limit is None or not partial.limit_violations:
            found = contacts(plant, partial.t[-1:], partial.q[-1:])
            raise SimulationError(
                "collisions='stop': contact of " + ", ".join(str(c) for c in found),
                float(partial.t[-1]),
                partial.q[-1].copy(),
                partial.v[-1].copy(),
                partial,
                "collision",
            )
        first = partial.limit_violations[0]
        j = int(np.searchsorted(partial.t, first.time))
        raise SimulationError(
            f"limits='stop': the URDF {first.kind} limit was exceeded by {first}",
            first.time,
            partial.q[j].copy(),
            partial.v[j].copy(),
            partial,
            "limit",
        )
    trajectory = record_trajectory(plant, grid, Q, V, A, TAU, checks)
    if policy != "ignore":
        warn(trajectory.limit_violations, stacklevel=2)
    if contact_policy == "warn":
        warn_contacts(trajectory.collisions(), stacklevel=2)
    return trajectory


def closed_loop(
    plant: Robot,
    control: Callable[[float, np.ndarray, np.ndarray], Any] | None,
    bounds: np.ndarray | None,
    disturbance: Callable[[float, np.ndarray, np.ndarray], Any] | None,
    defer: bool = False,
) -> tuple[Dynamics, bool]:
    """``dynamics(t, q, v) -> (tau, a)``: the controller's (saturated) efforts and the plant's
    acceleration, the function the integrators step (:mod:`pinarm.sim.integrators`), and
    whether it leaves out the range test of the acceleration.

    A controller with an ``unchecked`` entry (:class:`pinarm.control.UncheckedController`) is
    called through it: the states are float64, finite and of the right shapes by construction,
    and such a controller neither writes them nor returns anything but float64 efforts of shape
    (nu,). Any other callable (and the disturbance) receives read-only copies of q and v and its
    output is checked. Any
    exception the controller (or the disturbance) raises, and a non-finite acceleration, stop
    the loop with a ``_DivergedError`` that :func:`simulate` turns into a SimulationError. The
    acceleration is Pinocchio's articulated-body algorithm in its WORLD convention (as
    ``Robot.aba`` and ``abaInParallel``). The variant returned does only the work its
    arguments need: without a controller, saturation or disturbance it is one
    articulated-body call.

    With ``defer``, the variants that evaluate only Pinocchio's and pinarm's code (no
    controller, or a controller's ``unchecked`` entry; no saturation, no disturbance, fully
    actuated) leave out the per-evaluation range test; the caller must then test every
    acceleration they return (:func:`simulate` tests each block of recorded samples at once and
    replays a block that fails with the test on). Every other variant tests each evaluation.
    """
    nv, nu = plant.nv, plant.nu
    model, data = plant.model, plant.data
    aba, world = pin.aba, pin.Convention.WORLD
    S = np.array(plant.S)
    fully_actuated = plant.fully_actuated
    fe = force_function(plant.force_elements)
    shape_u = (nu,)
    shape_v = (nv,)
    joints = plant.actuated_joints
    lower = -np.inf if bounds is None else -bounds
    hypot, bound = math.hypot, MAGNITUDE
    zero = np.zeros(nu)
    zero.flags.writeable = False
    rest = np.zeros(nv)
    rest.flags.writeable = False
    frombuffer = np.frombuffer  # read-only float64 arrays over immutable bytes
    law = getattr(control, "unchecked", None)
    guarded = not callable(law)
    if guarded:
        law = control
    check = not defer or (control is not None and guarded)  # passive and lean's range test

    # −f_e(q, v) as one elementwise product when the force elements are a diagonal damping
    # (the URDF's <dynamics damping>): bitwise −(D v), without the general call.
    minus_damping = None
    if fe is not None:
        elements = plant.force_elements
        diagonal = np.diag(elements.damping)
        if (
            not elements.stiffness.any()
            and not elements.coulomb.any()
            and np.array_equal(elements.damping, np.diag(diagonal))
        ):
            minus_damping = (-diagonal).__mul__

    def passive(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Zero efforts: the plant's own motion."""
        force = rest if fe is None else -fe(q, v)
        a = aba(model, data, q, v, force, world)
        if check and not hypot(*a.tolist()) <= bound:
            raise _diagnose(t, q, v, zero, force)
        return zero, a

    def damped(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``passive`` for a diagonal damping only (one product, no call)."""
        force = minus_damping(v)  # type: ignore[misc]
        a = aba(model, data, q, v, force, world)
        if check and not hypot(*a.tolist()) <= bound:
            raise _diagnose(t, q, v, zero, force)
        return zero, a

    def efforts(t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        if guarded:  # copies over immutable bytes: setflags(write=True) is refused on them
            q, v = frombuffer(q.tobytes()), frombuffer(v.tobytes())
        try:
            tau = law(t, q, v)  # type: ignore[misc]
        except Exception as exc:
            raise _DivergedError(t, q, v, None, raised("controller", exc), "raised") from exc
        if guarded and (
            type(tau) is not np.ndarray or tau.dtype is not FLOAT64 or tau.shape != shape_u
        ):
            tau = _effort(tau, nu, t, joints)
        return tau

    def general(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The closed loop at (t, q, v): the controller's tau and the plant's acceleration."""
        tau = zero if control is None else efforts(t, q, v)
        if bounds is not None:
            tau = np.minimum(np.maximum(tau, lower), bounds)
        force = tau if fully_actuated else S @ tau
        if fe is not None:
            force = force - fe(q, v)
        if disturbance is not None:
            try:
                d = disturbance(t, frombuffer(q.tobytes()), frombuffer(v.tobytes()))
            except Exception as exc:
                raise _DivergedError(t, q, v, tau, raised("disturbance", exc), "raised") from exc
            if type(d) is not np.ndarray or d.dtype is not FLOAT64 or d.shape != shape_v:
                d = vector(d, nv, "disturbance")
            force = force + d
        a = aba(model, data, q, v, force, world)
        if not hypot(*a.tolist()) <= bound:
            raise _diagnose(t, q, v, tau, force)
        return tau, a

    def lean(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``general`` without saturation and disturbance, fully actuated (the common case),
        ``efforts`` inlined."""
        try:
            if guarded:
                tau = law(t, frombuffer(q.tobytes()), frombuffer(v.tobytes()))  # type: ignore[misc]
            else:
                tau = law(t, q, v)  # type: ignore[misc]
        except Exception as exc:
            raise _DivergedError(t, q, v, None, raised("controller", exc), "raised") from exc
        if guarded and (
            type(tau) is not np.ndarray or tau.dtype is not FLOAT64 or tau.shape != shape_u
        ):
            tau = _effort(tau, nu, t, joints)
        if minus_damping is not None:
            force = minus_damping(v)
            force += tau  # tau − D v, bitwise, without a second temporary
        else:
            force = tau if fe is None else tau - fe(q, v)
        a = aba(model, data, q, v, force, world)
        if check and not hypot(*a.tolist()) <= bound:
            raise _diagnose(t, q, v, tau, force)
        return tau, a

    if bounds is None and disturbance is None:
        if control is None:
            return (passive if minus_damping is None else damped), not check
        if fully_actuated:
            return lean, not check
    return general, False


class RunSettings(NamedTuple):
    """The checked arguments :func:`simulate` and :func:`pinarm.sim.simulate_batch` share."""

    t_final: float
    dt: float
    make_step: Callable[..., Step]
    policy: str
    bounds: np.ndarray | None
    max_memory: float

    @classmethod
    def checked(
        cls,
        plant: Robot,
        t_final: Any,
        dt: Any,
        integrator: Any,
        limits: Any,
        torque_limits: Any,
        disturbance: Any,
        progress: Any,
        max_memory: Any,
        disturbance_form: str = "disturbance(t, q, v) -> force",
    ) -> RunSettings:
        """Check them (InputError or UnknownNameError naming the argument); the effort bounds
        are :func:`~pinarm.sim.limits.effort_bounds` of ``torque_limits`` and the policy."""
        t_final = scalar(t_final, "t_final", nonnegative=True)
        dt = scalar(dt, "dt", positive=True)
        make_step = integrator_named(integrator)
        policy = policy_named(limits)
        bounds = effort_bounds(torque_limits, policy, plant)
        if disturbance is not None and not callable(disturbance):
            raise InputError(
                "disturbance", f"a callable {disturbance_form}, or None", describe(disturbance)
            )
        if not isinstance(progress, bool):
            raise InputError("progress", "True or False", describe(progress))
        max_memory = scalar(max_memory, "max_memory", positive=True)
        return cls(t_final, dt, make_step, policy, bounds, max_memory)


def raised(what: str, exc: BaseException) -> str:
    """The reason of a SimulationError chained to an exception of user code (``what``: the
    controller, the disturbance)."""
    return f"the {what} raised {type(exc).__name__}: {exc}"


def plant_of(robot: Any, plant: Any) -> Robot:
    """The simulated robot: ``plant``, checked to be a Robot of ``robot``'s nq, nv and nu, or
    ``robot`` when it is None; InputError naming ``robot`` or ``plant`` otherwise."""
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
    if plant is None:
        return robot
    if not isinstance(plant, Robot):
        raise InputError("plant", "a pinarm.Robot or None", describe(plant))
    if (plant.nq, plant.nv, plant.nu) != (robot.nq, robot.nv, robot.nu):
        raise InputError(
            "plant",
            f"a robot with nq, nv, nu = {robot.nq}, {robot.nv}, {robot.nu} like {robot.name}",
            f"{plant.name} with nq, nv, nu = {plant.nq}, {plant.nv}, {plant.nu}",
        )
    return plant


def control_of(controller: Any, nu: int) -> Callable[[float, np.ndarray, np.ndarray], Any]:
    """``controller`` if it is callable; for None, a law returning read-only zero efforts of
    shape (nu,); InputError naming ``controller`` otherwise."""
    if controller is None:
        zero = np.zeros(nu)
        zero.flags.writeable = False

        def control(t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
            return zero

        return control
    if callable(controller):
        return controller
    raise InputError(
        "controller", "a callable controller(t, q, v) -> tau, or None", describe(controller)
    )


def record_trajectory(
    robot: Robot,
    times: list[float] | np.ndarray,
    Q: np.ndarray,
    V: np.ndarray,
    A: np.ndarray,
    TAU: np.ndarray,
    checks: PlantLimits | None = None,
) -> Trajectory:
    """The :class:`Trajectory` of the first len(times) rows of the sample arrays; its tip
    positions and energies T + V are those of ``robot`` (the plant), computed when first read,
    and its limit violations those of ``checks`` (default: the plant's limits)."""
    n = len(times)
    t = np.array(times)
    t.flags.writeable = False
    for samples in (Q, V, A, TAU):
        samples.flags.writeable = False
    checks = plant_limits(robot) if checks is None else checks
    violations = checks.violations(t, Q[:n], V[:n], TAU[:n])
    return Trajectory(t, Q[:n], V[:n], A[:n], TAU[:n], robot=robot, limit_violations=violations)


class _Bar:
    """A rich progress bar, imported only when asked for."""

    def __init__(self, total: int) -> None:
        from rich.progress import Progress

        self._progress = Progress(transient=True)
        self._task = self._progress.add_task("simulating", total=total)
        self._progress.start()

    def advance(self, steps: int) -> None:
        self._progress.advance(self._task, steps)

    def stop(self) -> None:
        self._progress.stop()
