"""Redundancy resolution at the acceleration level: the exam's Exercise 2, eqs. (4)–(6).

A task r(q) ∈ R^m (the exam: m = 1, the x coordinate of the tip of a 2R arm) has
ṙ = J_r(q) q̇ and r̈ = J_r q̈ + J̇_r q̇. Among the joint accelerations that realize a commanded task
acceleration r̈_c, pick the one closest to a preferred q̈0 (the exam: q̈0 = −K_v q̇):

    minimize    ½ (q̈ − q̈0)ᵀ W (q̈ − q̈0)
    subject to  J_r q̈ = r̈_c − J̇_r q̇
                q̈_min <= q̈ <= q̈_max                       (optional)
                τ_min <= M(q) q̈ + n(q, q̇) <= τ_max          (optional)

Without bounds the answer is the closed form of eq. (4), with the weighted pseudo-inverse
J# = W⁻¹J_rᵀ(J_r W⁻¹ J_rᵀ)⁻¹ (the exam: W = I):

    q̈ = q̈0 + J# (r̈_c − J̇_r q̇ − J_r q̈0)                                         (4)

and with a task error the command is corrected by a PD action (eq. (6)):

    r̈_c = r̈_d + K_D (ṙ_d − J_r q̇) + K_P (r_d − r(q)).                              (6)

Singular J_r: the closed form raises :class:`~pinarm.errors.SingularityError`. The QP meets the
task exactly wherever it can; where it cannot (bounds that exclude every q̈ realizing r̈_c, or
J_r = 0 with a non-zero right-hand side), it solves a second QP with a slack σ on the task,
J_r q̈ − σ = r̈_c − J̇_r q̇ and the cost ½ (q̈ − q̈0)ᵀW(q̈ − q̈0) + ½ w_s |σ|², which keeps the best
achievable task acceleration within the bounds; this is damped least squares with damping
1/w_s, so at J_r = 0 it returns q̈0. The result says so (``task_met`` False, the shortfall in
``slack``), or, with ``on_infeasible="raise"``, a :class:`~pinarm.errors.QPError` carrying the
solver status is raised instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.avoidance import (
    AVOIDANCE_TASK_WEIGHT,
    AvoidanceRows,
    AvoidanceSettings,
    avoidance_settings,
)
from pinarm.control.base import (
    JointSpaceController,
    Rebuilt,
    checked_state,
    force_element_function,
    gain_matrix,
)
from pinarm.control.references import as_reference
from pinarm.errors import InputError, QPError, SingularityError
from pinarm.qp import DenseQP, QPResult, parse_bounds
from pinarm.robot import Robot
from pinarm.validation import FLOAT64, MAGNITUDE, describe, vector

__all__ = [
    "RedundancyController",
    "Task",
    "TaskAccelerationQP",
    "TaskAccelerationResult",
    "TaskKinematics",
    "TipTask",
    "closed_form_acceleration",
    "pd_task_command",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
# J_r W⁻¹ J_rᵀ is treated as singular when its smallest Cholesky pivot (squared) is below this
# fraction of max(1, its largest diagonal entry): σ_min(J_r) below about 1e-10 m.
_SINGULAR = 1e-20


class TaskKinematics(NamedTuple):
    """A task's value and first-order kinematics at one state (a NamedTuple: cheap to build).

    Attributes:
        r: task coordinates [m], shape (m,).
        J: task Jacobian ∂r/∂q (velocity map), shape (m, nv).
        Jdot_v: J̇ q̇ [m/s²], shape (m,): r̈ = J q̈ + J̇ q̇.
    """

    r: np.ndarray
    J: np.ndarray
    Jdot_v: np.ndarray


class Task(Protocol):
    """A task: ``dim`` coordinates and their kinematics at (q, v)."""

    dim: int

    def kinematics(self, q: np.ndarray, v: np.ndarray) -> TaskKinematics:
        """The task's r, J and J̇ q̇ at (q, v)."""


