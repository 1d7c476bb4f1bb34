"""Eigenvalues of a linearization and what they say about the nonlinear equilibrium.

Notes §33–§35, MLS §4.3 (the indirect method of Lyapunov, Theorem 4.6):

* all eigenvalues with Re λ < 0: the linearization is asymptotically (exponentially) stable,
  and so, locally, is the nonlinear equilibrium (``"stable"``);
* some eigenvalue with Re λ > 0: the nonlinear equilibrium is unstable (``"unstable"``; this
  holds even when other eigenvalues sit on the imaginary axis — Lyapunov's instability theorem
  by linearization — though Hartman–Grobman then does not apply);
* otherwise some eigenvalues lie on the imaginary axis and none to its right: the equilibrium
  is *non-hyperbolic*, Hartman–Grobman does not apply and the indirect method is inconclusive.
  ``"center"`` when every eigenvalue is purely imaginary and nonzero (the notes' hanging arm:
  two pairs ±jp, ±jq), ``"inconclusive"`` otherwise (zero eigenvalues, or a mix with Re < 0).

Tolerance: an eigenvalue counts as on the imaginary axis when |Re λ| ≤ ``tol`` with
``tol = rtol · max(1, ρ(A))`` (ρ the spectral radius), ``rtol = 1e-9`` by default — Re λ of
a matrix built from Pinocchio's dynamics is exact to about 1e-13 ρ, and physical damping gives
|Re λ| far above 1e-9 ρ. An eigenvalue counts as zero when |λ| ≤ ``tol``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis._arrays import square
from pinarm.validation import scalar

__all__ = ["RTOL", "Stability", "classify"]

#: Default relative tolerance for "on the imaginary axis".
RTOL = 1e-9


@dataclass(frozen=True)
class Stability:
    """Eigenvalues of A and the verdict of the indirect method.

    Attributes:
        eigenvalues: eig(A), shape (n,), complex [1/s], sorted by real part then imaginary part.
        hyperbolic: no eigenvalue on the imaginary axis.
        hartman_grobman: Hartman–Grobman applies (= hyperbolic): the nonlinear flow is locally
            topologically conjugate to the linear one.
        indirect_method_conclusive: the indirect method decides (all Re λ < 0 or some Re λ > 0).
        classification: ``"stable"`` (locally asymptotically stable), ``"unstable"``,
            ``"center"`` (all eigenvalues purely imaginary, nonzero: linear center, nonlinear
            undecided) or ``"inconclusive"``.
        linear_classification: the linear system's own behaviour: ``"asymptotically stable"``,
            ``"marginally stable"`` (imaginary-axis eigenvalues semisimple), ``"unstable"``.
        spectral_abscissa: max Re λ [1/s].
        tol: the tolerance used on Re λ [1/s].
    """

    eigenvalues: np.ndarray
    hyperbolic: bool
    hartman_grobman: bool
    indirect_method_conclusive: bool
    classification: str
    linear_classification: str
    spectral_abscissa: float
    tol: float

    @property
    def on_axis(self) -> NDArray[np.float64]:
        """The eigenvalues on the imaginary axis, shape (k,)."""
        return self.eigenvalues[np.abs(self.eigenvalues.real) <= self.tol]


def _semisimple(A: np.ndarray, eigenvalues: np.ndarray, tol: float) -> bool:
    """Whether every imaginary-axis eigenvalue has equal algebraic and geometric multiplicity."""
    n = A.shape[0]
    seen: list[complex] = []
    for lam in eigenvalues[np.abs(eigenvalues.real) <= tol]:
        if any(abs(lam - s) <= 1e3 * tol for s in seen):
            continue
        seen.append(lam)
        algebraic = int(np.sum(np.abs(eigenvalues - lam) <= 1e3 * tol))
        sigma = np.linalg.svd(A - lam * np.eye(n), compute_uv=False)
        geometric = int(np.sum(sigma <= 1e3 * tol * max(1.0, sigma[0])))
        if geometric < algebraic:
            return False
    return True


def classify(A: ArrayLike, rtol: float = RTOL) -> Stability:
    """Classify the equilibrium whose linearization has state matrix ``A``.

    Args:
        A: square state matrix [1/s], shape (n, n) (e.g. ``linearize(...).A``).
        rtol: relative tolerance on Re λ (see the module docstring).
    """
    arr = square(A, "A")
    rtol = scalar(rtol, "rtol", positive=True)
    eigenvalues = np.linalg.eigvals(arr).astype(complex)
    order = np.lexsort((eigenvalues.imag, eigenvalues.real))
    eigenvalues = eigenvalues[order]
    rho = float(np.max(np.abs(eigenvalues)))
    tol = rtol * max(1.0, rho)
    re = eigenvalues.real
    on_axis = np.abs(re) <= tol
    hyperbolic = not on_axis.any()
    if (re > tol).any():
        classification = "unstable"
    elif hyperbolic:
        classification = "stable"
    elif on_axis.all() and (np.abs(eigenvalues) > tol).all():
        classification = "center"
    else:
        classification = "inconclusive"
    if (re > tol).any():
        linear = "unstable"
    elif hyperbolic:
        linear = "asymptotically stable"
    else:
        linear = "marginally stable" if _semisimple(arr, eigenvalues, tol) else "unstable"
    return Stability(
        eigenvalues=eigenvalues,
        hyperbolic=hyperbolic,
        hartman_grobman=hyperbolic,
        indirect_method_conclusive=classification in ("stable", "unstable"),
        classification=classification,
        linear_classification=linear,
        spectral_abscissa=float(re.max()),
        tol=tol,
    )
