"""``identify``: base parameters from joint logs by least squares, or a consistent model by SDP.

The logs (:class:`~pinarm.identification.Measurements`, one or several, stacked) give the
base regressor W_b (N nv × r, :func:`~pinarm.identification.base_columns`) and the torques y =
tau − tau_known. Columns are scaled to unit norm before any solve (the units' weights removed)
and solved through their Gram matrix with one step of iterative refinement (as accurate as a QR
here: exact data give the base parameters to 1e-12 relative on the Panda).

- ``"ols"``: β̂ = argmin ‖W_b β − y‖²; σ² = ‖r‖² / (m − r) with m = N nv rows, and the
  covariance σ² (W_bᵀ W_b)⁻¹ (Gautier's relative standard deviations 100 σ_i / |β̂_i|).
- ``"wls"``: each joint's residual variance from the OLS fit, σ_j² = ‖r_j‖² / (N − r / nv)
  (Gautier & Poignet 2001), weights 1 / σ_j on its rows, then OLS of the weighted problem and
  its covariance.
- ``"consistent"``: the semidefinite program of :mod:`pinarm.identification.consistent` on the
  WLS-weighted data, with the prior (``prior=None``: the robot's own parameters, its URDF
  inertias and force elements; or another Robot of the same structure; or a vector in
  :func:`~pinarm.identification.column_names` order). It accepts logs that do not excite every
  base parameter (the prior holds those); least squares refuses them.

The linear algebra runs on one OpenBLAS thread (``blas.one_blas_thread``): on this
2-core machine under load, OpenBLAS's two threads made an 80-state Panda identification 14×
slower (127 ms against 9 ms).

%σ are honest for white torque noise: a test draws 100 noisy logs of the Panda and finds the
true base parameters within ±3σ in more than 99 % of the draws. Noise on q, v and a is not in
the model (errors in variables); filtering (:class:`~pinarm.identification.Measurements`)
keeps it small.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis.regressor import body_names
from pinarm.errors import InputError, ResourceLimitError
from pinarm.identification.blas import one_blas_thread
from pinarm.identification.columns import (
    FRICTION,
    BaseColumns,
    base_columns,
    column_names,
    friction_joints,
    friction_kinds,
    identification_regressor,
    known_torque,
    nominal_parameters,
)
from pinarm.identification.consistent import MARGIN, PRIOR_WEIGHT, solve_consistent
from pinarm.identification.measurements import Measurements, as_logs
from pinarm.identification.physical import body_scales, check_physical
from pinarm.identification.result import Identification, friction_table
from pinarm.robot import Robot
from pinarm.sim.integrators import MAX_MEMORY
from pinarm.validation import describe, scalar, vector

__all__ = [
    "AS_PREPARED",
    "MAX_CONDITION",
    "METHODS",
    "SIGMA_FLOOR",
    "identify",
]

#: The estimation methods.
METHODS = ("ols", "wls", "consistent")
#: ``cutoff`` default of :func:`identify`: each log as its Measurements prepared it.
AS_PREPARED = "as prepared"
#: Smallest residual standard deviation of a joint, relative to its torque RMS (the weights
#: of exact data): the consistent program stays well scaled (at 1e-6, exact data with an
#: active bound made Clarabel report the always-feasible program infeasible) and exact data
#: still give its base parameters to 1e-7.
SIGMA_FLOOR = 1e-4
#: Least squares refuses a column-scaled base regressor of condition number above this.
MAX_CONDITION = 1e8


class _Stack:
    """The data of all logs: base regressor, torques, known torques, joint signals."""

    def __init__(self, robot: Robot, base: BaseColumns, logs: Sequence[Measurements]) -> None:
        blocks, targets, signals = [], [], []
        for log in logs:
            kwargs: dict[str, Any] = {"friction": base.friction, "armature": base.armature}
            W = identification_regressor(robot, log.q, log.v, log.a, **kwargs)
            blocks.append(W[:, base.independent])
            known = known_torque(robot, log.q, log.v, log.a, **kwargs)
            targets.append(log.tau - known)
            signals.append((log.v, log.a))
        self.W = blocks[0] if len(blocks) == 1 else np.vstack(blocks)  # (N nv, r)
        self.tau = targets[0] if len(targets) == 1 else np.vstack(targets)  # (N, nv)
        self.V = np.vstack([v for v, _ in signals])
        self.A = np.vstack([a for _, a in signals])
        self.samples = self.tau.shape[0]
        self.nv = robot.nv


class _Solved:
    """β̂ of a least-squares problem, rows weighted by ``weights`` (or not), through the Gram
    matrix of the unit-norm columns (module docstring)."""

    def __init__(
        self, W: NDArray[np.float64], y: NDArray[np.float64], weights: NDArray[np.float64] | None
    ) -> None:
        if weights is not None:
            W, y = W * weights[:, None], y * weights
        gram = W.T @ W
        norms = np.sqrt(np.diag(gram)).copy()
        norms[norms == 0] = 1.0
        gram /= np.outer(norms, norms)
        eigenvalues, U = np.linalg.eigh(gram)
        top = eigenvalues[-1] if eigenvalues.size else 1.0
        keep = eigenvalues > top / MAX_CONDITION**2
        inverse = (U[:, keep] / eigenvalues[keep]) @ U[:, keep].T
        self.rhs = (W.T @ y) / norms  # Wsᵀ y, Ws = W / norms
        beta = (inverse @ self.rhs) / norms
        residual = y - W @ beta
        beta += (inverse @ ((W.T @ residual) / norms)) / norms  # one refinement step
        self.beta = beta
        self.residual = y - W @ beta  # weighted
        self.norms = norms
        self.inverse = inverse  # (Wsᵀ Ws)⁺
        self.eigenvalues = eigenvalues
        self.U = U
        self.keep = keep
        self.condition = (
            math.sqrt(top / eigenvalues[0]) if eigenvalues.size and eigenvalues[0] > 0 else np.inf
        )

    def compressed(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(F, z) with ‖W β − y‖² = ‖F β − z‖² + const, F = Λ^½ Uᵀ N (N the column norms,
        U Λ Uᵀ the scaled Gram matrix; its null directions left out): r rows, whatever the
        number of samples."""
        root = np.sqrt(self.eigenvalues[self.keep])
        F = (root[:, None] * self.U[:, self.keep].T) * self.norms[None, :]
        return F, (self.U[:, self.keep].T @ self.rhs) / root

    def covariance(self, sigma2: float) -> NDArray[np.float64]:
        return sigma2 * self.inverse / np.outer(self.norms, self.norms)


