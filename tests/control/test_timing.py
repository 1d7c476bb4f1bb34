"""time_optimal: closed forms on straight paths, toppra itself on the Panda (the same path and
constraints), the limits held at 1 kHz by an independent check, its evaluation against toppra's
ParametrizeConstAccel and finite differences, and every refusal."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pinarm.control import ComputedTorque, JointPath, LimitRatios, Waypoints, time_optimal
from pinarm.control.timing import BindingPart
from pinarm.errors import InputError
from pinarm.sim import simulate

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
PANDA_WAYPOINTS = np.array(
    [
        READY,
        [0.3, -0.4, 0.2, -2.0, 0.1, 1.8, 0.9],
        [0.6, -0.1, 0.3, -1.6, -0.2, 1.9, 1.2],
        [0.5, 0.2, 0.1, -1.9, 0.0, 2.2, 0.8],
    ]
)
ACCELERATION = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])  # Franka's datasheet [rad/s²]


@pytest.fixture(scope="module")
def panda_path() -> JointPath:
    return JointPath(PANDA_WAYPOINTS)


@pytest.fixture(scope="module")
def panda_timing(panda_path):
    return time_optimal(robot("panda_arm"), panda_path)


def independent_ratios(r, timing, limits, duration=None):
    """|v|, |a|, |τ| over their limits at 1 kHz: the reference called one time at a time, the
    efforts by Pinocchio's RNEA plus the URDF damping D v (not through pinarm's batch)."""
    model, data = r.model, r.model.createData()
    damping = np.diag(r.force_elements.damping)
    duration = timing.duration if duration is None else duration
    out = []
    for k in range(int(duration * 1000) + 2):
        q, v, a = timing(min(k * 1e-3, duration))
        tau = pin.rnea(model, data, q, v, a) + damping * v
        out.append(np.concatenate([np.abs(v), np.abs(a), np.abs(tau)]) / limits)
    return np.array(out)


def toppra_duration(r, path: JointPath, gridpoints, velocity, effort, acceleration=None) -> float:
    """toppra alone: SplineInterpolator, its joint constraints, TOPPRA, ParametrizeConstAccel."""
    import toppra
    import toppra.constraint as tc

    model, data = r.model, r.model.createData()
    constraints = [tc.JointVelocityConstraint(np.column_stack([-velocity, velocity]))]
    if acceleration is not None:
        constraints.append(
            tc.JointAccelerationConstraint(np.column_stack([-acceleration, acceleration]))
        )
    constraints.append(
        tc.JointTorqueConstraint(
            lambda q, v, a: pin.rnea(model, data, q, v, a),
            np.column_stack([-effort, effort]),
            np.zeros(r.nv),
            discretization_scheme=tc.DiscretizationType.Interpolation,
        )
    )
    instance = toppra.algorithm.TOPPRA(
        constraints, toppra.SplineInterpolator(path.s, path.waypoints), gridpoints=gridpoints
    )
    return float(instance.compute_trajectory(0, 0).duration)


def test_straight_path_under_velocity_limits_closed_form() -> None:
    """q = q0 + s Δ: ṡ ≤ ṡ* = min v_i/|Δ_i| everywhere; ṡ rises from 0 over the first interval
    and falls over the last (constant s̈ there), so T = (N − 2) Δs/ṡ* + 2 · 2Δs/ṡ* = (1 + 2/N)/ṡ*."""
    r = robot("planar_2r")
    delta = np.array([0.5, 0.3])
    path = JointPath([[0.0, 0.0], delta])
    timing = time_optimal(r, path, velocity_limits=[1.0, 2.0], effort_limits=None, gridpoints=101)
    rate = min(1.0 / 0.5, 2.0 / 0.3)
    assert timing.duration == pytest.approx((1 + 2 / 100) / rate, rel=1e-6)
    _, v, _ = timing(timing.duration / 2)
    assert np.allclose(v, delta * rate, rtol=1e-6)


def test_straight_path_under_acceleration_limits_closed_form() -> None:
    """Bang-bang at the admissible path acceleration α = min a_i/|Δ_i|: T = 2 √(1/α)."""
    r = robot("planar_2r")
    delta = np.array([0.5, -0.3])
    path = JointPath([[0.1, 0.2], np.array([0.1, 0.2]) + delta])
    timing = time_optimal(
        r, path, velocity_limits=None, acceleration_limits=[2.0, 3.0], effort_limits=None
    )
    alpha = min(2.0 / 0.5, 3.0 / 0.3)
    assert timing.duration == pytest.approx(2 * math.sqrt(1 / alpha), rel=1e-6)
    _, _, a = timing(0.25 * timing.duration)
    assert np.allclose(a, delta * alpha, rtol=1e-5)
    _, _, a = timing(0.75 * timing.duration)
    assert np.allclose(a, -delta * alpha, rtol=1e-5)


def test_panda_at_rest_at_both_ends_and_through_the_waypoints(panda_timing, panda_path) -> None:
    q, v, a = panda_timing(0.0)
    assert np.array_equal(q, READY) and not v.any()
    assert np.allclose(a, panda_path(0.0, 1) * panda_timing._u[0], rtol=1e-12)  # starts moving
    q, v, a = panda_timing(panda_timing.duration)
    assert np.array_equal(q, PANDA_WAYPOINTS[-1]) and not v.any() and not a.any()
    for t in (-1.0, panda_timing.duration + 1):
        _, v, a = panda_timing(t)
        assert not v.any() and not a.any()
    assert np.array_equal(panda_timing(-1.0)[0], READY)
    assert np.array_equal(panda_timing(panda_timing.duration + 1)[0], PANDA_WAYPOINTS[-1])
    assert panda_timing.sd[0] == 0.0 and panda_timing.sd[-1] == 0.0
    assert set(panda_path.s) <= set(panda_timing.gridpoints)


def test_panda_holds_the_urdf_limits_at_1khz(panda_timing) -> None:
    r = robot("panda_arm")
    limits = np.concatenate([r.limits.velocity, np.full(7, np.inf), r.limits.effort])
    ratios = independent_ratios(r, panda_timing, limits)
    assert ratios[:, :7].max() <= 1.001  # the requirement: velocity within 0.1 %
    assert ratios[:, 14:].max() <= 1.01  # efforts within 1 %
    assert ratios.max() <= 1.0 + 1e-9  # what the re-timing aims for
    # time-optimal: some limit is (nearly) reached at almost every sample
    assert (ratios.max(axis=1) >= 0.98).mean() > 0.9
    found = panda_timing.ratios(r)
    assert isinstance(found, LimitRatios)
    assert np.allclose(found.velocity, ratios[: len(found.t), :7], rtol=0, atol=1e-12)
    assert np.allclose(found.effort, ratios[: len(found.t), 14:], rtol=0, atol=1e-9)


def test_panda_duration_within_1_percent_of_toppra(panda_timing, panda_path) -> None:
    r = robot("panda_arm")
    peer = toppra_duration(
        r, panda_path, panda_timing.gridpoints, r.limits.velocity, r.limits.effort
    )
    assert panda_timing.duration == pytest.approx(peer, rel=0.01)
    assert panda_timing.duration >= peer * (1 - 1e-4)  # tightening only ever slows it down
    # where toppra's own timing breaks the limits between gridpoints, the re-timing tightened
    assert (panda_timing.factors <= 1.0).all() and panda_timing.rounds >= 2


def test_panda_with_acceleration_limits_and_without_damping(panda_path) -> None:
    """The same path on the Panda without its URDF damping, with Franka's acceleration limits:
    toppra on the very same constraints, and the acceleration limits held."""
    r = robot("panda_arm")
    import pinarm

    bare = pinarm.load("panda_arm", force_elements=False)
    timing = time_optimal(bare, panda_path, acceleration_limits=ACCELERATION)
    peer = toppra_duration(
        bare, panda_path, timing.gridpoints, r.limits.velocity, r.limits.effort, ACCELERATION
    )
    assert timing.duration == pytest.approx(peer, rel=0.01)
    found = timing.ratios(bare)
    assert max(found.peak().values()) <= 1.0
    assert found.peak()["acceleration"] > 0.99
    assert "acceleration" in {part.kind for part in found.binding()}


def test_evaluation_is_toppras_constant_acceleration_timing(panda_timing, panda_path) -> None:
    import toppra

    peer = toppra.parametrizer.ParametrizeConstAccel(
        toppra.SplineInterpolator(panda_path.s, panda_path.waypoints),
        panda_timing.gridpoints,
        panda_timing.sd,
    )
    assert peer.duration == pytest.approx(panda_timing.duration, rel=1e-12)
    t = np.linspace(0.0, panda_timing.duration, 53)[1:-1]
    q, v, a = panda_timing.sample(t)
    assert np.allclose(q, peer(t), rtol=0, atol=1e-12)
    assert np.allclose(v, peer(t, 1), rtol=0, atol=1e-10)
    assert np.allclose(a, peer(t, 2), rtol=0, atol=1e-8)
    for i, time in enumerate(t):
        assert np.array_equal(panda_timing(float(time))[1], v[i])


def test_derivatives_by_finite_differences(panda_timing) -> None:
    """Inside one gridpoint interval (s̈ is constant there)."""
    h = 1e-7
    times = panda_timing.times
    for k in (5, 150, 390):
        t = 0.5 * (times[k] + times[k + 1])
        (q_m, v_m, _), (q_p, v_p, _) = panda_timing(t - h), panda_timing(t + h)
        _, v, a = panda_timing(t)
        assert np.allclose((q_p - q_m) / (2 * h), v, atol=1e-6)
        assert np.allclose((v_p - v_m) / (2 * h), a, atol=1e-4)


def test_computed_torque_follows_it_within_the_limits(panda_timing) -> None:
    """The timing as a reference of a controller and the simulator (the Reference protocol)."""
    r = robot("panda_arm")
    controller = ComputedTorque(r, panda_timing, 100.0, 20.0)
    T = panda_timing.duration
    run = simulate(r, controller, READY, np.zeros(7), T + 1.0, 1e-3, limits="ignore")
    desired = panda_timing.sample(run.t)[0]
    assert np.abs(run.q - desired).max() < 1e-3  # s̈ jumps at the gridpoints
    assert np.abs(run.q[-1] - PANDA_WAYPOINTS[-1]).max() < 1e-6
    assert (np.abs(run.tau) <= r.limits.effort * 1.01).all()
    assert (np.abs(run.v) <= r.limits.velocity * 1.001).all()


def test_infeasible_below_gravity_names_the_joint_and_the_sample(panda_path) -> None:
    r = robot("panda_arm")
    weak = r.limits.effort.copy()
    weak[1] = 5.0  # panda_joint2 holds the arm's weight: about 9 N m at READY... and more
    with pytest.raises(InputError, match=r"panda_joint2 needs .* at rest at s = ") as caught:
        time_optimal(r, panda_path, effort_limits=weak)
    assert caught.value.argument == "effort_limits"


@pytest.mark.parametrize(
    ("kwargs", "argument", "words"),
    [
        ({"velocity_limits": np.zeros(7)}, "velocity_limits", "> 0"),
        ({"velocity_limits": -np.ones(7)}, "velocity_limits", "panda_joint1"),
        ({"velocity_limits": np.ones(6)}, "velocity_limits", "shape (7,)"),
        ({"velocity_limits": "fast"}, "velocity_limits", "'urdf'"),
        ({"acceleration_limits": "urdf"}, "acceleration_limits", "None or an array"),
        ({"acceleration_limits": [1.0] * 6 + [np.nan]}, "acceleration_limits", "nan"),
        ({"effort_limits": np.full(7, -1.0)}, "effort_limits", "> 0"),
        (
            {"velocity_limits": None, "effort_limits": None},
            "velocity_limits",
            "at least one finite",
        ),
        ({"gridpoints": 5}, "gridpoints", ">= 10"),
        ({"gridpoints": 100.0}, "gridpoints", "integer"),
        ({"check_dt": 0.0}, "check_dt", "> 0"),
    ],
)
def test_refusals_name_the_argument(panda_path, kwargs, argument: str, words: str) -> None:
    with pytest.raises(InputError, match=__import__("re").escape(words)) as caught:
        time_optimal(robot("panda_arm"), panda_path, **kwargs)
    assert caught.value.argument == argument


def test_refusals_of_robot_and_path(panda_path) -> None:
    with pytest.raises(InputError, match="declares no limits") as caught:
        time_optimal(robot("planar_2r"), JointPath([[0.0, 0.0], [1.0, 1.0]]))
    assert caught.value.argument == "velocity_limits"
    with pytest.raises(InputError, match="declares no limits") as caught:
        time_optimal(
            robot("planar_2r"), JointPath([[0.0, 0.0], [1.0, 1.0]]), velocity_limits=[1, 1]
        )
    assert caught.value.argument == "effort_limits"
    with pytest.raises(InputError, match="2 coordinates") as caught:
        time_optimal(robot("panda_arm"), JointPath([[0.0, 0.0], [1.0, 1.0]]))
    assert caught.value.argument == "path"
    with pytest.raises(InputError) as caught:
        time_optimal(robot("panda_arm"), PANDA_WAYPOINTS)
    assert caught.value.argument == "path"
    with pytest.raises(InputError) as caught:
        time_optimal("panda_arm", panda_path)
    assert caught.value.argument == "robot"
    with pytest.raises(InputError, match="underactuated") as caught:
        time_optimal(
            robot("pendubot"),
            JointPath([[0.0, 0.0], [1.0, 1.0]]),
            velocity_limits=None,
            effort_limits=[1.0, 1.0],
        )
    assert caught.value.argument == "effort_limits"


def test_binding_parts_group_the_samples() -> None:
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    zero = np.zeros((6, 2))
    velocity = np.array([[1.0, 0.2], [1.0, 0.2], [0.5, 0.2], [1.0, 0.2], [0.2, 0.3], [0.2, 0.3]])
    effort = np.array([[0.1, 0.1]] * 4 + [[0.2, 1.0], [0.2, 0.995]])
    ratios = LimitRatios(
        t, np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0]), velocity, zero, effort, names=("a", "b")
    )
    assert ratios.peak() == {"velocity": 1.0, "acceleration": 0.0, "effort": 1.0}
    assert ratios.binding() == (
        BindingPart("velocity", "a", 0.0, 0.6, 0.0, 0.3, 1.0),
        BindingPart("effort", "b", 0.8, 1.0, 0.4, 0.5, 1.0),
    )


@pytest.mark.parametrize("kind", ["quintic", "cubic"])
def test_fastest_waypoints_hold_the_limits_and_no_faster_ones_do(kind: str) -> None:
    r = robot("panda_arm")
    fastest = Waypoints.fastest(r, PANDA_WAYPOINTS, kind=kind)
    assert isinstance(fastest, Waypoints) and fastest.kind == kind
    assert fastest.times[0] == 0.0 and (np.diff(fastest.times) > 0).all()
    assert np.array_equal(fastest.positions, PANDA_WAYPOINTS)
    limits = np.concatenate([r.limits.velocity, np.full(7, np.inf), r.limits.effort])
    ratios = independent_ratios(r, fastest, limits, fastest.times[-1])
    assert 0.999 <= ratios.max() <= 1.0 + 1e-9
    quicker = Waypoints(fastest.times * 0.999, PANDA_WAYPOINTS, kind)
    assert independent_ratios(r, quicker, limits, quicker.times[-1]).max() > 1.0


def test_fastest_waypoints_refusals() -> None:
    with pytest.raises(InputError) as caught:
        Waypoints.fastest(robot("panda_arm"), PANDA_WAYPOINTS, kind="linear")
    assert caught.value.argument == "kind"
    with pytest.raises(InputError, match="declares no limits"):
        Waypoints.fastest(robot("planar_2r"), [[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(InputError) as caught:
        Waypoints.fastest(robot("panda_arm"), [READY, READY])
    assert caught.value.argument == "positions"


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    middle=st.tuples(st.floats(-1.0, 0.5), st.floats(-1.0, 1.0)),
    limits=st.tuples(st.floats(0.5, 5.0), st.floats(0.5, 5.0)),
    k=st.floats(0.5, 2.0),
)
def test_durations_scale_with_the_limits(middle, limits, k) -> None:
    """Time scaling: k times the velocity limits give 1/k of the duration, k times the
    acceleration limits 1/√k (ṡ → k ṡ, resp. √k ṡ, keeps every constraint as it was); to the
    re-timing's 1 kHz check, whose samples fall elsewhere on the path when the duration changes."""
    r = robot("planar_2r")
    path = JointPath([[0.0, 0.0], [middle[0], middle[1] + 1.5], [1.0, 2.0]])
    v = np.array(limits)
    base = time_optimal(r, path, velocity_limits=v, effort_limits=None, gridpoints=51)
    quick = time_optimal(r, path, velocity_limits=k * v, effort_limits=None, gridpoints=51)
    assert quick.duration == pytest.approx(base.duration / k, rel=1e-3)
    base = time_optimal(
        r, path, velocity_limits=None, acceleration_limits=v, effort_limits=None, gridpoints=51
    )
    quick = time_optimal(
        r, path, velocity_limits=None, acceleration_limits=k * v, effort_limits=None, gridpoints=51
    )
    assert quick.duration == pytest.approx(base.duration / math.sqrt(k), rel=1e-3)
