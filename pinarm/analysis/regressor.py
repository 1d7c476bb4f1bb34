"""Linear parametrization Y(q, v, a) π = tau and the base (minimal) parameters (exam Ex. 1).

**Standard parameters.** Pinocchio's ``computeJointTorqueRegressor`` is linear in ten
parameters per body (one body per joint, fixed links merged), in the order of
``pin.Inertia.toDynamicParameters``:

    π_body = (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz)

with c the centre of mass and I the rotational inertia **about the origin of the joint frame**,
I = I_C + m S(c)ᵀ S(c) (I_C barycentric): the parallel-axis theorem makes the regressor linear in
π. The exam's "standard dynamic parameters" are barycentric instead (m, m d_c, I_C); both have
ten entries per link and are related by that invertible map, so rank counts agree. In
particular I_xx = I_C,xx + m (c_y² + c_z²), I_xy = I_C,xy − m c_x c_y, and so on.

**Structural assumptions** (the exam's "centre of mass on the link's axis, diagonal barycentric
inertia") are linear restrictions in π only in combination: with c on the link's axis a, the
joint-frame products of inertia equal the barycentric ones (c_x c_y = c_x c_z = c_y c_z = 0), so
"diagonal barycentric" becomes "I_xy = I_xz = I_yz = 0" and "CoM on a" becomes "m c_b = 0 for
b ≠ a": five parameters per link set to zero. "Diagonal barycentric inertia" without a CoM axis
is not linear in π (I_xy = −m c_x c_y) and is refused. The exam's link frames are Pinocchio's
joint frames when the URDF's inertial frames are not rotated (pinarm's ``prr`` robot).

**Force elements** (springs, dampers, friction: :mod:`pinarm.force_elements`) are linear in
their own coefficients and are appended as extra columns (default), so that Y π = robot.rnea.

**Base parameters.** Y is stacked over random states into W (N nv × p); columns that are zero
at every sample are the parameters that *never appear*. The remaining columns are scaled to
unit norm and factored by QR with column pivoting, W P = Q R. The numerical rank r is the number
of |R_ii| > ``rtol`` |R_00| (``rtol = 1e-8`` by default; with 40 random states the smallest
identifiable |R_ii|/|R_00| measured on the bundled robots, UR5 and Panda is above 0.3, the
structurally zero ones below 1e-14, so any rtol between about 1e-12 and 1e-2 gives the same
rank). With R = [R1 R2] (R1 r × r), the base parameters are
β = π_1 + R1⁻¹ R2 π_2 (columns rescaled back), π_1 the r pivoted parameters and π_2 the rest,
and W π = W_1 β: each base parameter is a standard one plus a combination of the others.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.validation import describe, scalar, vector

__all__ = [
    "PARAMETER_NAMES",
    "RTOL",
    "Assumptions",
    "BaseParameters",
    "base_parameters",
    "base_regressor",
    "body_names",
    "from_barycentric",
    "parameter_names",
    "regressor",
    "stacked_regressor",
    "standard_parameters",
    "to_barycentric",
]

#: Pinocchio's per-body parameter order (``pin.Inertia.toDynamicParameters``).
PARAMETER_NAMES = ("m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")

#: Default relative rank tolerance on |R_ii| / |R_00|.
RTOL = 1e-8

_AXES = ("x", "y", "z")
_OFF_DIAGONAL = ("I_xy", "I_xz", "I_yz")


def body_names(robot: Robot) -> tuple[str, ...]:
    """The name of each joint's body (its URDF link, else the joint name), shape (njoints − 1,)."""
    model = robot.model
    names = []
    for jid in range(1, model.njoints):
        name = model.names[jid]
        for frame in model.frames:
            if (
                frame.type == pin.FrameType.BODY
                and frame.parentJoint == jid
                and frame.placement.isIdentity()
            ):
                name = frame.name
                break
        names.append(name)
    return tuple(names)


def parameter_names(robot: Robot, force_elements: bool = True) -> tuple[str, ...]:
    """``"<body>.<parameter>"`` for every standard parameter, then the force elements' names."""
    names = [f"{body}.{p}" for body in body_names(robot) for p in PARAMETER_NAMES]
    if force_elements:
        for spec in robot.force_elements.specs:
            names.append(f"{spec.kind}({','.join(spec.joints)})")
    return tuple(names)


