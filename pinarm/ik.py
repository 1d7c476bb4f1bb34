"""Inverse kinematics: joint positions that put a frame at a pose, within the joint limits.

:func:`solve` runs a differential IK from a start configuration and restarts it from random
configurations within the limits until it succeeds or its time budget is spent (TRAC-IK's answer
to local solvers stuck against a joint limit: P. Beeson and B. Ames, "TRAC-IK: an open-source
library for improved solving of generic inverse kinematics", Humanoids 2015).

One step, at configuration q with frame placement ``oMf`` and target ``oMt``:

- pose error e = log6(oMf⁻¹ oMt) [m, rad], shape (6,), in the frame's axes, and its Jacobian
  J_e = −Jlog6(oMt⁻¹ oMf) J_f(q), with J_f the frame Jacobian in the frame's axes (Pinocchio's
  ``LOCAL``), so that e(q ⊕ δq) ≈ e + J_e δq; with ``position_only``, e = p(q) − p_t [m] and J_e
  the translational Jacobian in the base axes;
- the step δq minimizes ½‖e + J_e δq‖² + ½ λ ‖δq‖², λ = 10⁻² ‖e‖² + 10⁻⁹ (Levenberg–Marquardt
  damping on the error: T. Sugihara, "Solvability-unconcerned inverse kinematics by the
  Levenberg–Marquardt method", IEEE T-RO 27(5), 2011), subject to
  lower − q <= δq <= upper − q for every joint with position limits (the differential-IK bounds
  of pink): a proxsuite QP (:class:`pinarm.qp.DenseQP`), whose answer is then solved exactly on
  the bounds it found active (:func:`_polish`);
- q ← integrate(q, δq) (``pinocchio.integrate``: unbounded revolute joints stored as (cos, sin)
  stay on their circle), the bounded coordinates clipped to their limits.

A start is abandoned when its error has not halved in 4 steps or after 30 steps (converging
starts take a median of about 11 steps here); the next start is a random configuration within
the limits.
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv as _dposv

from pinarm.errors import InputError
from pinarm.qp import DenseQP
from pinarm.robot import Robot
from pinarm.validation import describe, floats, scalar, vector

__all__ = [
    "DAMPING",
    "DAMPING_FLOOR",
    "MAX_STEPS",
    "PATIENCE",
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
# The step QP's tolerances: the polish (:func:`_polish`) makes the step exact on the QP's active
# set, so the QP is asked for little more than that set: absolute 1e-9, relative 1e-2 (on 300
# targets per arm: mean proxsuite iterations 1.2 instead of 3.1 with 1e-14 / 1e-6, about 11 %
# less time per step, the same successes and step counts); a step that leaves the bounds by up
# to that tolerance is clipped with the configuration. At most 100 proxsuite iterations a step
# (with 1000, a badly conditioned step could take milliseconds; its x is still a useful step).
_QP_EPS_ABS = 1e-9
_QP_EPS_REL = 1e-2
_QP_MAX_ITER = 100
_POLISH_SLACK = 1e-9
_SQRT2 = math.sqrt(2.0)
# A 4×4 target's rotation must be orthonormal to this tolerance.
_ORTHONORMAL = 1e-9


@dataclass(frozen=True)
class IKResult:
    """The answer of :func:`solve`.

    Attributes:
        q: the configuration found, shape (nq,), within the joint limits; when ``success`` is
            False, the closest one found (smallest ‖e‖, the pose error in m and rad).
        success: both errors are within the tolerance (position only: the position error).
        position_error: ‖p(q) − p_target‖, distance of the frame's origin from the target [m].
        orientation_error: angle of the rotation from the frame's orientation to the target's,
            ‖log3(R(q)ᵀ R_target)‖ [rad]; NaN when ``position_only`` (no orientation asked).
        iterations: QP steps taken, over all starts.
        restarts: random starts after the first one.
    """

    q: np.ndarray
    success: bool
    position_error: float
    orientation_error: float
    iterations: int
    restarts: int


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
    limits: PositionLimits
    qp: DenseQP
    selection: np.ndarray | None


# One step QP per robot, built on its first solve (a Robot's model is never changed in place).
_WORKSPACES: weakref.WeakKeyDictionary[Robot, _Workspace] = weakref.WeakKeyDictionary()


def _workspace(robot: Robot) -> _Workspace:
    work = _WORKSPACES.get(robot)
    if work is None:
        limits = position_limits(robot)
        nv, k = robot.nv, limits.iv.size
        qp = DenseQP(
            nv,
            0,
            k,
            eps_abs=_QP_EPS_ABS,
            eps_rel=_QP_EPS_REL,
            max_iter=_QP_MAX_ITER,
            warm_start=False,
            problem="inverse kinematics step",
        )
        selection = None
        if k:
            selection = np.zeros((k, nv))
            selection[np.arange(k), limits.iv] = 1.0
        work = _WORKSPACES[robot] = _Workspace(limits, qp, selection)
    return work


def solve(
    robot: Robot,
    target: pin.SE3 | np.ndarray | Any,
    frame: str | None = None,
    q0: np.ndarray | Any | None = None,
    *,
    position_only: bool = False,
    time_budget: float = 0.02,
    tolerance: float = 1e-9,
    max_restarts: int | None = None,
    rng: np.random.Generator | int | None = None,
) -> IKResult:
    """Joint positions that put ``frame`` at ``target``, within the joint position limits.

    Args:
        robot: the robot (its ``data`` is used: not thread-safe).
        target: the desired pose of the frame in the base: a ``pinocchio.SE3`` or a 4×4
            homogeneous matrix [m]; with ``position_only``, also a position, shape (3,) [m].
        frame: name of the frame (default: the robot's tip).
        q0: first start, shape (nq,) (default: the neutral configuration clipped to the limits);
            a start outside the limits is brought within them by the first step.
        position_only: reach the target's position only (3 equations instead of 6).
        time_budget: wall time after which the best configuration found is returned [s], > 0;
            at least one step is always taken.
        tolerance: success when the position error [m] and the orientation error [rad] are
            both at most this, > 0.
        max_restarts: at most this many random restarts (default: as many as the time budget
            allows); with it and a seeded ``rng`` the answer does not depend on the machine's
            speed as long as the budget is not reached.
        rng: a ``numpy.random.Generator`` or a seed for the random restarts.

    Returns:
        The :class:`IKResult`; an unreachable target gives ``success=False`` and the closest
        configuration found, never an exception.

    Raises:
        InputError: a target that is not a pose (or a position with ``position_only``), a
            rotation that is not orthonormal, a wrong q0, a non-positive budget or tolerance.
        UnknownNameError: an unknown frame name.
        MetadataError: ``frame`` is None and the robot has no tip frame.
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (pinarm.load(...))", describe(robot))
    model, data = robot.model, robot.data
    fid = robot.frame_id(frame)
    oMt = _target(target, position_only)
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
    rng = np.random.default_rng(rng)
    work = _workspace(robot)
    limits, qp, selection = work.limits, work.qp, work.selection
    iq: np.ndarray | slice
    iq, lower, upper = limits.iq, limits.lower, limits.upper
    k = limits.iq.size
    q = _start(robot, q0, limits)

    diagonal = slice(None, None, model.nv + 1)  # H.flat[diagonal]: H's diagonal
    if iq.tolist() == list(range(model.nq)):  # every coordinate bounded: views, not copies
        iq = slice(None)
    p_t, R_t = oMt.translation, oMt.rotation
    local = pin.ReferenceFrame.LOCAL
    aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def pose_error(q: np.ndarray) -> tuple[pin.SE3, pin.SE3 | None, np.ndarray, float]:
        pin.forwardKinematics(model, data, q)
        oMf = pin.updateFramePlacement(model, data, fid)
        if position_only:
            e = oMf.translation - p_t
            return oMf, None, e, math.sqrt(float(e @ e))
        iMd = oMf.actInv(oMt)
        e = pin.log6(iMd).vector
        return oMf, iMd, e, math.sqrt(float(e @ e))

    start = time.perf_counter()
    oMf, iMd, e, error = pose_error(q)
    best_error, best_q = math.inf, q
    steps = restarts = attempt_steps = 0
    history = [error]  # the error after each step of this start
    while True:
        if error < best_error:
            best_error, best_q = error, q
            # both errors are at most ‖e‖ (the angle is ‖ω‖ of e = (v, ω); the distance is
            # ‖J_l(ω) v‖ <= ‖v‖): only ‖e‖ <= √2 · tolerance can pass
            if error <= _SQRT2 * tolerance and _errors(oMf, p_t, R_t, position_only) <= tolerance:
                break
        if time.perf_counter() - start > time_budget:
            break
        stalled = attempt_steps >= PATIENCE and error > STALL * history[-1 - PATIENCE]
        if attempt_steps >= MAX_STEPS or stalled:
            if max_restarts is not None and restarts >= max_restarts:
                break
            q = robot.random_configuration(rng)
            oMf, iMd, e, error = pose_error(q)
            restarts += 1
            attempt_steps = 0
            history = [error]
            continue
        if position_only:
            J = pin.computeFrameJacobian(model, data, q, fid, aligned)[:3]
        else:
            assert iMd is not None  # the full pose error carries the error placement
            J = -pin.Jlog6(iMd.inverse()) @ pin.computeFrameJacobian(model, data, q, fid, local)
        Jte = J.T @ e
        H = J.T @ J
        H.flat[diagonal] += DAMPING * error * error + DAMPING_FLOOR
        if k:
            lower_step, upper_step = lower - q[iq], upper - q[iq]
            if qp.initialized:
                result = qp.solve(H=H, g_vec=Jte, l=lower_step, u=upper_step)
            else:
                result = qp.solve(H=H, g_vec=Jte, C=selection, l=lower_step, u=upper_step)
            step = _polish(H, Jte, result.x, result.z, limits.iv, lower_step, upper_step)
        else:
            step = _polish(H, Jte, qp.solve(H=H, g_vec=Jte).x, None, limits.iv, None, None)
        steps += 1
        attempt_steps += 1
        q = pin.integrate(model, q, step)
        if k:
            q[iq] = np.minimum(np.maximum(q[iq], lower), upper)
        oMf, iMd, e, error = pose_error(q)
        history.append(error)

    pin.forwardKinematics(model, data, best_q)
    oMf = pin.updateFramePlacement(model, data, fid)
    position_error = float(np.linalg.norm(oMf.translation - p_t))
    orientation_error = (
        math.nan if position_only else float(np.linalg.norm(pin.log3(oMf.rotation.T @ R_t)))
    )
    success = position_error <= tolerance and (position_only or orientation_error <= tolerance)
    return IKResult(best_q.copy(), success, position_error, orientation_error, steps, restarts)


def _polish(
    H: np.ndarray,
    g_vec: np.ndarray,
    x: np.ndarray,
    z: np.ndarray | None,
    iv: np.ndarray,
    lower: np.ndarray | None,
    upper: np.ndarray | None,
) -> np.ndarray:
    """The QP's minimizer solved exactly on the active set the QP found.

    The bounds with a non-zero multiplier z are held at their value and the other variables
    solve H_FF x_F = −(g_F + H_FA x_A) by a Cholesky factorization (LAPACK's dposv; OSQP's
    solution polishing). The QP's stopping test is on residuals, ‖H x + g‖ small, which near a
    singular target leaves the step wrong by up to 100 % along a direction where H's eigenvalue
    is about 1e-9 (there the residual is a billion times smaller than the error); the
    factorization is exact to cond(H) · 1e-16. The polished step is kept only if it satisfies
    every bound (to 1e-9: the configuration is clipped to the limits after the step anyway);
    otherwise, or when the factorization fails, the QP's x is.
    """
    if z is None or not z.any():
        _, polished, info = _dposv(H, -g_vec)
    else:
        assert lower is not None and upper is not None  # multipliers come with bounds
        active = z != 0.0
        fixed = iv[active]
        values = np.where(z[active] > 0.0, upper[active], lower[active])
        K = H.copy()
        rhs = -g_vec - H[:, fixed] @ values
        K[fixed, :] = 0.0
        K[:, fixed] = 0.0
        K[fixed, fixed] = 1.0
        rhs[fixed] = values
        _, polished, info = _dposv(K, rhs)
    if info != 0:  # not positive definite to working precision
        return x
    if lower is not None and upper is not None:
        step = polished[iv]
        if (step < lower - _POLISH_SLACK).any() or (step > upper + _POLISH_SLACK).any():
            return x
    return polished


def _errors(oMf: pin.SE3, p_t: np.ndarray, R_t: np.ndarray, position_only: bool) -> float:
    """The larger of the position error [m] and (unless position only) the orientation error."""
    position = float(np.linalg.norm(oMf.translation - p_t))
    if position_only:
        return position
    return max(position, float(np.linalg.norm(pin.log3(oMf.rotation.T @ R_t))))


def _target(target: Any, position_only: bool) -> pin.SE3:
    """The target as an SE3 (a position: identity rotation, used only with position_only)."""
    if isinstance(target, pin.SE3):
        T = np.array(target.homogeneous)
    else:
        T = floats(target, "target", "a pinocchio.SE3 or a 4×4 homogeneous matrix")
    if T.shape == (3,):
        if not position_only:
            raise InputError(
                "target",
                "a pinocchio.SE3 or a 4×4 homogeneous matrix",
                "a position of shape (3,)",
                "pass position_only=True to reach a position",
            )
        return pin.SE3(np.eye(3), vector(T, 3, "target"))
    if T.shape != (4, 4):
        expected = "a pinocchio.SE3, a 4×4 homogeneous matrix" + (
            " or a position of shape (3,)" if position_only else ""
        )
        raise InputError("target", expected, describe(target))
    if not np.isfinite(T).all():
        raise InputError("target", "finite values", "NaN or inf entries")
    if T[3].tolist() != [0.0, 0.0, 0.0, 1.0]:
        raise InputError("target", "a homogeneous matrix with last row (0, 0, 0, 1)", T[3].tolist())
    R = T[:3, :3]
    deviation = float(np.abs(R.T @ R - np.eye(3)).max())
    if deviation > _ORTHONORMAL or np.linalg.det(R) <= 0:
        raise InputError(
            "target",
            f"a rotation block R with |RᵀR − I| <= {_ORTHONORMAL:g} and det R = +1",
            f"|RᵀR − I| = {deviation:.3g}, det R = {np.linalg.det(R):.6g}",
            "orthonormalize it, e.g. with pinocchio.SE3(pinocchio.Quaternion(R).normalized()...)",
        )
    return pin.SE3(R.copy(), T[:3, 3].copy())


def _start(robot: Robot, q0: Any, limits: PositionLimits) -> np.ndarray:
    """The first start: q0 checked, or the neutral configuration clipped to the limits."""
    if q0 is None:
        q = robot.neutral()
        q[limits.iq] = np.clip(q[limits.iq], limits.lower, limits.upper)
        return q
    q = np.array(vector(q0, robot.nq, "q0"))
    if robot.nq != robot.nv and not pin.isNormalized(robot.model, q, 1e-9):
        raise InputError(
            "q0",
            "a configuration whose unit-complex and quaternion parts have norm 1",
            describe(q0),
            "use robot.normalize(q0)",
        )
    return q
