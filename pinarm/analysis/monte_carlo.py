"""Monte Carlo robustness study: a controller designed on a robot's model, run on perturbed plants.

:func:`monte_carlo` draws ``samples`` plants from :class:`Perturbations` (independent uniform
draws from one ``numpy`` generator seeded by ``seed``, all drawn in the calling process before any
simulation, so the study is reproducible and independent of the executor and the chunking),
simulates the closed loop on each with :func:`pinarm.sim.simulate` (``plant=``), and summarizes
the tracking error e(t) = q(t) ⊖ q_d(t) and the effort τ(t) per sample and as quantiles over the
samples.

How each perturbation reaches the Pinocchio model of the plant (:func:`perturbed_plant`); the
controller keeps the nominal model throughout:

* mass and inertia: body j's mass m_j and rotational inertia I_j (about its centre of mass) are
  multiplied by s_j ~ U(1 − a, 1 + a), by ``Robot.with_scaled_inertias`` (``model.inertias[j]``;
  the centre of mass stays where it is);
* centre of mass: body j's centre of mass moves by δ_j ~ U([−c, c]³) in the joint's frame
  (``pin.Inertia(m_j, c_j + δ_j, I_j)``: I_j stays the inertia about the moved centre);
* joint friction: viscous b_i ~ U(0, b) [N m s/rad, N s/m] and Coulomb f_i ~ U(0, f) [N m, N] on
  every one-coordinate joint i, added to the robot's force elements (the generalized force
  f_e(q, v) = ... + b_i v_i + f_i sign(v_i) of :mod:`pinarm.force_elements`);
* payload: a point mass m_p ~ U(lo, hi) [kg] at the origin of the tip frame, added to the
  inertia of the joint that carries the frame (``pin.Model.appendBodyToJoint`` at the frame's
  placement).

Bodies are Pinocchio's: one per joint, fixed links merged into their parent.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinarm.analysis.sweep import diverged, private_copy, run_chunks
from pinarm.analysis.variants import with_force_elements
from pinarm.catalog import ForceElementSpec
from pinarm.control.references import Reference, as_reference
from pinarm.errors import InputError, MetadataError, SimulationError
from pinarm.force_elements import joint_slots
from pinarm.robot import Robot
from pinarm.sim.integrators import integrator_named, time_grid
from pinarm.sim.simulate import simulate
from pinarm.validation import describe, scalar, vector

__all__ = [
    "LEVELS",
    "METRICS",
    "MonteCarlo",
    "Perturbations",
    "PlantParameters",
    "draw_plants",
    "monte_carlo",
    "perturbed_plant",
]

#: Quantile levels of the summary unless others are asked for.
LEVELS = (0.05, 0.25, 0.5, 0.75, 0.95)
#: Metrics summarized per sample (names of :class:`MonteCarlo` fields).
METRICS = ("rms_error", "max_error", "final_error", "rms_effort", "max_effort")


def _range(value: Any, name: str) -> tuple[float, float]:
    if isinstance(value, tuple | list):
        if len(value) != 2:
            raise InputError(name, "a number or a pair (low, high)", describe(value))
        low, high = (scalar(x, name, nonnegative=True) for x in value)
    else:
        low = high = scalar(value, name, nonnegative=True)
    if low > high:
        raise InputError(name, "a pair (low, high) with low <= high", describe(value))
    return low, high


@dataclass(frozen=True)
class Perturbations:
    """The ranges plants are drawn from (each draw uniform and independent).

    Attributes:
        inertia: a, the relative spread of every body's mass and rotational inertia: scale
            factors U(1 − a, 1 + a), 0 <= a < 1 (0.1: ±10 %).
        com_shift: c [m], the half-width of every body's centre-of-mass shift, per axis.
        viscous: b [N m s/rad, N s/m], the largest viscous friction added per joint: U(0, b).
        coulomb: f [N m, N], the largest Coulomb friction added per joint: U(0, f).
        payload: [kg] the tip payload's mass: a number (fixed) or a pair (low, high).
    """

    inertia: float = 0.0
    com_shift: float = 0.0
    viscous: float = 0.0
    coulomb: float = 0.0
    payload: float | tuple[float, float] = 0.0

    def __post_init__(self) -> None:
        a = scalar(self.inertia, "inertia", nonnegative=True)
        if a >= 1.0:
            raise InputError("inertia", "a relative spread 0 <= a < 1", a)
        for name in ("com_shift", "viscous", "coulomb"):
            scalar(getattr(self, name), name, nonnegative=True)
        _range(self.payload, "payload")


@dataclass(frozen=True)
class PlantParameters:
    """The drawn parameters of every plant (k samples, n bodies, nv velocity coordinates).

    Attributes:
        scale: mass and inertia factors, shape (k, n).
        com_shift: centre-of-mass shifts in the joints' frames [m], shape (k, n, 3).
        viscous: added viscous friction [N m s/rad, N s/m], shape (k, nv) (0 on joints with
            more than one coordinate).
        coulomb: added Coulomb friction [N m, N], shape (k, nv).
        payload: tip payload mass [kg], shape (k,).
    """

    scale: np.ndarray
    com_shift: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    payload: np.ndarray

    def __len__(self) -> int:
        return self.payload.shape[0]

    def row(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
        """Sample i's (scale, com_shift, viscous, coulomb, payload)."""
        return (
            self.scale[i],
            self.com_shift[i],
            self.viscous[i],
            self.coulomb[i],
            float(self.payload[i]),
        )