def standard_parameters(robot: Robot, force_elements: bool = True) -> NDArray[np.float64]:
    """π: the model's standard parameters (joint-frame inertias), then the force coefficients.

    Shape (10 (njoints − 1) [+ number of force elements],) [kg, kg m, kg m², N/m, N s/m, N].
    """
    pi = [
        np.array(robot.model.inertias[j].toDynamicParameters())
        for j in range(1, robot.model.njoints)
    ]
    extra = [spec.coefficient for spec in robot.force_elements.specs] if force_elements else []
    return np.concatenate([*pi, np.array(extra, dtype=float)])


def to_barycentric(pi_body: Any) -> NDArray[np.float64]:
    """One body's Pinocchio parameters (m, m c, I about the joint origin) -> (m, c, I_C).

    Returns (m, c_x, c_y, c_z, I_C,xx, I_C,xy, I_C,yy, I_C,xz, I_C,yz, I_C,zz) [kg, m, kg m²]:
    the centre of mass and the barycentric inertia I_C = I − m S(c)ᵀ S(c), the exam's
    convention. Raises InputError for m <= 0 (the CoM is then undefined).
    """
    pi_body = vector(pi_body, 10, "pi_body")
    if pi_body[0] <= 0:
        raise InputError("pi_body", "a body with mass m > 0", f"m = {pi_body[0]}")
    inertia = pin.Inertia.FromDynamicParameters(np.array(pi_body))
    I_c = np.array(inertia.inertia)
    c = np.array(inertia.lever)
    return np.array(
        [inertia.mass, *c, I_c[0, 0], I_c[0, 1], I_c[1, 1], I_c[0, 2], I_c[1, 2], I_c[2, 2]]
    )


def from_barycentric(bary: Any) -> NDArray[np.float64]:
    """Inverse of :func:`to_barycentric`: (m, c, I_C) -> Pinocchio's (m, m c, I), shape (10,)."""
    bary = vector(bary, 10, "bary")
    m, c = bary[0], bary[1:4]
    I_c = np.array(
        [[bary[4], bary[5], bary[7]], [bary[5], bary[6], bary[8]], [bary[7], bary[8], bary[9]]]
    )
    return np.array(pin.Inertia(m, c, I_c).toDynamicParameters())


