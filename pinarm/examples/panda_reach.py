"""A reach on a real arm: the Panda (``panda_arm``, fingers locked) goes from its ready pose to a
grasp, within its URDF limits.

1. Inverse kinematics (:func:`pinarm.ik.solve`) of three hand poses, the hand pointing down: a
   via pose above the way, the pre-grasp 15 cm above the grasp, and the grasp; each solve starts
   from the previous answer (so consecutive configurations are close) and respects the joint
   limits.
2. Joint space: computed torque (MLS eq. (4.49), K_p = 100, K_v = 20: ζ = 1) along a quintic
   :class:`~pinarm.control.references.Waypoints` reference ready → via → pre-grasp in 2 s,
   the arm starting 0.05 rad off the reference on every joint; ``limits="saturate"``: efforts
   clipped to the URDF effort limits, positions and velocities checked against theirs.
3. Workspace: the tip follows the straight line pre-grasp → grasp (a minimum-jerk
   :class:`~pinarm.control.references.Quintic` of the tip position, 1.5 s) under workspace
   computed torque in its redundant form (7 joints, a 3-D tip task: the exam's eqs. (4) and (6),
   q̈ = J⁺(r̈_c − J̇q̇) + (I − J⁺J) q̈0 with q̈0 = −K_v q̇, τ = M q̈ + C q̇ + g:
   :class:`~pinarm.control.redundancy.RedundancyController`), so that ë + K_D ė + K_P e = 0
   along the line. The task holds the tip's position only; the hand's orientation is free and
   its change is reported.
4. Step 2 again with gains 100 times higher (K_p = 10⁴, K_v = 200): from the same offset the law
   asks for more than the URDF efforts; they saturate, and the row and the figure show for how
   long, with the limit violations that follow.
5. Timing without hand-picked times, along the same waypoints ready → via → pre-grasp: the
   time-optimal timing (:func:`~pinarm.control.timing.time_optimal`, TOPP-RA) of the joint path
   through them within the URDF velocity and effort limits, the limit that binds on each part of
   it (the largest of |v_i|/v_max,i and |τ_i|/τ_max,i, sampled at 1 kHz, when it is at least
   0.99), and :meth:`~pinarm.control.references.Waypoints.fastest`: the same
   quintic reference as step 2 with the fastest times that keep it within those limits.
6. The line of step 3 as a tool path: :class:`~pinarm.control.cartesian.CartesianLine`
   pre-grasp → grasp (the hand pointing down all along), 200 poses by
   :func:`pinarm.ik.track` from the pre-grasp answer (each warm-started from the previous one,
   a joint step above its ``max_step`` a failure), and the joint path through the 200 answers
   timed by :func:`~pinarm.control.timing.time_optimal`; between the samples the tip leaves the
   line by the distance reported (sampled at 1 kHz), and the motion is played back.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import pinarm
from pinarm import ik
from pinarm.control import (
    CartesianLine,
    ComputedTorque,
    JointPath,
    LimitRatios,
    Quintic,
    RedundancyController,
    TipTask,
    Waypoints,
    time_optimal,
)
from pinarm.control.timing import ROUNDING
from pinarm.errors import LimitWarning
from pinarm.examples.report import Motion, Report, computed, tip_positions
from pinarm.files import writer
from pinarm.ik import tracking
from pinarm.sim import Trajectory, simulate

__all__ = [
    "ABOVE",
    "DOWN",
    "DT",
    "GRASP",
    "IK_OPTIONS",
    "KEY",
    "LINE_TIME",
    "OFFSET",
    "READY",
    "ROBOT",
    "SETTLE",
    "VIA_RISE",
    "WAYPOINT_TIMES",
    "ZOOM",
    "effort_ratio",
    "line_distance",
    "poses",
    "run",
    "solve_poses",
    "violations",
    "waypoint_reference",
]

KEY = "panda_reach"
ROBOT = "panda_arm"
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
DOWN = np.diag([1.0, -1.0, -1.0])  # the hand's z axis pointing down, as at READY
GRASP = np.array([0.5, 0.25, 0.12])  # [m]
ABOVE = np.array([0.0, 0.0, 0.15])  # pre-grasp offset [m]
VIA_RISE = np.array([0.0, 0.0, 0.1])  # the via pose: above the middle of the way [m]
OFFSET = 0.05  # initial joint offset from the reference [rad]
WAYPOINT_TIMES = (0.0, 1.0, 2.0)  # [s]
KP, KV = 100.0, 20.0
HIGH_KP, HIGH_KV = 1e4, 200.0
LINE_TIME = 1.5  # [s]
TASK_KP, TASK_KD, NULL_KV = 100.0, 20.0, 10.0
SETTLE = 0.5  # simulated time after each reference ends [s]
DT = 2e-3  # [s]
ZOOM = 0.15  # the effort figure's close-up of the high-gain start [s]
IK_OPTIONS: dict[str, Any] = {"time_budget": 1.0, "max_restarts": 50, "rng": 0}  # reproducible
BINDS = 0.99  # a limit binds where its ratio is at least this
RATIO_DT = 1e-3  # the limit ratios' sample period [s]
TOOL_SAMPLES = 200  # poses along the tool line


def effort_ratio(trajectory: Trajectory, effort: np.ndarray) -> np.ndarray:
    """|τ_i(t)| / τ_max,i, shape (N, nu): 1 where the effort sits on its URDF limit."""
    return np.abs(trajectory.tau) / effort


def line_distance(points: np.ndarray, start: np.ndarray, goal: np.ndarray) -> float:
    """Largest distance of ``points`` (N, 3) from the straight line through start and goal [m]."""
    direction = (goal - start) / np.linalg.norm(goal - start)
    relative = points - start
    return float(np.linalg.norm(relative - np.outer(relative @ direction, direction), axis=1).max())


def violations(trajectory: Trajectory) -> str:
    """The trajectory's limit violations in words ("none" when it has none)."""
    if not trajectory.limit_violations:
        return "none"
    return "; ".join(
        f"{v.joint} {v.kind} {v.value:.3g} {v.unit} beyond {v.limit:.3g} "
        f"(first at t = {v.time:g} s)"
        for v in trajectory.limit_violations
    )


