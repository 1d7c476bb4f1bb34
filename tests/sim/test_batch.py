"""simulate_batch: every copy equals its own simulate run (robots with force elements,
underactuated, nq != nv; batched and per-state controllers; limits, plant, disturbance), the
record choices, divergence, and the errors of its arguments."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import argument_error, limited, robot

import pinarm
from pinarm.analysis import StateFeedback, linearize, lqr
from pinarm.control import (
    PD,
    ComputedTorque,
    PDGravityCompensation,
    Sinusoid,
    vectorized,
)
from pinarm.errors import (
    InputError,
    LimitWarning,
    SimulationError,
    SingularityError,
    UnknownNameError,
)
from pinarm.sim import BatchTrajectory, simulate, simulate_batch

INTEGRATORS = ("rk4", "semi_implicit_euler")
# the equality tests run the default limits="warn" on both sides; the limits tests check warnings
pytestmark = pytest.mark.filterwarnings("ignore::pinarm.errors.LimitWarning")


def initial_states(r: pinarm.Robot, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    Q0 = np.array([r.random_configuration(rng) for _ in range(n)])
    return Q0, rng.uniform(-1.0, 1.0, (n, r.nv))


def separate_runs(r: pinarm.Robot, controller, Q0, V0, *args, **kwargs) -> list:
    """``simulate`` of every row of (Q0, V0), with the same other arguments."""
    return [simulate(r, controller, q, v, *args, **kwargs) for q, v in zip(Q0, V0, strict=True)]


def assert_rows_match(batch: BatchTrajectory, runs: list[pinarm.sim.Trajectory]) -> None:
    """Every copy's q, v, a, tau equal its simulate run to 1e-12 (relative to its scale)."""
    assert batch.n_copies == len(runs)
    for i, run in enumerate(runs):
        np.testing.assert_array_equal(batch.t, run.t)
        for name in ("q", "v", "a", "tau"):
            expected = getattr(run, name)
            scale = max(1.0, float(np.abs(expected).max()))
            np.testing.assert_allclose(
                getattr(batch, name)[:, i], expected, rtol=0, atol=1e-12 * scale, err_msg=name
            )


def pendubot_lqr() -> tuple[pinarm.Robot, StateFeedback]:
    r = robot("pendubot")
    lin = linearize(r, r.configuration("upright"))
    return r, StateFeedback.about(lin, lqr(lin.A, lin.B, 10.0, 1.0).K)


CASES = {
    # fully actuated, no force elements: PD set-point
    "planar_2r": lambda r, Q0: PD(r, Q0[0], 20.0, 5.0),
    # underactuated (nu = 1) with springs, dampers and friction: PD + gravity
    "two_mass_elastic": lambda r, Q0: PDGravityCompensation(r, [0.1, 0.1], 30.0, 4.0),
    # 9 joints with URDF damping, tracking a moving reference with computed torque
    "panda": lambda r, Q0: ComputedTorque(
        r, Sinusoid(np.full(9, 0.2), 1.0, offset=Q0[0]), 100.0, 20.0
    ),
    # three joints, non-diagonal gains
    "elbow_3r": lambda r, Q0: ComputedTorque(
        r, Q0[0], [[50.0, 5.0, 0.0], [5.0, 40.0, 0.0], [0.0, 0.0, 30.0]], 12.0
    ),
}


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("name", sorted(CASES))
def test_every_copy_equals_its_own_simulate_run(name: str, integrator: str) -> None:
    r = robot(name)
    Q0, V0 = initial_states(r, 4, seed=1)
    controller = CASES[name](r, Q0)
    batch = simulate_batch(r, controller, Q0, V0, 0.2, 2e-3, integrator, threads=2)
    runs = separate_runs(r, controller, Q0, V0, 0.2, 2e-3, integrator)
    assert_rows_match(batch, runs)
    assert not batch.failed.any() and batch.failures == (None,) * 4
    assert np.isnan(batch.failure_time).all()


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_underactuated_state_feedback(integrator: str) -> None:
    """The Pendubot (nu = 1) under LQR state feedback about its upright equilibrium."""
    r, controller = pendubot_lqr()
    x0 = controller.x0
    rng = np.random.default_rng(2)
    Q0 = x0[:2] + rng.uniform(-0.05, 0.05, (5, 2))
    V0 = rng.uniform(-0.1, 0.1, (5, 2))
    batch = simulate_batch(r, controller, Q0, V0, 0.5, 5e-3, integrator)
    runs = separate_runs(r, controller, Q0, V0, 0.5, 5e-3, integrator)
    assert_rows_match(batch, runs)
    assert batch.tau.shape == (101, 5, 1)


