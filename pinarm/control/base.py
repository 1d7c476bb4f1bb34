"""The controller interface and the shared work of every controller: gains, states, actuation.

Every controller is a callable ``controller(t, q, v) -> tau``: time t [s], configuration q
[rad or m], shape (nq,), velocity v [rad/s or m/s], shape (nv,), returning the actuator efforts
tau [N m or N], shape (nu,). The simulator (:func:`pinarm.sim.simulate`) knows only this
protocol and its optional entries below.

Batched form: a controller may also have a method ``batch(t, Q, V) -> TAU`` (the
:class:`BatchController` protocol), the same law for N states at the same time t: Q of shape
(N, nq), V of shape (N, nv), one state per row, returning TAU of shape (N, nu) whose row i equals
``controller(t, Q[i], V[i])`` to rounding. It is a separate method, so the per-state ``__call__``
keeps its fast path untouched. :func:`pinarm.sim.simulate_batch` calls ``batch`` when there is
one and otherwise loops ``__call__`` over the rows (one Python call per state: slower). PD, PD
with gravity compensation, computed torque (Pinocchio's ``rneaInParallel``) and
:class:`pinarm.analysis.StateFeedback` have it; :func:`vectorized` marks a plain function that
already takes (N, ·) arrays.

Unchecked form (:class:`UncheckedController`): a controller may also offer
``unchecked(t, q, v) -> tau``, the same law without the input checks of ``__call__``, for callers
whose states are already checked: q float64 of shape (nq,), v float64 of shape (nv,), finite and
of norm at most :data:`pinarm.validation.MAGNITUDE`, q normalized where nq ≠ nv, t a float. It
must not write into q or v, and returns a new float64 array of shape (nu,) equal to ``__call__``'s
bit for bit. Batched controllers may add ``unchecked_batch(t, Q, V)``, the same for ``batch``
(Q, V float64 of shapes (N, nq), (N, nv), every row as above). :func:`pinarm.sim.simulate` calls
``unchecked`` when a controller has it (its states are checked and finite by construction) and
then neither makes q and v read-only nor re-checks the efforts; any other callable gets read-only
q and v and its output checked. Every joint-space controller of :mod:`pinarm.control` (and
:class:`pinarm.analysis.StateFeedback`) is written once, as ``unchecked``; its ``__call__`` checks
q and v and calls it.

The joint-space laws compute a generalized force of shape (nv,); on an underactuated robot
(nu < nv, actuation matrix S of shape (nv, nu)) they return Sᵀ of it, the components on the
actuated joints, so that S tau is that force with the unactuated rows removed. Exact
cancellation of the dynamics (computed torque) is then impossible and the error equations of
the sources no longer hold.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.control.references import Constant, as_reference
from pinarm.errors import InputError
from pinarm.force_elements import force_function
from pinarm.parallel import check_normalized
from pinarm.robot import Robot
from pinarm.validation import describe, fast_path, rows, vector

__all__ = [
    "BatchController",
    "Controller",
    "JointSpaceController",
    "Rebuilt",
    "TrackingController",
    "UncheckedController",
    "apply_gain",
    "apply_gain_rows",
    "checked_state",
    "checked_states",
    "force_element_function",
    "gain_matrix",
    "vectorized",
]


@runtime_checkable
class Controller(Protocol):
    """A feedback law ``tau = controller(t, q, v)``."""

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """The efforts at time t in state (q, v).

        Args:
            t: time [s].
            q: configuration [rad, m], shape (nq,).
            v: velocity [rad/s, m/s], shape (nv,).

        Returns:
            Actuator efforts [N m, N], shape (nu,).
        """
        ...


@runtime_checkable
class BatchController(Protocol):
    """A controller with a batched form ``TAU = controller.batch(t, Q, V)``."""

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """The efforts of one state, as :class:`Controller`."""
        ...

    def batch(self, t: float, Q: np.ndarray, V: np.ndarray) -> NDArray[np.float64]:
        """The efforts of N states at once.

        Args:
            t: time [s], the same for every row.
            Q: configurations [rad, m], shape (N, nq).
            V: velocities [rad/s, m/s], shape (N, nv).

        Returns:
            Actuator efforts [N m, N], shape (N, nu); row i is ``controller(t, Q[i], V[i])``.
        """
        ...


@runtime_checkable
class UncheckedController(Protocol):
    """A controller with an unchecked entry ``tau = controller.unchecked(t, q, v)``."""

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """The efforts of one state, inputs checked, as :class:`Controller`."""
        ...

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """The same efforts without input checks.

        Args:
            t: time [s], a float.
            q: configuration [rad, m], float64, shape (nq,), finite (normalized where nq ≠ nv);
                not written.
            v: velocity [rad/s, m/s], float64, shape (nv,), finite; not written.

        Returns:
            Actuator efforts [N m, N], a new float64 array of shape (nu,), equal to
            ``controller(t, q, v)``.
        """
        ...


class vectorized:  # noqa: N801 (used as a decorator, like functools' wrappers)
    """A plain function ``law(t, Q, V) -> TAU`` on (N, nq), (N, nv) arrays as a
    :class:`BatchController`: ``batch`` is ``law`` itself, and the per-state call
    ``(t, q, v) -> tau`` runs it on one row (q, v of shapes (nq,), (nv,); tau of shape (nu,))."""

    def __init__(self, law: Callable[[float, np.ndarray, np.ndarray], Any]) -> None:
        if not callable(law):
            raise InputError("law", "a callable law(t, Q, V) -> TAU", describe(law))
        self.batch = law

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        return np.asarray(self.batch(t, q[None, :], v[None, :]), dtype=np.float64)[0]


def gain_matrix(
    value: Any, n: int, name: str, *, positive_definite: bool = True
) -> NDArray[np.float64]:
    """A gain as an (n, n) float64 matrix: a scalar k (k I), a vector (diag) or a matrix.

    Args:
        value: scalar, shape (n,) or shape (n, n).
        n: the dimension.
        name: the gain's name for error messages (``"Kp"``).
        positive_definite: require a symmetric positive-definite matrix (the stability proofs
            of MLS Props. 4.8–4.10 use K = Kᵀ > 0): a scalar or every diagonal entry > 0.

    Returns:
        The matrix, shape (n, n), read-only.

    Raises:
        InputError: naming ``name``, for a wrong shape, non-finite entries, or (with
            ``positive_definite``) a non-symmetric or not positive-definite matrix.
    """
    if isinstance(value, bool) or value is None or isinstance(value, str | bytes):
        raise InputError(name, f"a number, a vector of length {n} or an ({n}, {n}) matrix", value)
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(
            name, f"a number, a vector of length {n} or an ({n}, {n}) matrix", describe(value)
        ) from None
    if arr.ndim == 0:
        K = float(arr) * np.eye(n)
    elif arr.shape == (n,):
        K = np.diag(arr)
    elif arr.shape == (n, n):
        K = arr.copy()
    else:
        raise InputError(
            name, f"a number, a vector of length {n} or an ({n}, {n}) matrix", describe(value)
        )
    if not np.isfinite(K).all():
        raise InputError(name, "finite entries", describe(value))
    if positive_definite:
        scale = max(1.0, float(np.abs(K).max()))
        if not np.allclose(K, K.T, rtol=0.0, atol=1e-12 * scale):
            raise InputError(
                name,
                "a symmetric positive-definite matrix",
                f"a non-symmetric matrix {K.tolist()}",
            )
        K = 0.5 * (K + K.T)
        smallest = float(np.linalg.eigvalsh(K)[0])
        if not smallest > 0.0:
            raise InputError(
                name,
                "a positive-definite gain (scalar > 0, entries > 0, or eigenvalues > 0)",
                f"smallest eigenvalue {smallest:.6g}",
            )
    K.flags.writeable = False
    return K


def apply_gain(K: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """The fastest function x -> K x: an elementwise product when K is diagonal."""
    if np.count_nonzero(K - np.diag(np.diag(K))) == 0:
        return np.diag(K).copy().__mul__
    return K.__matmul__


def apply_gain_rows(K: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """The fastest function X -> X Kᵀ on N vectors, one per row (row i: K X[i]): an elementwise
    product when K is diagonal (the same one as :func:`apply_gain`'s)."""
    if np.count_nonzero(K - np.diag(np.diag(K))) == 0:
        return np.diag(K).copy().__mul__
    return np.array(K.T).__rmatmul__


def force_element_function(
    robot: Robot,
) -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
    """f_e(q, v) of the robot's force elements (``robot.force_elements.force``, unchecked, for
    the hot path), or None when it has none (:func:`pinarm.force_elements.force_function`)."""
    return force_function(robot.force_elements)


def _rebuild(cls: type, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
    return cls(*args, **kwargs)


class Rebuilt:
    """Pickles as its class and constructor arguments, so that the copy is built anew.

    Controllers hold a Pinocchio ``Data``, closures of their fast paths and solver objects
    (proxsuite) that must not be shared between threads and do not all pickle. A pickled
    controller is therefore its constructor call: unpickling (and ``copy.deepcopy``) runs the
    constructor again on the unpickled arguments, which gives the copy its own Robot (a fresh
    ``Data``, see ``Robot.__reduce__``) and its own solver; state of past calls (``last``, a QP's
    warm start) is not carried over. The arguments must pickle themselves (references of
    :mod:`pinarm.control.references` do; a lambda does not).
    """

    _arguments: tuple[tuple[Any, ...], dict[str, Any]]

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        self = super().__new__(cls)
        self._arguments = (args, kwargs)
        return self

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        args, kwargs = self._arguments
        return (_rebuild, (type(self), args, kwargs))


def checked_state(model: pin.Model, q: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """q, shape (nq,), and v, shape (nv,), checked for ``model`` (q normalized where nq ≠ nv).

    The controllers' slow path: their calls test the fast path (float64 vectors of the right
    shapes) inline and come here otherwise. Raises InputError naming ``q`` or ``v``.
    """
    q = vector(q, model.nq, "q")
    v = vector(v, model.nv, "v")
    if model.nq != model.nv and not pin.isNormalized(model, q, 1e-9):
        raise InputError("q", "a normalized configuration", describe(q))
    return q, v


def checked_states(model: pin.Model, Q: ArrayLike, V: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Q, shape (N, nq), and V, shape (N, nv), checked for ``model``: float64, as many rows,
    each finite and of norm <= 1e100, normalized where nq ≠ nv. The batch form of
    :func:`checked_state`; raises InputError naming ``Q`` or ``V`` (and the row)."""
    Q = rows(Q, model.nq, "Q")
    V = rows(V, model.nv, "V")
    if V.shape[0] != Q.shape[0]:
        raise InputError("V", f"{Q.shape[0]} rows, as many as Q", describe(V))
    if model.nq != model.nv:
        check_normalized(model, Q, "Q")
    return Q, V


class JointSpaceController(Rebuilt, ABC):
    """Shared state of the joint-space laws: the robot, its model and data, the actuation.

    They pickle as their constructor call (:class:`Rebuilt`). Subclasses write their law once,
    as :meth:`unchecked` (the :class:`UncheckedController` entry); ``__call__`` checks q and v
    and calls it. The laws compute a generalized force of shape (nv,) and return
    ``self._actuated(f)``.
    """

    def __init__(self, robot: Robot) -> None:
        if not isinstance(robot, Robot):
            raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
        self.robot = robot
        self._model = robot.model
        self._data = robot.data
        self._nv = robot.nv
        self._euclidean = robot.nq == robot.nv
        self._fast = fast_path(robot.nq, robot.nv)
        self._fully_actuated = robot.fully_actuated
        self._St = np.array(robot.S.T)
        self._S = np.array(robot.S)
        self._fe = force_element_function(robot)

    def __call__(self, t: float, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """The efforts [N m, N], shape (nu,), at time t [s] in state q, shape (nq,), v, shape
        (nv,): InputError naming ``q`` or ``v`` unless they are float64-convertible vectors of
        these shapes, finite (and q normalized where nq ≠ nv); then :meth:`unchecked`."""
        q, v = self._checked(q, v)
        return self.unchecked(t, q, v)

    @abstractmethod
    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """The law at time t [s] for checked q, shape (nq,), and v, shape (nv,) (the contract of
        :class:`UncheckedController`): efforts [N m, N], shape (nu,)."""

    def _state(self, q: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """q and v checked (the slow path; _checked tests the fast path first)."""
        return checked_state(self._model, q, v)

    def _checked(self, q: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """q and v: float64 vectors of the right sizes, finite and in range (else InputError)."""
        if self._euclidean and self._fast(q, v):
            return q, v  # type: ignore[return-value]  # the fast test passed: float64 arrays
        return self._state(q, v)

    def _error(self, q: np.ndarray, q_d: np.ndarray) -> NDArray[np.float64]:
        """e = q ⊖ q_d, shape (nv,) (q − q_d on vector-space joints)."""
        if self._euclidean:
            return q - q_d
        return pin.difference(self._model, q_d, q)

    def _actuated(self, force: np.ndarray) -> NDArray[np.float64]:
        """Sᵀ force: the efforts of the actuated joints, shape (nu,)."""
        return force if self._fully_actuated else self._St @ force

    # ---- the batched forms' shared pieces (N states, one per row)
    def _errors(self, Q: np.ndarray, q_d: np.ndarray) -> NDArray[np.float64]:
        """E = Q ⊖ q_d row by row, shape (N, nv)."""
        if self._euclidean:
            return Q - q_d
        difference, model = pin.difference, self._model
        return np.array([difference(model, q_d, q) for q in Q]).reshape(Q.shape[0], self._nv)

    def _actuated_rows(self, F: np.ndarray) -> NDArray[np.float64]:
        """Sᵀ f of every row of F (N, nv): shape (N, nu)."""
        return F if self._fully_actuated else F @ self._S


class TrackingController(JointSpaceController):
    """A joint-space law with a reference and the gains K_p, K_v on e = q ⊖ q_d, ė = v − v_d.

    The shared constructor of :class:`~pinarm.control.pd.PD`,
    :class:`~pinarm.control.augmented_pd.AugmentedPD` and
    :class:`~pinarm.control.computed_torque.ComputedTorque` (their docstrings give the units).

    Args:
        robot: the model the controller uses.
        reference: set-point, shape (nq,), a Reference or a callable t -> (q_d, v_d, a_d)
            (:func:`~pinarm.control.references.as_reference`).
        Kp: proportional gain: scalar, shape (nv,) or (nv, nv), symmetric positive definite.
        Kv: derivative gain: the same forms.

    Attributes:
        reference: the checked reference.
        Kp, Kv: the gains as read-only (nv, nv) matrices.
    """

    def __init__(self, robot: Robot, reference: Any, Kp: ArrayLike, Kv: ArrayLike) -> None:
        super().__init__(robot)
        self.reference = as_reference(reference, robot.nq, robot.nv)
        self.Kp = gain_matrix(Kp, robot.nv, "Kp")
        self.Kv = gain_matrix(Kv, robot.nv, "Kv")
        self._kp = apply_gain(self.Kp)
        self._kv = apply_gain(self.Kv)
        self._minus_kv = apply_gain(-self.Kv)  # x -> −K_v x, bitwise −(K_v x)
        self._kp_rows = apply_gain_rows(self.Kp)
        self._kv_rows = apply_gain_rows(self.Kv)
        # a set-point on vector-space joints (v_d = a_d = 0, e = q − q_d): the laws skip the
        # reference call and the zero terms
        self._set_point = (
            self.reference.position
            if isinstance(self.reference, Constant) and self._euclidean
            else None
        )

    def _pd(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """−K_v ė − K_p e [N m, N], shape (nv,), at time t [s] (MLS eq. (4.51))."""
        set_point = self._set_point
        if set_point is not None:
            return self._minus_kv(v) - self._kp(q - set_point)
        q_d, v_d, _ = self.reference(t)
        return self._minus_kv(v - v_d) - self._kp(self._error(q, q_d))

    def _pd_rows(self, t: float, Q: np.ndarray, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """−K_v (V − v_d) − K_p (Q ⊖ q_d) row by row, shape (N, nv), and the reference's a_d,
        shape (nv,), at time t."""
        q_d, v_d, a_d = self.reference(t)
        return -self._kv_rows(V - v_d) - self._kp_rows(self._errors(Q, q_d)), a_d
