"""Linear state-feedback design on a linearization: controllability, LQR, pole placement.

* :func:`controllability`: the Kalman matrix 𝒞 = [B, AB, …, Aⁿ⁻¹B] (exam Ex. 4), its singular
  values and conditioning, and the dimension of the controllable subspace. That dimension is
  computed by an orthogonal staircase (Krylov) iteration — B's range, then A times the newest
  directions with the found ones projected out (twice), a direction counting when its singular
  value exceeds ``rtol`` ‖A‖₂ (``rtol = 1e-10`` by default) — because the SVD rank of 𝒞 itself
  fails for larger n: its columns grow like ρ(A)ᵏ, and for the Panda (n = 18) σ_max/σ_min of 𝒞
  exceeds 1e21, so the matrix rank (also returned, with a 1e3 σ_max max(n, n m) ε tolerance)
  reads about 4 where the pair is controllable. The PBH test (rank [A − λI, B] at every
  eigenvalue λ of A, singular values above ``rtol`` max(1, σ_max)) is returned as a second
  opinion.
* :func:`lqr`: u = u0 − K (x − x0) minimizing ∫ δxᵀ Q δx + δuᵀ R δu dt, from
  ``scipy.linalg.solve_continuous_are``.
* :func:`place`: K with eig(A − B K) = ``poles``, from ``scipy.signal.place_poles``; an
  uncontrollable pair raises :class:`~pinarm.errors.UncontrollableError`.
* :class:`StateFeedback`: the closed-loop controller ``controller(t, q, v) -> tau`` that applies
  such a gain about an equilibrium (picklable, so that process pools can run it), with the
  batched form ``batch(t, Q, V) -> TAU`` for N states (:func:`pinarm.sim.simulate_batch`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis._arrays import finite, square
from pinarm.analysis.linearize import Linearization
from pinarm.errors import InputError, UncontrollableError
from pinarm.validation import describe, floats, matrix, rows, vector

__all__ = ["LQR", "Controllability", "StateFeedback", "controllability", "lqr", "place"]


def _pair(A: ArrayLike, B: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    a = square(A, "A")
    n = a.shape[0]
    b = floats(B, "B", f"a matrix of shape ({n}, m)")
    if b.ndim == 1 and b.shape[0] == n:
        b = b[:, None]
    if b.ndim != 2 or b.shape[0] != n or b.shape[1] == 0:
        raise InputError("B", f"a matrix of shape ({n}, m)", describe(B))
    return a, finite(b, "B")


@dataclass(frozen=True)
class Controllability:
    """The controllability of a pair (A, B).

    Attributes:
        matrix: 𝒞 = [B, AB, …, Aⁿ⁻¹B], shape (n, n m).
        rank: dimension of the controllable subspace (orthogonal staircase, see the module
            docstring).
        n: the state dimension.
        singular_values: of 𝒞, descending, shape (min(n, n m),).
        condition: σ_max / σ_min of 𝒞 (inf when it is numerically singular).
        matrix_rank: the SVD rank of 𝒞 with tolerance 1e3 σ_max max(n, n m) ε (numpy's rule
            with a safety factor; reliable for small n only).
        pbh_rank: min over the eigenvalues λ of A of rank [A − λI, B].
        rtol: the relative tolerance of ``rank`` and ``pbh_rank``.
        controllable: rank == n.
    """

    matrix: np.ndarray
    rank: int
    n: int
    singular_values: np.ndarray
    condition: float
    matrix_rank: int
    pbh_rank: int
    rtol: float
    controllable: bool


def _staircase_dimension(a: np.ndarray, b: np.ndarray, rtol: float) -> int:
    n = a.shape[0]
    scale_a = max(float(np.linalg.norm(a, 2)), np.finfo(float).tiny)
    u, s, _ = np.linalg.svd(b, full_matrices=False)
    if s.size == 0 or s[0] == 0.0:
        return 0
    block = u[:, s > rtol * s[0]]
    basis = block
    while basis.shape[1] < n and block.shape[1]:
        w = a @ block
        for _ in range(2):  # classical Gram–Schmidt, repeated for orthogonality
            w = w - basis @ (basis.T @ w)
        u, s, _ = np.linalg.svd(w, full_matrices=False)
        block = u[:, s > rtol * scale_a]
        basis = np.hstack([basis, block])
    return min(basis.shape[1], n)


def controllability(A: ArrayLike, B: ArrayLike, rtol: float = 1e-10) -> Controllability:
    """Controllability matrix, controllable-subspace dimension and conditioning of (A, B).

    Args:
        A: state matrix, shape (n, n).
        B: input matrix, shape (n, m) (or (n,) for one input).
        rtol: relative tolerance of the staircase and PBH ranks (default 1e-10).
    """
    a, b = _pair(A, B)
    n, m = b.shape
    rtol = float(rtol)
    blocks = [b]
    for _ in range(n - 1):
        blocks.append(a @ blocks[-1])
    kalman = np.hstack(blocks)
    sigma = np.linalg.svd(kalman, compute_uv=False)
    tol = float(sigma[0]) * max(n, n * m) * np.finfo(float).eps * 1e3 if sigma.size else 0.0
    matrix_rank = int(np.sum(sigma > tol))
    condition = float(sigma[0] / sigma[-1]) if matrix_rank == n and sigma[-1] > 0 else float("inf")
    pbh = n
    for lam in np.linalg.eigvals(a):
        s = np.linalg.svd(np.hstack([a - lam * np.eye(n), b.astype(complex)]), compute_uv=False)
        pbh = min(pbh, int(np.sum(s > rtol * max(1.0, float(s[0])))))
    rank = _staircase_dimension(a, b, rtol)
    return Controllability(
        matrix=kalman,
        rank=rank,
        n=n,
        singular_values=sigma,
        condition=condition,
        matrix_rank=matrix_rank,
        pbh_rank=pbh,
        rtol=rtol,
        controllable=rank == n,
    )


@dataclass(frozen=True)
class LQR:
    """An infinite-horizon LQR design.

    Attributes:
        K: the gain, shape (m, n): δu = −K δx.
        P: the Riccati solution, shape (n, n), symmetric positive definite.
        closed_loop_eigenvalues: eig(A − B K), shape (n,), complex [1/s].
    """

    K: np.ndarray
    P: np.ndarray
    closed_loop_eigenvalues: np.ndarray


def _weights(W: Any, k: int, name: str) -> NDArray[np.float64]:
    w = floats(W, name, f"a number, a vector of length {k} or a ({k}, {k}) matrix")
    if w.ndim == 0:
        w = float(w) * np.eye(k)
    if w.ndim == 1:
        w = np.diag(vector(w, k, name))
    w = matrix(w, (k, k), name)
    if not np.allclose(w, w.T):
        raise InputError(name, "a symmetric matrix", "a non-symmetric one")
    return 0.5 * (w + w.T)


def lqr(A: ArrayLike, B: ArrayLike, Q: ArrayLike = 1.0, R: Any = 1.0) -> LQR:
    """LQR gain from the continuous algebraic Riccati equation AᵀP + PA − PBR⁻¹BᵀP + Q = 0.

    Args:
        A: shape (n, n); B: shape (n, m).
        Q: state weight, shape (n, n), (n,) (a diagonal) or a scalar (times I); PSD.
        R: input weight, shape (m, m), (m,) or a scalar; positive definite.

    Raises:
        UncontrollableError: (A, B) not stabilizable enough for the Riccati solver (it fails).
        InputError: bad shapes or weights.
    """
    a, b = _pair(A, B)
    n, m = b.shape
    q = _weights(Q, n, "Q")
    r = _weights(R, m, "R")
    if np.linalg.eigvalsh(r).min() <= 0:
        raise InputError("R", "a positive definite matrix", f"eigenvalues {np.linalg.eigvalsh(r)}")
    if np.linalg.eigvalsh(q).min() < -1e-12 * max(1.0, np.abs(q).max()):
        raise InputError("Q", "a positive semi-definite matrix", "a matrix with eigenvalues < 0")
    try:
        P = scipy.linalg.solve_continuous_are(a, b, q, r)
    except (np.linalg.LinAlgError, ValueError) as exc:
        ctrb = controllability(a, b)
        raise UncontrollableError(
            "(A, B)", ctrb.rank, n, f"the Riccati equation has no stabilizing solution: {exc}"
        ) from None
    K = np.linalg.solve(r, b.T @ P)
    return LQR(K=K, P=0.5 * (P + P.T), closed_loop_eigenvalues=np.linalg.eigvals(a - b @ K))


def place(A: ArrayLike, B: ArrayLike, poles: ArrayLike) -> NDArray[np.float64]:
    """Gain K (shape (m, n)) with eig(A − B K) = ``poles``, from ``scipy.signal.place_poles``.

    Args:
        poles: desired closed-loop eigenvalues, shape (n,), complex ones in conjugate pairs;
            a pole may repeat at most rank(B) times (a scipy restriction).

    Raises:
        UncontrollableError: (A, B) is not controllable (checked first with
            :func:`controllability`: an uncontrollable mode cannot be moved).
        InputError: wrong number of poles, or poles scipy cannot place.
    """
    a, b = _pair(A, B)
    n = a.shape[0]
    try:
        p = np.atleast_1d(np.asarray(poles, dtype=complex))
    except (TypeError, ValueError):
        raise InputError("poles", f"{n} closed-loop eigenvalues", describe(poles)) from None
    if p.shape != (n,) or not np.isfinite(p).all():
        raise InputError("poles", f"{n} finite closed-loop eigenvalues", describe(poles))
    ctrb = controllability(a, b)
    if not ctrb.controllable:
        raise UncontrollableError(
            "(A, B)",
            min(ctrb.rank, ctrb.pbh_rank),
            n,
            "pole placement needs every mode controllable; try lqr() on a stabilizable pair",
        )
    try:
        result = scipy.signal.place_poles(a, b, p)
    except ValueError as exc:
        raise InputError("poles", "poles that scipy.signal.place_poles accepts", str(exc)) from None
    return np.array(result.gain_matrix)


@dataclass(frozen=True)
class StateFeedback:
    """Linear state feedback about an equilibrium: tau = u0 − K (x − x0), x = (q, v).

    Attributes:
        K: gain, shape (nu, 2 nv) [N m/rad, N m s/rad or N/m, N s/m].
        x0: the equilibrium state (q̄, 0), shape (2 nv,).
        u0: the equilibrium effort tau̅, shape (nu,) [N m or N].
        wrap: True where a coordinate of q is an angle whose error is wrapped to [−π, π), shape
            (nv,) or empty (no wrapping).
        saturation: |tau| limit [N m or N], or None.
    """

    K: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    wrap: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    saturation: float | None = None

    @classmethod
    def about(
        cls,
        lin: Linearization,
        K: ArrayLike,
        wrap: ArrayLike | None = None,
        saturation: float | None = None,
    ) -> StateFeedback:
        """Feedback with gain ``K`` about the point ``lin`` was taken at."""
        k = matrix(np.atleast_2d(np.asarray(K, dtype=float)), lin.B.T.shape, "K")
        w = np.zeros(0, dtype=bool) if wrap is None else np.asarray(wrap, dtype=bool)
        return cls(K=k, x0=lin.x0.copy(), u0=lin.u0.copy(), wrap=w, saturation=saturation)

    def __call__(self, t: float, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """tau = u0 − K (x − x0) [N m, N], shape (nu,), at q, shape (nv,), v, shape (nv,).

        Raises:
            InputError: q or v not a finite float64-convertible vector of shape (nv,).
        """
        n = self.x0.shape[0] // 2
        return self.unchecked(t, vector(q, n, "q"), vector(v, n, "v"))

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> NDArray[np.float64]:
        """``self(t, q, v)`` for checked q and v (:class:`pinarm.control.UncheckedController`)."""
        n = q.shape[0]
        dq = q - self.x0[:n]
        if self.wrap.size:
            dq = np.where(self.wrap, (dq + np.pi) % (2 * np.pi) - np.pi, dq)
        tau = self.u0 - self.K[:, :n] @ dq - self.K[:, n:] @ (v - self.x0[n:])
        if self.saturation is not None:
            tau = np.clip(tau, -self.saturation, self.saturation)
        return tau

    def batch(self, t: float, Q: ArrayLike, V: ArrayLike) -> NDArray[np.float64]:
        """tau = u0 − K (x − x0) for N states: Q, shape (N, nv), V, shape (N, nv) -> [N m, N],
        shape (N, nu) (row i: ``self(t, Q[i], V[i])``).

        Raises:
            InputError: Q or V not float64-convertible arrays of shape (N, nv) with as many
                rows, or not finite (naming the argument and the row).
        """
        n = self.x0.shape[0] // 2
        Q = rows(Q, n, "Q")
        V = rows(V, n, "V")
        if V.shape[0] != Q.shape[0]:
            raise InputError("V", f"{Q.shape[0]} rows, as many as Q", describe(V))
        return self.unchecked_batch(t, Q, V)

    def unchecked_batch(self, t: float, Q: np.ndarray, V: np.ndarray) -> NDArray[np.float64]:
        """:meth:`batch` for checked Q and V."""
        n = self.x0.shape[0] // 2
        dQ = Q - self.x0[:n]
        if self.wrap.size:
            dQ = np.where(self.wrap, (dQ + np.pi) % (2 * np.pi) - np.pi, dQ)
        TAU = self.u0 - dQ @ self.K[:, :n].T - (V - self.x0[n:]) @ self.K[:, n:].T
        if self.saturation is not None:
            TAU = np.clip(TAU, -self.saturation, self.saturation)
        return TAU
