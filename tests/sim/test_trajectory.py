"""Trajectory: .npz round trip, validation, read-only arrays; decay_rate."""

from __future__ import annotations

import dataclasses
import io
import pickle
import struct
import zipfile
from pathlib import Path

import numpy as np
import pytest
from helpers import limited, robot

import pinarm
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


# ---------------------------------------------------------------------- lazy records, repr
def test_tip_and_energy_are_computed_when_first_read() -> None:
    r = robot("planar_2r_point_mass")
    trajectory = simulate(r, None, [0.3, 0.2], [0.0, 0.5], 0.05, 1e-3)
    assert "tip" not in trajectory.__dict__ and "energy" not in trajectory.__dict__
    tip = trajectory.tip
    assert "energy" in trajectory.__dict__  # one pass gives both
    for k in (0, 25, 50):
        q, v = trajectory.q[k], trajectory.v[k]
        assert np.allclose(tip[k], r.tip_position(q), atol=1e-15)
        assert trajectory.energy[k] == pytest.approx(r.energy(q, v), abs=1e-12)
    assert trajectory.tip is tip
    copy = pickle.loads(pickle.dumps(simulate(r, None, [0.3, 0.2], [0.0, 0.5], 0.05, 1e-3)))
    assert np.array_equal(copy.tip, tip) and copy.robot.name == r.name


def test_short_repr() -> None:
    r = limited("planar_2r")
    trajectory = simulate(r, None, r.neutral(), np.zeros(2), 5.0, 1e-3)
    assert repr(trajectory) == "Trajectory(n=5001, t=[0, 5] s, nq=2, robot='planar_2r')"
    strong = simulate(
        r,
        lambda t, q, v: np.array([300.0, 0.0]),
        r.neutral(),
        np.zeros(2),
        0.01,
        1e-3,
        limits="ignore",
    )
    assert repr(strong).endswith("limit_violations=1)")
    assert repr(sample()) == "Trajectory(n=5, t=[0, 0.4] s, nq=2)"


# --------------------------------------------------------------------------- from_samples
def test_from_samples_differences_match_the_analytic_derivatives() -> None:
    """q = sin(ω t) on uneven times: second-order differences, error O(h²)."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5e-3, 1.5e-3, 2000))
    q = np.column_stack([np.sin(2.0 * t), 0.3 * np.cos(t)])
    trajectory = Trajectory.from_samples(t, q)
    v = np.column_stack([2.0 * np.cos(2.0 * t), -0.3 * np.sin(t)])
    a = np.column_stack([-4.0 * np.sin(2.0 * t), -0.3 * np.cos(t)])
    assert np.abs(trajectory.v - v).max() < 2e-5
    assert np.abs(trajectory.a - a)[5:-5].max() < 5e-3
    assert np.isnan(trajectory.tau).all() and trajectory.tau.shape == (2000, 2)
    assert trajectory.tip is None and trajectory.energy is None


def test_from_samples_of_a_simulation_recovers_it_with_a_robot() -> None:
    r = limited("planar_2r_point_mass")
    controller = ComputedTorque(r, notes_reference(), 100.0, 20.0)
    run = simulate(r, controller, [0.0, 0.0], [0.0, 0.0], 0.5, 1e-4, limits="ignore")
    rebuilt = Trajectory.from_samples(run.t, run.q, robot=r)
    assert np.abs(rebuilt.v - run.v).max() < 1e-4
    assert np.abs(rebuilt.a[5:-5] - run.a[5:-5]).max() < 1e-2
    # tau by inverse dynamics of the differenced motion; tip and energy from the robot
    k = 2000
    assert np.allclose(rebuilt.tau[k], r.rnea(run.q[k], rebuilt.v[k], rebuilt.a[k]), atol=1e-9)
    assert np.abs(rebuilt.tau[5:-5] - run.tau[5:-5]).max() < 0.05
    assert np.allclose(rebuilt.tip, run.tip, atol=1e-15)
    exact = Trajectory.from_samples(run.t, run.q, run.v, run.a, run.tau, robot=r)
    assert np.array_equal(exact.tau, run.tau) and np.array_equal(exact.energy, run.energy)
    assert [x.kind for x in exact.limit_violations] == ["effort"]


def test_from_samples_differences_on_the_manifold(wheel: pinarm.Robot) -> None:
    """A continuous joint, q = (cos θ, sin θ) with θ = 2 t²: v = θ' = 4 t across the ±π seam."""
    r = wheel
    t = np.linspace(0.0, 2.0, 801)
    theta = 2.0 * t * t
    q = np.column_stack([np.cos(theta), np.sin(theta)])
    trajectory = Trajectory.from_samples(t, q, robot=r)
    assert np.abs(trajectory.v[:, 0] - 4.0 * t).max() < 1e-3
    assert np.abs(trajectory.a[:, 0] - 4.0).max() < 1e-2
    with pytest.raises(InputError) as info:
        Trajectory.from_samples(t, 2.0 * q, robot=r)
    assert info.value.argument == "q"


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"t": [0.0, 0.2, 0.1]}, "t"),
        ({"t": [0.0]}, "t"),
        ({"t": []}, "t"),
        ({"q": [[0.0, 0.0], [np.nan, 0.0], [0.0, 0.0]]}, "q"),
        ({"q": [[0.0], [0.0], [0.0]]}, "q"),
        ({"v": np.zeros((2, 2))}, "v"),
        ({"tau": np.zeros((3, 5))}, "tau"),
        ({"robot": "planar_2r"}, "robot"),
    ],
)
def test_from_samples_refuses_bad_samples(kwargs: dict, argument: str) -> None:
    args = {"t": [0.0, 0.1, 0.2], "q": np.zeros((3, 2)), "robot": robot("planar_2r")}
    args.update(kwargs)
    if argument == "t" and len(args["t"]) < 3:
        args["q"] = np.zeros((len(args["t"]), 2))
    with pytest.raises(InputError) as info:
        Trajectory.from_samples(**args)
    assert info.value.argument == argument