class TipTask(Rebuilt):
    """Some coordinates of a frame's position (default: the tip) in the base frame.

    Args:
        robot: the robot.
        axes: which coordinates, 0 = x, 1 = y, 2 = z (the exam: ``(0,)``, p_x only).
        frame: the frame (default: the robot's tip).

    The Jacobian is the translational part of ``robot.frame_jacobian`` in
    ``local_world_aligned`` axes, J̇ q̇ the classical acceleration of the frame's origin at q̈ = 0.
    """

    def __init__(self, robot: Robot, axes: Sequence[int] = (0,), frame: str | None = None) -> None:
        if not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
        axes = tuple(axes)
        if not axes or len(set(axes)) != len(axes) or not all(a in (0, 1, 2) for a in axes):
            raise InputError("axes", "distinct coordinates among 0 (x), 1 (y), 2 (z)", axes)
        self.robot = robot
        self.axes = axes
        self.dim = len(axes)
        contiguous = axes == tuple(range(axes[0], axes[0] + len(axes)))
        self._rows = slice(axes[0], axes[0] + len(axes)) if contiguous else list(axes)
        self._fid = robot.frame_id(frame)
        self._model = robot.model
        self._data = robot.data
        self._zero = np.zeros(robot.nv)

    def kinematics(self, q: np.ndarray, v: np.ndarray) -> TaskKinematics:
        """r, J and J̇ q̇ at (q, v) (q, v trusted: float64 of shapes (nq,), (nv,))."""
        model, data, fid = self._model, self._data, self._fid
        pin.forwardKinematics(model, data, q, v, self._zero)
        pin.computeJointJacobians(model, data)
        placement = pin.updateFramePlacement(model, data, fid)
        J = pin.getFrameJacobian(model, data, fid, _LWA)
        a = pin.getFrameClassicalAcceleration(model, data, fid, _LWA).linear
        rows = self._rows
        # the placement is a view of the robot's data: copy
        return TaskKinematics(placement.translation[rows].copy(), J[rows], a[rows])


def pd_task_command(
    kin: TaskKinematics,
    v: np.ndarray,
    r_d: np.ndarray,
    rdot_d: np.ndarray,
    rddot_d: np.ndarray,
    KP: np.ndarray | None = None,
    KD: np.ndarray | None = None,
) -> NDArray[np.float64]:
    """The exam's eq. (6) task command r̈_c = r̈_d + K_D (ṙ_d − J_r q̇) + K_P (r_d − r) [m/s²].

    Args:
        kin: the task kinematics at (q, v).
        v: joint velocity, shape (nv,).
        r_d: desired task position [m], shape (m,).
        rdot_d: desired task velocity [m/s], shape (m,).
        rddot_d: desired task acceleration [m/s²], shape (m,).
        KP: task stiffness [1/s²], shape (m, m), or None for no correction (eq. (4)).
        KD: task damping [1/s], shape (m, m), or None for no correction (eq. (4)).
    """
    command = rddot_d
    if KD is not None:
        command = command + KD @ (rdot_d - kin.J @ v)
    if KP is not None:
        command = command + KP @ (r_d - kin.r)
    return command


def closed_form_acceleration(
    J: np.ndarray,
    rhs: np.ndarray,
    qdd0: np.ndarray,
    W: np.ndarray | None = None,
    state: Any = None,
) -> NDArray[np.float64]:
    """Exam eq. (4): q̈ = q̈0 + J# (rhs − J q̈0), J# = W⁻¹Jᵀ(J W⁻¹ Jᵀ)⁻¹ [rad/s²], shape (nv,).

    Args:
        J: task Jacobian, shape (m, nv).
        rhs: r̈_c − J̇ q̇ [m/s²], shape (m,).
        qdd0: preferred joint acceleration, shape (nv,).
        W: weight, shape (nv, nv), symmetric positive definite (default: identity).
        state: the configuration, only for the error message.

    Raises:
        SingularityError: J W⁻¹ Jᵀ is singular (J_r = 0 for a 1-D task).
    """
    WiJt = J.T if W is None else np.linalg.solve(W, J.T)
    G = J @ WiJt
    if G.shape == (1, 1):
        g = float(G[0, 0])
        if not g > _SINGULAR * max(1.0, g):
            raise SingularityError(
                "J_r(q)",
                f"the task Jacobian {J.tolist()} has rank 0: no joint acceleration changes "
                "the task acceleration (the closed form of eq. (4) divides by J_r W⁻¹ J_rᵀ = 0)",
                state,
            )
        return qdd0 + WiJt[:, 0] * ((float(rhs[0]) - float(J[0] @ qdd0)) / g)
    try:
        L = np.linalg.cholesky(G)
        pivot = float(np.min(np.diag(L))) ** 2
    except np.linalg.LinAlgError:
        pivot = 0.0
    if not pivot > _SINGULAR * max(1.0, float(np.max(np.diag(G)))):
        raise SingularityError(
            "J_r(q)",
            f"the task Jacobian (shape {J.shape}) has rank < {J.shape[0]}: J_r W⁻¹ J_rᵀ has "
            f"eigenvalues {np.linalg.eigvalsh(G).tolist()}",
            state,
        )
    Li = np.linalg.inv(L)  # G⁻¹ = L⁻ᵀ L⁻¹
    return qdd0 + WiJt @ (Li.T @ (Li @ (rhs - J @ qdd0)))


