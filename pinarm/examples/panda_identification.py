"""Identification of a Panda arm from its joint logs, and what the identified model buys.

Gaz et al., "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of Feasible
Parameters Using Penalty-Based Optimization", IEEE RA-L 4(4), 2019: 43 inertial + 21 friction
base parameters, a Fourier excitation of condition number 121.88, validation torque RMS about
0.16–1.0 N m per joint.

1. The "true" arm differs from ``panda_arm``: every body's mass and rotational inertia scaled
   by a factor drawn in [0.85, 1.15] and its centre of mass moved by up to 1 cm per axis (both
   keep every body physical), a 1 kg point payload at the flange (``panda_link8``), and joint
   friction of the published size: viscous :data:`VISCOUS` (0.05–0.6 N m s/rad) and Coulomb
   :data:`COULOMB` (0.2–1.2 N m) on top of the URDF's 0.003 N m s/rad.
2. An excitation (:func:`pinarm.identification.excitation`, 5 harmonics, period
   :data:`PERIOD`, :data:`ITERATIONS` SLSQP iterations from a fixed seed: deterministic)
   is tracked by computed torque designed on the nominal model (K_p = 100, K_v = 20) on the
   true arm (:func:`pinarm.sim.simulate`, RK4, 2 ms).
3. The log a controller would record: sample times 1.02 ± 0.19 ms (jittered, normal), q with
   encoder noise σ = 1e-4 rad, the commanded torques with noise σ = 0.05 N m, no velocity or
   acceleration; :class:`~pinarm.identification.Measurements` resamples, filters (10 Hz) and
   differentiates it; :func:`~pinarm.identification.identify` with ``method="consistent"``.
4. Validation on another trajectory (a random Fourier excitation, seed :data:`VALIDATION_SEED`)
   tracked the same way: the held-out torque RMS per joint of the identified model against the
   nominal URDF's.
5. Computed torque along the validation trajectory with the identified model (its inertias
   and friction, :attr:`pinarm.identification.Identification.robot`) and with the nominal
   one, both on the true arm: the tracking errors side by side.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicHermiteSpline

import pinarm
from pinarm.analysis import perturbed_plant
from pinarm.control import ComputedTorque
from pinarm.errors import LimitWarning
from pinarm.examples.report import Motion, Report, compare, computed
from pinarm.identification import (
    Excitation,
    Measurements,
    excitation,
    identify,
    pseudo_inertia,
)
from pinarm.identification.report import write_report
from pinarm.sim import Trajectory, simulate

__all__ = [
    "COULOMB",
    "DT",
    "ITERATIONS",
    "KEY",
    "LOG_SEED",
    "PERIOD",
    "ROBOT",
    "SAMPLES",
    "SCALE",
    "SEED",
    "SHIFT",
    "VALIDATION_SEED",
    "VISCOUS",
    "joint_log",
    "run",
    "track",
    "true_arm",
]

KEY = "panda_identification"
ROBOT = "panda_arm"
SEED = 2019  # the true arm's draw
SCALE = (0.85, 1.15)  # mass and rotational inertia factors
SHIFT = 0.01  # centre-of-mass shift per axis [m]
PAYLOAD, FLANGE = 1.0, "panda_link8"  # [kg]
VISCOUS = np.array([0.6, 0.5, 0.4, 0.35, 0.15, 0.1, 0.05])  # [N m s/rad]
COULOMB = np.array([1.2, 1.0, 0.8, 0.9, 0.4, 0.3, 0.2])  # [N m]
PERIOD = 10.0  # the excitation's period [s]
ITERATIONS = 25  # its SLSQP iterations
SAMPLES = 60  # its objective's time samples per period
VALIDATION_SEED = 7
KP, KV = 100.0, 20.0
DT = 2e-3  # simulation step [s]
SAMPLE_TIME, JITTER = 1.02e-3, 0.19e-3  # log sample time and its standard deviation [s]
Q_NOISE, TAU_NOISE = 1e-4, 0.05  # [rad], [N m]
LOG_SEED = 11
GAZ_CONDITION, GAZ_RANK = "121.88", "64"


def true_arm(nominal: pinarm.Robot) -> pinarm.Robot:
    """The arm the logs come from (module docstring, item 1)."""
    rng = np.random.default_rng(SEED)
    n = nominal.model.njoints - 1
    plant = perturbed_plant(
        nominal,
        rng.uniform(*SCALE, n),
        rng.uniform(-SHIFT, SHIFT, (n, 3)),
        VISCOUS,
        COULOMB,
        0.0,
    )
    model = plant.model
    flange = model.frames[model.getFrameId(FLANGE)]
    point = pin.Inertia(PAYLOAD, np.zeros(3), np.zeros((3, 3)))
    model.appendBodyToJoint(flange.parentJoint, point, flange.placement)
    return plant


def track(
    model: pinarm.Robot, plant: pinarm.Robot, reference: Excitation, t_final: float
) -> Trajectory:
    """Computed torque designed on ``model`` tracking ``reference`` on ``plant``, from rest."""
    controller = ComputedTorque(model, reference, KP, KV)
    q0, v0, _ = reference(0.0)
    with warnings.catch_warnings():  # the true arm's limits are not the point here
        warnings.simplefilter("ignore", LimitWarning)
        return simulate(model, controller, q0, v0, t_final, DT, plant=plant)


def joint_log(trajectory: Trajectory, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What a controller logs of ``trajectory`` (module docstring, item 3): sample times
    [s], shape (N,), positions [rad] and torques [N m], shapes (N, 7)."""
    rng = np.random.default_rng(seed)
    end = float(trajectory.t[-1])
    steps = rng.normal(SAMPLE_TIME, JITTER, int(1.2 * end / SAMPLE_TIME))
    t = np.cumsum(np.clip(steps, 0.1 * SAMPLE_TIME, None))
    t = t[t < end]
    q = CubicHermiteSpline(trajectory.t, trajectory.q, trajectory.v)(t)
    tau = np.stack([np.interp(t, trajectory.t, x) for x in trajectory.tau.T], axis=1)
    return t, q + rng.normal(0.0, Q_NOISE, q.shape), tau + rng.normal(0.0, TAU_NOISE, tau.shape)


