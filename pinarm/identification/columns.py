"""The identification regressor: Pinocchio's inertial columns plus friction and drive columns.

**Columns.** For a state (q, v, a) the joint torque is linear in p parameters,

    tau = Y(q, v, a) π + tau_known(q, v, a),

where Y = [Y_I  Y_F] holds

- Pinocchio's ``computeJointTorqueRegressor``: ten columns per body, in the order of
  ``pin.Inertia.toDynamicParameters`` (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz,
  I_zz; the inertia about the joint frame's origin; names ``"<body>.m"`` ... as
  :func:`pinarm.analysis.parameter_names`);
- per one-coordinate joint j (revolute, prismatic) and per kind in ``friction`` (in that order):
  ``"viscous"`` f_v,j v_j [N m s/rad], ``"coulomb"`` f_c,j sign(v_j) [N m], ``"offset"`` f_o,j
  [N m] (a constant: sensor bias, unbalanced cable or spring), then with ``armature`` the drive
  inertia I_a,j a_j [kg m²] (the motor's inertia reflected through the gear, Pinocchio's
  ``model.armature``); names ``"<joint>.f_v"``, ``"<joint>.f_c"``, ``"<joint>.f_o"``,
  ``"<joint>.I_a"``, joint-major (all of joint 1's, then joint 2's).

The columns carry the *total* joint friction: the robot's own viscous and Coulomb force elements
(URDF ``<dynamics damping friction>``, robots.toml) are the nominal values of f_v and f_c
(:func:`nominal_parameters`, the prior of the consistent estimate), not extra terms. What the
columns cannot express is known and kept out of the estimate: robots.toml's springs and
two-joint dampers, the kinds of friction not asked for, and ``model.armature`` when
``armature=False`` (:func:`known_torque`). So ``Y π₀ + tau_known = robot.rnea`` exactly for
the nominal π₀.

**Stacking.** :func:`identification_regressor` evaluates Y on N states and stacks it
sample-major: rows k nv ... k nv + nv − 1 are sample k, shape (N nv, p); ``tau.reshape(-1)`` of
an (N, nv) torque array lines up with it.

**Base parameters** (:func:`base_columns`) over all columns, inertial and friction alike: the
stack on random states (q uniform within the joint limits, v and a normal with standard
deviation 2) factored by QR with column pivoting, :func:`pinarm.analysis.regressor.factor_stack`
(rank tolerance and the map β = E π as documented there). The Panda arm (``panda_arm``) with the
default friction has rank 64 = 43 inertial + 21 friction, as Gaz et al. (IEEE RA-L 4(4), 2019)
find. The base regressor is the pivot columns, W_b = W[:, independent], and W π = W_b E π for
every π.

**Scaling.** :func:`condition_number` is the 2-norm condition number of a stack after scaling
every column to unit norm (the measure an excitation is optimized for; scaling removes the
units' arbitrary weights).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis.regressor import RTOL, BaseParameters, factor_stack, parameter_names
from pinarm.errors import InputError, UnknownNameError
from pinarm.force_elements import assemble, joint_slots
from pinarm.robot import Robot
from pinarm.validation import describe, floats, frozen, rows

__all__ = [
    "FRICTION",
    "BaseColumns",
    "base_columns",
    "column_names",
    "condition_number",
    "friction_joints",
    "friction_kinds",
    "identification_regressor",
    "known_torque",
    "nominal_parameters",
    "states",
]

#: The friction kinds, in their column order, and the default of every ``friction=`` argument.
FRICTION = ("viscous", "coulomb", "offset")

_SUFFIX = {"viscous": "f_v", "coulomb": "f_c", "offset": "f_o"}
_ARMATURE = "I_a"


def friction_kinds(friction: Sequence[str]) -> tuple[str, ...]:
    """``friction`` checked: a subset of :data:`FRICTION` without repeats, in column order.

    Raises UnknownNameError for a name that is not a kind, InputError for a bare string or a
    repeat.
    """
    if isinstance(friction, str) or not isinstance(friction, Sequence | set | frozenset):
        raise InputError(
            "friction", f"a sequence of names from {FRICTION} (possibly empty)", describe(friction)
        )
    names = list(friction)
    for name in names:
        if name not in FRICTION:
            raise UnknownNameError("friction", str(name), list(FRICTION), [])
    if len(set(names)) != len(names):
        raise InputError("friction", "each kind at most once", repr(tuple(names)))
    return tuple(kind for kind in FRICTION if kind in names)


def friction_joints(robot: Robot) -> tuple[tuple[str, int], ...]:
    """(joint name, velocity index) of every joint carrying friction columns (one coordinate)."""
    return tuple((s.name, s.idx_v) for s in joint_slots(robot.model) if s.scalar)


def column_names(
    robot: Robot, *, friction: Sequence[str] = FRICTION, armature: bool = False
) -> tuple[str, ...]:
    """The p column names: the bodies' ten, then each joint's friction and armature ones."""
    kinds = friction_kinds(friction)
    extra = [_SUFFIX[k] for k in kinds] + ([_ARMATURE] if armature else [])
    joints = [f"{joint}.{suffix}" for joint, _ in friction_joints(robot) for suffix in extra]
    return parameter_names(robot, force_elements=False) + tuple(joints)


def _friction_specs(robot: Robot) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The robot's per-joint viscous and Coulomb coefficients (its one-joint force elements)."""
    viscous = np.zeros(robot.nv)
    coulomb = np.zeros(robot.nv)
    index = {name: iv for name, iv in friction_joints(robot)}
    for spec in robot.force_elements.specs:
        if spec.kind == "viscous":
            viscous[index[spec.joints[0]]] += spec.coefficient
        elif spec.kind == "coulomb":
            coulomb[index[spec.joints[0]]] += spec.coefficient
    return viscous, coulomb


