"""The product-of-exponentials route to M(q) and C(q, q̇): MLS §3.3, Proposition 4.3.

A third way to the dynamics, independent of Pinocchio's algorithms and of the symbolic
derivation: the joint twists ξ_i (base frame, q = 0), the link frames g_sl_i(0) (at the centre of
mass, axes of the joint frame) and the link generalized inertias ℳ_i = diag(m_i I, 𝓘_i) are read
from the Pinocchio model (only its data: ``jointPlacements``, joint axes, ``inertias``), and

    A_lj = Ad⁻¹(e^{ξ̂_{j+1} θ_{j+1}} ⋯ e^{ξ̂_l θ_l})   (l ≥ j, along the chain; I for l = j)  (4.27)
    ℳ'_l = Ad_{g_sl_l(0)⁻¹}ᵀ ℳ_l Ad_{g_sl_l(0)⁻¹}                                          (4.28)
    M_ij = Σ_{l ≥ max(i, j)} ξ_iᵀ A_liᵀ ℳ'_l A_lj ξ_j                                        (4.29)
    ∂M_ij/∂θ_k = Σ_l ([A_ki ξ_i, ξ_k]ᵀ A_lkᵀ ℳ'_l A_lj ξ_j
                      + ξ_iᵀ A_liᵀ ℳ'_l A_lk [A_kj ξ_j, ξ_k])                             (4.30)

with C_ij = ½ Σ_k (∂M_ij/∂θ_k + ∂M_ik/∂θ_j − ∂M_kj/∂θ_i) θ̇_k (eq. (4.23)). For a tree
"l ≥ j" means "joint j is on the path from the base to joint l"; a serial chain gives the book's
sums. The derivative term of (4.30) for a pair (l, j) is taken only where k lies on the path
strictly after j up to l (elsewhere ∂(A_lj ξ_j)/∂θ_k = 0, as in the proof of Prop. 4.3).

Twists are ξ = (v, ω) as in MLS (linear part first). The SE(3) helpers (hat maps, the exponential
of a twist by MLS eq. (2.36), Ad, the Lie bracket of eq. (4.26)) are written here with numpy;
``pinocchio.exp6``, ``SE3.action`` and ``crba`` are not used, so that this route checks
Pinocchio's rather than repeating it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.robot import Robot
from pinarm.symbolic.derive import links
from pinarm.validation import vector

__all__ = [
    "PoEModel",
    "adjoint",
    "bracket",
    "hat",
    "inverse",
    "poe_mass_matrix",
    "poe_model",
    "twist_exp",
]


# ------------------------------------------------------------------------- SE(3) helpers
def hat(w: np.ndarray) -> NDArray[np.float64]:
    """ŵ, the 3 × 3 skew matrix with ŵ x = w × x."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def twist_exp(xi: np.ndarray, theta: float) -> NDArray[np.float64]:
    """e^{ξ̂ θ} as a 4 × 4 homogeneous matrix, ξ = (v, ω) with |ω| = 1 or ω = 0 (MLS eq. 2.36)."""
    v, w = xi[:3], xi[3:]
    g = np.eye(4)
    if np.allclose(w, 0.0):
        g[:3, 3] = v * theta
        return g
    W = hat(w)
    R = np.eye(3) + np.sin(theta) * W + (1.0 - np.cos(theta)) * (W @ W)  # Rodrigues
    g[:3, :3] = R
    g[:3, 3] = (np.eye(3) - R) @ np.cross(w, v) + w * (w @ v) * theta
    return g


def inverse(g: np.ndarray) -> NDArray[np.float64]:
    """g⁻¹ of a homogeneous matrix: (Rᵀ, −Rᵀ p)."""
    out = np.eye(4)
    R = g[:3, :3]
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ g[:3, 3]
    return out


def adjoint(g: np.ndarray) -> NDArray[np.float64]:
    """Ad_g = [[R, p̂ R], [0, R]] (6 × 6), acting on twists (v, ω)."""
    R, p = g[:3, :3], g[:3, 3]
    out = np.zeros((6, 6))
    out[:3, :3] = R
    out[:3, 3:] = hat(p) @ R
    out[3:, 3:] = R
    return out


def bracket(a: np.ndarray, b: np.ndarray) -> NDArray[np.float64]:
    """The Lie bracket [a, b] = (ξ̂_a ξ̂_b − ξ̂_b ξ̂_a)^∨ of two twists (MLS eq. (4.26))."""
    va, wa, vb, wb = a[:3], a[3:], b[:3], b[3:]
    return np.concatenate((np.cross(wa, vb) - np.cross(wb, va), np.cross(wa, wb)))