@contextmanager
def _progress(enabled: bool, total: int) -> Iterator[Any]:
    """A rich progress bar (imported only when asked for), or a stand-in that does nothing."""
    if not enabled:

        class _Silent:
            def update(self, description: str) -> None:
                pass

        yield _Silent()
        return
    from rich.progress import Progress

    bar = Progress(transient=True)
    task = bar.add_task("identification", total=total)

    class _Bar:
        def update(self, description: str) -> None:
            bar.update(task, description=description, advance=1)

    bar.start()
    try:
        yield _Bar()
    finally:
        bar.stop()


@functools.lru_cache(maxsize=16)
def _base_columns(robot: Robot, kinds: tuple[str, ...], armature: bool) -> BaseColumns:
    """:func:`base_columns` once per robot and columns (a robot's model is never changed)."""
    return base_columns(robot, friction=kinds, armature=armature)


def _prior(
    robot: Robot, prior: Robot | ArrayLike | None, kinds: tuple[str, ...], armature: bool
) -> NDArray[np.float64]:
    p = len(column_names(robot, friction=kinds, armature=armature))
    if prior is None:
        return nominal_parameters(robot, friction=kinds, armature=armature)
    if isinstance(prior, Robot):
        if body_names(prior) != body_names(robot) or prior.nv != robot.nv:
            raise InputError(
                "prior",
                f"a robot with the bodies of {robot.name!r} ({', '.join(body_names(robot))})",
                f"{prior.name!r} with bodies {', '.join(body_names(prior))}",
            )
        return nominal_parameters(prior, friction=kinds, armature=armature)
    return vector(prior, p, "prior")


def _check_logs(robot: Robot, logs: Sequence[Measurements], cutoff: Any) -> list[Measurements]:
    out = []
    for k, log in enumerate(logs):
        name = "data" if len(logs) == 1 else f"data[{k}]"
        if log.nq != robot.nq or log.nv != robot.nv:
            raise InputError(
                name,
                f"samples of {robot.name!r}: q with nq = {robot.nq} and tau with nv = "
                f"{robot.nv} columns",
                f"q with {log.nq} and tau with {log.nv} columns",
            )
        if isinstance(cutoff, str):
            if cutoff != AS_PREPARED:
                raise InputError("cutoff", f"a frequency [Hz], None or {AS_PREPARED!r}", cutoff)
            out.append(log)
        else:
            out.append(log.with_cutoff(cutoff))
    return out


