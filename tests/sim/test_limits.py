"""URDF joint limits: Robot.limits, and simulate's limits= policies (warn, saturate, stop,
ignore) checked against the samples by an independent numpy scan."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import limited, robot

import pinarm
from pinarm.control import ComputedTorque, Sinusoid
from pinarm.errors import InputError, LimitWarning, SimulationError, UnknownNameError
from pinarm.sim import simulate

LINK = (
    '<link name="{0}"><inertial><origin xyz="0.3 0 0"/><mass value="1"/>'
    '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
)
# A continuous joint without <limit>, a revolute joint whose limits are all zero (undeclared),
# and a prismatic joint with real limits.
MIXED_URDF = f"""<?xml version="1.0"?>
<robot name="mixed">
  <link name="base"/>
  {LINK.format("a")}{LINK.format("b")}{LINK.format("c")}
  <joint name="spin" type="continuous"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="zero" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit effort="0" velocity="0"/></joint>
  <joint name="slide" type="prismatic"><parent link="b"/><child link="c"/>
    <axis xyz="0 0 1"/><limit lower="-0.1" upper="0.2" effort="30" velocity="0.5"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def mixed(tmp_path_factory: pytest.TempPathFactory) -> pinarm.Robot:
    path = Path(tmp_path_factory.mktemp("urdf")) / "mixed.urdf"
    path.write_text(MIXED_URDF)
    return pinarm.load(path)