# ------------------------------------------------------------------------------ the model
@dataclass(frozen=True)
class PoEModel:
    """The product-of-exponentials description of an open chain (or tree), in q order.

    Attributes:
        joints: joint names.
        twists: ξ_i = (v, ω) in the base frame at q = 0, shape (n, 6).
        link_frames: g_sl_i(0), the link frames at the centres of mass, shape (n, 4, 4).
        link_inertias: ℳ_i = diag(m_i I, 𝓘_i) in the link frames, shape (n, 6, 6).
        paths: per joint, the joints from the base to it (itself last), as q indices.
    """

    joints: tuple[str, ...]
    twists: np.ndarray
    link_frames: np.ndarray
    link_inertias: np.ndarray
    paths: tuple[tuple[int, ...], ...]

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def transformed_inertias(self) -> NDArray[np.float64]:
        """ℳ'_i = Ad_{g_sl_i(0)⁻¹}ᵀ ℳ_i Ad_{g_sl_i(0)⁻¹} (eq. (4.28)), shape (n, 6, 6)."""
        out = np.empty_like(self.link_inertias)
        for i in range(self.n):
            Ad = adjoint(inverse(self.link_frames[i]))
            out[i] = Ad.T @ self.link_inertias[i] @ Ad
        return out

    def _adjoints(self, q: np.ndarray) -> dict[tuple[int, int], np.ndarray]:
        """A_lj of eq. (4.27) for every l and every j on the path of l."""
        exps = [twist_exp(self.twists[j], q[j]) for j in range(self.n)]
        out = {}
        for b, path in enumerate(self.paths):
            g = np.eye(4)
            out[(b, b)] = np.eye(6)
            for pos in range(len(path) - 1, 0, -1):  # j = path[pos - 1]: product after j to l
                g = exps[path[pos]] @ g
                out[(b, path[pos - 1])] = adjoint(inverse(g))
        return out

    def M(self, q: ArrayLike) -> NDArray[np.float64]:
        """M(q) by eq. (4.29), shape (n, n)."""
        q = vector(q, self.n, "q")
        A = self._adjoints(q)
        Mp = self.transformed_inertias
        out = np.zeros((self.n, self.n))
        for b, path in enumerate(self.paths):
            cols = {j: A[(b, j)] @ self.twists[j] for j in path}
            for i in path:
                for j in path:
                    out[i, j] += cols[i] @ Mp[b] @ cols[j]
        return out

    def dM(self, q: ArrayLike) -> NDArray[np.float64]:
        """∂M_ij/∂θ_k by eq. (4.30), shape (n, n, n) indexed [k, i, j]."""
        q = vector(q, self.n, "q")
        A = self._adjoints(q)
        Mp = self.transformed_inertias
        n = self.n
        out = np.zeros((n, n, n))
        for b, path in enumerate(self.paths):
            cols = {j: A[(b, j)] @ self.twists[j] for j in path}
            for k in path:
                after_k = path[: path.index(k)]  # the j for which k lies strictly after j
                # ∂(A_lj ξ_j)/∂θ_k = A_lk [A_kj ξ_j, ξ_k]
                d = {
                    j: A[(b, k)] @ bracket(A[(k, j)] @ self.twists[j], self.twists[k])
                    for j in after_k
                }
                for i in path:
                    for j in path:
                        value = 0.0
                        if i in d:
                            value += d[i] @ Mp[b] @ cols[j]
                        if j in d:
                            value += cols[i] @ Mp[b] @ d[j]
                        out[k, i, j] += value
        return out

    def C(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """C(q, v) of eq. (4.23) from the derivatives (4.30), shape (n, n)."""
        v = vector(v, self.n, "v")
        dM = self.dM(q)
        # Γ_ijk = ½ (∂_k M_ij + ∂_j M_ik − ∂_i M_kj)
        gamma = 0.5 * (
            np.einsum("kij->ijk", dM) + np.einsum("jik->ijk", dM) - np.einsum("ikj->ijk", dM)
        )
        return gamma @ v


def poe_model(robot: Robot) -> PoEModel:
    """The :class:`PoEModel` of ``robot`` (revolute and prismatic joints only).

    Raises:
        InputError: an unsupported joint (see :func:`pinarm.symbolic.derive.links`).
    """
    chain = links(robot, max_joints=None)
    n = len(chain)
    order = sorted(range(n), key=lambda k: chain[k].iq)
    position = {chain[k].index: rank for rank, k in enumerate(order)}
    frames = {0: np.eye(4)}
    twists = np.zeros((n, 6))
    link_frames = np.zeros((n, 4, 4))
    inertias = np.zeros((n, 6, 6))
    paths: list[tuple[int, ...]] = [()] * n
    for link in chain:  # parents come first in Pinocchio's order
        X = np.eye(4)
        X[:3, :3] = link.rotation
        X[:3, 3] = link.translation
        g0 = frames[link.parent] @ X
        frames[link.index] = g0
        i = position[link.index]
        axis = g0[:3, :3] @ link.axis
        if link.kind == "revolute":
            twists[i] = np.concatenate((-np.cross(axis, g0[:3, 3]), axis))
        else:
            twists[i] = np.concatenate((axis, np.zeros(3)))
        com = np.eye(4)
        com[:3, 3] = link.lever
        link_frames[i] = g0 @ com
        inertias[i, :3, :3] = link.mass * np.eye(3)
        inertias[i, 3:, 3:] = link.inertia
        parent_path = paths[position[link.parent]] if link.parent else ()
        paths[i] = (*parent_path, i)
    return PoEModel(
        joints=tuple(chain[k].name for k in order),
        twists=twists,
        link_frames=link_frames,
        link_inertias=inertias,
        paths=tuple(paths),
    )


def poe_mass_matrix(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """M(q) of ``robot`` by MLS Proposition 4.3 (eq. (4.29)), shape (nv, nv)."""
    return poe_model(robot).M(q)