def _joint_run(robot: pinarm.Robot, reference: Waypoints, Kp: float, Kv: float) -> Trajectory:
    q0 = reference(0.0)[0] + OFFSET
    t_final = WAYPOINT_TIMES[-1] + SETTLE
    controller = ComputedTorque(robot, reference, Kp, Kv)
    with warnings.catch_warnings():  # the violations are rows of the report
        warnings.simplefilter("ignore", LimitWarning)
        return simulate(robot, controller, q0, np.zeros(robot.nv), t_final, DT, limits="saturate")


def _figures(
    robot: pinarm.Robot,
    runs: dict[str, Trajectory],
    desired: dict[str, np.ndarray],
    line: Trajectory,
    line_desired: np.ndarray,
    out: Path,
) -> list[Path]:
    from pinarm.viz import plots

    made = [_effort_figure(robot, runs, out / "efforts_against_urdf_limits.png")]
    for name, trajectory in runs.items():
        made.append(
            plots.joint_tracking(
                trajectory,
                desired[name],
                out / f"{name}_joint_error.png",
                robot=robot,
                title=f"computed torque through the waypoints, {name.replace('_', ' ')}: q_d − q",
            ).path
        )
    made.append(
        plots.tip_path(
            tip_positions(line),
            out / "line_tip_path.png",
            desired=line_desired,
            title="workspace computed torque: tip path pre-grasp → grasp",
        ).path
    )
    made.append(
        plots.task_tracking(
            line.t,
            tip_positions(line),
            line_desired,
            out / "line_tip_error.png",
            title="workspace computed torque: tip error along the line",
        ).path
    )
    return made


