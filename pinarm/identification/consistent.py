"""The physically consistent estimate: a semidefinite program in the full parameters.

Unknowns: the p full parameters π (ten per body, then the friction and armature columns),
written π = π₀ + S x with π₀ the prior and S the parameter scales (the bodies' mass and length
scales of :mod:`pinarm.identification.physical`; for friction and armature, the torque RMS of
the joint divided by the RMS of the column's signal: the coefficient that alone would explain
the joint's torque). The program (Wensing, Kim, Slotine, IEEE RA-L 3(1), 2018, eq. (19),
with a prior in place of their bounding ellipsoids) is

    minimize    ‖W_w (E π) − y_w‖² / m  +  λ ‖x‖² / m
    subject to  D_b^-½ J_b(π_b) D_b^-½ ⪰ ε 1₄   for every body b  (so m_b ≥ ε m_s,b > 0),
                f_v ≥ 0,  f_c ≥ 0,  I_a ≥ 0     for every joint,

with W_w the weighted base regressor (rows divided by each joint's residual standard deviation:
unit-variance rows, as in :func:`pinarm.identification.identify`'s ``"wls"``), m its number of
rows, E the base map, J_b the pseudo-inertia and D_b its scale. The data term is compressed
exactly to r rows first (the Gram matrix's square root), so the program's size does not depend
on the length of the log. λ = ``prior_weight`` (default :data:`PRIOR_WEIGHT` = 1) makes the
prior a Gaussian belief of one scale per parameter (a mass known to ±100 %, a friction
coefficient to ± the joint's torque): negligible beside m unit-variance rows where the data see
the parameters, decisive where they do not (the combinations outside the base parameters, the
base parameters a poor excitation leaves unseen). ε = ``margin`` (default :data:`MARGIN` =
1e-6): the nominal Panda's link 2 sits at 2.8e-5 of its scale, so the margin excludes no real
link. Solved by Clarabel through cvxpy (interior point; about 0.1-0.5 s for the Panda's 91
unknowns and seven 4 × 4 inequalities, whatever the log length).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from pinarm.errors import IdentificationError
from pinarm.identification.physical import PSEUDO_INERTIA_MAP, BodyScales, pseudo_inertia

__all__ = [
    "MARGIN",
    "PRIOR_WEIGHT",
    "SOLVED",
    "solve_consistent",
]

#: Default weight λ of the prior (module docstring).
PRIOR_WEIGHT = 1.0
#: Default margin ε of the pseudo-inertia inequalities, relative to each body's scale.
MARGIN = 1e-6
#: Statuses of cvxpy accepted as solved.
SOLVED = ("optimal", "optimal_inaccurate")


def solve_consistent(
    F: NDArray[np.float64],
    z: NDArray[np.float64],
    rows: int,
    E: NDArray[np.float64],
    prior: NDArray[np.float64],
    scale: NDArray[np.float64],
    bodies: BodyScales,
    nonnegative: Sequence[int],
    *,
    margin: float = MARGIN,
    prior_weight: float = PRIOR_WEIGHT,
) -> NDArray[np.float64]:
    """π of the program in the module docstring.

    Args:
        F: the compressed weighted base regressor, shape (k, r): ‖W_w β − y_w‖² = ‖F β − z‖²
            + const.
        z: the compressed weighted torques, shape (k,).
        rows: m, the weighted regressor's number of rows.
        E: the base map β = E π, shape (r, p).
        prior: π₀, shape (p,).
        scale: S's diagonal, shape (p,), > 0.
        bodies: the bodies' scales (their number nb: the first 10 nb parameters are inertial).
        nonnegative: indices of the parameters bounded below by zero.
        margin: ε.
        prior_weight: λ.

    Raises:
        IdentificationError: the solver did not solve the program; names the body whose
            inequality is the most violated at the solver's last point.
    """
    import cvxpy as cp

    p = prior.shape[0]
    x = cp.Variable(p)
    root = np.sqrt(rows)
    M = (F @ (E * scale)) / root
    c = (z - F @ (E @ prior)) / root
    objective = cp.sum_squares(M @ x - c) + (prior_weight / rows) * cp.sum_squares(x)
    constraints = []
    lmis = []
    for b in range(len(bodies.names)):
        d = 1.0 / np.sqrt(np.diag(bodies.pseudo_inertia(b)))
        basis = PSEUDO_INERTIA_MAP * (d[:, None] * d[None, :])  # D^-½ B_k D^-½
        k = slice(10 * b, 10 * b + 10)
        constant = np.einsum("k,kij->ij", prior[k], basis)
        linear = (basis * scale[k, None, None]).reshape(10, 16).T  # (16, 10)
        J = cp.reshape(linear @ x[k], (4, 4), order="F") + constant
        lmis.append((linear, constant, k))
        constraints.append(0.5 * (J + J.T) >> margin * np.eye(4))
    index = np.asarray(nonnegative, dtype=np.intp)
    if index.size:
        constraints.append(prior[index] + cp.multiply(scale[index], x[index]) >= 0)
    problem = cp.Problem(cp.Minimize(objective), constraints)
    try:
        with warnings.catch_warnings():
            # "optimal_inaccurate" is accepted and the answer verified below (every body's
            # pseudo-inertia positive definite): cvxpy's warning about it says nothing more
            warnings.filterwarnings("ignore", "Solution may be inaccurate", UserWarning)
            problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        raise IdentificationError(
            f"consistent identification: Clarabel failed ({exc})", None, "solver_error"
        ) from None
    if problem.status not in SOLVED or x.value is None:
        worst, body = np.inf, None
        if x.value is not None:
            for b, (linear, constant, k) in enumerate(lmis):
                J_value = (linear @ x.value[k]).reshape(4, 4, order="F") + constant
                smallest = float(np.linalg.eigvalsh(0.5 * (J_value + J_value.T))[0])
                if smallest < worst:
                    worst, body = smallest, bodies.names[b]
        where = f"; body {body!r} is the furthest from physical" if body else ""
        raise IdentificationError(
            f"consistent identification: the semidefinite program was not solved (Clarabel "
            f"status {problem.status!r}){where}",
            body,
            str(problem.status),
        )
    pi = prior + scale * np.asarray(x.value)
    # the bounds hold to the solver's tolerance (-1e-10 happens): make them exact, so that the
    # identified robot's force elements are valid
    pi[index] = np.maximum(pi[index], 0.0)
    for b, name in enumerate(bodies.names):
        smallest = float(np.linalg.eigvalsh(pseudo_inertia(pi[10 * b : 10 * b + 10]))[0])
        if not smallest > 0:
            raise IdentificationError(
                f"consistent identification: body {name!r} came out of the solver (status "
                f"{problem.status!r}) with pseudo-inertia eigenvalue {smallest:.3g}, not "
                "positive definite; a larger margin may help",
                name,
                str(problem.status),
            )
    return pi