def _joint_weights(
    residual: NDArray[np.float64], tau: NDArray[np.float64], rank: int
) -> NDArray[np.float64]:
    """1 / σ_j per joint, σ_j² = ‖r_j‖² / (N − r / nv) from the OLS residual r (N, nv); on
    exact data no joint is trusted beyond :data:`SIGMA_FLOOR` of its torque RMS, so that the
    weights and the consistent program's scale stay finite."""
    samples, nv = residual.shape
    sigma = np.sqrt((residual**2).sum(axis=0) / max(samples - rank / nv, 1.0))
    floor = np.maximum(SIGMA_FLOOR * np.sqrt(np.mean(tau**2, axis=0)), np.finfo(float).tiny)
    return 1.0 / np.maximum(sigma, floor)


def _friction_scales(
    stack: _Stack, robot: Robot, kinds: tuple[str, ...], armature: bool
) -> NDArray[np.float64]:
    """Per friction column: RMS(tau_j) / RMS(signal) (consistent's module docstring)."""
    out = []
    for _, iv in friction_joints(robot):
        torque = float(np.sqrt(np.mean(stack.tau[:, iv] ** 2))) or 1.0
        v, a = stack.V[:, iv], stack.A[:, iv]
        signal = {"viscous": v, "coulomb": np.sign(v), "offset": np.ones_like(v)}
        for kind in [*kinds, *(["armature"] if armature else [])]:
            x = a if kind == "armature" else signal[kind]
            rms = float(np.sqrt(np.mean(x**2)))
            out.append(torque / rms if rms > 1e-12 else torque)
    return np.array(out)


def _closest_full(
    E: NDArray[np.float64], scale: NDArray[np.float64], prior: NDArray[np.float64], beta: Any
) -> NDArray[np.float64]:
    """π = π₀ + S (E S)⁺ (β − E π₀): E π = β, and ‖S⁻¹ (π − π₀)‖ the least (result's module
    docstring)."""
    ES = E * scale
    return prior + scale * (ES.T @ scipy.linalg.solve(ES @ ES.T, beta - E @ prior))