def draw_plants(
    robot: Robot, perturbations: Perturbations, samples: int, seed: int
) -> PlantParameters:
    """``samples`` parameter sets drawn from ``perturbations`` with ``np.random.default_rng(seed)``
    (in this order: scales, shifts, viscous, Coulomb, payload)."""
    rng = np.random.default_rng(seed)
    n = robot.model.njoints - 1
    nv = robot.nv
    scalar_v = np.zeros(nv, dtype=bool)
    for slot in joint_slots(robot.model):
        scalar_v[slot.idx_v] = slot.scalar
    p = perturbations
    a, c = float(p.inertia), float(p.com_shift)
    low, high = _range(p.payload, "payload")
    return PlantParameters(
        scale=rng.uniform(1.0 - a, 1.0 + a, (samples, n)),
        com_shift=rng.uniform(-c, c, (samples, n, 3)),
        viscous=rng.uniform(0.0, float(p.viscous), (samples, nv)) * scalar_v,
        coulomb=rng.uniform(0.0, float(p.coulomb), (samples, nv)) * scalar_v,
        payload=rng.uniform(low, high, samples),
    )


def perturbed_plant(
    robot: Robot,
    scale: ArrayLike,
    com_shift: Any,
    viscous: Any,
    coulomb: Any,
    payload: float,
) -> Robot:
    """A copy of ``robot`` with the perturbations of the module docstring applied.

    Args:
        robot: the nominal robot.
        scale: mass and inertia factors, shape (n,) (n = njoints − 1 bodies), > 0.
        com_shift: centre-of-mass shifts [m], shape (n, 3), in each joint's frame.
        viscous: added viscous friction per velocity coordinate, shape (nv,), >= 0.
        coulomb: added Coulomb friction per velocity coordinate, shape (nv,), >= 0.
        payload: point mass at the tip frame's origin [kg], >= 0 (the robot needs a tip if > 0).
    """
    n = robot.model.njoints - 1
    shifts = np.asarray(com_shift, dtype=float)
    if shifts.shape != (n, 3) or not np.isfinite(shifts).all():
        raise InputError("com_shift", f"finite shifts of shape ({n}, 3) [m]", describe(com_shift))
    viscous = vector(viscous, robot.nv, "viscous")
    coulomb = vector(coulomb, robot.nv, "coulomb")
    if (viscous < 0).any() or (coulomb < 0).any():
        raise InputError("viscous, coulomb", "coefficients >= 0", "a negative coefficient")
    payload = scalar(payload, "payload", nonnegative=True)
    model = robot.with_scaled_inertias(scale).model.copy()
    for jid in range(1, model.njoints):
        inertia = model.inertias[jid]
        model.inertias[jid] = pin.Inertia(
            inertia.mass, inertia.lever + shifts[jid - 1], inertia.inertia
        )
    if payload > 0.0:
        if robot.tip is None:
            raise MetadataError(f"{robot.name} has no tip frame to carry a payload")
        frame = model.frames[robot.frame_id()]
        point = pin.Inertia(payload, np.zeros(3), np.zeros((3, 3)))
        model.appendBodyToJoint(frame.parentJoint, point, frame.placement)
    plant = Robot(model, robot.info, robot.force_elements)
    extra = [
        ForceElementSpec(kind, (slot.name,), float(values[slot.idx_v]))
        for slot in joint_slots(model)
        if slot.scalar
        for kind, values in (("viscous", viscous), ("coulomb", coulomb))
        if values[slot.idx_v] > 0.0
    ]
    return with_force_elements(plant, extra, replace=False) if extra else plant


@dataclass(frozen=True)
class _Job:
    robot: Robot
    controller: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    reference: Reference
    parameters: PlantParameters
    q0: np.ndarray
    v0: np.ndarray
    t_final: float
    dt: float
    integrator: str
    recorded: np.ndarray


