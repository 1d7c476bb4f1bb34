"""Exam Ex. 4, continued: the Pendubot's LQR region of attraction on a fine grid slice.

The LQR of the ``pendubot`` entry (Q = diag(10, 10, 1, 1), R = 1 at the upright equilibrium
(π/2, 0)) is simulated from every state of a fine grid in the slice of initial angles at rest,
|Δq_i| ≤ 0.6 rad, through :func:`pinarm.analysis.region_of_attraction` on its default executor
(a process pool; a ``distributed.Client`` runs the same code on a cluster). The fine grid holds
the coarse 9 × 9 grid of the ``pendubot`` entry, and the two runs give the same verdict there,
with other chunks, other workers and other neighbours in the batch.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import pinarm
from pinarm.analysis import (
    StateFeedback,
    forced_equilibrium,
    grid_samples,
    linearize,
    lqr,
    region_of_attraction,
)
from pinarm.examples import pendubot
from pinarm.examples.report import Report, computed

__all__ = ["KEY", "POINTS", "ROBOT", "run"]

KEY = "pendubot_region_of_attraction"
ROBOT = "pendubot"
POINTS = 3 * (pendubot.ROA_POINTS - 1) + 1  # 25: every coarse point is a fine one


def run(out: Path | None = None) -> Report:
    """The fine-grid region of attraction, its figure and its agreement with the coarse grid."""
    robot = pinarm.load(ROBOT)
    q_up = robot.configuration("upright")
    lin = linearize(robot, q_up, np.zeros(2), forced_equilibrium(robot, q_up))
    design = lqr(lin.A, lin.B, pendubot.Q_WEIGHT, pendubot.R_WEIGHT)
    controller = StateFeedback.about(lin, design.K, wrap=[True, True])
    span = pendubot.ROA_SPAN
    settings: dict[str, Any] = {
        "t_final": pendubot.ROA_T,
        "dt": 5e-3,
        "tol": pendubot.ROA_TOL,
        "wrap": [1, 1],
    }
    fine = region_of_attraction(
        robot,
        controller,
        lin.x0,
        grid_samples(lin.x0, [0, 1], [span, span], POINTS),
        **settings,
    )
    coarse_points = pendubot.ROA_POINTS
    coarse = region_of_attraction(
        robot,
        controller,
        lin.x0,
        grid_samples(lin.x0, [0, 1], [span, span], coarse_points),
        executor="serial",
        **settings,
    )
    step = (POINTS - 1) // (coarse_points - 1)
    on_coarse = fine.attracted.reshape(POINTS, POINTS)[::step, ::step].ravel()
    error_fine = fine.final_error.reshape(POINTS, POINTS)[::step, ::step].ravel()
    finite = np.isfinite(coarse.final_error)
    same_errors = bool(
        np.array_equal(np.isfinite(error_fine), finite)
        and np.all(np.abs(error_fine[finite] - coarse.final_error[finite]) <= 1e-12)
    )
    figures: tuple[str, ...] = ()
    if out is not None:
        from pinarm.viz.sweeps import attraction_map

        line = np.linspace(-span, span, POINTS)
        saved = attraction_map(
            line,
            line,
            fine.attracted.reshape(POINTS, POINTS),
            Path(out) / "pendubot_roa_fine.png",
            xlabel="Δq1 [rad]",
            ylabel="Δq2 [rad]",
            title=f"Pendubot LQR, upright: {POINTS} × {POINTS} initial angles at rest",
        )
        figures = (str(saved.path),)
    rows = (
        computed(
            "grid of initial angles at rest (points per axis, |Δq_i| ≤ span [rad])", [POINTS, span]
        ),
        computed("share of the fine grid attracted", fine.fraction),
        computed("inner radius ‖Δq‖∞ of the fine grid [rad]", fine.radius),
        computed(
            f"share of the coarse {coarse_points} × {coarse_points} grid attracted (pendubot)",
            coarse.fraction,
        ),
        computed("diverged initial states of the fine grid", int(np.isinf(fine.final_error).sum())),
    )
    checks = {
        "the equilibrium itself is attracted": bool(fine.attracted[(POINTS * POINTS) // 2]),
        "both outcomes occur on the slice": 0.0 < fine.fraction < 1.0,
        "coarse and fine grids agree on their common states (verdicts, errors to 1e-12)": bool(
            np.array_equal(on_coarse, coarse.attracted) and same_errors
        ),
        "the fine grid's inner radius is at most the coarse one's": fine.radius
        <= coarse.radius + 1e-12,
    }
    return Report(
        key=KEY,
        title="Pendubot: LQR region of attraction on a fine grid, through the executor",
        source="robotics2-exam-2024-07-08 Ex. 4 (local stabilization)",
        rows=rows,
        checks=checks,
        figures=figures,
    )