# ----------------------------------------------------------------------------------- CSV
def test_csv_round_trip_is_exact_and_names_every_column(tmp_path: Path) -> None:
    r = robot("pendubot")
    run = simulate(r, None, [0.3, 0.1], [0.0, 0.0], 0.05, 1e-3)
    path = run.to_csv(tmp_path / "run.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert header == [
        "t",
        "q_joint1",
        "q_joint2",
        "v_joint1",
        "v_joint2",
        "a_joint1",
        "a_joint2",
        "tau_joint1",
        "tip_x",
        "tip_y",
        "tip_z",
        "energy",
    ]
    back = Trajectory.read_csv(path, robot=r)
    assert_same(run, back)
    plain = Trajectory.read_csv(path)
    assert np.array_equal(plain.q, run.q) and np.array_equal(plain.energy, run.energy)


def test_csv_of_positions_only_is_differenced(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    t = np.linspace(0.0, 1.0, 101)
    rows = "\n".join(f"{x:.17g},{np.sin(x):.17g},{x * x:.17g}" for x in t)
    path.write_text("t,q_joint1,q_joint2\n" + rows + "\n")
    trajectory = Trajectory.read_csv(path, robot=robot("planar_2r"))
    assert np.abs(trajectory.v[:, 1] - 2.0 * t).max() < 1e-9
    assert np.abs(trajectory.v[:, 0] - np.cos(t)).max() < 1e-4


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "header"),
        ("t,q_joint1,q_joint2\n", "at least one sample"),
        ("t,q_joint1,q_joint2\n0,1\n", "line 2: 2 values"),
        ("t,q_joint1,q_joint2\n0,1,x\n", "numbers"),
        ("t,q_joint1,q_joint2,w_joint1\n0,1,2,3\n", "unknown columns w_joint1"),
        ("t,q_joint1,q_joint1\n0,1,2\n", "repeated"),
        ("t,q_a,q_b\n0,1,2\n0.1,1,2\n", "q_joint1, q_joint2"),
        ("q_joint1,q_joint2\n1,2\n", "no t"),
        ("t,q_joint1,q_joint2\n0,1,2\n0,1,2\n", "increasing"),
    ],
)
def test_malformed_csv_files_are_refused(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=match):
        Trajectory.read_csv(path, robot=robot("planar_2r"))