def _effort_figure(robot: pinarm.Robot, runs: dict[str, Trajectory], path: Path) -> Path:
    """τ_i / τ_max,i of each run, and the high-gain run's first 0.15 s, where it saturates."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    effort = robot.limits.effort
    panels: list[tuple[str, Trajectory, float | None]] = [
        (name, trajectory, None) for name, trajectory in runs.items()
    ]
    panels.append(("high_gains", runs["high_gains"], ZOOM))
    fig, axes = plt.subplots(len(panels), 1, figsize=(6.4, 7.6))
    for ax, (name, trajectory, window) in zip(axes, panels, strict=True):
        keep = slice(None) if window is None else trajectory.t <= window
        signed = trajectory.tau[keep] / effort
        for i, joint in enumerate(robot.actuated_joints):
            ax.plot(trajectory.t[keep], signed[:, i], lw=1.0, label=joint.replace("panda_", ""))
        for bound in (-1.0, 1.0):
            ax.axhline(bound, color="tab:red", lw=1.0, ls="--")
        label = name.replace("_", " ")
        if window is not None:
            label += f", first {window:g} s"
        ax.set_title(f"{label}: efforts ÷ URDF effort limits (dashed: ±1)", fontsize=10)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("τ / τ_max [-]")
        ax.set_ylim(-1.15, 1.15)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, ncol=4, loc="lower left")
    fig.tight_layout()
    with writer(path) as fh:
        fig.savefig(fh, format="png", dpi=100)
    plt.close(fig)
    return path


def reference_ratios(
    robot: pinarm.Robot, reference: Waypoints, dt: float = RATIO_DT
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t [s], |v_d,i|/v_max,i and |τ_d,i|/τ_max,i (τ_d = rnea(q_d, v_d, a_d)) of a Waypoints
    reference every dt from its first to its last time: shapes (m,), (m, nv), (m, nv)."""
    t = np.arange(reference.times[0], reference.times[-1] + dt / 2, dt)
    q, v, a = (np.array(x) for x in zip(*(reference(float(time)) for time in t), strict=True))
    tau = robot.rnea(q, v, a)
    return t, np.abs(v) / robot.limits.velocity, np.abs(tau) / robot.limits.effort


def binding_text(ratios: LimitRatios) -> str:
    """The limits that bind along the path, in order: "s 0.00–0.02: effort of joint4; ..."."""
    return "; ".join(
        f"s {part.s_start:.2f}–{part.s_end:.2f}: {part.kind} of "
        f"{part.joint.replace('panda_', '')} ({part.ratio:.4f})"
        for part in ratios.binding(BINDS)
    )