class TaskAccelerationResult(NamedTuple):
    """The answer of the task-acceleration problem at one state (a NamedTuple: immutable and
    cheap to build on the control loop's hot path).

    Attributes:
        qdd: joint acceleration [rad/s², m/s²], shape (nv,).
        commanded: the commanded task acceleration r̈_c [m/s²], shape (m,).
        achieved: the task acceleration q̈ gives, J q̈ + J̇ q̇ [m/s²], shape (m,).
        task_met: True when J q̈ = r̈_c − J̇ q̇ holds (to the solver tolerance), False when the
            slack QP had to give up part of the task.
        slack: r̈_c − achieved [m/s²], shape (m,) (zeros when the task is met).
        torque: M q̈ + n, the generalized force that produces q̈ [N m, N], shape (nv,), when
            torque bounds were given (else None).
        qp: the solver's result of the QP that gave q̈ (None for the closed form).
        method: ``"qp"``, ``"qp+slack"`` or ``"closed_form"``.
    """

    qdd: np.ndarray
    commanded: np.ndarray
    achieved: np.ndarray
    task_met: bool
    slack: np.ndarray
    torque: np.ndarray | None
    qp: QPResult | None
    method: str


class TaskAccelerationQP(Rebuilt):
    """The task-acceleration QP of the module docstring, built once and re-solved warm-started.

    Args:
        robot: the robot (its model gives M and n for the torque bounds).
        task: the task (default: ``TipTask(robot, (0,))``, the exam's p_x).
        weight: W, scalar, shape (nv,) or (nv, nv), symmetric positive definite (default I).
        acceleration_bounds: joint-acceleration limits [rad/s², m/s²]: a symmetric limit
            (number, list or array of shape (nv,): |q̈| <= limit) or a tuple (lower, upper),
            each a number or shape (nv,) (±inf allowed).
        torque_bounds: limits of M q̈ + n [N m, N], same forms (the robot must be fully
            actuated).
        slack_weight: w_s, the weight of the task slack when the task is infeasible, in W's
            units (default 1e6: the task counts a million times more than the preference q̈0;
            1e4 with ``avoid_collisions``, see there).
        on_infeasible: ``"slack"`` (default: solve the slack QP and report the shortfall) or
            ``"raise"`` (raise QPError with the solver status).
        eps_abs: solver tolerance (1e-10: agrees with eq. (4) to about 1e-9).
        warm_start: warm-start each solve from the previous one.
        avoid_collisions: add the second-order velocity damper of
            :mod:`pinarm.control.avoidance` (one row per checked pair of the robot's collision
            geometry and obstacles): G q̈ ≤ ω² (d − d_s) − 2ω G q̇ for the pairs closer than
            ``influence_distance``. While a pair is that close, the task becomes a cost of
            weight ``slack_weight`` (the slack QP: damped least squares, default 1e4) and the
            rows stay hard: kept exactly, a task pointing into an obstacle would need joint
            accelerations without bound (measured on the Panda: 8 rad/s within 0.2 s with
            the task kept, none with it weighted), while as a cost the arm slides around the
            obstacle and the result reports the shortfall (``task_met`` False, ``slack``).
            Farther away the QP is the plain one (the same answer as without avoidance).
        safety_distance: d_s [m], the distance the rows keep (default 0.02).
        influence_distance: d_i [m], pairs closer than it get a row (default 0.10).
        avoidance_bandwidth: ω [rad/s] of the distance dynamics (default 20).

    Not thread-safe (it uses the robot's data).

    Attributes:
        avoidance: the :class:`~pinarm.control.avoidance.AvoidanceRows` (None without
            ``avoid_collisions``); its ``closest`` holds the pairs within reach at the latest
            solve (:class:`pinarm.geometry.Distance`).
    """

    def __init__(
        self,
        robot: Robot,
        task: Task | None = None,
        *,
        weight: ArrayLike | None = None,
        acceleration_bounds: Any = None,
        torque_bounds: ArrayLike | None = None,
        slack_weight: float | None = None,
        on_infeasible: str = "slack",
        eps_abs: float = 1e-10,
        warm_start: bool = True,
        avoid_collisions: bool = False,
        safety_distance: float = AvoidanceSettings.safety_distance,
        influence_distance: float = AvoidanceSettings.influence_distance,
        avoidance_bandwidth: float = AvoidanceSettings.bandwidth,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
        if not isinstance(avoid_collisions, bool):
            raise InputError("avoid_collisions", "True or False", describe(avoid_collisions))
        task = TipTask(robot, (0,)) if task is None else task
        if not (
            isinstance(getattr(task, "dim", None), int)
            and callable(getattr(task, "kinematics", None))
        ):
            raise InputError("task", "a task with dim and kinematics(q, v)", describe(task))
        if on_infeasible not in ("slack", "raise"):
            raise InputError("on_infeasible", "'slack' or 'raise'", repr(on_infeasible))
        if slack_weight is None:
            slack_weight = AVOIDANCE_TASK_WEIGHT if avoid_collisions else 1e6
        if not (
            isinstance(slack_weight, int | float)
            and math.isfinite(slack_weight)
            and slack_weight > 0
        ):
            raise InputError("slack_weight", "a number > 0", describe(slack_weight))
        nv = robot.nv
        self.robot = robot
        self.task = task
        self.dim = m = task.dim
        self.W = None if weight is None else gain_matrix(weight, nv, "weight")
        self._identity_weight = self.W is None
        self.acceleration_bounds = parse_bounds(acceleration_bounds, nv, "acceleration_bounds")
        self.torque_bounds = parse_bounds(torque_bounds, nv, "torque_bounds")
        if self.torque_bounds is not None and robot.nu != nv:
            raise InputError(
                "torque_bounds",
                "a fully actuated robot (nu = nv)",
                f"{robot.name} with nu = {robot.nu}, nv = {nv}",
            )
        self.on_infeasible = on_infeasible
        self.slack_weight = float(slack_weight)
        self._model, self._data = robot.model, robot.data
        self._nv = nv
        self._euclidean = robot.nq == nv
        self._fe = force_element_function(robot)
        self._H = np.eye(nv) if self.W is None else np.array(self.W)
        self.avoidance = (
            AvoidanceRows(
                robot,
                avoidance_settings(
                    robot, safety_distance, influence_distance, avoidance_bandwidth
                ),
            )
            if avoid_collisions
            else None
        )
        avoidance_rows = 0 if self.avoidance is None else self.avoidance.rows
        n_in = nv * (self.acceleration_bounds is not None) + nv * (self.torque_bounds is not None)
        n_in += avoidance_rows
        self.n_in = n_in
        # The inequalities that change with the state (written at every solve).
        self._varying = self.torque_bounds is not None or self.avoidance is not None
        problem = f"task-acceleration QP ({robot.name}, {m}-D task)"
        self.problem = problem
        self._qp = DenseQP(nv, m, n_in, eps_abs=eps_abs, warm_start=warm_start, problem=problem)
        self._slack_qp: DenseQP | None = None
        self._slack_args = (eps_abs, warm_start)
        # Constant parts of the inequalities.
        self._C = np.zeros((n_in, nv))
        self._l = np.zeros(n_in)
        self._u = np.zeros(n_in)
        row = 0
        if self.acceleration_bounds is not None:
            self._C[:nv] = np.eye(nv)
            self._l[:nv], self._u[:nv] = self.acceleration_bounds
            row = nv
        torque_end = n_in - avoidance_rows
        self._torque_rows = slice(row, torque_end)
        self._l_torque = self._l[row:torque_end]  # views: written in place at every solve
        self._u_torque = self._u[row:torque_end]
        self._C_avoid = self._C[torque_end:]
        self._l_avoid = self._l[torque_end:]
        self._u_avoid = self._u[torque_end:]
        self._first = True
        self._q_shape, self._v_shape, self._r_shape = (robot.nq,), (nv,), (m,)
        self._zero_v = np.zeros(nv)
        self._zero_v.flags.writeable = False
        self._zero_r = np.zeros(m)
        self._zero_r.flags.writeable = False

    # ------------------------------------------------------------------------------ helpers
    def _state(self, q: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        return checked_state(self._model, q, v)

    def _dynamics(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        model, data = self._model, self._data
        M = pin.crba(model, data, q)
        n = pin.nonLinearEffects(model, data, q, v)
        if self._fe is not None:
            n = n + self._fe(q, v)
        return M, n

    # -------------------------------------------------------------------------------- solve
    def solve(
        self,
        q: ArrayLike,
        v: ArrayLike,
        task_acceleration: ArrayLike,
        qdd0: ArrayLike | None = None,
        kinematics: TaskKinematics | None = None,
    ) -> TaskAccelerationResult:
        """The joint acceleration closest to ``qdd0`` that realizes ``task_acceleration``.

        Args:
            q: configuration, shape (nq,).
            v: velocity, shape (nv,).
            task_acceleration: r̈_c [m/s²], shape (m,) (with eq. (6)'s correction, if any:
                see :func:`pd_task_command`).
            qdd0: preferred joint acceleration q̈0, shape (nv,) (default 0; the exam: −K_v q̇).
            kinematics: the task kinematics at (q, v), if already computed.

        Raises:
            InputError: wrong shapes or non-finite values.
            QPError: the task is infeasible and ``on_infeasible="raise"``, or the slack QP
                failed (bounds that exclude every acceleration): carries the solver status.
        """
        nv = self._nv
        rdd = task_acceleration
        if qdd0 is None:
            qdd0 = self._zero_v
        if not (
            type(q) is np.ndarray
            and type(v) is np.ndarray
            and type(rdd) is np.ndarray
            and type(qdd0) is np.ndarray
            and q.dtype is FLOAT64
            and v.dtype is FLOAT64
            and rdd.dtype is FLOAT64
            and qdd0.dtype is FLOAT64
            and q.shape == self._q_shape
            and v.shape == self._v_shape
            and rdd.shape == self._r_shape
            and qdd0.shape == self._v_shape
            and self._euclidean
            # NaN fails the comparison, inf and norms beyond 1e100 exceed it (pinarm.validation)
            and math.hypot(*q.tolist(), *v.tolist(), *rdd.tolist(), *qdd0.tolist()) <= MAGNITUDE
        ):
            q, v = self._state(q, v)
            rdd = vector(rdd, self.dim, "task_acceleration")
            qdd0 = vector(qdd0, nv, "qdd0")
        kin = self.task.kinematics(q, v) if kinematics is None else kinematics
        J = kin.J
        rhs = rdd - kin.Jdot_v
        g_vec = -qdd0 if self._identity_weight else -(self._H @ qdd0)
        torque = None
        qp = self._qp
        near = 0
        if self.n_in:
            C, lower, upper = self._C, self._l, self._u
            if self.torque_bounds is not None:
                M, n = self._dynamics(q, v)
                C[self._torque_rows] = M
                np.subtract(self.torque_bounds[0], n, out=self._l_torque)
                np.subtract(self.torque_bounds[1], n, out=self._u_torque)
            if self.avoidance is not None:
                near = self.avoidance.fill(q, v, self._C_avoid, self._l_avoid, self._u_avoid)
            if near:
                result = None
            elif self._first:
                result = qp.solve(H=self._H, g_vec=g_vec, A=J, b=rhs, C=C, l=lower, u=upper)
            elif self._varying:
                result = qp.solve(g_vec=g_vec, A=J, b=rhs, C=C, l=lower, u=upper)
            else:
                result = qp.solve(g_vec=g_vec, A=J, b=rhs)
        elif self._first:
            result = qp.solve(H=self._H, g_vec=g_vec, A=J, b=rhs)
        else:
            result = qp.solve(g_vec=g_vec, A=J, b=rhs)
        if result is None:
            # A pair within the influence distance: the task is a cost (see avoid_collisions).
            result = self._solve_slack(J, rhs, g_vec)
            method = "qp+slack"
        else:
            self._first = False
            method = "qp"
        if not result.found:
            if self.on_infeasible == "raise":
                raise QPError(
                    self.problem,
                    result.status,
                    f"no joint acceleration realizes the task acceleration {rdd.tolist()} "
                    f"at q = {q.tolist()}"
                    + (" within the bounds" if self.n_in else " (singular task Jacobian?)"),
                    result,
                )
            result = self._solve_slack(J, rhs, g_vec)
            method = "qp+slack"
        qdd = result.x[:nv]
        if self.torque_bounds is not None:
            torque = M @ qdd + n
        achieved = J @ qdd + kin.Jdot_v
        task_met = method == "qp"
        slack = self._zero_r if task_met else rdd - achieved
        return TaskAccelerationResult(qdd, rdd, achieved, task_met, slack, torque, result, method)

    def _solve_slack(self, J: np.ndarray, rhs: np.ndarray, g_vec: np.ndarray) -> QPResult:
        nv, m = self._nv, self.dim
        if self._slack_qp is None:
            eps_abs, warm_start = self._slack_args
            # Its multipliers are about slack_weight times the shortfall: a relative tolerance
            # above the rounding floor (module pinarm.qp).
            self._slack_qp = DenseQP(
                nv + m,
                m,
                self.n_in,
                eps_abs=eps_abs,
                eps_rel=1e-13,
                warm_start=warm_start,
                problem=self.problem + " with task slack",
            )
            H = np.zeros((nv + m, nv + m))
            H[:nv, :nv] = self._H
            H[nv:, nv:] = self.slack_weight * np.eye(m)
            self._Hs = H
            self._As = np.zeros((m, nv + m))
            self._As[:, nv:] = -np.eye(m)
            self._Cs = np.zeros((self.n_in, nv + m))
            self._gs = np.zeros(nv + m)
            first = True
        else:
            first = False
        self._As[:, :nv] = J
        self._gs[:nv] = g_vec
        kwargs: dict[str, np.ndarray] = {"g_vec": self._gs, "A": self._As, "b": rhs}
        if first:
            kwargs["H"] = self._Hs
        if self.n_in:
            self._Cs[:, :nv] = self._C
            kwargs.update(C=self._Cs, l=self._l, u=self._u)
        result = self._slack_qp.solve(**kwargs)
        if not result.found:
            raise QPError(
                self._slack_qp.problem,
                result.status,
                "the bounds exclude every joint acceleration (acceleration bounds and torque "
                "bounds that contradict each other?)",
                result,
            )
        return result

    def closed_form(
        self,
        q: ArrayLike,
        v: ArrayLike,
        task_acceleration: ArrayLike,
        qdd0: ArrayLike | None = None,
    ) -> TaskAccelerationResult:
        """Exam eq. (4) at the same data, bounds ignored.

        Raises:
            SingularityError: J_r(q) is singular there.
        """
        q, v = self._state(q, v)
        rdd = vector(task_acceleration, self.dim, "task_acceleration")
        qdd0 = np.zeros(self._nv) if qdd0 is None else vector(qdd0, self._nv, "qdd0")
        kin = self.task.kinematics(q, v)
        qdd = closed_form_acceleration(kin.J, rdd - kin.Jdot_v, qdd0, self.W, q.copy())
        achieved = kin.J @ qdd + kin.Jdot_v
        torque = None
        if self.torque_bounds is not None:
            M, n = self._dynamics(q, v)
            torque = M @ qdd + n
        return TaskAccelerationResult(
            qdd, rdd, achieved, True, np.zeros(self.dim), torque, None, "closed_form"
        )


class RedundancyController(JointSpaceController):
    """The exam's eq. (6) as a controller: q̈ from the QP (or eq. (4)), τ = rnea(q, v, q̈).

        q̈0 = −K_v q̇,   r̈_c = r̈_d + K_D (ṙ_d − J_r q̇) + K_P (r_d − r),
        q̈ = argmin of the task-acceleration QP (or eq. (4)),   τ = M q̈ + C q̇ + g + f_e.

    Args:
        robot: the model the controller uses (fully actuated).
        reference: the desired task trajectory: a set-point [m], shape (m,), a
            :class:`~pinarm.control.references.Reference` of m coordinates, or a callable
            t -> (r_d, ṙ_d, r̈_d).
        Kv: joint damping of the preferred acceleration q̈0 = −K_v q̇ [1/s]: scalar, shape (nv,)
            or (nv, nv) (the exam: diag(2, 2)); 0 for q̈0 = 0.
        KP: task proportional gain [1/s²], scalar, shape (m,) or (m, m), or None (eq. (4)).
        KD: task derivative gain [1/s], same forms, or None.
        task: the task (default: the tip's x coordinate).
        method: ``"qp"`` (default) or ``"closed_form"`` (eq. (4)/(6); bounds not allowed).
        **qp_options: passed to :class:`TaskAccelerationQP` (weight, acceleration_bounds,
            torque_bounds, slack_weight, on_infeasible, eps_abs, warm_start,
            avoid_collisions, safety_distance, influence_distance, avoidance_bandwidth).

    Attributes:
        last: the :class:`TaskAccelerationResult` of the latest call.
        problem: the :class:`TaskAccelerationQP`.
    """

    def __init__(
        self,
        robot: Robot,
        reference: Any,
        Kv: ArrayLike = 0.0,
        KP: Any = None,
        KD: Any = None,
        task: Task | None = None,
        method: str = "qp",
        **qp_options: Any,
    ) -> None:
        super().__init__(robot)
        if robot.nu != robot.nv:
            raise InputError(
                "robot",
                "a fully actuated robot (nu = nv): the controller realizes a joint acceleration",
                f"{robot.name} with nu = {robot.nu}, nv = {robot.nv}",
            )
        if method not in ("qp", "closed_form"):
            raise InputError("method", "'qp' or 'closed_form'", repr(method))
        self.problem = TaskAccelerationQP(robot, task, **qp_options)
        if method == "closed_form" and self.problem.n_in:
            raise InputError(
                "method", "'qp' when bounds are given (eq. (4) knows no bounds)", repr(method)
            )
        self.method = method
        self.task = self.problem.task
        m = self.task.dim
        self.reference = as_reference(reference, m, m)
        zero = isinstance(Kv, int | float) and not isinstance(Kv, bool) and Kv == 0
        self.Kv = np.zeros((robot.nv, robot.nv)) if zero else gain_matrix(Kv, robot.nv, "Kv")
        self.KP = None if KP is None else gain_matrix(KP, m, "KP")
        self.KD = None if KD is None else gain_matrix(KD, m, "KD")
        self.last: TaskAccelerationResult | None = None

    def acceleration(self, t: float, q: ArrayLike, v: ArrayLike) -> TaskAccelerationResult:
        """The task-acceleration problem's answer at (t, q, v)."""
        q, v = self._checked(q, v)
        r_d, rdot_d, rddot_d = self.reference(t)
        kin = self.task.kinematics(q, v)
        command = pd_task_command(kin, v, r_d, rdot_d, rddot_d, self.KP, self.KD)
        qdd0 = -(self.Kv @ v)
        if self.method == "qp":
            result = self.problem.solve(q, v, command, qdd0, kinematics=kin)
        else:
            qdd = closed_form_acceleration(kin.J, command - kin.Jdot_v, qdd0, self.problem.W, q)
            result = TaskAccelerationResult(
                qdd,
                command,
                kin.J @ qdd + kin.Jdot_v,
                True,
                np.zeros(self.task.dim),
                None,
                None,
                "closed_form",
            )
        self.last = result
        return result

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """τ = rnea(q, v, q̈) [N m, N], shape (nu,)."""
        result = self.acceleration(t, q, v)
        if result.torque is not None:
            return result.torque
        tau = pin.rnea(self._model, self._data, q, v, result.qdd)
        if self._fe is not None:
            tau += self._fe(q, v)
        return tau