def identify(
    robot: Robot,
    data: Measurements | Sequence[Measurements],
    *,
    method: str = "ols",
    friction: Sequence[str] = FRICTION,
    armature: bool = False,
    cutoff: float | str | None = AS_PREPARED,
    prior: Robot | ArrayLike | None = None,
    margin: float = MARGIN,
    prior_weight: float = PRIOR_WEIGHT,
    progress: bool = False,
    max_memory: float = MAX_MEMORY,
) -> Identification:
    """Identify a robot's base parameters, or a physically consistent model (module docstring).

    Args:
        robot: the nominal model: its kinematics, gravity and known force elements; its own
            parameters are the default prior.
        data: one log or several (:class:`~pinarm.identification.Measurements`), stacked.
        method: ``"ols"``, ``"wls"`` or ``"consistent"``.
        friction: the friction columns per joint, a subset of ``("viscous", "coulomb",
            "offset")``.
        armature: identify each joint's armature (drive inertia) too.
        cutoff: ``"as prepared"`` (default) uses each log as it is; a cutoff [Hz] or None
            prepares every log again with it (:meth:`Measurements.with_cutoff`).
        prior: the prior of the consistent method and of the least-squares reconstruction of
            the full parameters (None: ``robot``'s; a Robot with the same bodies; or a vector).
        margin: ε of the pseudo-inertia inequalities (consistent).
        prior_weight: λ of the prior (consistent).
        progress: show a progress bar (rich); the library is silent otherwise.
        max_memory: the budget of the stacked regressors [bytes] (default 1 GiB: 87 000 Panda
            samples used as they are; preprocessed logs are decimated far below that).

    Raises:
        ResourceLimitError: the stacked regressors would exceed ``max_memory`` (refused before
            they are built).
        InputError: naming the argument: an unknown method, a log of another robot, too few
            samples for the rank (the message says how many are needed), a log that does not
            excite every base parameter (least squares), a prior that is no physical body.
        UnknownNameError: an unknown friction kind.
        IdentificationError: the consistent program was not solved (naming the body).
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot", describe(robot))
    if method not in METHODS:
        raise InputError("method", f"one of {METHODS}", repr(method))
    kinds = friction_kinds(friction)
    if not isinstance(armature, bool):
        raise InputError("armature", "True or False", describe(armature))
    if not isinstance(progress, bool):
        raise InputError("progress", "True or False", describe(progress))
    margin = scalar(margin, "margin", positive=True)
    prior_weight = scalar(prior_weight, "prior_weight", positive=True)
    logs = _check_logs(robot, as_logs(data), cutoff)
    pi0 = _prior(robot, prior, kinds, armature)
    n_inertial = 10 * len(body_names(robot))
    check_physical(robot, pi0[:n_inertial], "prior")
    base = _base_columns(robot, kinds, armature)
    r, nv = base.rank, robot.nv
    samples = sum(len(log) for log in logs)
    needed = math.ceil((r + 1) / nv)
    if method != "consistent" and samples < needed:
        raise InputError(
            "data",
            f"at least {needed} samples ({r} base parameters, {nv} torque rows per sample, and "
            "one more row for the residual variance)",
            f"{samples} samples",
        )
    p = len(base.names)
    estimate = 8.0 * samples * nv * (p + 2 * r)  # W, its base columns, their weighted copy
    if not estimate <= scalar(max_memory, "max_memory", positive=True):
        raise ResourceLimitError(
            "regressor rows",
            f"{samples} samples of {nv} joints need about {estimate:.3g} bytes of regressors",
            estimate,
            f"max_memory = {max_memory:.3g} bytes (decimate the logs, Measurements' default, "
            "or raise max_memory)",
        )
    with _progress(progress, len(logs) + 3) as bar, one_blas_thread():
        bar.update(f"regressor of {samples} samples")
        stack = _Stack(robot, base, logs)
        y = stack.tau.reshape(-1)
        bar.update("least squares")
        ols = _Solved(stack.W, y, None)
        residual = ols.residual.reshape(-1, nv)
        if method != "consistent" and ols.condition > MAX_CONDITION:
            weakest = ols.U[:, 0]
            top = np.argsort(-np.abs(weakest))[:3]
            raise InputError(
                "data",
                f"logs that excite all {r} base parameters (column-scaled regressor of "
                f"condition number at most {MAX_CONDITION:g})",
                f"condition number {ols.condition:.3g}; the least excited direction is mostly "
                f"{', '.join(base.base_names[i] for i in top)}",
                "use a richer excitation (pinarm.identification.excitation), more logs, or "
                "method='consistent', whose prior holds what the data cannot see",
            )
        dof = max(stack.W.shape[0] - r, 1)
        solved, sigma2 = ols, float(ols.residual @ ols.residual) / dof
        if method in ("wls", "consistent"):
            row_weights = np.tile(_joint_weights(residual, stack.tau, r), samples)
            solved = _Solved(stack.W, y, row_weights)
            sigma2 = float(solved.residual @ solved.residual) / dof
        covariance = solved.covariance(sigma2)
        scale = np.concatenate(
            [
                body_scales(robot, pi0[:n_inertial]).parameters(),
                _friction_scales(stack, robot, kinds, armature),
            ]
        )
        E = np.asarray(base.combinations)
        if method == "consistent":
            bar.update("semidefinite program (Clarabel)")
            F, z = solved.compressed()
            nonnegative = [
                i for i, name in enumerate(base.names) if name.endswith((".f_v", ".f_c", ".I_a"))
            ]
            bodies = body_scales(robot, pi0[:n_inertial])
            pi = solve_consistent(
                F,
                z,
                stack.W.shape[0],
                E,
                pi0,
                scale,
                bodies,
                nonnegative,
                margin=margin,
                prior_weight=prior_weight,
            )
            beta = E @ pi
        else:
            beta = solved.beta
            pi = _closest_full(E, scale, pi0, beta)
        bar.update("residuals")
        predicted = (stack.W @ beta).reshape(-1, nv)
        residual_rms = np.sqrt(np.mean((stack.tau - predicted) ** 2, axis=0))
        std = np.sqrt(np.maximum(np.diag(covariance), 0.0))
        with np.errstate(divide="ignore"):
            std_percent = np.where(beta != 0, 100.0 * std / np.abs(beta), np.inf)
    return Identification(
        method=method,
        base_names=base.base_names,
        base_parameters=beta,
        std_percent=std_percent,
        covariance=covariance,
        names=base.names,
        parameters=pi,
        prior=pi0,
        friction=friction_table(robot, base.names, pi),
        residual_rms=residual_rms,
        samples=samples,
        base=base,
        nominal=robot,
    )
