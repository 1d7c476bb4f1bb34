"""Lagrangian dynamics of a Pinocchio model, derived symbolically with sympy.

:func:`derive` reads the kinematic tree of a :class:`pinarm.Robot` (``model.parents``,
``model.jointPlacements``, the joint axes of the joint model types RX/RY/RZ/PX/PY/PZ and
RevoluteUnaligned/PrismaticUnaligned, ``model.inertias`` and ``model.gravity``), writes the kinetic
energy T and the potential energy V of the links, and derives

* M(q), the inertia matrix: T = ½ q̇ᵀ M(q) q̇ (MLS eq. (4.18)–(4.19)),
* the Christoffel symbols Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_kj/∂q_i) (MLS eq. (4.22)),
* C(q, q̇) with C_ij = Σ_k Γ_ijk q̇_k (MLS eq. (4.23), Pinocchio's ``computeCoriolisMatrix``),
* g(q) = ∂V/∂q, the generalized gravity,
* the Euler–Lagrange equations d/dt ∂L/∂q̇_i − ∂L/∂q_i = τ_i, L = T − V, differentiated on
  their own from L (not assembled from M, C and g, so that they check them).

How. Every link velocity is written in the link's own frame by the outward recursion
ω_i = R_iᵀ ω_λ + a_i q̇_i (revolute), v_i = R_iᵀ (v_λ + ω_λ × p_i) + a_i q̇_i (prismatic),
v_ci = v_i + ω_i × c_i, where λ is the parent joint, (R_i, p_i) the placement of joint i in its
parent's frame composed with the joint's motion, a_i the joint axis and c_i the centre of mass;
then T = ½ Σ_i (m_i |v_ci|² + ω_iᵀ I_i ω_i) and V = −Σ_i m_i gᵀ p_ci. The arithmetic runs in
a sparse polynomial ring over the rationals whose generators are sin q_i, cos q_i (revolute),
q_i (prismatic), q̇, q̈ and the link parameters; after every product sin² q_i is replaced by
1 − cos² q_i. That remainder is a canonical form (the polynomials sin² q_i + cos² q_i − 1 form
a Gröbner basis), so the results are exact, expanded and free of hidden cancellations, and
derivation costs polynomial arithmetic only: no ``simplify``. ``simplify=True`` then rewrites
the trigonometric coefficient of every parameter and velocity monomial of each entry with
sympy's ``TR10i`` or ``fu`` (products of sines and cosines into sin/cos of sums), keeping the
shortest, where the coefficient is small (:data:`TRIGSIMP_MAX_OPS`) and within a time budget
(``simplify_budget``).

Numbers. With ``numeric=True`` (the default) every link number of the model enters as an exact
rational: the simplest fraction with denominator ≤ 10⁶ within 1e-13 of it (0.8 → 4/5,
0.08333333333333333 → 1/12, Pinocchio's 0.0040000000000000036 for a URDF's 0.004 → 1/250), else
the exact value of its shortest decimal representation (``Rational(repr(x))``): the results are
exact for the model's data, and symbolic comparisons are exact. Rotation entries of the joint
placements within 1e-12 of 0, ±1/2 or ±1 are snapped to them (they are float images of exact
rotations such as rpy = π/2). With ``numeric=False`` the link parameters are symbols, named by
the joint index i (1-based, model order): ``m1`` mass, ``c1x c1y c1z`` centre of mass in the
joint frame, ``I1xx I1xy I1xz I1yy I1yz I1zz`` inertia about the centre of mass in the joint
frame's axes, ``d2x d2y d2z`` translation of joint 2's placement in its parent's frame, and
``g0`` the magnitude of gravity (its direction stays numeric). A parameter whose value is
exactly zero stays zero (a structural zero, ``structural_zeros=True``) so that the results keep
the structure of the source's models; :attr:`Derivation.parameters` gives the values.

Limits. Joints with one coordinate only (revolute and prismatic, any axis); spherical,
free-flyer, planar, translation, helical, universal, composite joints and continuous joints
(nq = 2 ≠ nv = 1) are refused with an :class:`~pinarm.errors.InputError` naming the joint.
The cost grows steeply with the number of joints: more than ``max_joints`` (6 by default) is
refused before any work starts.

Force elements of robots.toml (springs, dampers, friction) are not part of the derivation: it is
the rigid-body Lagrangian, as Pinocchio's ``crba``, ``computeCoriolisMatrix`` and
``computeGeneralizedGravity`` compute it.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement, ring
from sympy.simplify.fu import TR10i, fu

from pinarm.errors import InputError
from pinarm.robot import Robot
from pinarm.symbolic.derivation import Derivation, exact_rational

__all__ = [
    "DEFAULT_MAX_JOINTS",
    "SNAP_TOLERANCE",
    "TRIGSIMP_MAX_OPS",
    "Link",
    "derive",
    "is_zero",
    "links",
    "model_digest",
    "trig_polynomial",
]

DEFAULT_MAX_JOINTS = 6
"""More joints than this are refused by :func:`derive` unless ``max_joints`` is raised."""

TRIGSIMP_MAX_OPS = 150
"""``simplify=True`` rewrites a trigonometric coefficient only when it has at most this many
operations (see :class:`_Tidy`)."""

SNAP_TOLERANCE = 1e-12
"""Placement rotation entries this close to 0, ±1/2 or ±1 are taken as exactly that value."""

_AXES = {
    "JointModelRX": ("revolute", (1.0, 0.0, 0.0)),
    "JointModelRY": ("revolute", (0.0, 1.0, 0.0)),
    "JointModelRZ": ("revolute", (0.0, 0.0, 1.0)),
    "JointModelPX": ("prismatic", (1.0, 0.0, 0.0)),
    "JointModelPY": ("prismatic", (0.0, 1.0, 0.0)),
    "JointModelPZ": ("prismatic", (0.0, 0.0, 1.0)),
    "JointModelRevoluteUnaligned": ("revolute", None),
    "JointModelPrismaticUnaligned": ("prismatic", None),
}
_WHAT = {
    "JointModelRUBX": "a continuous joint (nq = 2 ≠ nv = 1)",
    "JointModelRUBY": "a continuous joint (nq = 2 ≠ nv = 1)",
    "JointModelRUBZ": "a continuous joint (nq = 2 ≠ nv = 1)",
    "JointModelRevoluteUnboundedUnaligned": "a continuous joint (nq = 2 ≠ nv = 1)",
    "JointModelFreeFlyer": "a free-flyer (floating) joint",
    "JointModelPlanar": "a planar joint",
    "JointModelSpherical": "a spherical joint",
    "JointModelSphericalZYX": "a spherical (ZYX) joint",
    "JointModelTranslation": "a translation joint",
}


# ------------------------------------------------------------------------------ the model
@dataclass(frozen=True)
class Link:
    """One joint of the tree and the body it carries, read from the Pinocchio model.

    Attributes:
        index: the joint index in the model (1-based; 0 is the universe).
        name: the joint name.
        kind: ``"revolute"`` or ``"prismatic"``.
        axis: unit joint axis in the joint frame, shape (3,).
        parent: index of the parent joint (0 for the universe).
        iq: index of the joint coordinate in q (and v).
        rotation: rotation of the joint placement in the parent joint frame, shape (3, 3).
        translation: translation of the joint placement [m], shape (3,).
        mass: body mass [kg].
        lever: centre of mass in the joint frame [m], shape (3,).
        inertia: rotational inertia about the centre of mass, joint-frame axes [kg m²], (3, 3).
    """

    index: int
    name: str
    kind: str
    axis: np.ndarray
    parent: int
    iq: int
    rotation: np.ndarray
    translation: np.ndarray
    mass: float
    lever: np.ndarray
    inertia: np.ndarray


def links(robot: Robot, max_joints: int | None = DEFAULT_MAX_JOINTS) -> tuple[Link, ...]:
    """The joints of ``robot`` in model order, checked for :func:`derive` and :mod:`.poe`.

    Raises:
        InputError: ``robot`` is not a Robot, has a joint with more or other than one
            revolute or prismatic coordinate (the message names the joint and its type), or
            has more than ``max_joints`` joints (``None``: no limit).
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (pinarm.load(name))", type(robot).__name__)
    model = robot.model
    out = []
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        kind_name = joint.shortname()
        name = model.names[jid]
        if kind_name not in _AXES:
            what = _WHAT.get(kind_name, f"a joint with nq = {joint.nq}, nv = {joint.nv}")
            raise InputError(
                "robot",
                "revolute or prismatic joints with one coordinate each "
                "(RX/RY/RZ/PX/PY/PZ, RevoluteUnaligned, PrismaticUnaligned)",
                f"joint {name!r} ({kind_name}: {what}) in robot {robot.name!r}",
                "symbolic derivation supports fixed-base trees of 1-DOF joints only",
            )
        kind, fixed_axis = _AXES[kind_name]
        axis = np.array(joint.extract().axis if fixed_axis is None else fixed_axis, dtype=float)
        placement = model.jointPlacements[jid]
        inertia = model.inertias[jid]
        out.append(
            Link(
                index=jid,
                name=name,
                kind=kind,
                axis=axis / np.linalg.norm(axis),
                parent=int(model.parents[jid]),
                iq=int(model.idx_qs[jid]),
                rotation=np.array(placement.rotation),
                translation=np.array(placement.translation),
                mass=float(inertia.mass),
                lever=np.array(inertia.lever),
                inertia=np.array(inertia.inertia),
            )
        )
    if not out:
        raise InputError("robot", "at least one joint", f"{robot.name} with no joints")
    if max_joints is not None and len(out) > max_joints:
        raise InputError(
            "robot",
            f"at most max_joints={max_joints} joints for a symbolic derivation",
            f"{robot.name} with {len(out)} joints",
            "the cost grows steeply with the number of joints; pass max_joints=... to try "
            "anyway, or use Pinocchio's numerical algorithms (robot.M, robot.C, robot.g)",
        )
    return tuple(out)