def nominal_parameters(
    robot: Robot, *, friction: Sequence[str] = FRICTION, armature: bool = False
) -> NDArray[np.float64]:
    """π₀: the robot's own parameters in :func:`column_names` order, shape (p,).

    The URDF's inertias (``toDynamicParameters``), its viscous and Coulomb force elements as
    f_v and f_c, offsets 0, ``model.armature`` as I_a [kg, kg m, kg m², N m s/rad, N m, N m].
    """
    kinds = friction_kinds(friction)
    model = robot.model
    inertial = [np.array(model.inertias[j].toDynamicParameters()) for j in range(1, model.njoints)]
    viscous, coulomb = _friction_specs(robot)
    values = {"viscous": viscous, "coulomb": coulomb, "offset": np.zeros(robot.nv)}
    extra = []
    for _, iv in friction_joints(robot):
        extra += [values[k][iv] for k in kinds]
        if armature:
            extra.append(float(model.armature[iv]))
    return np.concatenate([*inertial, np.array(extra, dtype=float)])


def _batch(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """``x`` as checked rows (N, n); one vector (n,) is one row."""
    arr = floats(x, name)
    return rows(arr[None, :] if arr.ndim == 1 else arr, n, name)


def states(
    robot: Robot, q: ArrayLike, v: ArrayLike, a: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """q, v, a checked as N states: shapes (N, nq), (N, nv), (N, nv) (one vector: N = 1)."""
    Q, V, A = _batch(q, robot.nq, "q"), _batch(v, robot.nv, "v"), _batch(a, robot.nv, "a")
    for X, name in ((V, "v"), (A, "a")):
        if X.shape[0] != Q.shape[0]:
            raise InputError(name, f"{Q.shape[0]} rows, as many as q", describe(X))
    return Q, V, A


def identification_regressor(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    *,
    friction: Sequence[str] = FRICTION,
    armature: bool = False,
) -> NDArray[np.float64]:
    """W: Y(q_k, v_k, a_k) stacked over N states, shape (N nv, p) (module docstring).

    Args:
        robot: the model (its kinematics and gravity).
        q: configurations, shape (N, nq) (or (nq,) for one state) [rad, m].
        v: velocities, shape (N, nv) [rad/s, m/s].
        a: accelerations, shape (N, nv) [rad/s², m/s²].
        friction: the friction kinds, a subset of :data:`FRICTION`.
        armature: add the drive-inertia column I_a a per joint.
    """
    kinds = friction_kinds(friction)
    Q, V, A = states(robot, q, v, a)
    n, nv = Q.shape[0], robot.nv
    model = robot.model
    data = model.createData()
    n_inertial = 10 * (model.njoints - 1)
    joints = [iv for _, iv in friction_joints(robot)]
    per_joint = len(kinds) + int(armature)
    W = np.zeros((n, nv, n_inertial + per_joint * len(joints)))
    for k in range(n):
        W[k, :, :n_inertial] = pin.computeJointTorqueRegressor(model, data, Q[k], V[k], A[k])
    signals = {"viscous": V, "coulomb": np.sign(V), "offset": np.ones_like(V)}
    column = n_inertial
    for iv in joints:
        for kind in kinds:
            W[:, iv, column] = signals[kind][:, iv]
            column += 1
        if armature:
            W[:, iv, column] = A[:, iv]
            column += 1
    return W.reshape(n * nv, -1)


def known_torque(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    *,
    friction: Sequence[str] = FRICTION,
    armature: bool = False,
) -> NDArray[np.float64]:
    """tau_known: the part of ``robot.rnea`` no column carries, shape (N, nv) [N, N m].

    Springs and two-joint dampers (robots.toml), the robot's viscous and Coulomb elements of
    the kinds not in ``friction``, and ``model.armature`` a unless ``armature``; zero for most
    arms. Shapes as :func:`identification_regressor`.
    """
    kinds = friction_kinds(friction)
    Q, V, A = states(robot, q, v, a)
    specs = [s for s in robot.force_elements.specs if s.kind in ("spring", "damper")]
    out = np.zeros_like(V)
    if specs:
        out += assemble(specs, joint_slots(robot.model), robot.nv).force_rows(Q, V)
    viscous, coulomb = _friction_specs(robot)
    if "viscous" not in kinds:
        out += viscous * V
    if "coulomb" not in kinds:
        out += coulomb * np.sign(V)
    if not armature:
        out += np.asarray(robot.model.armature) * A
    return out


def condition_number(W: ArrayLike) -> float:
    """2-norm condition number of W after scaling each column to unit norm (inf if rank-deficient
    or a column is zero)."""
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] < W.shape[1]:
        raise InputError("W", "a 2-D array with at least as many rows as columns", describe(W))
    norms = np.linalg.norm(W, axis=0)
    if not (norms > 0).all():
        return float("inf")
    s = np.linalg.svd(W / norms, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


@dataclass(frozen=True)
class BaseColumns:
    """The base (identifiable) parameters of the identification regressor.

    Attributes:
        names: all p column names (:func:`column_names`).
        base_names: the r base parameters, each named by its pivot column (``BaseParameters
            .independent``; :meth:`expressions` spells the combinations out).
        independent: indices of those pivot columns into ``names``, shape (r,): the base
            regressor is ``W[:, independent]``.
        combinations: E, shape (r, p): β = E π.
        nominal: β₀ = E π₀ for the robot's own parameters (:func:`nominal_parameters`), shape (r,).
        rank: r.
        friction: the friction kinds of the columns.
        armature: whether the armature columns are in.
        parameters: the factorization's full record (never-appearing columns, |R_ii|/|R_00|, rtol).
    """

    names: tuple[str, ...]
    base_names: tuple[str, ...]
    independent: NDArray[np.intp]
    combinations: NDArray[np.float64]
    nominal: NDArray[np.float64]
    rank: int
    friction: tuple[str, ...]
    armature: bool
    parameters: BaseParameters

    def regressor(
        self, robot: Robot, q: ArrayLike, v: ArrayLike, a: ArrayLike
    ) -> NDArray[np.float64]:
        """W_b on N states: the base columns of :func:`identification_regressor`, (N nv, r)."""
        W = identification_regressor(robot, q, v, a, friction=self.friction, armature=self.armature)
        return W[:, self.independent]

    def base(self, pi: ArrayLike) -> NDArray[np.float64]:
        """β = E π of full parameters π, shape (p,) -> (r,)."""
        pi = np.asarray(pi, dtype=float)
        if pi.shape != (len(self.names),):
            raise InputError("pi", f"a vector of length {len(self.names)}", describe(pi))
        return self.combinations @ pi

    def expressions(self, digits: int = 6) -> tuple[str, ...]:
        """Each base parameter as text (``"panda_link7.I_zz - 1*panda_link7.I_xx"`` style)."""
        return self.parameters.expressions(digits)


def base_columns(
    robot: Robot,
    *,
    friction: Sequence[str] = FRICTION,
    armature: bool = False,
    n_samples: int = 40,
    rng: np.random.Generator | int | None = 0,
    rtol: float = RTOL,
) -> BaseColumns:
    """Base parameters over all columns, inertial and friction (module docstring).

    Args:
        robot: the model.
        friction: the friction kinds, a subset of :data:`FRICTION`.
        armature: add the drive-inertia columns.
        n_samples: random states stacked (each adds nv rows).
        rng: a generator or seed (default 0: reproducible).
        rtol: rank tolerance on |R_ii| / |R_00|.
    """
    kinds = friction_kinds(friction)
    if isinstance(n_samples, bool) or not isinstance(n_samples, int) or n_samples < 1:
        raise InputError("n_samples", "an integer >= 1", describe(n_samples))
    generator = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    Q = np.array([robot.random_configuration(generator) for _ in range(n_samples)])
    V = 2.0 * generator.standard_normal((n_samples, robot.nv))
    A = 2.0 * generator.standard_normal((n_samples, robot.nv))
    W = identification_regressor(robot, Q, V, A, friction=kinds, armature=armature)
    names = column_names(robot, friction=kinds, armature=armature)
    pi0 = nominal_parameters(robot, friction=kinds, armature=armature)
    base = factor_stack(W, names, pi0, rtol=rtol)
    index = {name: i for i, name in enumerate(names)}
    independent = np.array([index[name] for name in base.independent], dtype=np.intp)
    independent.flags.writeable = False
    return BaseColumns(
        names=names,
        base_names=base.independent,
        independent=independent,
        combinations=frozen(base.combinations),
        nominal=frozen(base.values),
        rank=base.rank,
        friction=kinds,
        armature=bool(armature),
        parameters=base,
    )
