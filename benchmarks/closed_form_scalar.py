"""The closed forms of pinarm.closed_form written with scalar ``math`` operations, for timing.

One function per bundled robot, ``<robot>(p, gravity) -> Kernels``, from the same formulas as
the robot's module in :mod:`pinarm.closed_form` (same parameters ``p`` = ``robot.parameters``,
same gravity mapping ``g0 = −gravity[1]`` for the planar arms and ``−gravity[2]`` for the 3-D
robots). Each returns three kernels that use only float arithmetic and ``sin``/``cos`` (``math``'s,
or ``numpy``'s with ``lib=numpy``) on the entries of their arguments (lists or float64 arrays),
with the parameters bound as closure constants, so that the very same source runs in Python,
compiles with ``numba.njit``, and (with ``lib=numpy``, on the columns of (N, n) arrays) evaluates
a batch of states:

* ``rnea(q, v, a)``: τ = M a + C v + g (+ f_e for two_mass_elastic) as a tuple of n floats;
* ``M(q)``: the inertia matrix, row-major, as a tuple of n² floats;
* ``C(q, v)``: the Coriolis matrix of MLS eq. (4.23) (Christoffel form), row-major, n² floats.

``rnea`` never forms M and C: it sums their products with a and v term by term, as one would by
hand. :func:`python_variants` and :func:`numba_variants` wrap the kernels into functions of float64
arrays returning arrays (and, for numba, filling preallocated ones), which
``benchmarks/closed_form.py`` verifies against Pinocchio before timing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import numpy as np

from pinarm.closed_form import g0_along

try:  # a helper shared by several kernels must also be callable from numba-compiled code
    from numba.extending import register_jitable as _shared
except ImportError:  # no numba: the kernels run in Python (and on numpy columns) only

    def _shared(fn: Callable[..., Any]) -> Callable[..., Any]:
        return fn


class Kernels(NamedTuple):
    """The scalar kernels of one robot (see the module docstring)."""

    name: str
    n: int
    rnea: Callable[..., tuple]
    M: Callable[..., tuple]
    C: Callable[..., tuple]
    rigid_rnea: Callable[..., tuple] | None = None


def _planar_g0(gravity: Any, name: str) -> float:
    return g0_along(gravity, axis=1, ignored=(2,), robot=name)


def _spatial_g0(gravity: Any, name: str, ignored: tuple[int, ...] = ()) -> float:
    return g0_along(gravity, axis=2, ignored=ignored, robot=name)


# ------------------------------------------------------------------------ planar 2R arms
def planar_2r_point_mass(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """Notes §7.3: point masses m1 at the elbow, m2 at the tip, gravity along −y.

    The two-bar formulas with each mass at its link's end (r1 = L1, r2 = L2) and no rotational
    inertia: α = (m1 + m2) L1² + m2 L2², β = m2 L1 L2, δ = m2 L2².
    """
    L1, L2, m1, m2 = (float(p[k]) for k in ("L1", "L2", "m1", "m2"))
    g0 = _planar_g0(gravity, "planar_2r_point_mass")
    return _planar_bars("planar_2r_point_mass", m1, m2, L1, L1, L2, 0.0, 0.0, g0, lib)


def _planar_bars(
    name: str,
    m1: float,
    m2: float,
    l1: float,
    r1: float,
    r2: float,
    I1: float,
    I2: float,
    g0: float,
    lib: Any,
) -> Kernels:
    """MLS eq. (4.10)–(4.11) (and exam Ex. 4, eq. (20)): α, β, δ of two bars, gravity −y."""
    cos, sin = lib.cos, lib.sin
    alpha = I1 + I2 + m1 * r1 * r1 + m2 * (l1 * l1 + r2 * r2)
    beta = m2 * l1 * r2
    delta = I2 + m2 * r2 * r2
    g1_0 = (m1 * r1 + m2 * l1) * g0
    g2_0 = m2 * r2 * g0

    def rnea(q, v, a):
        q1 = q[0]
        q2 = q[1]
        v1 = v[0]
        v2 = v[1]
        c2 = cos(q2)
        h = beta * sin(q2)
        m12 = delta + beta * c2
        g2 = g2_0 * cos(q1 + q2)
        t1 = (alpha + 2.0 * beta * c2) * a[0] + m12 * a[1] - h * (2.0 * v1 + v2) * v2
        t2 = m12 * a[0] + delta * a[1] + h * v1 * v1 + g2
        return (t1 + g1_0 * cos(q1) + g2, t2)

    def M(q):
        c2 = cos(q[1])
        m12 = delta + beta * c2
        return (alpha + 2.0 * beta * c2, m12, m12, delta)

    def C(q, v):
        h = beta * sin(q[1])
        v1 = v[0]
        v2 = v[1]
        return (-h * v2, -h * (v1 + v2), h * v1, 0.0)

    return Kernels(name, 2, rnea, M, C)


def planar_2r(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """MLS §2.3: homogeneous bars, Iz = m (l² + w²) / 12 (Example 4.2)."""
    l1, l2, r1, r2, m1, m2, w = (float(p[k]) for k in ("l1", "l2", "r1", "r2", "m1", "m2", "w"))
    I1 = m1 * (l1 * l1 + w * w) / 12.0
    I2 = m2 * (l2 * l2 + w * w) / 12.0
    g0 = _planar_g0(gravity, "planar_2r")
    return _planar_bars("planar_2r", m1, m2, l1, r1, r2, I1, I2, g0, lib)


def pendubot(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """Exam Ex. 4, eq. (20): CoMs at dc1, dc2, inertias I1, I2 about the CoMs."""
    m1, m2, l1, dc1, dc2, I1, I2 = (
        float(p[k]) for k in ("m1", "m2", "l1", "dc1", "dc2", "I1", "I2")
    )
    g0 = _planar_g0(gravity, "pendubot")
    return _planar_bars("pendubot", m1, m2, l1, dc1, dc2, I1, I2, g0, lib)


# ------------------------------------------------------------------------------ elbow 3R
def elbow_3r(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """MLS Example 4.3: M11 of the rotation about z, the 2×2 block of the planar elbow.

    With u = l1 c2 + r2 c23 (the reach of link 3's CoM), A = ½ ∂M11/∂θ2, B = ½ ∂M11/∂θ3 and
    h = m3 l1 r2 s3: C11 = A θ̇2 + B θ̇3, C12 = A θ̇1, C13 = B θ̇1, C21 = −A θ̇1, C31 = −B θ̇1,
    C22 = −h θ̇3, C23 = −h (θ̇2 + θ̇3), C32 = h θ̇2; g = (0, −g0 (m2 r1 c2 + m3 u), −g0 m3 r2 c23).

    The three kernels share two helpers (the trigonometry with u, and M11), which numba
    compiles along with the kernel that calls them.
    """
    cos, sin = lib.cos, lib.sin
    keys = ("l1", "r1", "r2", "m2", "m3", "Iz1", "Ix2", "Iy2", "Iz2", "Ix3", "Iy3", "Iz3")
    l1, r1, r2, m2, m3, Iz1, Ix2, Iy2, Iz2, Ix3, Iy3, Iz3 = (float(p[k]) for k in keys)
    g0 = _spatial_g0(gravity, "elbow_3r")
    d2 = Iy2 - Iz2 - m2 * r1 * r1  # coefficient of s2 c2 in A
    d3 = Iy3 - Iz3  # coefficient of s23 c23 in A and B
    m22_0 = Ix2 + Ix3 + m2 * r1 * r1 + m3 * (l1 * l1 + r2 * r2)
    m33 = Ix3 + m3 * r2 * r2
    k = m3 * l1 * r2

    @_shared
    def reach(q):
        q2 = q[1]
        q23 = q2 + q[2]
        c2 = cos(q2)
        c23 = cos(q23)
        return sin(q2), c2, sin(q23), c23, l1 * c2 + r2 * c23

    @_shared
    def m11(s2, c2, s23, c23, u):
        return (
            Iz1
            + Iy2 * s2 * s2
            + Iz2 * c2 * c2
            + Iy3 * s23 * s23
            + Iz3 * c23 * c23
            + m2 * r1 * r1 * c2 * c2
            + m3 * u * u
        )

    def rnea(q, v, a):
        v1 = v[0]
        v2 = v[1]
        v3 = v[2]
        s2, c2, s23, c23, u = reach(q)
        c3 = cos(q[2])
        h = k * sin(q[2])
        B = d3 * s23 * c23 - m3 * r2 * u * s23
        A = d2 * s2 * c2 + B - m3 * l1 * u * s2
        m23 = m33 + k * c3
        g3 = -g0 * m3 * r2 * c23
        t1 = m11(s2, c2, s23, c23, u) * a[0] + 2.0 * v1 * (A * v2 + B * v3)
        t2 = (m22_0 + 2.0 * k * c3) * a[1] + m23 * a[2] - A * v1 * v1 - h * v3 * (2.0 * v2 + v3)
        t3 = m23 * a[1] + m33 * a[2] - B * v1 * v1 + h * v2 * v2 + g3
        return (t1, t2 - g0 * (m2 * r1 * c2 + m3 * l1 * c2) + g3, t3)

    def M(q):
        c3 = cos(q[2])
        m23 = m33 + k * c3
        return (m11(*reach(q)), 0.0, 0.0, 0.0, m22_0 + 2.0 * k * c3, m23, 0.0, m23, m33)

    def C(q, v):
        s2, c2, s23, c23, u = reach(q)
        B = d3 * s23 * c23 - m3 * r2 * u * s23
        A = d2 * s2 * c2 + B - m3 * l1 * u * s2
        h = k * sin(q[2])
        v1 = v[0]
        v2 = v[1]
        v3 = v[2]
        return (
            A * v2 + B * v3, A * v1, B * v1,
            -A * v1, -h * v3, -h * (v2 + v3),
            -B * v1, h * v2, 0.0,
        )  # fmt: skip

    return Kernels("elbow_3r", 3, rnea, M, C)


# ---------------------------------------------------------------------------------- SCARA
def scara(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """MLS Example 4.4: α, β, γ, δ of the three revolute joints; joint 4 carries m4 along z.

    M = [[α + β + 2γ c2, β + γ c2, δ, 0], [β + γ c2, β, δ, 0], [δ, δ, δ, 0], [0, 0, 0, m4]],
    C11 = −γ s2 θ̇2, C12 = −γ s2 (θ̇1 + θ̇2), C21 = γ s2 θ̇1, g = (0, 0, 0, m4 g0).
    """
    cos, sin = lib.cos, lib.sin
    keys = ("l1", "l2", "r1", "r2", "m1", "m2", "m3", "m4", "Iz1", "Iz2", "Iz3", "Iz4")
    l1, l2, r1, r2, m1, m2, m3, m4, Iz1, Iz2, Iz3, Iz4 = (float(p[k]) for k in keys)
    g0 = _spatial_g0(gravity, "scara")
    alpha = Iz1 + m1 * r1 * r1 + m2 * l1 * l1 + (m3 + m4) * l1 * l1
    beta = Iz2 + Iz3 + Iz4 + m2 * r2 * r2 + (m3 + m4) * l2 * l2
    gamma = l1 * (m2 * r2 + (m3 + m4) * l2)
    delta = Iz3 + Iz4
    g4 = m4 * g0

    def rnea(q, v, a):
        q2 = q[1]
        v1 = v[0]
        v2 = v[1]
        a1 = a[0]
        a2 = a[1]
        a3 = a[2]
        c2 = cos(q2)
        h = gamma * sin(q2)
        m12 = beta + gamma * c2
        m11 = alpha + beta + 2.0 * gamma * c2
        t1 = m11 * a1 + m12 * a2 + delta * a3 - h * (2.0 * v1 + v2) * v2
        t2 = m12 * a1 + beta * a2 + delta * a3 + h * v1 * v1
        return (t1, t2, delta * (a1 + a2 + a3), m4 * a[3] + g4)

    def M(q):
        c2 = cos(q[1])
        m12 = beta + gamma * c2
        return (
            alpha + beta + 2.0 * gamma * c2, m12, delta, 0.0,
            m12, beta, delta, 0.0,
            delta, delta, delta, 0.0,
            0.0, 0.0, 0.0, m4,
        )  # fmt: skip

    def C(q, v):
        h = gamma * sin(q[1])
        v1 = v[0]
        v2 = v[1]
        return (
            -h * v2, -h * (v1 + v2), 0.0, 0.0,
            h * v1, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0,
        )  # fmt: skip

    return Kernels("scara", 4, rnea, M, C)


# ------------------------------------------------------------------------------------ PRR
def prr(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """Exam Ex. 1, M(q) and eqs. (1)–(2): k = m3 dc3 and w = Ic3xx − Ic3yy − m3 dc3².

    M = [[m, −k c2 c3, k s2 s3], [−k c2 c3, Ic2yy + Ic3xx s3² + (Ic3yy + k dc3) c3², 0],
    [k s2 s3, 0, Ic3zz + k dc3]] with m = m1 + m2 + m3; C12 = k (θ̇2 s2 c3 + θ̇3 c2 s3),
    C13 = k (θ̇2 c2 s3 + θ̇3 s2 c3), C22 = w s3 c3 θ̇3, C23 = w s3 c3 θ̇2, C32 = −w s3 c3 θ̇2;
    g = (m g0, −k g0 c2 c3, k g0 s2 s3).
    """
    cos, sin = lib.cos, lib.sin
    keys = ("dc3", "m1", "m2", "m3", "Ic2yy", "Ic3xx", "Ic3yy", "Ic3zz")
    dc3, m1, m2, m3, Iy2, Ix3, Iy3, Iz3 = (float(p[k]) for k in keys)
    g0 = _spatial_g0(gravity, "prr")
    mt = m1 + m2 + m3
    k = m3 * dc3
    iy3 = Iy3 + k * dc3
    m33 = Iz3 + k * dc3
    w = Ix3 - iy3

    def rnea(q, v, a):
        q2 = q[1]
        q3 = q[2]
        v2 = v[1]
        v3 = v[2]
        a1 = a[0]
        s2 = sin(q2)
        c2 = cos(q2)
        s3 = sin(q3)
        c3 = cos(q3)
        kcc = k * c2 * c3
        kss = k * s2 * s3
        wsc = w * s3 * c3
        t1 = (
            mt * (a1 + g0)
            - kcc * a[1]
            + kss * a[2]
            + k * ((v2 * v2 + v3 * v3) * s2 * c3 + 2.0 * v2 * v3 * c2 * s3)
        )
        t2 = -kcc * (a1 + g0) + (Iy2 + Ix3 * s3 * s3 + iy3 * c3 * c3) * a[1] + 2.0 * wsc * v2 * v3
        t3 = kss * (a1 + g0) + m33 * a[2] - wsc * v2 * v2
        return (t1, t2, t3)

    def M(q):
        s2 = sin(q[1])
        c2 = cos(q[1])
        s3 = sin(q[2])
        c3 = cos(q[2])
        m12 = -k * c2 * c3
        m13 = k * s2 * s3
        return (
            mt, m12, m13,
            m12, Iy2 + Ix3 * s3 * s3 + iy3 * c3 * c3, 0.0,
            m13, 0.0, m33,
        )  # fmt: skip

    def C(q, v):
        s2 = sin(q[1])
        c2 = cos(q[1])
        s3 = sin(q[2])
        c3 = cos(q[2])
        v2 = v[1]
        v3 = v[2]
        wsc = w * s3 * c3
        return (
            0.0, k * (v2 * s2 * c3 + v3 * c2 * s3), k * (v2 * c2 * s3 + v3 * s2 * c3),
            0.0, wsc * v3, wsc * v2,
            0.0, -wsc * v2, 0.0,
        )  # fmt: skip

    return Kernels("prr", 3, rnea, M, C)


# ---------------------------------------------------------------------- elastic two-mass
def two_mass_elastic(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """Exam Ex. 3, eqs. (7)–(8): M = diag(B, M), C = 0, g = (0, −M g0), plus f_e.

    ``rnea`` includes the force elements (as robot.rnea and the closed form's rnea do);
    ``rigid_rnea`` is M a + g alone (what pin.rnea computes).
    """
    del lib  # no trigonometry
    B, Mq, K, D, F_theta, F_q = (float(p[k]) for k in ("B", "M", "K", "D", "F_theta", "F_q"))
    g0 = _spatial_g0(gravity, "two_mass_elastic", ignored=(1,))
    gq = -Mq * g0

    def rnea(q, v, a):
        v1 = v[0]
        v2 = v[1]
        f = K * (q[0] - q[1]) + D * (v1 - v2)
        return (B * a[0] + f + F_theta * v1, Mq * a[1] + gq - f + F_q * v2)

    def rigid_rnea(q, v, a):
        return (B * a[0], Mq * a[1] + gq)

    def M(q):
        return (B, 0.0, 0.0, Mq)

    def C(q, v):
        return (0.0, 0.0, 0.0, 0.0)

    return Kernels("two_mass_elastic", 2, rnea, M, C, rigid_rnea)


# -------------------------------------------------------------------- spherical pendulum
def spherical_pendulum(p: Mapping[str, float], gravity: Any, lib: Any = math) -> Kernels:
    """MLS Example 4.1, eq. (4.7), in Pinocchio's order q = (φ, θ).

    M = diag(m l² sθ², m l²); with e = m l² sθ cθ: C = [[e θ̇, e φ̇], [−e φ̇, 0]];
    g = (0, m g0 l sθ).
    """
    cos, sin = lib.cos, lib.sin
    m, length = float(p["m"]), float(p["l"])
    g0 = _spatial_g0(gravity, "spherical_pendulum")
    ml2 = m * length * length
    mgl = m * g0 * length

    def rnea(q, v, a):
        s = sin(q[1])
        e = ml2 * s * cos(q[1])
        vphi = v[0]
        return (ml2 * s * s * a[0] + 2.0 * e * vphi * v[1], ml2 * a[1] - e * vphi * vphi + mgl * s)

    def M(q):
        s = sin(q[1])
        return (ml2 * s * s, 0.0, 0.0, ml2)

    def C(q, v):
        e = ml2 * sin(q[1]) * cos(q[1])
        return (e * v[1], e * v[0], -e * v[0], 0.0)

    return Kernels("spherical_pendulum", 2, rnea, M, C)


#: Robot name -> kernel factory.
FACTORIES: dict[str, Callable[[Mapping[str, float], Any], Kernels]] = {
    "planar_2r_point_mass": planar_2r_point_mass,
    "planar_2r": planar_2r,
    "pendubot": pendubot,
    "elbow_3r": elbow_3r,
    "scara": scara,
    "prr": prr,
    "two_mass_elastic": two_mass_elastic,
    "spherical_pendulum": spherical_pendulum,
}


def for_robot(robot: Any, lib: Any = math) -> Kernels:
    """The kernels of a bundled robot, bound to robot.parameters and robot.gravity.

    ``lib=numpy`` gives the same formulas on arrays: ``rnea(Q.T, V.T, A.T)`` then evaluates
    every state of (N, n) arrays at once (a tuple of n arrays of shape (N,)).
    """
    return FACTORIES[robot.name](robot.parameters, robot.gravity, lib)


def vectorized_rnea(k: Kernels) -> Callable[..., np.ndarray]:
    """(N, n) arrays -> (N, n): the kernel of ``for_robot(robot, numpy)`` on columns."""
    kernel = k.rnea
    stack = np.stack

    def rnea(Q, V, A):
        return stack(kernel(Q.T, V.T, A.T), axis=-1)

    return rnea


# ------------------------------------------------------------------------------ wrappers
class ArrayFunctions(NamedTuple):
    """Functions of float64 arrays: rnea(q, v, a) -> (n,), M(q) -> (n, n), C(q, v) -> (n, n)."""

    rnea: Callable[..., np.ndarray]
    M: Callable[..., np.ndarray]
    C: Callable[..., np.ndarray]
    rigid_rnea: Callable[..., np.ndarray] | None = None


def python_variants(k: Kernels) -> ArrayFunctions:
    """Pure-Python wrappers: the arrays' entries as Python floats in, a new array out."""
    shape = (k.n, k.n)
    M_k, C_k = k.M, k.C
    array = np.array

    def vector(kernel: Callable[..., tuple]) -> Callable[..., np.ndarray]:
        def wrapper(q, v, a):
            return array(kernel(q.tolist(), v.tolist(), a.tolist()))

        return wrapper

    def M(q):
        return array(M_k(q.tolist())).reshape(shape)

    def C(q, v):
        return array(C_k(q.tolist(), v.tolist())).reshape(shape)

    rigid = None if k.rigid_rnea is None else vector(k.rigid_rnea)
    return ArrayFunctions(vector(k.rnea), M, C, rigid)


class NumbaFunctions(NamedTuple):
    """numba-compiled kernels and wrappers of one robot.

    Attributes:
        rnea_tuple: the compiled kernel itself (arrays in, a tuple of floats out).
        rnea, M, C: arrays in, a new array out (what pin.rnea, crba... return).
        rnea_into, M_into, C_into: arrays in, the result written into a preallocated last
            argument (nothing allocated per call).
        rigid_rnea: two_mass_elastic's rigid-body part (arrays in, new array out), or None.
    """

    rnea_tuple: Callable[..., tuple]
    rnea: Callable[..., np.ndarray]
    M: Callable[..., np.ndarray]
    C: Callable[..., np.ndarray]
    rnea_into: Callable[..., None]
    M_into: Callable[..., None]
    C_into: Callable[..., None]
    rigid_rnea: Callable[..., np.ndarray] | None = None
    rigid_rnea_into: Callable[..., None] | None = None


# The compiled wrappers of a kernel of 1 to 3 array arguments: ``new`` returns a new array,
# ``into`` fills a preallocated last argument; written out for each arity and output rank (numba
# compiles star-argument functions into a slower dispatch), with n and shape as constants.
_WRAPPERS = """
def new({args}):
    t = kernel({args})
    out = np.empty(shape)
{store}
    return out


def into({args}, out):
    t = kernel({args})
{store}
"""
_STORE = {
    1: "    for i in range(n):\n        out[i] = t[i]",
    2: "    for i in range(n):\n        for j in range(n):\n            out[i, j] = t[i * n + j]",
}


def compiled_wrappers(
    kernel: Callable[..., tuple], arity: int, ndim: int, n: int, numba: Any
) -> tuple[Callable[..., np.ndarray], Callable[..., None]]:
    """numba-compiled (new, into) around a compiled kernel returning n (ndim 1) or n² floats."""
    source = _WRAPPERS.format(args=", ".join(("q", "v", "a")[:arity]), store=_STORE[ndim])
    namespace: dict[str, Any] = {"kernel": kernel, "np": np, "n": n, "shape": (n,) * ndim}
    exec(compile(source, f"<compiled wrappers/{arity}/{ndim}>", "exec"), namespace)
    return numba.njit(namespace["new"]), numba.njit(namespace["into"])


def numba_variants(k: Kernels, numba: Any) -> NumbaFunctions:
    """Compile the kernels with ``numba.njit`` (closure parameters become constants)."""
    njit, n = numba.njit, k.n
    rnea_k = njit(k.rnea)
    rnea, rnea_into = compiled_wrappers(rnea_k, 3, 1, n, numba)
    M, M_into = compiled_wrappers(njit(k.M), 1, 2, n, numba)
    C, C_into = compiled_wrappers(njit(k.C), 2, 2, n, numba)
    rigid = rigid_into = None
    if k.rigid_rnea is not None:
        rigid, rigid_into = compiled_wrappers(njit(k.rigid_rnea), 3, 1, n, numba)
    return NumbaFunctions(rnea_k, rnea, M, C, rnea_into, M_into, C_into, rigid, rigid_into)


def numba_batch(k: Kernels, numba: Any) -> Callable[..., np.ndarray]:
    """A compiled loop of the rnea kernel over the rows of (N, n) arrays -> (N, n)."""
    kernel = numba.njit(k.rnea)
    n = k.n

    @numba.njit
    def batch(Q, V, A):
        out = np.empty((Q.shape[0], n))
        for row in range(Q.shape[0]):
            t = kernel(Q[row], V[row], A[row])
            for i in range(n):
                out[row, i] = t[i]
        return out

    return batch