def _ratio_figure(
    optimal: LimitRatios, hand: tuple[np.ndarray, np.ndarray, np.ndarray], path: Path
) -> Path:
    """|v_i|/v_max,i and |τ_i|/τ_max,i along the time-optimal timing and the hand-picked one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_hand, v_hand, tau_hand = hand
    panels = [
        ("time-optimal: |v| / v_max", optimal.t, optimal.velocity),
        ("time-optimal: |τ| / τ_max", optimal.t, optimal.effort),
        ("hand-picked times: |v| / v_max", t_hand, v_hand),
        ("hand-picked times: |τ| / τ_max", t_hand, tau_hand),
    ]
    fig, axes = plt.subplots(2, 2, figsize=(9.6, 6.4), sharey=True)
    for ax, (title, t, ratio) in zip(axes.T.ravel(), panels, strict=True):
        for i, joint in enumerate(optimal.names):
            ax.plot(t, ratio[:, i], lw=1.0, label=joint.replace("panda_", ""))
        ax.axhline(1.0, color="tab:red", lw=1.0, ls="--")
        ax.set_title(title + " (dashed: the URDF limit)", fontsize=10)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("ratio [-]")
        ax.set_ylim(0.0, 1.1)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=4, loc="lower center")
    fig.tight_layout()
    with writer(path) as fh:
        fig.savefig(fh, format="png", dpi=100)
    plt.close(fig)
    return path


def poses(robot: pinarm.Robot) -> dict[str, pin.SE3]:
    """The three hand poses, in the order they are solved: via, pre-grasp, grasp."""
    pre = pin.SE3(DOWN, GRASP + ABOVE)
    middle = (robot.tip_position(READY) + pre.translation) / 2
    return {
        "via": pin.SE3(DOWN, middle + VIA_RISE),
        "pre-grasp": pre,
        "grasp": pin.SE3(DOWN, GRASP),
    }


def solve_poses(robot: pinarm.Robot) -> dict[str, ik.IKResult]:
    """IK of each pose from the previous answer (the first from READY)."""
    answers = {}
    start = READY
    for name, pose in poses(robot).items():
        answers[name] = ik.solve(robot, pose, q0=start, **IK_OPTIONS)
        start = answers[name].q
    return answers


def waypoint_reference(answers: dict[str, ik.IKResult]) -> Waypoints:
    """The quintic reference READY → via → pre-grasp at WAYPOINT_TIMES."""
    return Waypoints(WAYPOINT_TIMES, [READY, answers["via"].q, answers["pre-grasp"].q])


def run(out: Path | None = None) -> Report:
    """Solve the three poses, run the joint-space, workspace and high-gain motions; rows."""
    robot = pinarm.load(ROBOT)
    limits = robot.limits
    answers = solve_poses(robot)
    grasp, pre = poses(robot)["grasp"], poses(robot)["pre-grasp"]
    within = all(((a.q >= limits.lower) & (a.q <= limits.upper)).all() for a in answers.values())

    reference = waypoint_reference(answers)
    runs = {
        "nominal_gains": _joint_run(robot, reference, KP, KV),
        "high_gains": _joint_run(robot, reference, HIGH_KP, HIGH_KV),
    }
    desired = {name: np.array([reference(t)[0] for t in tr.t]) for name, tr in runs.items()}
    nominal, high = runs["nominal_gains"], runs["high_gains"]

    timing = time_optimal(robot, JointPath(reference.positions))
    timing_ratios = timing.ratios(robot, RATIO_DT)
    fastest = Waypoints.fastest(robot, reference.positions)
    hand_picked = reference_ratios(robot, reference)
    fastest_peak = max(x.max() for x in reference_ratios(robot, fastest)[1:])

    tool_line = CartesianLine(pre, grasp)
    tracked = ik.track(robot, tool_line.poses(TOOL_SAMPLES), answers["pre-grasp"].q)
    tool_timing = time_optimal(robot, JointPath(tracked.q))
    tool_ratios = tool_timing.ratios(robot, RATIO_DT)
    tool_q, tool_v, tool_a = tool_timing.sample(tool_ratios.t)
    tool = Trajectory.from_samples(tool_ratios.t, tool_q, tool_v, tool_a, robot=robot)
    tool_off_line = line_distance(tip_positions(tool), pre.translation, grasp.translation)
    tool_desired = tool_line.positions(tool_ratios.s)  # exact at the IK samples' s

    line_reference = Quintic(pre.translation, grasp.translation, LINE_TIME)
    controller = RedundancyController(
        robot,
        line_reference,
        Kv=NULL_KV,
        KP=TASK_KP,
        KD=TASK_KD,
        task=TipTask(robot, (0, 1, 2)),
        method="closed_form",
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LimitWarning)
        line = simulate(
            robot,
            controller,
            answers["pre-grasp"].q,
            np.zeros(robot.nv),
            LINE_TIME + SETTLE,
            DT,
            limits="saturate",
        )
    line_desired = np.array([line_reference(t)[0] for t in line.t])
    line_tip = tip_positions(line)
    on_line = line_distance(line_tip, pre.translation, grasp.translation)
    arrival = float(np.linalg.norm(line_tip[-1] - grasp.translation))
    hand = robot.frame_placement(line.q[-1])[:3, :3]
    turned = float(np.linalg.norm(pin.log3(hand.T @ DOWN)))

    effort = limits.effort
    ratios = {name: effort_ratio(tr, effort) for name, tr in runs.items()}
    ratios["line"] = effort_ratio(line, effort)
    saturated_time = {
        name: float(DT * (r >= 1.0 - 1e-12).any(axis=1).sum()) for name, r in ratios.items()
    }
    joint_error = {name: np.abs(desired[name] - tr.q).max(axis=1) for name, tr in runs.items()}

    def peak(name: str) -> str:
        r = ratios[name]
        k = int(np.argmax(r.max(axis=0)))
        return f"{r.max():.3f} ({robot.actuated_joints[k]}: {r[:, k].max() * effort[k]:.3g} N m)"

    rows = [computed("URDF effort limits τ_max [N m]", effort)]
    for name, a in answers.items():
        rows += [
            computed(f"IK {name}: position error [m]", a.position_error),
            computed(f"IK {name}: orientation error [rad]", a.orientation_error),
            computed(f"IK {name}: iterations, restarts", [a.iterations, a.restarts]),
        ]
    rows += [
        computed("IK answers within the URDF position limits", within),
        computed(
            "waypoints, nominal gains: max |q_d − q| [rad]",
            float(joint_error["nominal_gains"].max()),
            "0.05 rad initial offset",
        ),
        computed(
            "waypoints, nominal gains: final |q_d − q| [rad]",
            float(joint_error["nominal_gains"][-1]),
        ),
        computed("waypoints, nominal gains: peak |τ_i| / τ_max,i", peak("nominal_gains")),
        computed(
            "waypoints, nominal gains: time at the effort limits [s]",
            saturated_time["nominal_gains"],
        ),
        computed("waypoints, nominal gains: limit violations", violations(nominal)),
        computed("line: max distance of the tip from the line [m]", on_line),
        computed("line: final tip error to the grasp [m]", arrival),
        computed(
            "line: max tip tracking error [m]",
            float(np.linalg.norm(line.tip - line_desired, axis=1).max()),
        ),
        computed("line: peak |τ_i| / τ_max,i", peak("line")),
        computed("line: limit violations", violations(line)),
        computed("line: hand orientation change (not in the 3-D task) [rad]", turned),
        computed(
            "line: final |q − q_IK(grasp)| [rad]",
            float(np.linalg.norm(line.q[-1] - answers["grasp"].q)),
            "redundancy: another answer",
        ),
        computed("waypoints, gains × 100: peak |τ_i| / τ_max,i", peak("high_gains"), "saturated"),
        computed(
            "waypoints, gains × 100: time at the effort limits [s]", saturated_time["high_gains"]
        ),
        computed(
            "waypoints, gains × 100: max |q_d − q| [rad]", float(joint_error["high_gains"].max())
        ),
        computed(
            "waypoints, gains × 100: final |q_d − q| [rad]", float(joint_error["high_gains"][-1])
        ),
        computed("waypoints, gains × 100: limit violations", violations(high)),
        computed("timing: hand-picked duration ready → via → pre-grasp [s]", WAYPOINT_TIMES[-1]),
        computed(
            "timing: hand-picked, peak |v_d,i| / v_max,i and |τ_d,i| / τ_max,i",
            [float(hand_picked[1].max()), float(hand_picked[2].max())],
            "τ_d = rnea(q_d, v_d, a_d), at 1 kHz",
        ),
        computed(
            "timing: time-optimal duration (TOPP-RA, URDF velocity and effort limits) [s]",
            timing.duration,
            "the not-a-knot cubic through the same waypoints",
        ),
        computed(
            "timing: time-optimal, duration saved [s, %]",
            [
                WAYPOINT_TIMES[-1] - timing.duration,
                100 * (1 - timing.duration / WAYPOINT_TIMES[-1]),
            ],
        ),
        computed(
            "timing: time-optimal, peak |v_i| / v_max,i and |τ_i| / τ_max,i at 1 kHz",
            [timing_ratios.peak()["velocity"], timing_ratios.peak()["effort"]],
            f"{timing.rounds} TOPP-RA solves",
        ),
        computed("timing: time-optimal, the limit that binds along s", binding_text(timing_ratios)),
        computed(
            "timing: Waypoints.fastest times [s]",
            fastest.times,
            "the quintic of step 2, its times chosen",
        ),
        computed(
            "timing: Waypoints.fastest, peak ratio (velocity or effort) at 1 kHz", fastest_peak
        ),
        computed(
            f"tool line by ik.track: poses reached of {TOOL_SAMPLES}",
            int(tracked.reached.sum()),
            tracked.message or "pre-grasp → grasp, the hand pointing down",
        ),
        computed(
            "tool line by ik.track: max position error [m]", float(tracked.position_error.max())
        ),
        computed(
            "tool line by ik.track: max orientation error [rad]",
            float(tracked.orientation_error.max()),
        ),
        computed(
            "tool line by ik.track: largest joint step between samples [rad]",
            tracked.max_joint_step,
            f"a failure above {tracking.MAX_STEP:g} rad (ik.track's max_step)",
        ),
        computed(
            "tool line, time-optimal: duration [s]",
            tool_timing.duration,
            f"step 3 takes {LINE_TIME:g} s on the same line",
        ),
        computed(
            "tool line, time-optimal: max tip distance from the line at 1 kHz [m]",
            tool_off_line,
            "the joint spline between the IK samples",
        ),
        computed(
            "tool line, time-optimal: the limit that binds along s", binding_text(tool_ratios)
        ),
    ]
    checks = {
        "IK: three poses reached to 1e-9 within the limits": within
        and all(a.success for a in answers.values()),
        "nominal gains: efforts below the URDF limits": float(ratios["nominal_gains"].max()) < 1.0
        and float(ratios["line"].max()) < 1.0,
        "nominal gains: no limit violation": not nominal.limit_violations
        and not line.limit_violations,
        "waypoints, nominal gains: the offset decays (final error < 1e-6 rad)": float(
            joint_error["nominal_gains"][-1]
        )
        < 1e-6,
        "line: the tip stays on the straight line (< 1e-6 m)": on_line < 1e-6,
        "line: the tip reaches the grasp (< 1e-6 m)": arrival < 1e-6,
        "gains × 100: the efforts saturate at the URDF limits": saturated_time["high_gains"] > 0.0
        and float(ratios["high_gains"].max()) <= 1.0 + 1e-12,
        "time-optimal: within the URDF velocity and effort limits at 1 kHz": max(
            timing_ratios.peak().values()
        )
        <= 1.0 + ROUNDING,
        "time-optimal: a limit binds (ratio >= 0.99) on 90 % of the samples": float(
            np.mean(
                np.maximum(timing_ratios.velocity.max(axis=1), timing_ratios.effort.max(axis=1))
                >= BINDS
            )
        )
        >= 0.9,
        "timing: time-optimal < Waypoints.fastest < hand-picked": bool(
            timing.duration < fastest.times[-1] < WAYPOINT_TIMES[-1]
        ),
        "Waypoints.fastest: within the limits, tight (0.999 <= peak ratio <= 1)": bool(
            0.999 <= fastest_peak <= 1.0
        ),
        "tool line by ik.track: every pose to 1e-9, no jump": tracked.success
        and float(max(tracked.position_error.max(), tracked.orientation_error.max())) <= 1e-9,
        "tool line, time-optimal: within the limits, the tip within 1e-6 m of the line": bool(
            max(tool_ratios.peak().values()) <= 1.0 + ROUNDING and tool_off_line < 1e-6
        ),
    }
    figures: tuple[str, ...] = ()
    if out is not None:
        drawn = _figures(robot, runs, desired, line, line_desired, Path(out))
        drawn.append(
            _ratio_figure(timing_ratios, hand_picked, Path(out) / "timing_limit_ratios.png")
        )
        figures = tuple(str(p) for p in drawn)
    motions = (
        Motion(
            "waypoints",
            ROBOT,
            nominal,
            "computed torque through the IK waypoints ready → via → pre-grasp",
            desired_q=desired["nominal_gains"],
        ),
        Motion(
            "line",
            ROBOT,
            line,
            "workspace computed torque: the tip on the straight line pre-grasp → grasp",
            desired_tip=line_desired,
        ),
        Motion(
            "high_gains",
            ROBOT,
            high,
            "gains × 100: efforts saturated at the URDF limits",
            desired_q=desired["high_gains"],
        ),
        Motion(
            "tool_line",
            ROBOT,
            tool,
            "the tool line by ik.track, timed by time_optimal (the reference itself)",
            desired_tip=tool_desired,
        ),
    )
    return Report(
        key=KEY,
        title="Panda reach: IK poses, waypoints under computed torque, a straight tip line",
        source=(
            "pinarm: URDF limits, pinarm.ik, Waypoints; mls-ch4-robot-dynamics-and-control.txt "
            "§5.2 eq. (4.49), §5.4; robotics2-exam-2024-07-08.txt Ex. 2 eqs. (4), (6)"
        ),
        rows=tuple(rows),
        checks=checks,
        figures=figures,
        motions=motions,
    )