def _run_chunk(job: _Job, indices: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, bool]]:
    """Per sample: ‖e(t)‖₂ and ‖τ(t)‖₂ at the recorded steps, and whether it diverged."""
    robot, controller = private_copy(job.robot, job.controller)
    model = robot.model
    out = []
    for i in indices:
        plant = perturbed_plant(robot, *job.parameters.row(int(i)))
        try:
            with np.errstate(all="ignore"):
                traj = simulate(
                    robot,
                    controller,
                    job.q0,
                    job.v0,
                    job.t_final,
                    job.dt,
                    job.integrator,
                    plant=plant,
                )
        except SimulationError as exc:
            if not diverged(exc):
                raise
            out.append((np.empty(0), np.empty(0), True))
            continue
        k = job.recorded
        error = np.array(
            [
                pin.difference(model, job.reference(t)[0], q)
                for t, q in zip(traj.t[k], traj.q[k], strict=True)
            ]
        )
        effort = traj.tau[k]
        out.append((np.linalg.norm(error, axis=1), np.linalg.norm(effort, axis=1), False))
    return out


@dataclass(frozen=True)
class MonteCarlo:
    """The outcome of a Monte Carlo study (k samples, m quantile levels, r recorded times).

    Diverged samples (their motion blew up) have inf in every metric and in their rows of the
    time series; the quantiles are empirical (inverted CDF: each is one sample's value).

    Attributes:
        perturbations: what the plants were drawn from; seed: the generator's seed.
        parameters: the drawn plants (:class:`PlantParameters`).
        times: the recorded times [s], shape (r,) (every ``record_every``-th step and the last).
        error: ‖e(t)‖₂ per sample [rad, m], shape (k, r), e = q ⊖ q_d.
        effort: ‖τ(t)‖₂ per sample [N m, N], shape (k, r).
        rms_error: √(mean of ‖e‖² over the recorded times) [rad, m], shape (k,).
        max_error: max of ‖e‖ over the recorded times [rad, m], shape (k,).
        final_error: ‖e(t_final)‖ [rad, m], shape (k,).
        rms_effort: √(mean of ‖τ‖² over the recorded times) [N m, N], shape (k,).
        max_effort: max of ‖τ‖ over the recorded times [N m, N], shape (k,).
        diverged: whether each sample's motion diverged, shape (k,).
        levels: the quantile levels, shape (m,).
        quantiles: per metric name (:data:`METRICS`), its quantiles at ``levels``, shape (m,).
        error_quantiles: quantiles of ‖e(t)‖ at every recorded time, shape (m, r).
        effort_quantiles: quantiles of ‖τ(t)‖, shape (m, r).
    """

    perturbations: Perturbations
    seed: int
    parameters: PlantParameters
    times: np.ndarray
    error: np.ndarray
    effort: np.ndarray
    rms_error: np.ndarray
    max_error: np.ndarray
    final_error: np.ndarray
    rms_effort: np.ndarray
    max_effort: np.ndarray
    diverged: np.ndarray
    levels: np.ndarray
    quantiles: dict[str, np.ndarray]
    error_quantiles: np.ndarray
    effort_quantiles: np.ndarray

    def figure(self, path: str | Path, title: str | None = None) -> Any:
        """Error and effort quantile bands against time (``pinarm.viz.sweeps.quantile_bands``)."""
        from pinarm.viz.sweeps import quantile_bands

        return quantile_bands(
            self.times,
            {"‖e‖ = ‖q ⊖ q_d‖ [rad]": self.error_quantiles, "‖τ‖ [N m]": self.effort_quantiles},
            self.levels,
            path,
            title=title or f"Monte Carlo, {len(self.parameters)} plants",
        )


def _quantiles(x: np.ndarray, levels: np.ndarray) -> NDArray[np.float64]:
    return np.quantile(x, levels, axis=0, method="inverted_cdf")