def model_digest(robot: Robot) -> str:
    """SHA-256 of everything :func:`derive` reads from ``robot``'s model (joints, numbers)."""
    h = hashlib.sha256()
    for link in links(robot, max_joints=None):
        h.update(f"{link.index} {link.name} {link.kind} {link.parent} {link.iq}|".encode())
        for arr in (link.axis, link.rotation, link.translation, link.lever, link.inertia):
            h.update(np.ascontiguousarray(arr, dtype=np.float64).tobytes())
        h.update(np.float64(link.mass).tobytes())
    h.update(np.asarray(robot.gravity, dtype=np.float64).tobytes())
    return h.hexdigest()


def _snap(x: float) -> sp.Rational:
    for value in (0, 1, -1, sp.Rational(1, 2), -sp.Rational(1, 2)):
        if abs(x - float(value)) <= SNAP_TOLERANCE:
            return sp.Integer(value) if value in (0, 1, -1) else value
    return exact_rational(x)


def trig_polynomial(expr: sp.Expr, q: Sequence[sp.Symbol]) -> sp.Expr:
    """The canonical form of a polynomial in sin q_i, cos q_i (and anything else).

    ``expr`` is expanded (``expand_trig`` splits sin(q1 + q2) and friends), sin q_i and cos q_i
    become polynomial variables, every sin² q_i becomes 1 − cos² q_i, and the result is written
    back in sin and cos. Two such expressions are equal as functions iff their canonical forms
    are equal, so ``trig_polynomial(a - b, q) == 0`` decides ``a == b``.
    """
    expr = sp.sympify(expr)
    for _ in range(8):  # expand_trig of cos(2 (a + b)) leaves cos(a + b): repeat to a fixpoint
        expanded = sp.expand(sp.expand_trig(expr))
        if expanded == expr:
            break
        expr = expanded
    s = [sp.Dummy(f"s{i}") for i in range(len(q))]
    c = [sp.Dummy(f"c{i}") for i in range(len(q))]
    trig = {}
    for qi, si, ci in zip(q, s, c, strict=True):
        trig[sp.sin(qi)] = si
        trig[sp.cos(qi)] = ci
    expr = sp.expand(expr.xreplace(trig))
    if expr == 0:
        return sp.Integer(0)
    others = sorted(expr.free_symbols - set(s) - set(c), key=lambda x: x.name)
    gens = [*s, *c, *others]
    poly = sp.Poly(expr, *gens)
    n = len(q)
    out = sp.Integer(0)
    for monom, coeff in poly.terms():
        term = coeff
        for i, e in enumerate(monom):
            if i < n:
                term *= s[i] ** (e % 2) * (1 - c[i] ** 2) ** (e // 2)
            else:
                term *= gens[i] ** e
        out += term
    out = sp.expand(out)
    back = {si: sp.sin(qi) for si, qi in zip(s, q, strict=True)}
    back.update({ci: sp.cos(qi) for ci, qi in zip(c, q, strict=True)})
    return out.xreplace(back)


def is_zero(expr: sp.Expr, q: Sequence[sp.Symbol]) -> bool:
    """Whether ``expr``, a polynomial in sin q_i, cos q_i and other symbols, is identically 0."""
    return trig_polynomial(expr, q) == 0


class _Ring:
    """The polynomial ring of the derivation and its sin² = 1 − cos² reduction."""

    def __init__(self, kinds: Sequence[str], parameters: Sequence[sp.Symbol]) -> None:
        n = len(kinds)
        self.kinds = tuple(kinds)
        self.q = tuple(sp.Symbol(f"q{i + 1}") for i in range(n))
        self.qd = tuple(sp.Symbol(f"qd{i + 1}") for i in range(n))
        self.qdd = tuple(sp.Symbol(f"qdd{i + 1}") for i in range(n))
        coordinate: list[sp.Symbol] = []
        self._trig: dict[sp.Symbol, sp.Expr] = {}
        for i, kind in enumerate(kinds):
            if kind == "revolute":
                s, c = sp.Dummy(f"s{i + 1}"), sp.Dummy(f"c{i + 1}")
                coordinate += [s, c]
                self._trig[s] = sp.sin(self.q[i])
                self._trig[c] = sp.cos(self.q[i])
            else:
                coordinate.append(self.q[i])
        self.symbols = [*coordinate, *self.qd, *self.qdd, *parameters]
        self.R, *gens = ring(self.symbols, QQ)
        self.gen = dict(zip(self.symbols, gens, strict=True))
        position = {s: k for k, s in enumerate(self.symbols)}
        self._pairs: list[tuple[int, int]] = []  # (sin, cos) generator positions
        self._sin: list[Any] = []
        self._cos: list[Any] = []
        self._qgen: list[Any] = []
        k = 0
        for i, kind in enumerate(kinds):
            if kind == "revolute":
                s, c = coordinate[k], coordinate[k + 1]
                k += 2
                self._pairs.append((position[s], position[c]))
                self._sin.append(self.gen[s])
                self._cos.append(self.gen[c])
                self._qgen.append(None)
            else:
                k += 1
                self._sin.append(None)
                self._cos.append(None)
                self._qgen.append(self.gen[self.q[i]])
        self._one_minus_c2 = {c: self.R.one - self.R.gens[c] ** 2 for _, c in self._pairs}

    def const(self, x: Any) -> PolyElement:
        x = sp.Rational(x)
        return self.R.ground_new(QQ(int(x.p), int(x.q)))

    def element(self, x: sp.Expr) -> PolyElement:
        """A product of a rational and at most one parameter symbol, as a ring element."""
        if isinstance(x, sp.Rational):
            return self.const(x)
        coeff, rest = x.as_coeff_Mul()
        return self.const(coeff) * self.gen[rest]

    def sin(self, i: int) -> PolyElement:
        return self._sin[i]

    def cos(self, i: int) -> PolyElement:
        return self._cos[i]

    def coordinate(self, i: int) -> PolyElement:
        return self._qgen[i]

    def reduce(self, p: PolyElement) -> PolyElement:
        """p with every sin² q_i replaced by 1 − cos² q_i (the canonical remainder)."""
        pairs = self._pairs
        if not pairs or all(m[s] < 2 for m in p for s, _ in pairs):
            return p
        R = self.R
        out = R.zero
        for monom, coeff in p.items():
            exps = list(monom)
            factor = R.one
            for s, c in pairs:
                e = exps[s]
                if e >= 2:
                    exps[s] = e % 2
                    factor *= self._one_minus_c2[c] ** (e // 2)
            out += R({tuple(exps): coeff}) * factor
        return out

    def diff_q(self, p: PolyElement, i: int) -> PolyElement:
        """∂p/∂q_i (chain rule through sin q_i and cos q_i), reduced."""
        if self.kinds[i] == "prismatic":
            return p.diff(self._qgen[i])
        s, c = self._sin[i], self._cos[i]
        return self.reduce(p.diff(s) * c - p.diff(c) * s)

    def to_expr(self, p: PolyElement) -> sp.Expr:
        return p.as_expr(*self.symbols).xreplace(self._trig)


def _matvec(A: list[list[PolyElement]], x: list[PolyElement]) -> list[PolyElement]:
    return [A[r][0] * x[0] + A[r][1] * x[1] + A[r][2] * x[2] for r in range(3)]


def _matTvec(A: list[list[PolyElement]], x: list[PolyElement]) -> list[PolyElement]:
    return [A[0][r] * x[0] + A[1][r] * x[1] + A[2][r] * x[2] for r in range(3)]


def _matmul(A: list[list[PolyElement]], B: list[list[PolyElement]]) -> list[list[PolyElement]]:
    return [
        [A[r][0] * B[0][c] + A[r][1] * B[1][c] + A[r][2] * B[2][c] for c in range(3)]
        for r in range(3)
    ]


def _dot(a: list[PolyElement], b: list[PolyElement]) -> PolyElement:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: list[PolyElement], b: list[PolyElement]) -> list[PolyElement]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


# ------------------------------------------------------------------------------ derivation
@dataclass
class _Parameters:
    """Link numbers as ring elements: rationals, or symbols with recorded values."""

    numeric: bool
    structural_zeros: bool
    symbols: list[sp.Symbol] = field(default_factory=list)
    values: dict[sp.Symbol, float] = field(default_factory=dict)

    def entry(self, name: str, value: float) -> sp.Expr:
        if self.numeric or (self.structural_zeros and value == 0.0):
            return exact_rational(value)
        s = sp.Symbol(name)
        if s not in self.values:
            self.symbols.append(s)
            self.values[s] = float(value)
        return s


def _link_parameters(chain: Sequence[Link], gravity: np.ndarray, numeric: bool, zeros: bool):
    params = _Parameters(numeric, zeros)
    table = []
    for link in chain:
        i = link.index
        mass = params.entry(f"m{i}", link.mass)
        lever = [params.entry(f"c{i}{a}", link.lever[k]) for k, a in enumerate("xyz")]
        inertia = [[sp.Integer(0)] * 3 for _ in range(3)]
        for r, c, name in (
            (0, 0, "xx"),
            (0, 1, "xy"),
            (0, 2, "xz"),
            (1, 1, "yy"),
            (1, 2, "yz"),
            (2, 2, "zz"),
        ):
            value = 0.5 * (link.inertia[r, c] + link.inertia[c, r])
            inertia[r][c] = inertia[c][r] = params.entry(f"I{i}{name}", value)
        translation = [params.entry(f"d{i}{a}", link.translation[k]) for k, a in enumerate("xyz")]
        table.append((mass, lever, inertia, translation))
    magnitude = float(np.linalg.norm(gravity))
    if magnitude == 0.0:
        g_vec: list[sp.Expr] = [sp.Integer(0)] * 3
    elif numeric:
        g_vec = [exact_rational(x) for x in gravity]
    else:
        g0 = params.entry("g0", magnitude)
        g_vec = [_snap(x / magnitude) * g0 for x in gravity]
    return params, table, g_vec


def _rotation(ring_: _Ring, link: Link, i: int) -> list[list[PolyElement]]:
    """Rotation of the joint motion about the axis by q_i (Rodrigues), as ring elements."""
    R = ring_.R
    if link.kind == "prismatic":
        return [[R.one if r == c else R.zero for c in range(3)] for r in range(3)]
    a = [_snap(x) for x in link.axis]
    s, c = ring_.sin(i), ring_.cos(i)
    K = [[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]]
    K2 = sp.Matrix(K) * sp.Matrix(K)
    out = []
    for r in range(3):
        row = []
        for col in range(3):
            entry = ring_.const(1 if r == col else 0) + ring_.const(K[r][col]) * s
            entry += ring_.const(K2[r, col]) * (R.one - c)
            row.append(entry)
        out.append(row)
    return out


def derive(
    robot: Robot,
    *,
    numeric: bool = True,
    simplify: bool = True,
    max_joints: int | None = DEFAULT_MAX_JOINTS,
    structural_zeros: bool = True,
    simplify_budget: float = 30.0,
    memo: bool = True,
) -> Derivation:
    """The symbolic dynamics of ``robot``: M, Christoffel symbols, C, g, T, V, equations.

    Args:
        robot: a :class:`pinarm.Robot` whose joints are revolute or prismatic (one coordinate).
        numeric: substitute the robot's link numbers (exact rationals); ``False`` keeps them
            as symbols ``m1, c1x, ..., I1xx, ..., d2x, ..., g0`` (see the module docstring).
        simplify: rewrite the entries into shorter trigonometric forms (bounded by
            :data:`TRIGSIMP_MAX_OPS` and ``simplify_budget``); ``False`` keeps the expanded
            canonical form (exact either way).
        max_joints: refuse robots with more joints (``None``: no limit).
        structural_zeros: with ``numeric=False``, parameters equal to 0 stay 0.
        simplify_budget: wall time [s] after which simplification stops; the entries not
            reached yet keep the canonical form (``Derivation.simplified`` is then False).
        memo: reuse an earlier derivation of the same model and options in this process
            (its ``seconds`` is the time that derivation took).

    Returns:
        a :class:`Derivation`; its ``seconds`` is the wall time taken.

    Raises:
        InputError: an unsupported joint (named in the message) or too many joints.
    """
    chain = links(robot, max_joints)
    key = (
        robot.name,
        model_digest(robot),
        bool(numeric),
        bool(simplify),
        bool(structural_zeros),
        float(simplify_budget),
    )
    if memo and key in _MEMO:
        return _MEMO[key]
    result = _derive(
        robot.name,
        chain,
        robot.gravity,
        bool(numeric),
        bool(simplify),
        bool(structural_zeros),
        float(simplify_budget),
    )
    if memo:
        if len(_MEMO) >= 32:
            _MEMO.pop(next(iter(_MEMO)))
        _MEMO[key] = result
    return result


_MEMO: dict[tuple[Any, ...], Derivation] = {}


def _derive(
    name: str,
    chain: tuple[Link, ...],
    gravity: np.ndarray,
    numeric: bool,
    simplify: bool,
    structural_zeros: bool,
    budget: float,
) -> Derivation:
    start = time.perf_counter()
    n = len(chain)
    order = sorted(range(n), key=lambda k: chain[k].iq)  # q order
    coordinate_of = {chain[k].index: order.index(k) for k in range(n)}
    kinds = [chain[k].kind for k in order]
    params, table, g_vec = _link_parameters(chain, gravity, numeric, structural_zeros)
    rg = _Ring(kinds, params.symbols)
    R = rg.R
    zero3 = [R.zero] * 3

    # per joint: Jω, Jv of the joint-frame origin (joint-frame coordinates, 3 rows × n columns
    # as lists of ring elements), gravity in the joint frame, gravity · origin
    frames: dict[int, tuple[list[list[PolyElement]], list[list[PolyElement]], list, PolyElement]]
    frames = {
        0: (
            [list(zero3) for _ in range(n)],
            [list(zero3) for _ in range(n)],
            [rg.element(x) for x in g_vec],
            R.zero,
        )
    }
    T2 = R.zero  # 2 T
    V = R.zero
    M = [[R.zero] * n for _ in range(n)]
    for k, link in enumerate(chain):
        i = coordinate_of[link.index]
        mass, lever, inertia, translation = table[k]
        Jw_p, Jv_p, grav_p, height_p = frames[link.parent]
        Rp = [[rg.const(_snap(link.rotation[r, c])) for c in range(3)] for r in range(3)]
        Rj = _rotation(rg, link, i)
        p = [rg.element(x) for x in translation]
        axis = [rg.const(_snap(x)) for x in link.axis]
        if link.kind == "prismatic":  # origin moves along Rp · axis by q_i
            offset = _matvec(Rp, axis)
            p = [p[r] + offset[r] * rg.coordinate(i) for r in range(3)]
            Rrel = Rp
        else:
            Rrel = [[rg.reduce(x) for x in row] for row in _matmul(Rp, Rj)]
        Jw: list[list[PolyElement]] = []  # columns
        Jv: list[list[PolyElement]] = []
        for col in range(n):
            w = Jw_p[col]
            v = [a + b for a, b in zip(Jv_p[col], _cross(w, p), strict=True)]
            w = [rg.reduce(x) for x in _matTvec(Rrel, w)]
            v = [rg.reduce(x) for x in _matTvec(Rrel, v)]
            if col == i:
                if link.kind == "revolute":
                    w = [a + b for a, b in zip(w, axis, strict=True)]
                else:
                    v = [a + b for a, b in zip(v, axis, strict=True)]
            Jw.append(w)
            Jv.append(v)
        grav = [rg.reduce(x) for x in _matTvec(Rrel, grav_p)]
        height = rg.reduce(height_p + _dot(grav_p, p))
        frames[link.index] = (Jw, Jv, grav, height)
        # the body: centre of mass velocity and energies
        m = rg.element(mass)
        c = [rg.element(x) for x in lever]
        inertia_r = [[rg.element(x) for x in row] for row in inertia]
        Jc = [[a + b for a, b in zip(Jv[col], _cross(Jw[col], c), strict=True)] for col in range(n)]
        active = [col for col in range(n) if any(Jw[col]) or any(Jc[col])]
        if m:
            for a_ in active:
                for b_ in active:
                    if b_ < a_:
                        continue
                    M[a_][b_] += m * _dot(Jc[a_], Jc[b_])
        if any(any(row) for row in inertia_r):
            IJ = {col: _matvec(inertia_r, Jw[col]) for col in active}
            for a_ in active:
                for b_ in active:
                    if b_ < a_:
                        continue
                    M[a_][b_] += _dot(Jw[a_], IJ[b_])
        if m and any(grav):
            V -= m * (height + _dot(grav, c))
    for a_ in range(n):
        for b_ in range(a_, n):
            M[a_][b_] = rg.reduce(M[a_][b_])
            M[b_][a_] = M[a_][b_]
    V = rg.reduce(V)
    qd = [rg.gen[s] for s in rg.qd]
    qdd = [rg.gen[s] for s in rg.qdd]
    for a_ in range(n):
        for b_ in range(n):
            T2 += M[a_][b_] * qd[a_] * qd[b_]
    T = T2 * rg.const(sp.Rational(1, 2))
    # Christoffel symbols and C
    dM = [[[rg.diff_q(M[a_][b_], k) for b_ in range(n)] for a_ in range(n)] for k in range(n)]
    gamma = [
        [
            [
                (dM[k][i][j] + dM[j][i][k] - dM[i][k][j]) * rg.const(sp.Rational(1, 2))
                for k in range(n)
            ]
            for j in range(n)
        ]
        for i in range(n)
    ]
    C = [
        [sum((gamma[i][j][k] * qd[k] for k in range(n)), R.zero) for j in range(n)]
        for i in range(n)
    ]
    g = [rg.diff_q(V, i) for i in range(n)]
    # Euler–Lagrange, from L = T − V on its own
    L = T - V
    lhs = []
    for i in range(n):
        p_i = L.diff(qd[i])
        ddt = sum((rg.diff_q(p_i, k) * qd[k] + p_i.diff(qd[k]) * qdd[k] for k in range(n)), R.zero)
        lhs.append(rg.reduce(ddt - rg.diff_q(L, i)))

    tidy = _Tidy(rg, simplify, time.perf_counter() + budget)
    to = rg.to_expr
    # most wanted first, in case the simplification budget runs out
    M_e = sp.ImmutableMatrix(n, n, lambda a_, b_: tidy(to(M[a_][b_])))
    g_e = sp.ImmutableMatrix(n, 1, lambda a_, _: tidy(to(g[a_])))
    V_e, T_e = tidy(to(V)), tidy(to(T))
    C_e = sp.ImmutableMatrix(n, n, lambda a_, b_: tidy(to(C[a_][b_])))
    gamma_e = sp.ImmutableDenseNDimArray(
        [tidy(to(gamma[i][j][k])) for i in range(n) for j in range(n) for k in range(n)], (n, n, n)
    )
    tau = tuple(sp.Symbol(f"tau{i + 1}") for i in range(n))
    equations = tuple(sp.Eq(tidy(to(lhs[i])), tau[i]) for i in range(n))
    names = tuple(chain[k].name for k in order)
    return Derivation(
        robot=name,
        joints=names,
        kinds=tuple(kinds),
        q=rg.q,
        qd=rg.qd,
        qdd=rg.qdd,
        tau=tau,
        M=M_e,
        C=C_e,
        christoffel=gamma_e,
        g=g_e,
        T=T_e,
        V=V_e,
        equations=equations,
        parameters=dict(params.values),
        numeric=numeric,
        gravity=(float(gravity[0]), float(gravity[1]), float(gravity[2])),
        seconds=time.perf_counter() - start,
        simplified=simplify and not tidy.ran_out,
    )


class _Tidy:
    """Display simplification of canonical-form entries, bounded in time.

    An entry is split into its coefficients with respect to the symbols other than q (link
    parameters, q̇, q̈, prismatic coordinates); each coefficient, a polynomial in sin q_i and
    cos q_i with at most :data:`TRIGSIMP_MAX_OPS` operations, is replaced by the shortest of
    itself, sympy's ``TR10i`` (sums of products into sin/cos of sums) and ``fu``; the result is
    passed through ``factor_terms``. Past the deadline entries are returned unchanged.
    """

    def __init__(self, rg: _Ring, enabled: bool, deadline: float) -> None:
        self.q = set(rg.q)
        self.enabled = enabled
        self.deadline = deadline
        self.ran_out = False
        self._done: dict[sp.Expr, sp.Expr] = {}

    def __call__(self, expr: sp.Expr) -> sp.Expr:
        if expr not in self._done:
            self._done[expr] = self._tidy(expr)
        return self._done[expr]

    def _tidy(self, expr: sp.Expr) -> sp.Expr:
        if not self.enabled or expr.is_number or not expr.has(sp.sin, sp.cos):
            return expr if expr.is_number or not self.enabled else sp.factor_terms(expr)
        if time.perf_counter() > self.deadline:
            self.ran_out = True
            return expr
        gens = sorted(expr.free_symbols - self.q, key=lambda x: x.name)
        if not gens:
            return self._shortest(expr)
        out = sp.Integer(0)
        for monom, coeff in sp.Poly(expr, *gens).terms():
            out += self._shortest(coeff) * sp.Mul(*[x**e for x, e in zip(gens, monom, strict=True)])
        return sp.factor_terms(out)

    @staticmethod
    def _shortest(coeff: sp.Expr) -> sp.Expr:
        if coeff.is_number or not coeff.has(sp.sin, sp.cos):
            return coeff
        if sp.count_ops(coeff) > TRIGSIMP_MAX_OPS:
            return coeff
        candidates = [coeff, TR10i(coeff), fu(coeff)]
        return min(candidates, key=sp.count_ops)