def collect(func, *args, **kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = func(*args, **kwargs)
    return result, [w for w in caught if issubclass(w.category, LimitWarning)]


def scan(t, X, lower, upper):
    """Independent reference: per column, first time beyond [lower, upper] and worst value."""
    out = {}
    for j in range(X.shape[1]):
        beyond = (X[:, j] > upper[j]) | (X[:, j] < lower[j])
        if beyond.any():
            excess = np.maximum(X[:, j] - upper[j], lower[j] - X[:, j])
            out[j] = (t[np.nonzero(beyond)[0][0]], X[np.argmax(excess), j])
    return out


# ------------------------------------------------------------------------- Robot.limits
def test_panda_limits_are_the_urdf_values() -> None:
    r = robot("panda")
    limits = r.limits
    assert np.array_equal(limits.lower, r.model.lowerPositionLimit)
    assert np.array_equal(limits.upper, r.model.upperPositionLimit)
    assert np.array_equal(limits.velocity, r.model.velocityLimit)
    assert np.array_equal(limits.effort, r.model.effortLimit)
    assert limits.effort[0] == 87.0 and limits.upper[7] == 0.04
    assert limits.position_declared.all() and limits.effort_declared.all()
    assert limits.q_names == r.joint_names
    assert r.limits is limits  # computed once
    with pytest.raises(ValueError, match="read-only"):
        limits.lower[0] = 0.0


def test_undeclared_limits_are_masked_and_infinite(mixed: pinarm.Robot) -> None:
    limits = mixed.limits
    assert (mixed.nq, mixed.nv) == (4, 3)
    assert limits.q_names == ("spin[0]", "spin[1]", "zero", "slide")
    assert limits.v_names == ("spin", "zero", "slide")
    assert limits.position_declared.tolist() == [False, False, False, True]
    assert limits.velocity_declared.tolist() == [False, False, True]
    assert limits.effort_declared.tolist() == [False, False, True]
    assert limits.lower.tolist() == [-np.inf, -np.inf, -np.inf, -0.1]
    assert limits.upper.tolist() == [np.inf, np.inf, np.inf, 0.2]
    assert limits.velocity.tolist() == [np.inf, np.inf, 0.5]
    assert limits.effort.tolist() == [np.inf, np.inf, 30.0]


# ------------------------------------------------------------------------------- warn
def test_warn_names_each_kind_once_with_first_time_and_worst_value() -> None:
    """The issue's case: a 3 rad sinusoid on every Panda joint under computed torque."""
    r = robot("panda")
    reference = Sinusoid(np.full(9, 3.0), 1.0, np.zeros(9), np.zeros(9))
    controller = ComputedTorque(r, reference, 100.0, 20.0)
    trajectory, caught = collect(
        simulate, r, controller, np.zeros(9), np.zeros(9), 0.6, 2e-3, "semi_implicit_euler"
    )
    assert sorted(w.message.kind for w in caught) == ["effort", "position", "velocity"]
    limits = r.limits
    expected = {
        "position": scan(trajectory.t, trajectory.q, limits.lower, limits.upper),
        "velocity": scan(trajectory.t, trajectory.v, -limits.velocity, limits.velocity),
        "effort": scan(trajectory.t, trajectory.tau, -limits.effort, limits.effort),
    }
    records = {(v.kind, v.index): v for v in trajectory.limit_violations}
    assert len(records) == sum(len(x) for x in expected.values())
    for kind, columns in expected.items():
        for j, (first, worst) in columns.items():
            record = records[kind, j]
            assert record.joint == r.joint_names[j]
            assert (record.time, record.value) == (first, worst)
    fingers = records["position", 7]
    assert fingers.limit == 0.04 and fingers.unit == "m" and fingers.value > 0.04
    message = str(next(w.message for w in caught if w.message.kind == "effort"))
    assert "panda_joint2" in message and "87" in message and "N m" in message
    times = [v.time for v in trajectory.limit_violations]
    assert times == sorted(times)


def test_undeclared_limits_are_never_warned(mixed: pinarm.Robot) -> None:
    def push(t, q, v):
        # spins the continuous and the zero-limit joints; holds the slide (along z) up
        return np.array([50.0, 50.0, mixed.g(q)[2]])

    q0 = mixed.neutral()
    trajectory, caught = collect(simulate, mixed, push, q0, np.zeros(3), 0.5, 1e-3)
    assert np.abs(trajectory.v[:, :2]).max() > 10.0 and np.abs(trajectory.q[:, 2]).max() > 1.0
    assert np.abs(trajectory.q[:, 3]).max() < 1e-9
    assert caught == [] and trajectory.limit_violations == ()


def test_a_motion_within_the_limits_has_no_records() -> None:
    r = limited("planar_2r")
    trajectory, caught = collect(simulate, r, None, [0.1, 0.2], [0.0, 0.0], 0.2, 1e-3)
    assert caught == [] and trajectory.limit_violations == ()


# ------------------------------------------------------------------------ saturate
def test_saturate_clips_to_the_urdf_efforts_as_torque_limits_does() -> None:
    r = limited("planar_2r_point_mass")

    def strong(t, q, v):
        return np.array([500.0, -350.0])

    args = (r, strong, [0.0, 0.0], [0.0, 0.0], 0.3, 1e-3)
    saturated, caught = collect(simulate, *args, limits="saturate")
    urdf, _ = collect(simulate, *args, torque_limits="urdf")
    explicit, _ = collect(simulate, *args, torque_limits=200.0, limits="ignore")
    assert np.array_equal(saturated.tau, np.tile([200.0, -200.0], (len(saturated), 1)))
    assert np.array_equal(saturated.q, urdf.q) and np.array_equal(saturated.q, explicit.q)
    kinds = {w.message.kind for w in caught}
    assert "effort" not in kinds and "velocity" in kinds  # still told about the rest
    tighter, _ = collect(simulate, *args, limits="saturate", torque_limits=[300.0, 50.0])
    assert np.array_equal(tighter.tau[0], [200.0, -50.0])  # the smaller bound wins


# ----------------------------------------------------------------------------- stop
def test_stop_ends_at_the_first_violation_with_the_partial_trajectory() -> None:
    r = limited("prr")  # q1 prismatic within ±1 m

    def lift(t, q, v):
        return np.array([120.0, 0.0, 0.0])

    q0 = np.zeros(3)
    free, _ = collect(simulate, r, lift, q0, np.zeros(3), 1.0, 1e-3, limits="ignore")
    with pytest.raises(SimulationError) as info:
        simulate(r, lift, q0, np.zeros(3), 1.0, 1e-3, limits="stop")
    error = info.value
    first = free.limit_violations[0]
    assert first.kind in ("position", "velocity")
    partial = error.trajectory
    assert error.t == first.time == partial.t[-1]
    stopped = partial.limit_violations[0]
    assert (stopped.joint, stopped.kind, stopped.time) == (first.joint, first.kind, first.time)
    k = len(partial)
    assert np.array_equal(partial.q, free.q[:k]) and np.array_equal(error.q, free.q[k - 1])
    assert first.joint in str(error) and "stop" in str(error)


def test_stop_on_an_effort_keeps_the_sample_that_exceeded() -> None:
    r = limited("planar_2r")

    def late(t, q, v):
        return np.array([0.0 if t < 0.1995 else 250.0, 0.0])  # beyond 200 N m from t = 0.2 s

    with pytest.raises(SimulationError) as info:
        simulate(r, late, [0.0, 0.0], [0.0, 0.0], 1.0, 1e-3, limits="stop", integrator="rk4")
    partial = info.value.trajectory
    violation = partial.limit_violations[0]
    assert violation.kind == "effort" and violation.time == pytest.approx(0.2)
    assert (violation.value, violation.limit) == (250.0, 200.0)
    assert info.value.t == violation.time
    assert partial.t[-1] == pytest.approx(0.201)  # the step from it was taken, then stopped
    assert partial.tau[-2, 0] == 250.0 and np.isnan(partial.tau[-1]).all()


def test_ignore_keeps_the_records_and_emits_nothing() -> None:
    r = limited("planar_2r_point_mass")

    def strong(t, q, v):
        return np.array([500.0, 0.0])

    trajectory, caught = collect(
        simulate, r, strong, [0.0, 0.0], [0.0, 0.0], 0.05, 1e-3, limits="ignore"
    )
    assert caught == [] and trajectory.limit_violations[0].kind == "effort"


# ---------------------------------------------------------------------------- errors
def test_bad_policies_are_refused() -> None:
    r = limited("planar_2r")
    with pytest.raises(UnknownNameError, match="saturate"):
        simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.01, 1e-3, limits="saturat")
    with pytest.raises(InputError) as info:
        simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.01, 1e-3, limits=True)
    assert info.value.argument == "limits"
    with pytest.raises(InputError) as info:
        simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.01, 1e-3, torque_limits="urdf_limits")
    assert info.value.argument == "torque_limits"