def monte_carlo(
    robot: Robot,
    controller: Callable[[float, np.ndarray, np.ndarray], Any],
    perturbations: Perturbations,
    *,
    samples: int = 64,
    seed: int = 0,
    t_final: float = 2.0,
    dt: float = 1e-3,
    reference: Any = None,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    integrator: str = "rk4",
    record_every: int | None = None,
    levels: Sequence[float] = LEVELS,
    executor: Any = None,
    batch_size: int | None = None,
    progress: bool = False,
) -> MonteCarlo:
    """Simulate ``controller`` (designed on ``robot``) on ``samples`` perturbed plants.

    Args:
        robot: the nominal robot, the controller's model.
        controller: ``controller(t, q, v) -> tau`` (picklable for process pools and Dask).
        perturbations: the ranges of the plant parameters (:class:`Perturbations`).
        samples: number of plants, >= 1.
        seed: seed of ``numpy.random.default_rng`` for the draws.
        t_final: horizon [s]; dt: step [s]; integrator: one of pinarm.sim's.
        reference: the desired motion the error is measured against: a set-point, a
            :class:`~pinarm.control.references.Reference` or a callable t -> (q_d, v_d, a_d);
            default the controller's ``reference`` (joint-space controllers have one).
        q0: initial configuration [rad, m] (default: the reference at t = 0).
        v0: initial velocity [rad/s, m/s] (default: the reference at t = 0).
        record_every: keep ‖e‖ and ‖τ‖ at every k-th step (default: about 200 points).
        levels: quantile levels in [0, 1].
        executor: as for :func:`~pinarm.analysis.region_of_attraction`.
        batch_size: as for :func:`~pinarm.analysis.region_of_attraction`.
        progress: as for :func:`~pinarm.analysis.region_of_attraction`.

    Raises:
        InputError: a wrong argument (naming it), a controller that cannot travel to the tasks or
            returns a wrong shape.
        UnknownNameError: an unknown integrator.
        SimulationError: a simulation stopped on an error of the controller (chained to it).
    """
    if not isinstance(robot, Robot):
        raise InputError("robot", "a pinarm.Robot (see pinarm.load)", describe(robot))
    if not callable(controller):
        raise InputError(
            "controller", "a callable controller(t, q, v) -> tau", describe(controller)
        )
    if not isinstance(perturbations, Perturbations):
        raise InputError(
            "perturbations", "a pinarm.analysis.Perturbations", describe(perturbations)
        )
    for name, value in (("samples", samples), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
            raise InputError(name, "an integer >= 0", describe(value))
    if samples < 1:
        raise InputError("samples", "an integer >= 1", samples)
    t_final = scalar(t_final, "t_final", positive=True)
    dt = scalar(dt, "dt", positive=True)
    integrator_named(integrator)
    if reference is None:
        reference = getattr(controller, "reference", None)
        if not (isinstance(reference, Reference) and reference.nq == robot.nq):
            raise InputError(
                "reference",
                f"the desired motion in joint space ({robot.nq} positions): the controller has "
                "none",
                describe(reference),
            )
    reference = as_reference(reference, robot.nq, robot.nv)
    q_d0, v_d0, _ = reference(0.0)
    q0 = np.array(q_d0 if q0 is None else vector(q0, robot.nq, "q0"))
    v0 = np.array(v_d0 if v0 is None else vector(v0, robot.nv, "v0"))
    grid = np.array(time_grid(t_final, dt, 16 * int(samples)))  # ‖e‖, ‖τ‖ of every sample
    if record_every is None:
        record_every = max(1, (grid.shape[0] - 1) // 200)
    if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
        raise InputError("record_every", "an integer >= 1", describe(record_every))
    recorded = np.unique(np.r_[np.arange(0, grid.shape[0], record_every), grid.shape[0] - 1])
    lv = np.array(vector(np.atleast_1d(np.asarray(levels, dtype=float)), len(levels), "levels"))
    if not ((lv >= 0.0) & (lv <= 1.0)).all():
        raise InputError("levels", "quantile levels in [0, 1]", describe(levels))
    if _range(perturbations.payload, "payload")[1] > 0.0 and robot.tip is None:
        raise InputError("perturbations", "no payload: the robot has no tip frame", robot.name)

    parameters = draw_plants(robot, perturbations, int(samples), int(seed))
    job = _Job(robot, controller, reference, parameters, q0, v0, t_final, dt, integrator, recorded)
    rows = run_chunks(
        _run_chunk,
        job,
        np.arange(samples),
        travelling={"controller": controller, "reference": reference},
        executor=executor,
        batch_size=batch_size,
        progress=progress,
        label="Monte Carlo",
    )
    times = grid[recorded]
    r = times.shape[0]
    error = np.array([np.full(r, np.inf) if bad else e for e, _, bad in rows])
    effort = np.array([np.full(r, np.inf) if bad else f for _, f, bad in rows])
    metrics = {
        "rms_error": np.sqrt(np.mean(error**2, axis=1)),
        "max_error": error.max(axis=1),
        "final_error": error[:, -1],
        "rms_effort": np.sqrt(np.mean(effort**2, axis=1)),
        "max_effort": effort.max(axis=1),
    }
    return MonteCarlo(
        perturbations=perturbations,
        seed=int(seed),
        parameters=parameters,
        times=times,
        error=error,
        effort=effort,
        diverged=np.array([bad for _, _, bad in rows], dtype=bool),
        levels=lv,
        quantiles={name: _quantiles(values, lv) for name, values in metrics.items()},
        error_quantiles=_quantiles(error, lv),
        effort_quantiles=_quantiles(effort, lv),
        **metrics,
    )
