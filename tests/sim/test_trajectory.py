"""Trajectory: .npz round trip, validation, read-only arrays; decay_rate."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from helpers import robot

from pinarm.control import ComputedTorque, notes_reference
from pinarm.errors import InputError
from pinarm.sim import Trajectory, decay_rate, simulate


def sample(n: int = 5, tip: bool = True) -> Trajectory:
    rng = np.random.default_rng(0)
    return Trajectory(
        t=np.linspace(0.0, 0.4, n),
        q=rng.normal(size=(n, 2)),
        v=rng.normal(size=(n, 2)),
        a=rng.normal(size=(n, 2)),
        tau=rng.normal(size=(n, 1)),
        tip=rng.normal(size=(n, 3)) if tip else None,
        energy=rng.normal(size=n),
    )


ARRAYS = ("t", "q", "v", "a", "tau", "tip", "energy")


def assert_same(a: Trajectory, b: Trajectory) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        if x is None or y is None:
            assert x is None and y is None, name
        else:
            assert np.array_equal(x, y, equal_nan=True), name
            assert y.dtype == np.float64


def test_round_trip_of_a_simulation(tmp_path: Path) -> None:
    r = robot("planar_2r_point_mass")
    trajectory = simulate(
        r, ComputedTorque(r, notes_reference(), 100.0, 20.0), [0.0, 0.0], [0.0, 0.0], 0.2, 1e-3
    )
    path = trajectory.save(tmp_path / "run.npz")
    assert path == tmp_path / "run.npz" and path.exists()
    assert_same(trajectory, Trajectory.load(path))


def test_round_trip_without_tip_and_suffix_added(tmp_path: Path) -> None:
    trajectory = sample(tip=False)
    path = trajectory.save(tmp_path / "no_tip")
    assert path.name == "no_tip.npz"
    loaded = Trajectory.load(path)
    assert loaded.tip is None
    assert_same(trajectory, loaded)


def test_fields_shapes_and_read_only() -> None:
    trajectory = sample()
    assert len(trajectory) == 5
    assert (trajectory.nq, trajectory.nv, trajectory.nu) == (2, 2, 1)
    assert trajectory.duration == pytest.approx(0.4)
    with pytest.raises(ValueError, match="read-only"):
        trajectory.q[0, 0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        trajectory.t = np.zeros(5)  # type: ignore[misc]


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("q", np.zeros((4, 2))),
        ("energy", np.zeros((5, 1))),
        ("tip", np.zeros((5, 2))),
        ("a", np.zeros((5, 3))),
        ("t", np.array([0.0, 0.1, 0.1, 0.2, 0.3])),
        ("tau", "torques"),
    ],
)
def test_inconsistent_fields_are_refused(field: str, value: object) -> None:
    with pytest.raises(InputError) as info:
        dataclasses.replace(sample(), **{field: value})
    assert info.value.argument == field


def test_load_errors_name_the_path(tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        Trajectory.load(tmp_path / "missing.npz")
    assert info.value.argument == "path"
    np.savez(tmp_path / "other.npz", t=np.zeros(3))
    with pytest.raises(InputError, match="without the arrays"):
        Trajectory.load(tmp_path / "other.npz")
    (tmp_path / "garbage.npz").write_text("not a zip file")
    with pytest.raises(InputError):
        Trajectory.load(tmp_path / "garbage.npz")


def test_decay_rate_of_an_exponential() -> None:
    t = np.linspace(0.0, 3.0, 301)
    x = np.column_stack([2.0 * np.exp(-4.0 * t), -1.0 * np.exp(-4.0 * t)])
    assert decay_rate(t, x) == pytest.approx(4.0, rel=1e-10)
    assert decay_rate(t, np.exp(-0.5 * t), start=1.0, stop=2.0) == pytest.approx(0.5, rel=1e-10)
    with pytest.raises(InputError):
        decay_rate(t, np.zeros(10))
