"""Figures: non-empty PNG files with labelled axes (units in brackets), and their input errors."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from helpers import robot

from pinarm.errors import InputError
from pinarm.viz import plots

PNG = b"\x89PNG\r\n\x1a\n"
UNIT = re.compile(r"\[[^\]]+\]")


def _check(saved: plots.SavedFigure, path: Path) -> None:
    assert saved.path == path
    data = path.read_bytes()
    assert data.startswith(PNG) and len(data) > 5_000
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width >= 400 and height >= 300
    for ax in saved.figure.axes:
        if not ax.get_visible() or not ax.has_data():
            continue
        assert UNIT.search(ax.get_xlabel()), ax.get_xlabel()
        assert UNIT.search(ax.get_ylabel()), ax.get_ylabel()


def test_motion_figures(tmp_path: Path, arm, motion) -> None:
    trajectory, q_desired, tip_desired = motion
    saved = plots.joint_tracking(trajectory, q_desired, tmp_path / "joint.png", robot=arm)
    _check(saved, tmp_path / "joint.png")
    assert saved.figure.axes[0].get_ylabel() == "e = q_d − q [rad]"
    assert saved.figure.axes[1].get_yscale() == "log"
    _check(
        plots.task_tracking(trajectory.t, trajectory.tip, tip_desired, tmp_path / "task.png"),
        tmp_path / "task.png",
    )
    saved = plots.torques(trajectory, tmp_path / "tau.png", robot=arm)
    _check(saved, tmp_path / "tau.png")
    assert saved.figure.axes[0].get_ylabel() == "τ [N m]"
    _check(plots.energy(trajectory, tmp_path / "energy.png"), tmp_path / "energy.png")
    saved = plots.tip_path(trajectory.tip, tmp_path / "tip.png", desired=tip_desired)
    _check(saved, tmp_path / "tip.png")
    assert (saved.figure.axes[0].get_xlabel(), saved.figure.axes[0].get_ylabel()) == (
        "x [m]",
        "y [m]",
    )


def test_units_of_prismatic_joints(tmp_path: Path, motion) -> None:
    two_mass = robot("two_mass_elastic")
    trajectory, _, _ = motion
    n = len(trajectory)
    from pinarm.sim import Trajectory

    moved = Trajectory(
        trajectory.t,
        np.zeros((n, 2)),
        np.zeros((n, 2)),
        np.zeros((n, 2)),
        np.ones((n, 1)),
        None,
        np.zeros(n),
    )
    saved = plots.torques(moved, tmp_path / "tau.png", robot=two_mass)
    assert saved.figure.axes[0].get_ylabel() == "τ [N]"
    saved = plots.joint_tracking(moved, np.ones((n, 2)), tmp_path / "e.png", robot=two_mass)
    assert saved.figure.axes[0].get_ylabel() == "e = q_d − q [m]"


def test_analysis_figures(tmp_path: Path) -> None:
    saved = plots.eigenvalues([-1 + 2j, -1 - 2j, 0.5], tmp_path / "eig.png")
    _check(saved, tmp_path / "eig.png")
    assert saved.figure.axes[0].get_xlabel() == "Re λ [1/s]"
    # The exam's elastic two-mass system, eq. (18): P_θ(s) = (M s² + (D + F_q) s + K) / s den3(s).
    B, M, K, D, Ft, Fq = 1.0, 2.0, 100.0, 0.2, 0.5, 0.3
    den3 = [
        B * M,
        (D + Ft) * M + (D + Fq) * B,
        (B + M) * K + (Ft + Fq) * D + Ft * Fq,
        (Ft + Fq) * K,
    ]
    saved = plots.root_locus(
        [M, D + Fq, K], np.polymul([1, 0], den3), tmp_path / "rl.png", gain="K_P", marks=[50.0]
    )
    _check(saved, tmp_path / "rl.png")
    assert saved.figure.axes[0].get_ylabel() == "Im s [rad/s]"
    labels = [t.get_text() for t in saved.figure.axes[0].get_legend().get_texts()]
    assert "open-loop zeros" in labels and "K_P = 50" in labels
    # MLS Fig. 4.9: the damped oscillator's flow with the level sets of two Lyapunov functions.
    m, b, k, eps = 1.0, 0.5, 1.0, 0.2
    saved = plots.phase_portrait(
        lambda x: [x[1], -(k * x[0] + b * x[1]) / m],
        tmp_path / "phase.png",
        xlim=(-2, 2),
        ylim=(-2, 2),
        levels={
            "(a) energy": lambda x: 0.5 * m * x[1] ** 2 + 0.5 * k * x[0] ** 2,
            "(b) skewed": lambda x: (
                0.5 * m * x[1] ** 2 + 0.5 * k * x[0] ** 2 + eps * m * x[0] * x[1]
            ),
        },
        trajectories=[np.array([[1.5, 0.0], [1.0, -0.5], [0.2, -0.3]])],
    )
    _check(saved, tmp_path / "phase.png")
    assert [ax.get_title() for ax in saved.figure.axes] == ["(a) energy", "(b) skewed"]
    assert saved.figure.axes[0].get_xlabel() == "q [rad]"


def test_errors(tmp_path: Path, motion) -> None:
    trajectory, q_desired, _ = motion
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InputError, match="path") as info:
        plots.energy(trajectory, blocker / "e.png")
    assert info.value.argument == "path"
    with pytest.raises(InputError, match=r"\.png"):
        plots.energy(trajectory, tmp_path / "e.jpg")
    with pytest.raises(InputError, match="q_desired"):
        plots.joint_tracking(trajectory, q_desired[:-1], tmp_path / "j.png")
    with pytest.raises(InputError, match="trajectory"):
        plots.torques(np.zeros((3, 2)), tmp_path / "t.png")
    with pytest.raises(InputError, match="tip"):
        plots.tip_path(np.zeros((4, 2)), tmp_path / "p.png")
    with pytest.raises(InputError, match="numerator"):
        plots.root_locus([1, 0, 0, 0], [1, 1], tmp_path / "r.png")
    with pytest.raises(InputError, match="values"):
        plots.eigenvalues([np.nan], tmp_path / "e.png")


def test_joint_positions_lyapunov_and_singular_values(tmp_path: Path, arm, motion) -> None:
    trajectory, q_desired, _ = motion
    saved = plots.joint_positions(trajectory, tmp_path / "q.png", desired=q_desired, robot=arm)
    _check(saved, tmp_path / "q.png")
    t = np.linspace(0.0, 1.0, 50)
    V = np.exp(-t)
    saved = plots.lyapunov({"decaying": (t, V, -V)}, tmp_path / "V.png", log=True)
    _check(saved, tmp_path / "V.png")
    assert saved.figure.axes[0].get_yscale() == "log"
    sigma = np.array([3.0, 1.0, 1e-3, 1e-17, 0.0])
    saved = plots.singular_values({"Y": sigma}, tmp_path / "s.png", tol=1e-8)
    _check(saved, tmp_path / "s.png")
    legend = saved.figure.axes[0].get_legend()
    assert any("3" in text.get_text() for text in legend.get_texts())  # rank 3 above 1e-8
    with pytest.raises(InputError, match="sets"):
        plots.singular_values({"Y": [-1.0, 1.0]}, tmp_path / "bad.png")