def _force_columns(robot: Robot, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
    specs = robot.force_elements.specs
    cols = np.zeros((robot.nv, len(specs)))
    slots = {robot.model.names[j]: robot.model.idx_vs[j] for j in range(1, robot.model.njoints)}
    qidx = {robot.model.names[j]: robot.model.idx_qs[j] for j in range(1, robot.model.njoints)}
    for k, spec in enumerate(specs):
        idx = [slots[name] for name in spec.joints]
        if spec.kind in ("spring", "damper"):
            a, b = idx
            if spec.kind == "spring":
                d = q[qidx[spec.joints[0]]] - q[qidx[spec.joints[1]]]
            else:
                d = v[a] - v[b]
            cols[a, k] += d
            cols[b, k] -= d
        elif spec.kind == "viscous":
            cols[idx[0], k] = v[idx[0]]
        else:
            cols[idx[0], k] = np.sign(v[idx[0]])
    return cols


def regressor(
    robot: Robot, q: ArrayLike, v: ArrayLike, a: ArrayLike, force_elements: bool = True
) -> NDArray[np.float64]:
    """Y(q, v, a) with Y π = robot.rnea(q, v, a), shape (nv, 10 (njoints − 1) [+ n_elements]).

    Pinocchio's ``computeJointTorqueRegressor`` (joint-frame inertias, see the module
    docstring), plus one column per force element when ``force_elements``.
    """
    q = vector(q, robot.nq, "q")
    v = vector(v, robot.nv, "v")
    a = vector(a, robot.nv, "a")
    Y = np.array(pin.computeJointTorqueRegressor(robot.model, robot.data, q, v, a))
    if force_elements and not robot.force_elements.empty:
        Y = np.hstack([Y, _force_columns(robot, q, v)])
    return Y


def stacked_regressor(
    robot: Robot,
    n_samples: int = 40,
    rng: np.random.Generator | None = None,
    force_elements: bool = True,
    velocity_scale: float = 2.0,
) -> NDArray[np.float64]:
    """W: Y stacked over random states, shape (n_samples nv, p).

    q uniform within the joint limits (``robot.random_configuration``), v and a normal with
    standard deviation ``velocity_scale`` [rad/s, rad/s²].
    """
    rng = np.random.default_rng(0) if rng is None else rng
    rows = []
    for _ in range(n_samples):
        q = robot.random_configuration(rng)
        v = velocity_scale * rng.standard_normal(robot.nv)
        a = velocity_scale * rng.standard_normal(robot.nv)
        rows.append(regressor(robot, q, v, a, force_elements))
    return np.vstack(rows)


@dataclass(frozen=True)
class Assumptions:
    """Structural assumptions restricting the standard parameters (exam Ex. 1).

    Attributes:
        com_axis: per body, the link-frame axis (``"x"``, ``"y"``, ``"z"``) the centre of mass
            lies on, or None for no assumption; length njoints − 1.
        diagonal_inertia: per body, whether the barycentric inertia is diagonal in the link
            frame (requires a ``com_axis`` for that body; see the module docstring).
    """

    com_axis: tuple[str | None, ...]
    diagonal_inertia: tuple[bool, ...]

    @classmethod
    def links_along(cls, axes: Sequence[str]) -> Assumptions:
        """The exam's assumptions: CoM on the given axis of each link, diagonal I_C."""
        return cls(tuple(axes), tuple(True for _ in axes))

    def removed(self, robot: Robot) -> list[int]:
        """Indices (into the standard parameters) that the assumptions set to zero."""
        n = robot.model.njoints - 1
        if len(self.com_axis) != n or len(self.diagonal_inertia) != n:
            raise InputError(
                "assumptions",
                f"one entry per body ({n})",
                f"{len(self.com_axis)} CoM axes and {len(self.diagonal_inertia)} inertia flags",
            )
        out = []
        for body, (axis, diagonal) in enumerate(
            zip(self.com_axis, self.diagonal_inertia, strict=True)
        ):
            base = 10 * body
            if axis is not None:
                if axis not in _AXES:
                    raise InputError(f"assumptions.com_axis[{body}]", "'x', 'y', 'z' or None", axis)
                out += [base + 1 + i for i, a in enumerate(_AXES) if a != axis]
            if diagonal:
                if axis is None:
                    raise InputError(
                        f"assumptions.diagonal_inertia[{body}]",
                        "a body with a CoM axis too",
                        "a diagonal barycentric inertia without a CoM axis",
                        "I_xy about the joint origin is I_C,xy − m c_x c_y: nonlinear in π "
                        "unless the CoM lies on an axis",
                    )
                out += [base + PARAMETER_NAMES.index(p) for p in _OFF_DIAGONAL]
        return sorted(out)


@dataclass(frozen=True)
class BaseParameters:
    """The minimal parametrization Y_b(q, v, a) β = tau.

    Attributes:
        names: names of all standard parameters (see :func:`parameter_names`), length p.
        removed: names set to zero by the structural assumptions.
        never_appear: names whose regressor column vanishes at every sample (besides the
            removed ones): they play no role in the dynamics.
        independent: names of the r pivoted parameters, one per base parameter.
        combinations: E, shape (r, p): β = E π (each row a standard parameter plus others).
        values: β for the model's own parameters, shape (r,).
        rank: r, the number of base parameters.
        appearing: number of parameters that appear (p − removed − never-appearing).
        r_diagonal: |R_ii| / |R_00| of the pivoted QR, shape (p',), descending.
        rtol: the rank tolerance used.
    """

    names: tuple[str, ...]
    removed: tuple[str, ...]
    never_appear: tuple[str, ...]
    independent: tuple[str, ...]
    combinations: np.ndarray
    values: np.ndarray
    rank: int
    appearing: int
    r_diagonal: np.ndarray
    rtol: float

    def expressions(self, digits: int = 6, atol: float = 1e-9) -> tuple[str, ...]:
        """Each base parameter as text, ``"link3.I_yy - 1*link3.I_xx"`` style."""
        out = []
        for row in self.combinations:
            terms = []
            for c, name in zip(row, self.names, strict=True):
                if abs(c) <= atol:
                    continue
                if abs(c - 1.0) <= atol:
                    terms.append(f"+ {name}")
                elif abs(c + 1.0) <= atol:
                    terms.append(f"- {name}")
                else:
                    terms.append(f"{'+' if c > 0 else '-'} {abs(c):.{digits}g} {name}")
            text = " ".join(terms)
            out.append(text[2:] if text.startswith("+ ") else text)
        return tuple(out)


def base_parameters(
    robot: Robot,
    *,
    assumptions: Assumptions | None = None,
    n_samples: int = 40,
    rng: np.random.Generator | int | None = 0,
    rtol: float = RTOL,
    force_elements: bool = True,
) -> BaseParameters:
    """Base parameters by QR with column pivoting of the stacked regressor (module docstring).

    Args:
        robot: any robot.
        assumptions: structural assumptions (:class:`Assumptions`), or None for the general case.
        n_samples: number of random states stacked (each adds nv rows).
        rng: a generator or seed (default 0: reproducible).
        rtol: rank tolerance on |R_ii| / |R_00|.
        force_elements: include the force elements' coefficients as parameters.
    """
    rtol = scalar(rtol, "rtol", positive=True)
    if isinstance(n_samples, bool) or not isinstance(n_samples, int) or n_samples < 1:
        raise InputError("n_samples", "an integer >= 1", describe(n_samples))
    generator = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    names = parameter_names(robot, force_elements)
    W = stacked_regressor(robot, n_samples, generator, force_elements)
    removed = assumptions.removed(robot) if assumptions is not None else []
    return factor_stack(
        W, names, standard_parameters(robot, force_elements), removed=removed, rtol=rtol
    )


def factor_stack(
    W: ArrayLike,
    names: Sequence[str],
    values: ArrayLike,
    *,
    removed: Sequence[int] = (),
    rtol: float = RTOL,
) -> BaseParameters:
    """Base parameters of any stacked regressor W (rows: stacked states, p columns).

    The factorization of :func:`base_parameters` (module docstring) on a matrix built by the
    caller, for regressors with other columns (friction, armature: :mod:`pinarm.identification`).

    Args:
        W: the stacked regressor, shape (rows, p).
        names: the p parameter names.
        values: the parameters' values π, shape (p,): ``BaseParameters.values`` is E π.
        removed: indices of parameters set to zero beforehand (left out of the factorization).
        rtol: rank tolerance on |R_ii| / |R_00|.
    """
    rtol = scalar(rtol, "rtol", positive=True)
    names = tuple(names)
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[1] != len(names):
        raise InputError("W", f"a 2-D array with {len(names)} columns (one per name)", describe(W))
    pi = vector(values, len(names), "values")
    kept = [i for i in range(len(names)) if i not in set(removed)]
    norms = np.linalg.norm(W, axis=0)
    scale = float(norms.max()) if norms.size else 1.0
    never = [i for i in kept if norms[i] <= 1e-10 * scale]
    active = [i for i in kept if norms[i] > 1e-10 * scale]
    Wa = W[:, active] / norms[active]
    _, R, perm = scipy.linalg.qr(Wa, mode="economic", pivoting=True)
    diag = np.abs(np.diag(R))
    rel = diag / diag[0] if diag.size and diag[0] > 0 else diag
    r = int(np.sum(rel > rtol))
    R1, R2 = R[:r, :r], R[:r, r:]
    T = scipy.linalg.solve_triangular(R1, R2)  # r × (p' − r), in scaled columns
    p = len(names)
    E = np.zeros((r, p))
    cols = [active[k] for k in perm]
    for i in range(r):
        E[i, cols[i]] = 1.0
        for j in range(T.shape[1]):
            # β_i (unscaled) = π_i + Σ_j T_ij (norm_j / norm_i) π_j
            E[i, cols[r + j]] = T[i, j] * norms[cols[r + j]] / norms[cols[i]]
    E[np.abs(E) < 1e-10] = 0.0
    return BaseParameters(
        names=names,
        removed=tuple(names[i] for i in removed),
        never_appear=tuple(names[i] for i in never),
        independent=tuple(names[c] for c in cols[:r]),
        combinations=E,
        values=E @ pi,
        rank=r,
        appearing=len(active),
        r_diagonal=rel,
        rtol=rtol,
    )


def base_regressor(
    robot: Robot,
    base: BaseParameters,
    q: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    force_elements: bool = True,
) -> NDArray[np.float64]:
    """Y_b(q, v, a): the columns of Y of the independent parameters, shape (nv, r).

    Y_b β = Y π for every π that satisfies the assumptions the base was computed under.
    """
    Y = regressor(robot, q, v, a, force_elements)
    index = {name: i for i, name in enumerate(base.names)}
    return Y[:, [index[name] for name in base.independent]]