def test_csv_size_and_row_bounds(tmp_path: Path) -> None:
    path = sample().to_csv(tmp_path / "s.csv")
    with pytest.raises(InputError, match="max_bytes = 100 bytes"):
        Trajectory.read_csv(path, max_bytes=100)
    with pytest.raises(InputError, match="max_rows = 3"):
        Trajectory.read_csv(path, max_rows=3)
    with pytest.raises(InputError) as info:
        Trajectory.read_csv(tmp_path / "missing.csv")
    assert info.value.argument == "path"


# ------------------------------------------------------------------------------ .npz bomb
def _declare(path: Path, size: int) -> None:
    """Rewrite the inflated size that the zip headers of ``path`` declare for every member."""
    blob = bytearray(path.read_bytes())
    for signature, offset in ((b"PK\x03\x04", 22), (b"PK\x01\x02", 24)):
        start = 0
        while (start := blob.find(signature, start)) >= 0:
            blob[start + offset : start + offset + 4] = struct.pack("<I", size)
            start += 4
    path.write_bytes(bytes(blob))


def test_an_npz_declaring_gigabytes_is_refused_before_inflating(tmp_path: Path) -> None:
    """The issue's bomb inflates to 2.2 GB: declared sizes beyond the budget are refused."""
    path = sample().save(tmp_path / "bomb.npz")
    _declare(path, 2_200_000_000)
    with pytest.raises(InputError, match=r"max_bytes = 1\.074e\+09 bytes"):
        Trajectory.load(path)


def test_an_npz_beyond_a_smaller_budget_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "zeros.npz"
    np.savez_compressed(path, t=np.zeros(2_000_000))  # 16 MB of zeros in a small file
    assert path.stat().st_size < 100_000
    with pytest.raises(InputError, match="members declaring"):
        Trajectory.load(path, max_bytes=1e6)


def test_an_npy_header_larger_than_its_member_is_refused(tmp_path: Path) -> None:
    """A header claiming 10**12 values in a small member: refused, nothing allocated."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (10**12,)}
    )
    path = tmp_path / "liar.npz"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("t.npy", header.getvalue() + b"\0" * 64)
    with pytest.raises(InputError, match="header"):
        Trajectory.load(path)


def test_object_arrays_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "objects.npz"
    np.savez(path, t=np.array([{"a": 1}], dtype=object))
    with pytest.raises(InputError, match="no pickled objects"):
        Trajectory.load(path)


def test_the_archive_names_its_robot_and_says_how_to_reattach(tmp_path: Path) -> None:
    t = np.linspace(0.0, 1.0, 5)
    panda = robot("panda_arm")
    path = Trajectory.from_samples(t, np.zeros((5, 7)), robot=panda).save(tmp_path / "a.npz")
    assert Trajectory.saved_robot(path) == "panda_arm"
    assert Trajectory.load(path).robot is None  # a file loads no robot by itself
    again = Trajectory.load(path, robot=pinarm.load(Trajectory.saved_robot(path)))
    assert again.robot is not None and again.robot.name == "panda_arm"
    assert "pinarm.load" in (Trajectory.saved_robot.__doc__ or "")
    urdf = Path(__file__).resolve().parents[1] / "data" / "packages" / "mesh_arm" / "urdf"
    arm = pinarm.load(urdf / "mesh_arm.urdf", package_dirs=urdf.parent.parent)
    other = Trajectory.from_samples(t, np.zeros((5, 2)), robot=arm).save(tmp_path / "b.npz")
    assert Trajectory.saved_robot(other) == str(urdf / "mesh_arm.urdf")
    bare = Trajectory.from_samples(t, np.zeros((5, 2))).save(tmp_path / "c.npz")
    assert Trajectory.saved_robot(bare) is None