def test_per_state_controllers_are_looped_over_the_rows() -> None:
    """A controller without ``batch`` (a plain function) gives the same rows, called per row."""
    r = robot("two_mass_elastic")
    Q0, V0 = initial_states(r, 3, seed=4)
    pd = PD(r, [0.2, 0.2], 30.0, 4.0)
    calls = []

    def law(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        calls.append(q.shape)
        return pd(t, q, v)

    looped = simulate_batch(r, law, Q0, V0, 0.1, 1e-2, "rk4")
    batched = simulate_batch(r, pd, Q0, V0, 0.1, 1e-2, "rk4")
    assert set(calls) == {(2,)} and len(calls) == 3 * (4 * 10 + 1)
    runs = separate_runs(r, law, Q0, V0, 0.1, 1e-2, "rk4")
    assert_rows_match(looped, runs)
    assert_rows_match(batched, runs)


def test_zero_torque_and_list_inputs() -> None:
    r = robot("planar_2r")
    batch = simulate_batch(r, None, [[0.1, 0.2], [0.3, -0.4]], [[0.0, 0.0], [1, 2]], 0.05, 1e-2)
    runs = [
        simulate(r, None, [0.1, 0.2], [0.0, 0.0], 0.05, 1e-2),
        simulate(r, None, [0.3, -0.4], [1.0, 2.0], 0.05, 1e-2),
    ]
    assert_rows_match(batch, runs)
    assert (batch.tau == 0).all()


def test_a_vectorized_function_is_a_batched_controller() -> None:
    r = robot("planar_2r")
    K = np.array([[8.0, 1.0], [0.5, 6.0]])

    @vectorized
    def law(t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        return -Q @ K.T - 2.0 * V + np.sin(t)

    Q0, V0 = initial_states(r, 3, seed=5)
    np.testing.assert_allclose(law(0.3, Q0[1], V0[1]), law.batch(0.3, Q0, V0)[1], rtol=1e-15)
    batch = simulate_batch(r, law, Q0, V0, 0.1, 1e-2)
    assert_rows_match(batch, separate_runs(r, law, Q0, V0, 0.1, 1e-2))


@pytest.mark.parametrize("law", ["pd_gravity", "computed_torque"])
def test_the_unchecked_batch_entry_is_taken_and_equals_batch(
    law: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """simulate_batch calls ``unchecked_batch`` (its states are checked) and gets what
    ``batch`` gives: the same trajectories bit for bit."""
    r = robot("ur5")
    reference = Sinusoid(np.full(6, 0.2), 1.0, np.zeros(6), np.zeros(6))
    if law == "pd_gravity":
        make = lambda: PDGravityCompensation(r, np.zeros(6), 50.0, 10.0)  # noqa: E731
    else:
        make = lambda: ComputedTorque(r, reference, 100.0, 20.0)  # noqa: E731
    Q0, V0 = initial_states(r, 4, seed=11)
    checked = simulate_batch(r, make(), Q0, V0, 0.005, 1e-3)

    calls = []
    controller = make()
    unchecked = controller.unchecked_batch

    def counted(t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        calls.append(t)
        return unchecked(t, Q, V)

    monkeypatch.setattr(controller, "unchecked_batch", counted)
    monkeypatch.setattr(controller, "batch", None)  # the checked entry is not used
    fast = simulate_batch(r, controller, Q0, V0, 0.005, 1e-3)
    assert len(calls) == 4 * 5 + 1  # RK4: four evaluations per step, and the final sample
    np.testing.assert_array_equal(fast.q, checked.q)
    np.testing.assert_array_equal(fast.tau, checked.tau)


def test_the_controller_sees_read_only_states() -> None:
    r = robot("planar_2r")
    seen = []

    @vectorized
    def law(t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        seen.append((Q.flags.writeable, V.flags.writeable, Q.shape))
        return np.zeros((Q.shape[0], 2))

    Q0 = np.zeros((2, 2))
    simulate_batch(r, law, Q0, Q0, 0.02, 1e-2, "rk4")
    assert {s for s in seen} == {(False, False, (2, 2))}
    assert Q0.flags.writeable  # the caller's arrays are copied, never frozen


def test_configurations_on_a_manifold(wheel: pinarm.Robot) -> None:
    """nq = 2, nv = 1 (a continuous joint): rows integrated with pin.integrate, normalized."""
    r = wheel
    angles = np.array([0.0, 1.0, -2.5])
    Q0 = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    V0 = np.array([[3.0], [0.0], [-1.0]])
    controller = PD(r, r.neutral(), 5.0, 1.0)
    for integrator in INTEGRATORS:
        batch = simulate_batch(r, controller, Q0, V0, 0.3, 1e-2, integrator)
        runs = separate_runs(r, controller, Q0, V0, 0.3, 1e-2, integrator)
        assert_rows_match(batch, runs)
    assert np.allclose(np.linalg.norm(batch.q, axis=2), 1.0, atol=1e-12)
    with pytest.raises(InputError, match="Q0"):
        simulate_batch(r, None, 2 * Q0, V0, 0.1, 1e-2)


def test_torque_limits_plant_and_disturbance_as_in_simulate() -> None:
    r = robot("planar_2r")
    plant = r.with_scaled_inertias(1.2)
    controller = PD(r, [0.5, -0.5], 200.0, 10.0)
    Q0, V0 = initial_states(r, 3, seed=6)

    @vectorized
    def push(t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        return 0.5 * np.cos(Q) - 0.1 * V

    batch = simulate_batch(
        r, controller, Q0, V0, 0.2, 1e-2, torque_limits=[3.0, 2.0], plant=plant, disturbance=push
    )
    runs = separate_runs(
        r, controller, Q0, V0, 0.2, 1e-2, torque_limits=[3.0, 2.0], plant=plant, disturbance=push
    )
    assert_rows_match(batch, runs)
    assert np.abs(batch.tau).max(axis=(0, 1)).tolist() == [3.0, 2.0]  # saturated
    assert batch.plant is plant


def test_record_every_kth_sample_or_the_final_state() -> None:
    r = robot("planar_2r")
    Q0, V0 = initial_states(r, 3, seed=7)
    controller = PD(r, [0.0, 0.0], 10.0, 2.0)
    full = simulate_batch(r, controller, Q0, V0, 0.105, 1e-2)  # 11 steps, the last one 5 ms
    assert full.t.shape == (12,) and full.t[-1] == 0.105
    for record, kept in ((4, [0, 4, 8, 11]), (3, [0, 3, 6, 9, 11]), ("final", [11])):
        part = simulate_batch(r, controller, Q0, V0, 0.105, 1e-2, record=record)
        np.testing.assert_array_equal(part.t, full.t[kept])
        for name in ("q", "v", "a", "tau"):
            np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[kept])
    np.testing.assert_array_equal(part.final_q, full.q[-1])
    np.testing.assert_array_equal(part.final_v, full.v[-1])
    same = simulate_batch(r, controller, Q0, V0, 0.105, 1e-2, record=1)
    np.testing.assert_array_equal(same.q, full.q)
    start = simulate_batch(r, controller, Q0, V0, 0.0, 1e-2, record="final")
    np.testing.assert_array_equal(start.q[0], Q0)


def test_results_are_read_only_and_copies_give_trajectories() -> None:
    r = robot("planar_2r")
    Q0, V0 = initial_states(r, 2, seed=8)
    batch = simulate_batch(r, None, Q0, V0, 0.05, 1e-2)
    for x in (batch.t, batch.q, batch.v, batch.a, batch.tau, batch.failed):
        assert not x.flags.writeable
    one = batch.trajectory(1)
    run = simulate(r, None, Q0[1], V0[1], 0.05, 1e-2)
    np.testing.assert_allclose(one.q, run.q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(one.energy, run.energy, rtol=1e-12)
    np.testing.assert_allclose(one.tip, run.tip, rtol=0, atol=1e-13)
    assert "copies=2" in repr(batch) and "samples=6" in repr(batch)
    for bad in (2, -3, 1.0, True):
        with pytest.raises(InputError, match="i"):
            batch.trajectory(bad)


# ------------------------------------------------------------------------- divergence
def test_a_diverging_copy_raises_by_default() -> None:
    r = robot("spherical_pendulum")  # M is singular at θ = 0 (hanging)
    Q0 = np.array([[0.0, 0.5], r.configuration("hanging")])
    V0 = np.zeros((2, 2))
    with pytest.raises(SimulationError, match="copy 1") as info:
        simulate_batch(r, None, Q0, V0, 0.1, 1e-2)
    error = info.value
    assert isinstance(error.__cause__, SingularityError)
    assert error.t == 0.0 and np.array_equal(error.q, Q0[1])
    with pytest.raises(SimulationError) as single:
        simulate(r, None, Q0[1], V0[1], 0.1, 1e-2)
    assert single.value.reason in error.reason
    assert isinstance(error.trajectory, BatchTrajectory)
    np.testing.assert_array_equal(error.trajectory.q[0], Q0)


def test_continue_takes_the_diverged_copy_out_and_keeps_the_others() -> None:
    r = robot("planar_2r")
    Q0, V0 = initial_states(r, 3, seed=9)
    pd = PD(r, [0.0, 0.0], 10.0, 2.0)

    def law(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """PD, but copy 1 (recognized by its start) gets infinite torque from t = 0.05 s."""
        if t >= 0.05 - 1e-12 and q[0] > 10.0:
            return np.array([np.inf, 0.0])
        return pd(t, q, v)

    Q0[1, 0] = 10.5
    for integrator in INTEGRATORS:
        batch = simulate_batch(r, law, Q0, V0, 0.1, 1e-2, integrator, failure="continue")
        assert batch.failed.tolist() == [False, True, False]
        assert "controller returned efforts tau = [inf, 0.0]" in batch.failures[1]
        with pytest.raises(SimulationError) as single:
            simulate(r, law, Q0[1], V0[1], 0.1, 1e-2, integrator)
        assert batch.failure_time[1] == single.value.t
        partial = single.value.trajectory
        n = len(partial.t)
        np.testing.assert_allclose(batch.q[:n, 1], partial.q, rtol=0, atol=1e-12)
        assert np.isnan(batch.q[n:, 1]).all() and np.isnan(batch.a[n - 1 :, 1]).all()
        assert len(batch.trajectory(1).t) == n
        others = [simulate(r, law, Q0[i], V0[i], 0.1, 1e-2, integrator) for i in (0, 2)]
        kept = simulate_batch(r, law, Q0[[0, 2]], V0[[0, 2]], 0.1, 1e-2, integrator)
        assert_rows_match(kept, others)
        for j, i in enumerate((0, 2)):
            np.testing.assert_array_equal(batch.q[:, i], kept.q[:, j])


def test_a_singular_per_state_controller_fails_its_copy_only() -> None:
    r = robot("planar_2r")

    def law(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if q[0] > 1.0:
            raise SingularityError("J(q)", "the task Jacobian is singular", q)
        return -q - v

    Q0 = np.array([[0.1, 0.0], [1.5, 0.0]])
    V0 = np.zeros((2, 2))
    batch = simulate_batch(r, law, Q0, V0, 0.05, 1e-2, failure="continue")
    assert batch.failed.tolist() == [False, True] and batch.failure_time[1] == 0.0
    assert "the controller raised SingularityError" in batch.failures[1]
    with pytest.raises(
        SimulationError, match="copy 1: the controller raised SingularityError"
    ) as info:
        simulate_batch(r, law, Q0, V0, 0.05, 1e-2)
    assert isinstance(info.value.__cause__, SingularityError)


def test_a_singular_batched_controller_stops_the_batch() -> None:
    r = robot("planar_2r")

    @vectorized
    def law(t: float, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        if t > 0.015:
            raise SingularityError("J(q)", "the task Jacobian is singular", Q[0])
        return -Q

    with pytest.raises(SimulationError, match="batched controller raised SingularityError") as info:
        simulate_batch(r, law, np.zeros((2, 2)), np.zeros((2, 2)), 0.05, 1e-2, failure="continue")
    assert isinstance(info.value.__cause__, SingularityError)
    assert info.value.trajectory.t.tolist() == [0.0, 0.01]


# ------------------------------------------------------------------------------ limits
def limit_case() -> tuple[pinarm.Robot, PD, np.ndarray, np.ndarray]:
    """planar_2r (URDF: |tau| <= 200 N m, |v| <= 10 rad/s, |q| <= 2π) under a stiff PD: copies
    0 and 2 start far from the set-point (efforts beyond 200 N m), copy 1 near it (within)."""
    r = limited("planar_2r")
    Q0 = np.array([[1.5, -1.0], [0.02, 0.01], [-1.2, 0.8], [0.0, 0.0]])
    V0 = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 11.0]])  # copy 3: too fast
    return r, PD(r, [0.0, 0.0], 400.0, 5.0), Q0, V0


def same_violations(batch_records, run_records) -> None:
    assert [(r.joint, r.kind, r.time, r.index, r.limit) for r in batch_records] == [
        (r.joint, r.kind, r.time, r.index, r.limit) for r in run_records
    ]
    for a, b in zip(batch_records, run_records, strict=True):
        assert a.value == pytest.approx(b.value, rel=1e-12)


def test_warn_checks_every_copy_like_simulate() -> None:
    r, pd, Q0, V0 = limit_case()
    with pytest.warns(LimitWarning) as caught:
        batch = simulate_batch(r, pd, Q0, V0, 0.1, 1e-2, limits="warn")
    kinds = sorted(w.message.kind for w in caught)
    assert kinds == ["effort", "velocity"]  # one warning per kind for the whole batch
    effort = next(w.message for w in caught if w.message.kind == "effort")
    assert "2 copies exceeded the URDF effort limit" in str(effort)
    runs = separate_runs(r, pd, Q0, V0, 0.1, 1e-2, limits="ignore")
    assert_rows_match(batch, runs)
    for i, run in enumerate(runs):
        same_violations(batch.limit_violations[i], run.limit_violations)
        same_violations(batch.trajectory(i).limit_violations, run.limit_violations)
    assert batch.limit_violations[1] == ()


def test_ignore_warns_of_nothing_but_keeps_the_records() -> None:
    r, pd, Q0, V0 = limit_case()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        batch = simulate_batch(r, pd, Q0, V0, 0.1, 1e-2, limits="ignore")
    assert len(batch.limit_violations[0]) > 0


def test_saturate_clips_to_the_urdf_efforts_like_simulate() -> None:
    r, pd, Q0, V0 = limit_case()
    batch = simulate_batch(r, pd, Q0, V0, 0.1, 1e-2, "semi_implicit_euler", limits="saturate")
    runs = separate_runs(r, pd, Q0, V0, 0.1, 1e-2, "semi_implicit_euler", limits="saturate")
    assert_rows_match(batch, runs)
    assert np.abs(batch.tau).max() == 200.0
    urdf = simulate_batch(
        r, pd, Q0, V0, 0.1, 1e-2, "semi_implicit_euler", torque_limits="urdf", limits="ignore"
    )
    np.testing.assert_array_equal(urdf.q, batch.q)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_stop_takes_out_the_copies_at_their_first_violation(integrator: str) -> None:
    r, pd, Q0, V0 = limit_case()
    batch = simulate_batch(r, pd, Q0, V0, 0.1, 1e-2, integrator, limits="stop", failure="continue")
    assert batch.failed.tolist() == [True, False, True, True]
    for i in (0, 2, 3):
        with pytest.raises(SimulationError, match="limits='stop'") as single:
            simulate(r, pd, Q0[i], V0[i], 0.1, 1e-2, integrator, limits="stop")
        error = single.value
        assert batch.failure_time[i] == error.t
        assert error.reason in batch.failures[i]
        n = len(error.trajectory.t)
        mine = batch.trajectory(i)
        assert len(mine.t) == n
        np.testing.assert_allclose(mine.q, error.trajectory.q, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(np.isnan(mine.a), np.isnan(error.trajectory.a))
    run = simulate(r, pd, Q0[1], V0[1], 0.1, 1e-2, integrator, limits="stop")
    np.testing.assert_allclose(batch.q[:, 1], run.q, rtol=0, atol=1e-12)
    with pytest.raises(SimulationError, match="copy 0: limits='stop'") as info:
        simulate_batch(r, pd, Q0[:3], V0[:3], 0.1, 1e-2, integrator, limits="stop")
    assert info.value.t == batch.failure_time[0]
    assert info.value.trajectory.t.tolist() == [0.0, 0.01]
    assert info.value.kind == "limit" == single.value.kind
    assert not info.value.diverged


def test_stop_at_the_start() -> None:
    """A copy beyond its velocity limit at t = 0 stops there: one sample, a and tau NaN."""
    r, _, Q0, V0 = limit_case()
    batch = simulate_batch(r, None, Q0[2:], V0[2:], 0.1, 1e-2, limits="stop", failure="continue")
    assert batch.failed.tolist() == [False, True] and batch.failure_time[1] == 0.0
    stopped = batch.trajectory(1)
    assert len(stopped.t) == 1 and np.isnan(stopped.a).all() and np.isnan(stopped.tau).all()
    assert np.isnan(batch.q[1:, 1]).all() and np.isfinite(batch.q[:, 0]).all()


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_failed_copies_are_masked_alike_whatever_is_recorded(integrator: str) -> None:
    """The samples every k-th or final are those of record="all", NaN included, for copies
    that fail in a step (an infinite effort, a singular M at t = 0) or stop at a limit."""
    r, pd, Q0, V0 = limit_case()
    pendulum = robot("spherical_pendulum")  # M is singular at θ = 0 (hanging)
    far = Q0.copy()
    far[0, 0] += 10.5
    soft = PD(r, [0.0, 0.0], 10.0, 2.0)

    def law(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """PD, but copy 0 (recognized by its start) gets infinite torque from t = 0.05 s."""
        return np.array([np.inf, 0.0]) if t >= 0.05 - 1e-12 and q[0] > 10.0 else soft(t, q, v)

    cases = [
        (robot("planar_2r"), law, far, V0 * 0.0, {}),
        (r, pd, Q0, V0, {"limits": "stop"}),
        (pendulum, None, np.array([[0.0, 0.5], [0.0, 0.0]]), np.zeros((2, 2)), {}),
    ]
    for plant, controller, Q, V, kwargs in cases:
        run = (plant, controller, Q, V, 0.105, 1e-2, integrator)
        full = simulate_batch(*run, failure="continue", **kwargs)
        assert full.failed.any() and not full.failed.all()
        for i in np.flatnonzero(full.failed).tolist():  # each as simulate's partial trajectory
            with pytest.raises(SimulationError) as single:
                simulate(plant, controller, Q[i], V[i], *run[4:], **kwargs)
            partial, mine = single.value.trajectory, full.trajectory(i)
            for name in ("q", "v", "a", "tau"):
                expected = getattr(partial, name)
                np.testing.assert_allclose(getattr(mine, name), expected, rtol=1e-12, atol=1e-12)
        for record, kept in ((3, [0, 3, 6, 9, 11]), (1, list(range(12))), ("final", [11])):
            part = simulate_batch(*run, record, failure="continue", **kwargs)
            np.testing.assert_array_equal(part.failed, full.failed)
            np.testing.assert_array_equal(part.failure_time, full.failure_time)
            for name in ("q", "v", "a", "tau"):
                np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[kept])


# ------------------------------------------------------------------------------ errors
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"Q0": np.zeros(2)}, "Q0"),
        ({"Q0": np.zeros((0, 2)), "V0": np.zeros((0, 2))}, "Q0"),
        ({"Q0": np.zeros((3, 3))}, "Q0"),
        ({"Q0": [[np.nan, 0.0], [0.0, 0.0], [0.0, 0.0]]}, "Q0"),
        ({"Q0": "zeros"}, "Q0"),
        ({"V0": np.zeros((2, 2))}, "V0"),
        ({"V0": np.full((3, 2), np.inf)}, "V0"),
        ({"t_final": -1.0}, "t_final"),
        ({"dt": 0.0}, "dt"),
        ({"record": "some"}, "record"),
        ({"record": 0}, "record"),
        ({"record": True}, "record"),
        ({"record": 1.5}, "record"),
        ({"record": np.array([1, 2])}, "record"),
        ({"failure": "ignore"}, "failure"),
        ({"threads": 0}, "threads"),
        ({"torque_limits": -1.0}, "torque_limits"),
        ({"disturbance": 3.0}, "disturbance"),
        ({"progress": 1}, "progress"),
        ({"limits": 3}, "limits"),
        ({"torque_limits": "mjcf"}, "torque_limits"),
        ({"max_memory": 1000.0}, "record"),
        ({"max_memory": 100.0, "record": "final"}, "dt"),
        ({"max_memory": 0.0}, "max_memory"),
        ({"controller": 42}, "controller"),
        ({"robot": "planar_2r"}, "robot"),
        ({"plant": robot("elbow_3r")}, "plant"),
    ],
)
def test_argument_errors_name_the_argument(kwargs: dict, name: str) -> None:
    args = {
        "robot": robot("planar_2r"),
        "controller": None,
        "Q0": np.zeros((3, 2)),
        "V0": np.zeros((3, 2)),
        "t_final": 0.05,
        "dt": 1e-2,
    }
    assert argument_error(simulate_batch, args, kwargs).argument == name


def test_unknown_integrator() -> None:
    with pytest.raises(UnknownNameError, match="rk4"):
        simulate_batch(
            robot("planar_2r"), None, np.zeros((1, 2)), np.zeros((1, 2)), 0.1, 0.01, "rk5"
        )


@pytest.mark.parametrize(
    "output", [np.zeros((3, 3)), np.zeros(2), None, "tau", [[1.0, 2.0]] * 2, np.zeros((3, 2, 1))]
)
def test_a_batched_controller_returning_a_wrong_shape(output) -> None:
    law = vectorized(lambda t, Q, V: output)
    with pytest.raises(InputError, match=r"shape \(3, 2\)") as info:
        simulate_batch(robot("planar_2r"), law, np.zeros((3, 2)), np.zeros((3, 2)), 0.05, 1e-2)
    assert info.value.argument == "controller"


def test_outputs_that_convert_are_accepted() -> None:
    law = vectorized(lambda t, Q, V: [[1, 2]] * 3)
    batch = simulate_batch(robot("planar_2r"), law, np.zeros((3, 2)), np.zeros((3, 2)), 0.02, 1e-2)
    assert batch.tau.dtype == np.float64 and (batch.tau == [1.0, 2.0]).all()


def test_a_per_state_controller_or_disturbance_returning_a_wrong_shape() -> None:
    r = robot("planar_2r")
    zeros = np.zeros((2, 2))
    with pytest.raises(InputError) as info:
        simulate_batch(r, lambda t, q, v: np.zeros(3), zeros, zeros, 0.05, 1e-2)
    assert info.value.argument == "controller"
    with pytest.raises(InputError) as info:
        simulate_batch(r, None, zeros, zeros, 0.05, 1e-2, disturbance=lambda t, Q, V: np.zeros(2))
    assert info.value.argument == "disturbance"


def test_progress_bar_only_when_asked(capsys: pytest.CaptureFixture) -> None:
    r = robot("planar_2r")
    quiet = simulate_batch(r, None, np.zeros((2, 2)), np.ones((2, 2)), 0.05, 1e-2)
    assert capsys.readouterr().out == ""
    shown = simulate_batch(r, None, np.zeros((2, 2)), np.ones((2, 2)), 0.05, 1e-2, progress=True)
    np.testing.assert_array_equal(shown.q, quiet.q)