def test_textbook_robots_declare_no_limits_so_their_laws_run_unwarned() -> None:
    r = robot("planar_2r_point_mass")
    assert not r.limits.any_declared and np.isinf(r.limits.effort).all()
    assert limited("planar_2r_point_mass").limits.effort_declared.all()
    law = ComputedTorque(r, Sinusoid([1.0, 0.5]), Kp=400.0, Kv=40.0)
    trajectory, caught = collect(simulate, r, law, [0.0, 0.0], [0.0, 0.0], 0.5, 1e-3)
    assert np.abs(trajectory.tau).max() > 200.0  # beyond the URDF's placeholder 200 N m
    assert not caught and trajectory.limit_violations == ()


def test_an_arm_with_one_gain_for_all_joints_is_told_to_scale_them() -> None:
    from pinarm.control import PDGravityCompensation

    panda = pinarm.load("panda_arm")
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    stiff = PDGravityCompensation(panda, q0 + 0.2, Kp=400.0, Kv=40.0)
    with pytest.raises(SimulationError, match="diverged") as info:
        simulate(panda, stiff, q0, np.zeros(7), 1.0, 1e-3)
    assert "Kp = ω² diag(M(q0)), Kv = 2ζω diag(M(q0))" in str(info.value)
    m = np.diag(panda.M(q0))
    scaled = PDGravityCompensation(panda, q0 + 0.2, Kp=400.0 * m, Kv=40.0 * m)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run = simulate(panda, scaled, q0, np.zeros(7), 1.0, 1e-3)
    assert np.abs(run.q[-1] - (q0 + 0.2)).max() < 1e-3  # the same ω and ζ on every joint
    limits = [w.message for w in caught if isinstance(w.message, LimitWarning)]
    assert limits and all(
        ("diag(M(q0))" in str(w)) == (w.kind in ("velocity", "effort")) for w in limits
    )