def _rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(x**2, axis=0))


def _tracking_figure(
    runs: dict[str, Trajectory], reference: Excitation, robot: pinarm.Robot, path: Path
) -> Path:
    """‖e(t)‖ of each run (log scale) and the per-joint RMS errors side by side."""
    from pinarm.viz.plots import _figure, _save

    figure = _figure(2, 1, (6.4, 6.0))
    top, bottom = figure.axes
    joints = [j.replace("panda_", "") for j in robot.joint_names]
    width = 0.8 / len(runs)
    for m, (label, run) in enumerate(runs.items()):
        error = run.q - reference(run.t)[0]
        top.semilogy(run.t, np.linalg.norm(error, axis=1) + 1e-12, lw=1.0, label=label)
        x = np.arange(len(joints)) + (m - (len(runs) - 1) / 2) * width
        bottom.bar(x, _rms(error), width, label=label)
    top.set_ylim(bottom=1e-4)  # both start on the reference: e(0) = 0
    top.set_xlabel("t [s]")
    top.set_ylabel("‖q − q_d‖ [rad]")
    top.legend(fontsize=8)
    top.grid(True, which="both", alpha=0.3)
    bottom.set_yscale("log")
    bottom.set_xticks(np.arange(len(joints)), joints, fontsize=8)
    bottom.set_xlabel("joint [-]")
    bottom.set_ylabel("RMS |q_i − q_d,i| [rad]")
    bottom.legend(fontsize=8)
    bottom.grid(True, axis="y", which="both", alpha=0.3)
    figure.suptitle("Computed torque on the true arm: identified vs nominal model", fontsize=11)
    return _save(figure, path).path


