"""Sizes and values from untrusted files and arguments are bounded before the memory or time is
spent (issue 23, item 4, the non-URDF part): CSV trajectories, waypoints, ``check --states``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pinarm import cli
from pinarm.control.references import Waypoints
from pinarm.errors import InputError, ResourceLimitError
from pinarm.sim import Trajectory
from pinarm.sim.trajectory import CSV_COPIES, MAX_CSV_BYTES

MiB = 2**20


def _header(columns: int) -> str:
    return ",".join(["t", *(f"q_{i}" for i in range(columns - 1))]) + "\n"


def test_a_wide_csv_is_refused_from_its_header_and_first_row(tmp_path: Path) -> None:
    """The issue's file: 256 MiB of 2000 columns (6.4 GB and 65 s on main before refusal). Its
    size and first row give the estimate: nothing after the first row is read (the rest of
    this file is a hole of zero bytes that a reader would choke on)."""
    path = tmp_path / "wide.csv"
    with path.open("w") as fh:
        fh.write(_header(2000) + ",".join(["0"] * 2000) + "\n")
        fh.truncate(MAX_CSV_BYTES)
    with pytest.raises(ResourceLimitError) as caught:
        Trajectory.read_csv(path)
    message = str(caught.value)
    assert "2000 columns" in message and "MiB" in message and "max_memory = 1024 MiB" in message
    assert caught.value.estimate > 2**30


def test_rows_read_are_held_to_the_budget(tmp_path: Path) -> None:
    """A long first row (a low estimate) followed by short ones: counted as they are read."""
    path = tmp_path / "tricky.csv"
    long_row = ",".join(["0." + "0" * 200] * 10)
    short_rows = "".join(f"{k},1,2,3,4,5,6,7,8,9\n" for k in range(1, 5001))
    path.write_text(_header(10) + long_row + "\n" + short_rows)
    with pytest.raises(ResourceLimitError, match=r"101\+ rows need about"):
        Trajectory.read_csv(path, max_memory=100 * 10 * 8 * CSV_COPIES)
    assert len(Trajectory.read_csv(path)) == 5001  # within the default budget


def test_a_field_over_the_csv_limit_is_an_input_error(tmp_path: Path) -> None:
    path = tmp_path / "long-field.csv"
    path.write_text("t,q_0\n0," + "1" * (200 * 1024) + "\n")
    with pytest.raises(InputError, match="path") as caught:
        Trajectory.read_csv(path)
    assert "line 2" in str(caught.value) and "field larger than field limit" in str(caught.value)


def test_huge_positions_whose_differences_overflow_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "huge.csv"
    path.write_text("t,q_a,q_b\n0,0,1e308\n1,0,-1e308\n2,0,1e308\n")
    with pytest.raises(InputError) as caught:
        Trajectory.read_csv(path)
    assert caught.value.argument == "q"
    assert "v_1 = " in str(caught.value) and "inf at sample" in str(caught.value)
    with pytest.raises(InputError, match="v_1 = -inf at sample 0"):
        Trajectory.from_samples([0.0, 1.0], [[0.0, 1e308], [0.0, -1e308]])


def test_huge_velocities_whose_differences_overflow_are_refused() -> None:
    with pytest.raises(InputError) as caught:
        Trajectory.from_samples([0.0, 1.0, 2.0], np.zeros((3, 1)), [[1e308], [-1e308], [1e308]])
    assert caught.value.argument == "v" and "a_0 = " in str(caught.value)


def test_many_waypoints_are_refused_with_the_estimate() -> None:
    t = np.arange(1000.0)
    with pytest.raises(ResourceLimitError) as caught:
        Waypoints(t, np.zeros((1000, 7)), max_memory=MiB)
    assert "1000 waypoints of 7 coordinates" in str(caught.value)
    assert "max_memory = 1 MiB" in str(caught.value)
    assert len(Waypoints(t[:10], np.zeros((10, 7)), max_memory=MiB).times) == 10


def test_the_default_budget_refuses_millions_of_waypoints() -> None:
    """5·10⁶ waypoints would take about 1.3 GB (1e7 took 8 GB on main): refused at once."""
    n = 5_000_000
    with pytest.raises(ResourceLimitError, match="5000000 waypoints"):
        Waypoints(np.arange(float(n)), np.zeros((n, 1)))


@pytest.mark.parametrize("kind", ["quintic", "cubic"])
@pytest.mark.parametrize("step", [1e-300, 1e-150])
def test_waypoints_too_close_are_an_input_error(kind: str, step: float) -> None:
    with pytest.raises(InputError) as caught:
        Waypoints([0.0, step, 1.0], [[0.0], [1.0], [2.0]], kind=kind)
    assert caught.value.argument == "times" and f"{step:.3g} s" in str(caught.value)


def test_check_states_is_capped(capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["check", "planar_2r", "--states", "99999999999"]) == 2
    err = capsys.readouterr().err
    assert f"at most {cli.MAX_STATES} states" in err and "99999999999" in err
