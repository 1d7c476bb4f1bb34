"""Computed torque on the Panda arm under drawn model errors: a Monte Carlo robustness study.

MLS §5.3 (after Prop. 4.10): "errors in modeling will result in errors in tracking". The
``model_error`` entry shows it for one plant; here the controller (computed torque, MLS eq.
(4.49), K_p = 100 I, K_v = 20 I, designed on the nominal ``panda_arm``) tracks a sinusoid about
the ready pose on plants drawn at random: every body's mass and rotational inertia scaled by a
factor in [0.9, 1.1] and a payload of 0 to 1 kg at the tool centre point
(:func:`pinarm.analysis.monte_carlo`, seeded). The nominal plant tracks exactly; the drawn ones
keep a bounded, non-zero error whose quantiles over the samples are drawn against time. The
payload is the error that the arm feels most: the effort grows with it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import pinarm
from pinarm.analysis import Perturbations, monte_carlo
from pinarm.control import ComputedTorque, Sinusoid
from pinarm.examples.report import Report, computed

__all__ = ["KEY", "PERTURBATIONS", "READY", "ROBOT", "run"]

KEY = "monte_carlo_computed_torque"
ROBOT = "panda_arm"
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])  # [rad]
AMPLITUDE, OMEGA = 0.3, 2.0  # [rad], [rad/s]
KP, KV = 100.0, 20.0
PERTURBATIONS = Perturbations(inertia=0.1, payload=(0.0, 1.0))
SAMPLES, SEED = 24, 2024
T_FINAL, DT = 2.0, 2e-3  # [s]


def run(out: Path | None = None) -> Report:
    """The study, a perfect-model baseline, the quantile rows and the figure."""
    robot = pinarm.load(ROBOT)
    reference = Sinusoid(np.full(7, AMPLITUDE), OMEGA, offset=READY)
    controller = ComputedTorque(robot, reference, KP, KV)
    settings: dict[str, Any] = {"t_final": T_FINAL, "dt": DT, "seed": SEED}
    study = monte_carlo(robot, controller, PERTURBATIONS, samples=SAMPLES, **settings)
    baseline = monte_carlo(
        robot, controller, Perturbations(), samples=1, executor="serial", **settings
    )
    figures: tuple[str, ...] = ()
    if out is not None:
        saved = study.figure(
            Path(out) / "monte_carlo_error_quantiles.png",
            title=f"Panda arm, computed torque: {SAMPLES} plants, inertia ±10 %, payload 0–1 kg",
        )
        figures = (str(saved.path),)
    levels = [f"{level:.0%}" for level in study.levels]
    payload = study.parameters.payload
    correlation = float(np.corrcoef(payload, study.rms_effort)[0, 1])
    q = study.quantiles
    rows = (
        computed("quantile levels", levels),
        computed("max ‖e‖ over 0–2 s at those levels [rad]", q["max_error"]),
        computed("rms ‖e‖ at those levels [rad]", q["rms_error"]),
        computed("final ‖e(2 s)‖ at those levels [rad]", q["final_error"]),
        computed("rms ‖τ‖ at those levels [N m]", q["rms_effort"]),
        computed("nominal plant: max ‖e‖ [rad]", baseline.max_error[0]),
        computed("correlation of payload mass and rms ‖τ‖", correlation),
    )
    checks = {
        "nominal plant: the error vanishes (< 1e-8 rad)": bool(baseline.max_error[0] < 1e-8),
        "drawn plants: no motion diverges": not study.diverged.any(),
        "drawn plants: bounded error (95 % quantile of max ‖e‖ < 0.2 rad)": bool(
            q["max_error"][-1] < 0.2
        ),
        "drawn plants: non-zero error (5 % quantile of max ‖e‖ > 1e-3 rad)": bool(
            q["max_error"][0] > 1e-3
        ),
        "a heavier payload needs more effort (correlation > 0.5)": correlation > 0.5,
    }
    return Report(
        key=KEY,
        title="Panda arm: computed torque under ±10 % inertia errors and a tip payload",
        source="mls-ch4-robot-dynamics-and-control.txt §5.3 (after Prop. 4.10)",
        rows=rows,
        checks=checks,
        figures=figures,
    )
