"""Inverse kinematics: joint positions that put a frame at a pose, within the joint limits.

:func:`solve` runs a differential IK from a start configuration and restarts it from random
configurations within the limits until it succeeds or its time budget is spent (TRAC-IK's answer
to local solvers stuck against a joint limit: P. Beeson and B. Ames, "TRAC-IK: an open-source
library for improved solving of generic inverse kinematics", Humanoids 2015).

One step, at configuration q with frame placement ``oMf`` and target ``oMt``:

- pose error e = log6(oMf⁻¹ oMt) [m, rad], shape (6,), in the frame's axes, and its Jacobian
  J_e = −Jlog6(oMt⁻¹ oMf) J_f(q), with J_f the frame Jacobian in the frame's axes (Pinocchio's
  ``LOCAL``), so that e(q ⊕ δq) ≈ e + J_e δq; with ``position_only``, e = p(q) − p_t [m] and J_e
  the translational Jacobian in the base axes. The steps use −J_f for J_e: Jlog6 = I + O(‖e‖),
  so the step's error after a step is still O(‖e‖²) (Newton's quadratic convergence); on the
  benchmark's 300 targets per arm the iterations were the same (21.1 and 20.6 per Panda solve,
  14.4 and 14.7 per UR5 solve) at 7–12 % less time per step;
- the step δq solves (J_eᵀJ_e + λI) δq = −J_eᵀe, λ = 10⁻² ‖e‖² + 10⁻⁹: the minimizer of
  ½‖e + J_e δq‖² + ½ λ ‖δq‖² (Levenberg–Marquardt damping on the error: T. Sugihara,
  "Solvability-unconcerned inverse kinematics by the Levenberg–Marquardt method", IEEE T-RO
  27(5), 2011), an nv × nv Cholesky solve (LAPACK's dposv);
- joint limits, by projected Newton (D. P. Bertsekas, "Projected Newton methods for
  optimization problems with simple constraints", SIAM J. Control Optim. 20(2), 1982): when
  q ⊕ δq leaves the limits, the coordinates that sit on a limit and that the step pushes
  beyond it are held still, the others solve their rows of the same system again (one more
  Cholesky solve), and the result is clipped to the limits. Near an answer with a joint on its
  limit this is Newton's step on the free joints, so the convergence stays quadratic. (This
  module solved a proxsuite QP with the bounds at every step before; side by side on the
  benchmark's targets that cost 3 to 4 times as much wall time per step.) A
  revolute joint whose range spans a whole turn or more (the UR5's ±2π) is first moved by whole
  turns back into its range, the same pose: on 300 UR5 targets this took the mean cost from
  23.7 to 15.3 steps per solve (failed starts ended on a ±2π limit after a long step);
- with a ``posture`` q_ref, a step from a configuration that reaches the target also moves
  w·N (q_ref ⊖ q) in the task's null space,
  N = I − (J_eᵀJ_e + λI)⁻¹ J_eᵀJ_e (the damped projector: the posture does not move the pose to
  first order; A. Liégeois, IEEE T-SMC 7(12), 1977, gradient projection), scaled down to stay
  within the limits;
- q ← integrate(q, δq) (``pinocchio.integrate``: unbounded revolute joints stored as (cos, sin)
  stay on their circle; a plain sum when every coordinate is a bounded revolute or prismatic
  angle), the bounded coordinates clipped to their limits.

A start is abandoned when its error has not halved in 4 steps or after 30 steps; the next start
is a random configuration within the limits. With a posture, once the pose is reached, each
step from a configuration that reaches it adds the null-space move, and the steps after it
(plain ones) remove the move's second-order effect on the pose; this goes on for at most 50
steps, until a move is below 1e-6 [rad, m]; the reached configuration nearest q_ref is returned.
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dposv as _dposv

from pinarm.errors import InputError
from pinarm.ik.avoidance import INFLUENCE_DISTANCE, SAFETY_DISTANCE, Avoidance, avoidance
from pinarm.ik.targets import pose, reach_hint
from pinarm.robot import Robot
from pinarm.validation import describe, scalar, vector

__all__ = [
    "DAMPING",
    "DAMPING_FLOOR",
    "MAX_STEPS",
    "PATIENCE",
    "POSTURE_STEP",
    "POSTURE_STEPS",
    "STALL",
    "IKResult",
    "PositionLimits",
    "position_limits",
    "solve",
]

#: Levenberg–Marquardt damping λ = DAMPING ‖e‖² + DAMPING_FLOOR (Sugihara 2011's w_E and w̄_N).
DAMPING = 1e-2
DAMPING_FLOOR = 1e-9
#: Steps of one start before a restart.
MAX_STEPS = 30
#: A start is abandoned when its error has not fallen below STALL × its value PATIENCE steps ago.
PATIENCE = 4
STALL = 0.5
#: With a posture: at most this many steps after the pose is reached, ending when a posture
#: move is below POSTURE_STEP [rad, m] (∞-norm).
POSTURE_STEPS = 50
POSTURE_STEP = 1e-6
# Held coordinates are pinned by this diagonal penalty (:func:`_held_step`).
_PIN = 1e12
_SQRT2 = math.sqrt(2.0)
_TURN = 2.0 * math.pi


@dataclass(frozen=True)
class IKResult:
    """The answer of :func:`solve`.

    Attributes:
        q: the configuration found, shape (nq,), within the joint limits; when ``success`` is
            False, the closest one found: the smallest ‖e‖ = ‖log6(oMf⁻¹ oMt)‖, the norm of the
            6-vector (v [m], ω [rad]) of the frame-to-target twist in the frame's axes (with
            ``position_only``: the distance [m]); 1 rad counts as 1 m.
        success: both errors are within the tolerance (position only: the position error).
        position_error: ‖p(q) − p_target‖, distance of the frame's origin from the target [m].
        orientation_error: angle of the rotation from the frame's orientation to the target's,
            ‖log3(R(q)ᵀ R_target)‖ [rad]; NaN when ``position_only`` (no orientation was asked
            for: NaN says "not measured", never a number a caller could mistake for one).
        iterations: steps taken, over all starts.
        restarts: random starts after the first one.
        message: "" on success; otherwise why not, with a hint when the target lies beyond the
            arm's reach (a target in millimetres, say).
    """

    q: NDArray[np.float64]
    success: bool
    position_error: float
    orientation_error: float
    iterations: int
    restarts: int
    message: str = ""


@dataclass(frozen=True)
class PositionLimits:
    """The joints whose position is bounded, as the step QP sees them.

    Attributes:
        iv: their velocity indices (the QP's columns), shape (k,).
        iq: their configuration indices, shape (k,).
        lower: lower limits [rad, m], shape (k,).
        upper: upper limits [rad, m], shape (k,).
    """

    iv: np.ndarray
    iq: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


def position_limits(robot: Robot) -> PositionLimits:
    """The position limits the URDF declares (``robot.limits``), indexed for the step QP:
    revolute and prismatic joints with finite lower < upper; unbounded revolute joints
    (cos θ, sin θ) and multi-coordinate joints have none."""
    model, limits = robot.model, robot.limits
    iv, iq = [], []
    for jid in range(1, model.njoints):
        i = model.idx_qs[jid]
        if model.nqs[jid] == 1 and model.nvs[jid] == 1 and limits.position_declared[i]:
            iv.append(model.idx_vs[jid])
            iq.append(i)
    iq_arr = np.array(iq, dtype=int)
    return PositionLimits(
        np.array(iv, dtype=int), iq_arr, limits.lower[iq_arr].copy(), limits.upper[iq_arr].copy()
    )


@dataclass(frozen=True)
class _Workspace:
    """What one robot's solves share: its limits and the restart sampler."""

    limits: PositionLimits
    #: every coordinate is a bounded 1-DoF one (q ⊕ δq = q + δq, the limits apply to all of q)
    euclidean: bool
    #: uniform sampling bounds of the restarts in the tangent space at the neutral configuration
    sample_lower: np.ndarray
    sample_upper: np.ndarray
    neutral: np.ndarray
    eye: np.ndarray
    #: indices (into the bounded coordinates) of the revolute joints whose range spans at
    #: least a whole turn: a step beyond a limit can go around instead (euclidean models)
    turns: tuple[int, ...]


# One workspace per robot, built on its first solve (a Robot's model is never changed in place).
_WORKSPACES: weakref.WeakKeyDictionary[Robot, _Workspace] = weakref.WeakKeyDictionary()


def _workspace(robot: Robot) -> _Workspace:
    work = _WORKSPACES.get(robot)
    if work is None:
        limits = position_limits(robot)
        model = robot.model
        nv, k = robot.nv, limits.iv.size
        # the same bounds as Robot.random_configuration: the limits, [−π, π] where unlimited
        sample_lower, sample_upper = np.full(nv, -np.pi), np.full(nv, np.pi)
        sample_lower[limits.iv], sample_upper[limits.iv] = limits.lower, limits.upper
        euclidean = model.nq == model.nv == k and limits.iq.tolist() == list(range(k))
        neutral = pin.neutral(model)
        work = _WORKSPACES[robot] = _Workspace(
            limits,
            euclidean,
            sample_lower,
            sample_upper,
            neutral,
            np.eye(nv),
            _turns(robot, limits) if euclidean else (),
        )
    return work


def solve(
    robot: Robot,
    target: pin.SE3 | ArrayLike,
    frame: str | None = None,
    q0: ArrayLike | None = None,
    *,
    position_only: bool = False,
    time_budget: float = 0.02,
    tolerance: float = 1e-9,
    max_restarts: int | None = None,
    rng: np.random.Generator | int | None = None,
    posture: ArrayLike | None = None,
    posture_weight: float = 0.5,
    avoid_collisions: bool = False,
    safety_distance: float = SAFETY_DISTANCE,
    influence_distance: float = INFLUENCE_DISTANCE,
) -> IKResult:
    """Joint positions that put ``frame`` at ``target``, within the joint position limits.

    Args:
        robot: the robot (its ``data`` is used: not thread-safe).
        target: the desired pose of the frame in the base: a ``pinocchio.SE3`` or a 4×4
            homogeneous matrix [m]; with ``position_only``, also a position, shape (3,) [m].
        frame: name of the frame (default: the robot's tip).
        q0: first start, shape (nq,) (default: ``posture`` if given, else the neutral
            configuration, clipped to the limits); a start outside the limits is brought within
            them by the first step.
        position_only: reach the target's position only (3 equations instead of 6).
        time_budget: wall time after which the best configuration found is returned [s], > 0;
            at least one step is always taken.
        tolerance: success when the position error [m] and the orientation error [rad] are
            both at most this, > 0.
        max_restarts: at most this many random restarts (default: as many as the time budget
            allows); with it and a seeded ``rng`` the answer does not depend on the machine's
            speed as long as the budget is not reached.
        rng: a ``numpy.random.Generator`` or a seed for the random restarts.
        posture: a preferred configuration q_ref, shape (nq,): for a redundant arm, the answer
            is the one near q_ref that null-space steps reach (a local minimum of ‖q ⊖ q_ref‖
            over the configurations that reach the target).
        posture_weight: w in (0, 1], the fraction of the null-space posture error one move
            removes (1: all of it, to first order; on a curved set of answers that overshoots,
            and the default 0.5 converged where 1 oscillated). A move that a joint limit would
            block is scaled down to the limit, which ends the posture moves there.
        avoid_collisions: succeed only with an answer free of self-collision and of contact
            with the robot's obstacles (``robot.in_collision`` false: answers in collision are
            discarded and the search restarts), and keep the link pairs closer than
            ``influence_distance`` apart by velocity-damper rows in each step's QP
            (:mod:`pinarm.ik.avoidance`), so that a start near an obstacle slides along it.
            Off by default: it needs the robot's collision geometry, and a step then costs
            0.5–1.5 ms on the Panda (distances, damper rows and a QP), tens of times a plain step:
            give it a larger ``time_budget``. The posture moves are not made then.
        safety_distance: d_s, the distance the damper rows keep between the links of a pair
            [m], >= 0 (default 1 cm).
        influence_distance: pairs closer than this get a damper row [m], > safety_distance
            (default 5 cm).

    Returns:
        The :class:`IKResult`; an unreachable target gives ``success=False`` and the closest
        configuration found, never an exception.

    Raises:
        InputError: a target that is not a pose (or a position with ``position_only``), a
            rotation that is not orthonormal, a wrong q0 or posture, a non-positive budget or
            tolerance, a posture_weight outside (0, 1], influence_distance <= safety_distance.
        UnknownNameError: an unknown frame name.
        MetadataError: ``frame`` is None and the robot has no tip frame.
        PinarmError: ``avoid_collisions`` on a robot without collision geometry.
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (pinarm.load(...))", describe(robot))
    fid = robot.frame_id(frame)
    oMt = pose(target, "target", position_only=position_only)
    avoid = avoidance(robot, avoid_collisions, safety_distance, influence_distance)
    time_budget = scalar(time_budget, "time_budget", positive=True)
    tolerance = scalar(tolerance, "tolerance", positive=True)
    if max_restarts is not None and (
        isinstance(max_restarts, bool) or not isinstance(max_restarts, int) or max_restarts < 0
    ):
        raise InputError("max_restarts", "None or an integer >= 0", describe(max_restarts))
    if isinstance(rng, bool) or not (
        rng is None or isinstance(rng, np.random.Generator | int | np.integer)
    ):
        raise InputError("rng", "None, a seed or a numpy.random.Generator", describe(rng))
    work = _workspace(robot)
    q_ref = None if posture is None else _configuration(robot, posture, "posture")
    weight = scalar(posture_weight, "posture_weight", positive=True)
    if weight > 1.0:
        raise InputError("posture_weight", "a number in (0, 1]", weight)
    if q0 is None:
        q = _clipped(q_ref if q_ref is not None else work.neutral, work.limits)
    else:
        q = _configuration(robot, q0, "q0").copy()
    return _solve(
        robot,
        work,
        fid,
        oMt,
        q,
        position_only=position_only,
        time_budget=time_budget,
        tolerance=tolerance,
        max_restarts=max_restarts,
        rng=rng,
        q_ref=q_ref,
        weight=weight,
        avoid=avoid,
    )


def _solve(
    robot: Robot,
    work: _Workspace,
    fid: int,
    oMt: pin.SE3,
    q: np.ndarray,
    *,
    position_only: bool,
    time_budget: float,
    tolerance: float,
    max_restarts: int | None,
    rng: np.random.Generator | int | None,
    q_ref: np.ndarray | None,
    weight: float,
    avoid: Avoidance | None = None,
) -> IKResult:
    """The restarted Levenberg–Marquardt iteration of the module docstring (inputs checked).

    Written for few numpy calls per step (each costs about 1 µs here, as much as Pinocchio's
    forward kinematics): norms by ``math.hypot`` on lists, the limit test by comparing the
    clipped configuration with the stepped one, the bounded step only when it differs.
    """
    start = time.perf_counter()
    deadline = start + time_budget
    clock = time.perf_counter
    model, data = robot.model, robot.data
    limits, eye = work.limits, work.eye
    iv, lower, upper = limits.iv, limits.lower, limits.upper
    k = iv.size
    euclidean = work.euclidean
    iq: np.ndarray | slice = slice(None) if euclidean else limits.iq
    p_t, R_t = oMt.translation, oMt.rotation
    axes = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED if position_only else pin.ReferenceFrame.LOCAL
    jacobians, placement, frame_jacobian = (
        pin.computeJointJacobians,
        pin.updateFramePlacement,
        pin.getFrameJacobian,
    )
    log6, integrate = pin.log6, pin.integrate
    minimum, maximum, hypot = np.minimum, np.maximum, math.hypot
    bound = _SQRT2 * tolerance

    def measure(q: np.ndarray) -> tuple[pin.SE3, np.ndarray, float]:
        """(oMf, r, ‖r‖) with r = −e, the residual the step removes."""
        jacobians(model, data, q)  # the forward kinematics and the joint Jacobians at once
        oMf = placement(model, data, fid)
        r = p_t - oMf.translation if position_only else log6(oMf.actInv(oMt)).vector
        return oMf, r, hypot(*r.tolist())

    oMf, r, error = measure(q)
    best_error, best_q = math.inf, q
    found = False
    best_distance = math.inf  # with a posture: ‖q ⊖ q_ref‖ of the best reached configuration
    steps = restarts = attempt_steps = posture_steps = 0
    moved = math.inf  # the last posture step's ∞-norm
    history = [error]  # the error after each step of this start
    colliding = 0  # answers discarded because they were in collision
    sliding = False  # the last step had damper rows
    while True:
        reached = error <= bound and _errors(oMf, p_t, R_t, position_only) <= tolerance
        discard = reached and avoid is not None and avoid.in_collision(q)
        if discard:  # reached, but in collision: restart
            reached = False
            colliding += 1
        if reached:
            if q_ref is None:
                best_q, best_error, found = q, error, True
                break
            distance = float(np.linalg.norm(pin.difference(model, q, q_ref)))
            if not found or distance < best_distance:
                best_q, best_error, best_distance = q, error, distance
            found = True
            if moved <= POSTURE_STEP or posture_steps >= POSTURE_STEPS:
                break
        elif found:  # a posture step left the tolerance: the next steps bring it back
            if posture_steps >= POSTURE_STEPS:
                break
        elif error < best_error and (avoid is None or not (discard or avoid.in_collision(q))):
            best_error, best_q = error, q
        if clock() > deadline:
            break
        if found:
            posture_steps += 1
        elif (
            discard
            or attempt_steps >= MAX_STEPS
            or (
                attempt_steps >= PATIENCE
                and error > STALL * history[-1 - PATIENCE]
                and not sliding  # along an obstacle the error falls slowly
            )
        ):
            if max_restarts is not None and restarts >= max_restarts:
                break
            if not isinstance(rng, np.random.Generator):  # a seed costs 40 µs: only if used
                rng = np.random.default_rng(rng)
            v = rng.uniform(work.sample_lower, work.sample_upper)
            q = v if euclidean else integrate(model, work.neutral, v)
            oMf, r, error = measure(q)
            restarts += 1
            attempt_steps = 0
            history = [error]
            continue
        J = frame_jacobian(model, data, fid, axes)
        B = J[:3] if position_only else J  # −J_e (to first order in e: module docstring)
        H = B.T @ B
        H += (DAMPING * error * error + DAMPING_FLOOR) * eye
        rhs = r @ B  # Bᵀ r
        _, step, info = _dposv(H, rhs)
        if reached and q_ref is not None and info == 0:  # a posture step from a reached q
            step, moved = _with_posture(model, q, q_ref, weight, H, B, step, work)
        if info != 0:  # not positive definite to working precision: a gradient step
            step = rhs / float(np.abs(H).max())
        if avoid is not None:
            q_next, sliding = avoid.step(model, q, H, rhs, limits, iq)
        elif euclidean:
            stepped = q + step
            q_next = minimum(maximum(stepped, lower), upper)
            if q_next.tolist() != stepped.tolist():  # the step leaves the limits
                if work.turns:  # whole turns back into the range where that reaches it
                    stepped = _turned(stepped, work)
                    q_next = minimum(maximum(stepped, lower), upper)
                held = np.flatnonzero(q_next == q)  # at a limit and pushed beyond it
                if held.size:
                    step = _held_step(H, rhs, held)
                    q_next = minimum(maximum(q + step, lower), upper)
        else:
            q_next = integrate(model, q, step)
            if k:
                bounded = q[iq]
                stepped = q_next[iq]
                clipped = minimum(maximum(stepped, lower), upper)
                if clipped.tolist() != stepped.tolist():
                    held = iv[clipped == bounded]
                    if held.size:
                        step = _held_step(H, rhs, held)
                        q_next = integrate(model, q, step)
                        clipped = minimum(maximum(q_next[iq], lower), upper)
                q_next[iq] = clipped
        q = q_next
        steps += 1
        attempt_steps += 1
        oMf, r, error = measure(q)
        history.append(error)

    if best_q is not q:  # data holds the last configuration measured
        pin.forwardKinematics(model, data, best_q)
        oMf = placement(model, data, fid)
    position_error = hypot(*(oMf.translation - p_t).tolist())
    orientation_error = (
        math.nan if position_only else hypot(*pin.log3(oMf.rotation.T @ R_t).tolist())
    )
    success = position_error <= tolerance and (position_only or orientation_error <= tolerance)
    if success and avoid is not None and avoid.in_collision(best_q):
        success = False
    message = ""
    if not success:
        message = _failure(robot, fid, oMt, time.perf_counter() - start, restarts)
        if colliding:
            message += f"; {colliding} configurations reaching the target were in collision"
    return IKResult(
        best_q.copy(), success, position_error, orientation_error, steps, restarts, message
    )


def _turns(robot: Robot, limits: PositionLimits) -> tuple[int, ...]:
    """The bounded revolute joints whose range upper − lower is at least 2π (their index in
    the bounded coordinates)."""
    model = robot.model
    out = []
    for i, iq in enumerate(limits.iq.tolist()):
        joint = next(j for j in range(1, model.njoints) if model.idx_qs[j] == iq)
        revolute = model.joints[joint].shortname().startswith("JointModelR")
        if revolute and limits.upper[i] - limits.lower[i] >= _TURN:
            out.append(i)
    return tuple(out)


def _turned(q: np.ndarray, work: _Workspace) -> np.ndarray:
    """q with the angles of ``work.turns`` beyond a limit moved by whole turns towards their
    range (the same pose: q and q ± 2π put the joint's child at the same place)."""
    q = q.copy()
    lower, upper = work.limits.lower, work.limits.upper
    for i in work.turns:
        while q[i] > upper[i] and q[i] - _TURN >= lower[i]:
            q[i] -= _TURN
        while q[i] < lower[i] and q[i] + _TURN <= upper[i]:
            q[i] += _TURN
    return q


def _held_step(H: np.ndarray, rhs: np.ndarray, held: np.ndarray) -> np.ndarray:
    """The step with the coordinates ``held`` kept still: the others solve their rows of
    H δ = rhs (the held ones pinned by a diagonal penalty in one Cholesky solve)."""
    K = H.copy()
    K.flat[held * (H.shape[0] + 1)] += _PIN
    _, step, info = _dposv(K, rhs)
    return step if info == 0 else np.zeros_like(rhs)


def _with_posture(
    model: pin.Model,
    q: np.ndarray,
    q_ref: np.ndarray,
    weight: float,
    H: np.ndarray,
    B: np.ndarray,
    step: np.ndarray,
    work: _Workspace,
) -> tuple[np.ndarray, float]:
    """``step`` plus the null-space posture move w N (q_ref ⊖ q), scaled to stay within the
    limits (none when the task step alone leaves them), and the move's ∞-norm."""
    p = weight * pin.difference(model, q, q_ref)
    _, projected, info = _dposv(H, B.T @ (B @ p))
    if info != 0:
        return step, 0.0
    move = p - projected
    limits = work.limits
    if limits.iv.size:
        iq = slice(None) if work.euclidean else limits.iq
        lower_step, upper_step = limits.lower - q[iq], limits.upper - q[iq]
        task = step[limits.iv]
        if (task < lower_step).any() or (task > upper_step).any():
            return step, 0.0
        move *= _fraction(task, move[limits.iv], lower_step, upper_step)
    return step + move, float(np.abs(move).max())


def _fraction(step: np.ndarray, move: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """The largest α in [0, 1] with lower <= step + α move <= upper (step within the bounds)."""
    alpha = 1.0
    for s, m, lo, hi in zip(
        step.tolist(), move.tolist(), lower.tolist(), upper.tolist(), strict=True
    ):
        end = s + m
        if end > hi and m > 0.0:
            alpha = min(alpha, max(0.0, (hi - s) / m))
        elif end < lo and m < 0.0:
            alpha = min(alpha, max(0.0, (lo - s) / m))
    return alpha


def _failure(robot: Robot, fid: int, oMt: pin.SE3, elapsed: float, restarts: int) -> str:
    """Why a solve ended without reaching the target, and a hint when it is out of reach."""
    text = (
        f"the target was not reached in {elapsed * 1e3:.3g} ms ({restarts} restarts); "
        "the closest configuration found is returned"
    )
    hint = reach_hint(robot, fid, oMt)
    return f"{text}; {hint}" if hint else text


def _errors(oMf: pin.SE3, p_t: np.ndarray, R_t: np.ndarray, position_only: bool) -> float:
    """The larger of the position error [m] and (unless position only) the orientation error."""
    position = math.hypot(*(oMf.translation - p_t).tolist())
    if position_only:
        return position
    return max(position, math.hypot(*pin.log3(oMf.rotation.T @ R_t).tolist()))


def _clipped(q: np.ndarray, limits: PositionLimits) -> np.ndarray:
    """A copy of q with its bounded coordinates clipped to their limits."""
    q = q.copy()
    q[limits.iq] = np.clip(q[limits.iq], limits.lower, limits.upper)
    return q


def _configuration(robot: Robot, q: Any, name: str) -> np.ndarray:
    """A configuration argument checked: shape (nq,), finite, unit (cos, sin) and quaternions."""
    q = np.array(vector(q, robot.nq, name))
    if robot.nq != robot.nv and not pin.isNormalized(robot.model, q, 1e-9):
        raise InputError(
            name,
            "a configuration whose unit-complex and quaternion parts have norm 1",
            describe(q),
            f"use robot.normalize({name})",
        )
    return q
