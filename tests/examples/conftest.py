"""Fixtures of the example tests: run an example with an output folder while recording the
figures it draws with :mod:`pinarm.viz.plots`, and check them (PNG files, labelled axes) and
its declared motions."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType, SimpleNamespace

import numpy as np
import pytest

import pinarm
from pinarm.examples.report import Motion, Report
from pinarm.sim import Trajectory
from pinarm.viz import plots

PNG = b"\x89PNG\r\n\x1a\n"
UNIT = re.compile(r"\[[^\]]+\]")


@dataclass(frozen=True)
class Drawn:
    """An example's report with the figures it drew, by file name."""

    report: Report
    folder: Path
    saved: dict[str, plots.SavedFigure]


def run_drawing(example: ModuleType, folder: Path) -> Drawn:
    """``example.run(out=folder)``, recording every SavedFigure the plots functions return."""
    saved: list[plots.SavedFigure] = []
    with pytest.MonkeyPatch.context() as patch:
        for name in plots.__all__:
            function = getattr(plots, name)
            if name == "SavedFigure" or not callable(function):
                continue

            def recording(*args, _function=function, **kwargs):
                result = _function(*args, **kwargs)
                saved.append(result)
                return result

            patch.setattr(plots, name, recording)
        report = example.run(out=folder)
    return Drawn(report, folder, {s.path.name: s for s in saved})


def check_figures(drawn: Drawn, expected: set[str], unrecorded: set[str] = frozenset()) -> None:
    """The report lists exactly ``expected`` (file names) in its folder, each a non-empty PNG;
    every axes with data of the recorded ones has x and y labels with units in brackets.
    ``unrecorded``: figures drawn without pinarm.viz.plots (no SavedFigure to inspect)."""
    paths = [Path(f) for f in drawn.report.figures]
    assert {p.name for p in paths} == expected
    assert len(paths) == len(expected)
    for path in paths:
        assert path.parent == drawn.folder
        data = path.read_bytes()
        assert data.startswith(PNG) and len(data) > 5_000, path.name
        width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
        assert width >= 400 and height >= 300, path.name
        if path.name in unrecorded:
            continue
        figure = drawn.saved[path.name].figure
        shown = [ax for ax in figure.axes if ax.get_visible() and ax.has_data()]
        assert shown, path.name
        for ax in shown:
            assert UNIT.search(ax.get_xlabel()), (path.name, ax.get_xlabel())
            assert UNIT.search(ax.get_ylabel()), (path.name, ax.get_ylabel())


def check_motions(report: Report, names: list[str]) -> dict[str, Motion]:
    """The report declares motions ``names`` (in order) of bundled robots, each a Trajectory of
    its robot; desired_q and desired_tip, when given, have one row per sample."""
    motions = {m.name: m for m in report.motions}
    assert [m.name for m in report.motions] == names
    for m in report.motions:
        assert isinstance(m.trajectory, Trajectory), m.name
        assert m.title, m.name
        robot = pinarm.load(m.robot)
        assert m.trajectory.nq == robot.nq
        # The playback's robot has the simulated robot's kinematics: its tip moves as recorded.
        for k in (0, len(m.trajectory) // 2, len(m.trajectory) - 1):
            assert np.allclose(robot.tip_position(m.trajectory.q[k]), m.trajectory.tip[k])
        if m.desired_q is not None:
            assert np.shape(m.desired_q) == m.trajectory.q.shape, m.name
        if m.desired_tip is not None:
            assert np.shape(m.desired_tip) == (len(m.trajectory), 3), m.name
    return motions


@pytest.fixture(scope="session")
def figures() -> SimpleNamespace:
    """``figures.run(example, folder)``, ``figures.check(drawn, names)``,
    ``figures.motions(report, names)``."""
    return SimpleNamespace(run=run_drawing, check=check_figures, motions=check_motions)