def run(out: Path | None = None) -> Report:
    """Identify the true arm from a simulated log; validate; compare computed torque."""
    nominal = pinarm.load(ROBOT)
    plant = true_arm(nominal)
    ex = excitation(nominal, period=PERIOD, iterations=ITERATIONS, samples=SAMPLES)
    check = excitation(nominal, period=PERIOD, iterations=0, rng=VALIDATION_SEED, samples=20)

    logged = track(nominal, plant, ex, ex.period)
    data = Measurements(*joint_log(logged, LOG_SEED))
    ident = identify(nominal, data, method="consistent")

    nominal_run = track(nominal, plant, check, check.period)
    validation = Measurements(*joint_log(nominal_run, LOG_SEED + 1))
    identified_run = track(ident.robot, plant, check, check.period)

    held_out = ident.rms(validation)
    nominal_torque = nominal.rnea(validation.q, validation.v, validation.a)
    held_out_nominal = _rms(validation.tau - nominal_torque)
    errors = {
        "identified model": identified_run.q - check(identified_run.t)[0],
        "nominal model": nominal_run.q - check(nominal_run.t)[0],
    }
    rms_error = {k: _rms(e) for k, e in errors.items()}
    max_error = {k: float(np.abs(e).max()) for k, e in errors.items()}
    pseudo_min = min(
        float(np.linalg.eigvalsh(pseudo_inertia(row))[0])
        for row in ident.parameters[: 10 * 7].reshape(7, 10)
    )
    identified_friction = {
        "viscous": [ident.friction[j]["viscous"] for j in nominal.joint_names],
        "coulomb": [ident.friction[j]["coulomb"] for j in nominal.joint_names],
    }
    rows = (
        compare(
            "base parameters (rank of the 64-column regressor)", len(ident.base_names), GAZ_RANK
        ),
        computed(
            "excitation: condition number of the column-scaled base regressor",
            ex.condition_number,
            f"Gaz et al.'s excitation: {GAZ_CONDITION}; "
            f"random start {ex.initial_condition_number:.4g}",
        ),
        computed(
            "excitation: optimization time [s]",
            round(ex.seconds, 2),
            f"{ex.iterations} SLSQP iterations",
        ),
        computed("validation trajectory: condition number", check.condition_number),
        computed("log: samples (after resampling, filter edges, decimation)", len(data.t)),
        computed("identification data: torque residual RMS per joint [N m]", ident.residual_rms),
        computed(
            "held-out torque RMS per joint, identified model [N m]",
            held_out,
            "Gaz et al.: 0.16–1.0 N m",
        ),
        computed("held-out torque RMS per joint, nominal URDF [N m]", held_out_nominal),
        computed(
            "identified viscous friction [N m s/rad]",
            identified_friction["viscous"],
            f"true {(VISCOUS + 0.003).tolist()}",
        ),
        computed(
            "identified Coulomb friction [N m]",
            identified_friction["coulomb"],
            f"true {COULOMB.tolist()}",
        ),
        computed("identified: smallest pseudo-inertia eigenvalue [kg m²]", pseudo_min),
        computed(
            "computed torque, identified model: RMS error per joint [rad]",
            rms_error["identified model"],
        ),
        computed(
            "computed torque, nominal model: RMS error per joint [rad]", rms_error["nominal model"]
        ),
        computed("computed torque, identified model: max |e| [rad]", max_error["identified model"]),
        computed("computed torque, nominal model: max |e| [rad]", max_error["nominal model"]),
    )
    checks = {
        "64 base parameters (43 inertial + 21 friction), as Gaz et al.": len(ident.base_names)
        == 64,
        "the excitation is better conditioned than Gaz et al.'s 121.88": ex.condition_number
        < float(GAZ_CONDITION),
        "consistent: every pseudo-inertia positive definite": pseudo_min > 0,
        "held-out RMS of the identified model < 0.25 × the nominal URDF's, every joint": bool(
            (held_out < 0.25 * held_out_nominal).all()
        ),
        "the identified model tracks better (RMS error, every joint)": bool(
            (rms_error["identified model"] < rms_error["nominal model"]).all()
        ),
    }
    figures: tuple[str, ...] = ()
    if out is not None:
        folder = Path(out)
        written = write_report(
            ident,
            data,
            folder,
            validation=validation,
            validation_compare={"nominal URDF": nominal_torque},
        )
        tracking = _tracking_figure(
            {"identified model": identified_run, "nominal model": nominal_run},
            check,
            nominal,
            folder / "tracking_identified_vs_nominal.png",
        )
        figures = tuple(str(p) for p in (*written.figures, tracking))
    motions = (
        Motion(
            "excitation",
            ROBOT,
            logged,
            "the optimized excitation, tracked on the true arm (the identification log)",
            desired_q=ex(logged.t)[0],
        ),
        Motion(
            "validation_identified",
            ROBOT,
            identified_run,
            "validation trajectory: computed torque with the identified model",
            desired_q=check(identified_run.t)[0],
        ),
    )
    return Report(
        key=KEY,
        title=(
            "Panda arm: excitation, consistent identification, "
            "computed torque identified vs nominal"
        ),
        source="Gaz et al., IEEE RA-L 4(4), 2019; Swevers et al., IEEE T-RA 13(5), 1997",
        rows=rows,
        checks=checks,
        figures=figures,
        motions=motions,
    )
