"""simulate: accuracy (analytic error, RK4 order, energy), plant/limits/disturbances,
underactuated robots, manifolds (nq != nv), divergence and the errors of its arguments."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import argument_error, limited, robot
from scipy.linalg import expm

import pinarm
from pinarm.control import (
    PD,
    ComputedTorque,
    PDGravityCompensation,
    Sinusoid,
    WorkspaceComputedTorque,
    notes_reference,
)
from pinarm.errors import (
    InputError,
    PinarmError,
    SimulationError,
    SingularityError,
    UnknownNameError,
)
from pinarm.sim import Trajectory, simulate, simulate_batch


def hanging_state(r: pinarm.Robot) -> tuple[np.ndarray, np.ndarray]:
    return r.configuration("hanging") + np.array([0.4, -0.3]), np.array([0.5, -0.8])


# ------------------------------------------------------------------------------ accuracy
def test_computed_torque_error_follows_the_analytic_solution() -> None:
    """Perfect model: e(t) solves ë + Kv ė + Kp e = 0 (notes eq. (5), MLS (4.50)) to 1e-6."""
    r = robot("planar_2r_point_mass")
    reference = notes_reference()
    trajectory = simulate(
        r, ComputedTorque(r, reference, 100.0, 20.0), np.zeros(2), np.zeros(2), 3.0, 1e-3
    )
    desired = [reference(t) for t in trajectory.t]
    e = trajectory.q - np.array([d[0] for d in desired])
    e_dot = trajectory.v - np.array([d[1] for d in desired])
    t = trajectory.t[:, None]
    analytic = (e[0] + (e_dot[0] + 10.0 * e[0]) * t) * np.exp(-10.0 * t)
    assert np.abs(e - analytic).max() < 1e-6
    assert np.abs(e[0] - [0.0, -0.5]).max() == 0.0


def test_computed_torque_with_coupled_gains_follows_the_matrix_exponential() -> None:
    """Non-diagonal SPD gains: [e; ė](t) = expm(A t) [e0; ė0], A = [[0, I], [−Kp, −Kv]]."""
    r = robot("planar_2r")
    Kp = np.array([[80.0, 20.0], [20.0, 50.0]])
    Kv = np.array([[15.0, -3.0], [-3.0, 12.0]])
    reference = Sinusoid([0.4, -0.3], [1.0, 2.0], [0.0, 0.5], [0.2, 0.9])
    q0, v0 = np.array([0.5, 0.5]), np.array([-1.0, 2.0])
    trajectory = simulate(r, ComputedTorque(r, reference, Kp, Kv), q0, v0, 2.0, 1e-3)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Kp, -Kv]])
    q_d0, v_d0, _ = reference(0.0)
    x0 = np.concatenate([q0 - q_d0, v0 - v_d0])
    worst = 0.0
    for k in range(0, len(trajectory), 100):
        q_d, v_d, _ = reference(trajectory.t[k])
        x = np.concatenate([trajectory.q[k] - q_d, trajectory.v[k] - v_d])
        worst = max(worst, float(np.abs(x - expm(A * trajectory.t[k]) @ x0).max()))
    assert worst < 1e-6


def _final(r: pinarm.Robot, dt: float, integrator: str) -> np.ndarray:
    q0, v0 = hanging_state(r)
    trajectory = simulate(r, None, q0, v0, 1.0, dt, integrator=integrator)
    return np.concatenate([trajectory.q[-1], trajectory.v[-1]])


def test_rk4_error_falls_as_dt_to_the_fourth() -> None:
    """Passive double pendulum: the measured order of RK4 is 4 (semi-implicit Euler: 1)."""
    r = robot("planar_2r_point_mass")
    reference = _final(r, 0.0025 / 16, "rk4")
    steps = (0.01, 0.005, 0.0025)
    errors = [np.linalg.norm(_final(r, h, "rk4") - reference) for h in steps]
    orders = [np.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]
    assert orders == pytest.approx([4.0, 4.0], abs=0.25)
    euler = [np.linalg.norm(_final(r, h, "semi_implicit_euler") - reference) for h in steps]
    orders = [np.log2(euler[i] / euler[i + 1]) for i in range(len(euler) - 1)]
    assert orders == pytest.approx([1.0, 1.0], abs=0.15)


def test_passive_rk4_run_keeps_its_energy() -> None:
    """planar_2r_point_mass from a perturbed hanging state, 10 s at 1 ms: drift < 1e-8."""
    r = robot("planar_2r_point_mass")
    q0, v0 = hanging_state(r)
    trajectory = simulate(r, None, q0, v0, 10.0, 1e-3)
    assert len(trajectory) == 10_001
    assert trajectory.t[-1] == 10.0
    drift = np.abs(trajectory.energy - trajectory.energy[0]).max() / abs(trajectory.energy[0])
    assert drift < 1e-8
    assert np.ptp(trajectory.q[:, 0]) > 0.5  # it did swing


def test_semi_implicit_euler_energy_stays_bounded() -> None:
    r = robot("planar_2r_point_mass")
    q0, v0 = hanging_state(r)
    trajectory = simulate(r, None, q0, v0, 10.0, 1e-3, integrator="symplectic_euler")
    error = np.abs(trajectory.energy - trajectory.energy[0]) / abs(trajectory.energy[0])
    assert error.max() < 1e-3
    # no secular drift: the last second is no worse than twice the first second's worst
    assert error[-1000:].max() < 2 * error[:1000].max() + 1e-6


def test_recorded_quantities_are_consistent() -> None:
    r = robot("planar_2r_point_mass")
    controller = ComputedTorque(r, notes_reference(), 100.0, 20.0)
    trajectory = simulate(r, controller, [0.1, 0.2], [0.0, 0.0], 0.05, 1e-3)
    for k in (0, 17, len(trajectory) - 1):
        q, v = trajectory.q[k], trajectory.v[k]
        assert np.allclose(trajectory.tau[k], controller(trajectory.t[k], q, v), atol=1e-12)
        assert np.allclose(trajectory.a[k], r.aba(q, v, trajectory.tau[k]), atol=1e-12)
        assert np.allclose(trajectory.tip[k], r.tip_position(q), atol=1e-14)
        assert trajectory.energy[k] == pytest.approx(r.energy(q, v), abs=1e-12)


def test_time_grid_ends_exactly_at_t_final() -> None:
    r = robot("planar_2r_point_mass")
    trajectory = simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.0105, 1e-3)
    assert len(trajectory) == 12
    assert trajectory.t[-1] == 0.0105
    assert trajectory.t[-2] == pytest.approx(0.010)
    single = simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.0, 1e-3)
    assert len(single) == 1
    assert np.isfinite(single.a).all()
    assert simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.01, 0.1).t.tolist() == [0.0, 0.01]


# ------------------------------------------------------------------ plant, limits, forces
def test_plant_with_model_error_integrates_the_plant() -> None:
    r = robot("planar_2r_point_mass")
    plant = r.with_scaled_inertias(1.1)
    controller = ComputedTorque(r, notes_reference(), 100.0, 20.0)
    trajectory = simulate(r, controller, [0.0, 0.0], [0.0, 0.0], 0.5, 1e-3, plant=plant)
    k = 200
    q, v = trajectory.q[k], trajectory.v[k]
    assert np.allclose(trajectory.a[k], plant.aba(q, v, trajectory.tau[k]), atol=1e-12)
    assert not np.allclose(trajectory.a[k], r.aba(q, v, trajectory.tau[k]), atol=1e-3)
    assert trajectory.energy[k] == pytest.approx(plant.energy(q, v), abs=1e-12)


def test_torque_limits_saturate_what_is_applied_and_recorded() -> None:
    r = robot("planar_2r_point_mass")

    def strong(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.array([500.0, -500.0])

    trajectory = simulate(r, strong, [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3, torque_limits=[20.0, 5.0])
    assert np.array_equal(trajectory.tau, np.tile([20.0, -5.0], (len(trajectory), 1)))
    k = 50
    q, v = trajectory.q[k], trajectory.v[k]
    assert np.allclose(r.rnea(q, v, trajectory.a[k]), [20.0, -5.0], atol=1e-9)
    scalar = simulate(r, strong, [0.0, 0.0], [0.0, 0.0], 0.01, 1e-3, torque_limits=3.0)
    assert np.array_equal(scalar.tau[0], [3.0, -3.0])


def test_disturbance_adds_a_generalized_force() -> None:
    r = robot("planar_2r_point_mass")
    force = np.array([1.5, -0.7])
    pushed = simulate(r, None, [0.1, 0.2], [0.0, 0.0], 0.3, 1e-3, disturbance=lambda t, q, v: force)
    driven = simulate(r, lambda t, q, v: force, [0.1, 0.2], [0.0, 0.0], 0.3, 1e-3)
    assert np.allclose(pushed.q, driven.q, atol=1e-14, rtol=0)
    assert np.array_equal(pushed.tau, np.zeros_like(pushed.tau))


def test_force_elements_act_in_the_simulation() -> None:
    """two_mass_elastic: spring, damper and friction are in the forward dynamics."""
    r = robot("two_mass_elastic")
    trajectory = simulate(r, None, [0.0, 0.1], [0.3, 0.0], 0.2, 1e-3)
    k = 100
    q, v = trajectory.q[k], trajectory.v[k]
    assert np.allclose(r.rnea(q, v, trajectory.a[k]), np.zeros(2), atol=1e-9)
    assert np.allclose(trajectory.a[k], r.aba(q, v, np.zeros(1)), atol=1e-12)


@pytest.mark.parametrize("name", ["pendubot", "two_mass_elastic"])
def test_underactuated_robot_gets_S_tau(name: str) -> None:
    r = robot(name)
    assert r.nu == 1
    tau = np.array([1.5])
    trajectory = simulate(r, lambda t, q, v: tau, r.neutral(), np.zeros(r.nv), 0.2, 1e-3)
    assert trajectory.tau.shape == (len(trajectory), 1)
    for k in (0, 100, 200):
        q, v, a = trajectory.q[k], trajectory.v[k], trajectory.a[k]
        # M a + C v + g + f_e = S tau: tau on the actuated joint, nothing on the other
        assert np.allclose(r.rnea(q, v, a), r.S @ tau, atol=1e-9)


@pytest.mark.parametrize("name", ["pendubot", "two_mass_elastic"])
def test_underactuated_robot_refuses_a_torque_per_joint(name: str) -> None:
    r = robot(name)
    with pytest.raises(InputError) as info:
        simulate(r, lambda t, q, v: np.zeros(2), r.neutral(), np.zeros(2), 0.1, 1e-3)
    assert info.value.argument == "controller"
    assert "(1,)" in str(info.value)


def test_controller_returning_a_wrong_shape_later_is_refused() -> None:
    r = robot("planar_2r_point_mass")

    def fickle(t: float, q: np.ndarray, v: np.ndarray):
        return np.zeros(2) if t < 0.05 else np.zeros(3)

    with pytest.raises(InputError) as info:
        simulate(r, fickle, [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3)
    assert info.value.argument == "controller"
    assert "t = 0.05" in str(info.value)


def test_controller_output_is_converted() -> None:
    r = robot("planar_2r_point_mass")
    trajectory = simulate(r, lambda t, q, v: [1, 2], [0.0, 0.0], [0.0, 0.0], 0.01, 1e-3)
    assert trajectory.tau.dtype == np.float64
    assert np.array_equal(trajectory.tau[0], [1.0, 2.0])


def test_configuration_on_a_manifold(wheel: pinarm.Robot) -> None:
    """A continuous joint (q = (cos, sin), nq = 2, nv = 1) is integrated with pin.integrate."""
    r = wheel
    assert (r.nq, r.nv) == (2, 1)
    passive = simulate(r, None, r.neutral(), [3.0], 5.0, 1e-3)
    assert np.allclose(np.linalg.norm(passive.q, axis=1), 1.0, atol=1e-12)
    assert np.ptp(passive.energy) < 1e-8 * abs(passive.energy).max()
    assert passive.tip is None

    from pinarm.control import Analytic

    reference = Analytic(
        lambda t: np.array([np.cos(0.5 * t), np.sin(0.5 * t)]),
        lambda t: np.array([0.5]),
        lambda t: np.array([0.0]),
        nq=2,
        nv=1,
    )
    tracking = simulate(r, ComputedTorque(r, reference, 100.0, 20.0), r.neutral(), [0.0], 3.0, 1e-3)
    error = pin.difference(r.model, reference(3.0)[0], tracking.q[-1])
    assert np.abs(error).max() < 1e-8


def test_progress_bar_only_when_asked(capsys: pytest.CaptureFixture) -> None:
    r = robot("planar_2r_point_mass")
    simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.05, 1e-3)
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    trajectory = simulate(r, None, [0.0, 0.0], [0.0, 0.0], 0.05, 1e-3, progress=True)
    assert len(trajectory) == 51


# ------------------------------------------------------------------------- divergence
def test_singular_inertia_stops_with_a_simulation_error() -> None:
    r = robot("spherical_pendulum")  # M is singular at θ = 0
    with pytest.raises(SimulationError) as info:
        simulate(r, None, r.configuration("hanging"), [0.0, 0.0], 1.0, 1e-3)
    error = info.value
    assert isinstance(error, PinarmError)
    assert isinstance(error.__cause__, SingularityError)
    assert error.t == 0.0
    assert np.array_equal(error.q, [0.0, 0.0])
    assert isinstance(error.trajectory, Trajectory)
    assert len(error.trajectory) == 1
    assert "t = 0 s" in str(error)


def test_divergence_keeps_the_partial_trajectory() -> None:
    r = robot("planar_2r_point_mass")

    def failing(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.full(2, np.nan) if t > 0.05 else np.zeros(2)

    with pytest.raises(SimulationError) as info:
        simulate(r, failing, [0.0, 0.0], [0.0, 0.0], 1.0, 1e-3)
    error = info.value
    partial = error.trajectory
    assert error.t == pytest.approx(0.0505)  # an RK4 stage of the step from t = 0.050
    assert len(partial) == 51
    assert partial.t[-1] == pytest.approx(0.05)
    assert np.isfinite(partial.q).all() and np.isfinite(partial.energy).all()
    assert np.isfinite(partial.a[:-1]).all()
    assert "nan" in str(error)
    assert np.isfinite(error.q).all() and error.v.shape == (2,)


def test_controller_singularity_stops_with_a_simulation_error() -> None:
    """Workspace control toward an unreachable tip target runs into J(q) singular."""
    r = robot("planar_2r")
    controller = WorkspaceComputedTorque(r, [2.5, 0.0], 100.0, 20.0, singular_tolerance=1e-4)
    with pytest.raises(SimulationError) as info:
        simulate(r, controller, [0.3, 0.8], [0.0, 0.0], 3.0, 1e-3, torque_limits=20.0)
    assert isinstance(info.value.__cause__, SingularityError)
    assert info.value.__cause__.quantity == "J(q)"
    assert 0.0 < info.value.t < 3.0
    assert len(info.value.trajectory) > 10


# ----------------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-3}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"t_final": -1.0}, "t_final"),
        ({"t_final": "1"}, "t_final"),
        ({"q0": [0.0, 0.0, 0.0]}, "q0"),
        ({"q0": [0.0, float("nan")]}, "q0"),
        ({"v0": [[0.0, 0.0]]}, "v0"),
        ({"torque_limits": -1.0}, "torque_limits"),
        ({"torque_limits": [1.0, 0.0]}, "torque_limits"),
        ({"torque_limits": [1.0, 1.0, 1.0]}, "torque_limits"),
        ({"controller": "pd"}, "controller"),
        ({"disturbance": 3.0}, "disturbance"),
        ({"disturbance": lambda t, q, v: np.zeros(3)}, "disturbance"),
        ({"robot": "planar_2r"}, "robot"),
        ({"plant": "not a robot"}, "plant"),
        ({"progress": 1}, "progress"),
        ({"integrator": 4}, "integrator"),
    ],
)
def test_bad_arguments_name_themselves(kwargs: dict, argument: str) -> None:
    r = robot("planar_2r_point_mass")
    args = {
        "robot": r,
        "controller": None,
        "q0": [0.0, 0.0],
        "v0": [0.0, 0.0],
        "t_final": 0.01,
        "dt": 1e-3,
    }
    assert argument_error(simulate, args, kwargs).argument == argument


def test_plant_of_another_size_is_refused() -> None:
    with pytest.raises(InputError) as info:
        simulate(
            robot("planar_2r"), None, [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3, plant=robot("elbow_3r")
        )
    assert info.value.argument == "plant"


def test_unknown_integrator_lists_the_valid_ones() -> None:
    with pytest.raises(UnknownNameError) as info:
        simulate(robot("planar_2r"), None, [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3, integrator="rk5")
    assert "rk4" in str(info.value)


# ------------------------------------------------------------------ errors in user code
@pytest.mark.parametrize("integrator", ["rk4", "semi_implicit_euler"])
def test_any_controller_exception_stops_with_a_chained_simulation_error(integrator: str) -> None:
    r = robot("planar_2r_point_mass")

    def broken(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if t >= 0.0299:
            raise KeyError("gain table")
        return np.zeros(2)

    with pytest.raises(SimulationError) as info:
        simulate(r, broken, [0.1, 0.2], [0.0, 0.0], 1.0, 1e-3, integrator=integrator)
    error = info.value
    assert isinstance(error.__cause__, KeyError)
    assert "KeyError" in str(error) and "gain table" in str(error)
    assert error.t == pytest.approx(0.03)  # RK4: the last stage of the step from 0.029
    assert len(error.trajectory) == (31 if integrator == "semi_implicit_euler" else 30)
    assert np.isfinite(error.trajectory.q).all()


def test_a_controller_input_error_is_chained_too() -> None:
    """An InputError raised inside the controller is the controller's failure, not simulate's
    argument check: it is chained, while a wrong output shape stays an InputError."""
    r = robot("planar_2r_point_mass")

    def picky(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        raise InputError("q", "something else", "q")

    with pytest.raises(SimulationError) as info:
        simulate(r, picky, [0.1, 0.2], [0.0, 0.0], 0.1, 1e-3)
    assert isinstance(info.value.__cause__, InputError)


def test_the_controller_receives_read_only_states() -> None:
    r = robot("planar_2r_point_mass")
    seen = []

    def looking(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        seen.append((q.flags.writeable, v.flags.writeable))
        return np.zeros(2)

    simulate(r, looking, [0.1, 0.2], [0.0, 0.0], 0.01, 1e-3)
    assert len(seen) == 41 and not any(w for pair in seen for w in pair)

    def meddling(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        q[0] = 3.0  # today's bug: this moved the simulated arm
        return np.zeros(2)

    with pytest.raises(SimulationError) as info:
        simulate(r, meddling, [0.1, 0.2], [0.0, 0.0], 0.01, 1e-3)
    assert isinstance(info.value.__cause__, ValueError)
    assert np.array_equal(info.value.trajectory.q[0], [0.1, 0.2])


def test_a_failing_disturbance_is_chained() -> None:
    r = robot("planar_2r_point_mass")

    def gust(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        raise RuntimeError("sensor offline")

    with pytest.raises(SimulationError) as info:
        simulate(r, None, [0.1, 0.2], [0.0, 0.0], 0.1, 1e-3, disturbance=gust)
    assert isinstance(info.value.__cause__, RuntimeError)


# ------------------------------------------------------------------------- resources
@pytest.mark.parametrize(
    ("t_final", "dt"), [(1.0, 5e-324), (1e9, 1e-3), (1.0, 1e-12), (1e308, 1e-308)]
)
def test_sample_counts_beyond_the_memory_budget_are_refused_first(
    t_final: float, dt: float
) -> None:
    r = robot("planar_2r_point_mass")
    with pytest.raises(InputError) as info:
        simulate(r, None, [0.0, 0.0], [0.0, 0.0], t_final, dt)
    error = info.value
    assert error.argument == "dt"
    assert "max_memory = 1.074e+09 bytes" in str(error) and "samples" in str(error)


def test_the_memory_budget_is_an_argument() -> None:
    r = robot("planar_2r_point_mass")
    args = (r, None, [0.0, 0.0], [0.0, 0.0], 1.0, 1e-3)
    with pytest.raises(InputError, match="1001 samples"):
        simulate(*args, max_memory=10_000)
    assert len(simulate(*args, max_memory=1e6)) == 1001
    with pytest.raises(InputError) as info:
        simulate(*args, max_memory=-1.0)
    assert info.value.argument == "max_memory"


# ------------------------------------------------ unchecked controllers, deferred range test
def same_failure(
    r: pinarm.Robot, law: object, q0: object, t_final: float, dt: float
) -> SimulationError:
    """The SimulationError with a pinarm controller (its unchecked entry, the range test
    deferred to blocks of samples under semi-implicit Euler) equals the one with the same law
    as a plain function (tested at every evaluation): time, state, reason, kind, cause and
    partial trajectory, bit for bit. Returns the first."""
    errors = []
    for controller in (law, lambda t, q, v: law(t, q, v)):  # type: ignore[operator]
        with pytest.raises(SimulationError) as info:
            simulate(
                r,
                controller,
                q0,
                np.zeros(r.nv),
                t_final,
                dt,
                "semi_implicit_euler",
                limits="ignore",
            )
        errors.append(info.value)
    fast, plain = errors
    assert (fast.t, fast.reason, fast.kind) == (plain.t, plain.reason, plain.kind)
    assert np.array_equal(fast.q, plain.q) and np.array_equal(fast.v, plain.v)
    assert type(fast.__cause__) is type(plain.__cause__)
    for name in ("t", "q", "v", "a", "tau"):
        np.testing.assert_array_equal(
            getattr(fast.trajectory, name), getattr(plain.trajectory, name)
        )
    return fast


@pytest.mark.parametrize(("t_final", "kp", "kv"), [(0.4, 1e8, 10.0), (5.0, 3500.0, 1e-4)])
def test_a_deferred_divergence_is_reported_as_when_tested_per_evaluation(
    t_final: float, kp: float, kv: float
) -> None:
    """Euler at 10 ms, unstable: the overflow at once (first block of samples), or at 2.83 s
    (the second block of 256)."""
    r = robot("planar_2r_point_mass")
    error = same_failure(r, PD(r, [0.5, 0.5], kp, kv), [0.0, 0.0], t_final, 1e-2)
    assert error.kind == "diverged" and error.diverged
    assert error.t == pytest.approx(0.05 if kp > 1e4 else 2.83)
    assert np.isnan(error.trajectory.a[-1]).all()
    assert np.isfinite(error.trajectory.a[:-1]).all()


class NaNRefusing(PD):
    """A PD whose unchecked entry raises on a non-finite state, as a careful law would."""

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            raise ValueError("non-finite state")
        return super().unchecked(t, q, v)


def test_a_controller_raising_on_the_diverged_state_is_reported_as_divergence() -> None:
    """Past an undetected divergence the untested pass hands NaN to the controller, which
    raises: the run is still a divergence at the first bad sample, not the controller's error."""
    r = robot("planar_2r_point_mass")
    error = same_failure(r, NaNRefusing(r, [0.5, 0.5], 1e8, 10.0), [0.0, 0.0], 0.4, 1e-2)
    assert error.kind == "diverged" and error.__cause__ is None


def test_a_deferred_singularity_is_chained_as_when_tested() -> None:
    r = robot("spherical_pendulum")  # M is singular at θ = 0
    hanging = r.configuration("hanging")
    error = same_failure(r, PD(r, hanging, 1.0, 1.0), hanging, 1.0, 1e-3)
    assert isinstance(error.__cause__, SingularityError) and error.diverged


class Failing(PD):
    """A PD whose unchecked entry raises from t = 0.3 s on, on finite states."""

    def unchecked(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if t > 0.3:
            raise KeyError("gain table")
        return super().unchecked(t, q, v)


def test_a_controller_error_on_a_finite_state_stays_the_controllers() -> None:
    r = robot("planar_2r_point_mass")
    error = same_failure(r, Failing(r, [0.5, 0.5], 100.0, 20.0), [0.0, 0.0], 1.0, 1e-3)
    assert error.kind == "raised" and not error.diverged
    assert isinstance(error.__cause__, KeyError)


@pytest.mark.parametrize("integrator", ["semi_implicit_euler", "rk4"])
def test_simulate_calls_the_unchecked_entry_and_equals_the_plain_law(integrator: str) -> None:
    """The unchecked entry, not __call__; the same trajectory as the law given as a function."""
    r = robot("panda")
    calls = []

    class Counting(PDGravityCompensation):
        def __call__(self, t, q, v):
            calls.append(t)
            return super().__call__(t, q, v)

    law = Counting(r, r.neutral(), 50.0, 10.0)
    q0 = r.neutral() + 0.05
    fast = simulate(r, law, q0, np.zeros(r.nv), 0.3, 1e-3, integrator, limits="ignore")
    assert calls == []
    plain = simulate(
        r, lambda t, q, v: law(t, q, v), q0, np.zeros(r.nv), 0.3, 1e-3, integrator, limits="ignore"
    )
    assert len(calls) > 0
    for name in ("q", "v", "a", "tau"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(plain, name))


@pytest.mark.parametrize("integrator", ["semi_implicit_euler", "rk4"])
def test_simulate_equals_simulate_batch_rows_bit_for_bit(integrator: str) -> None:
    """Both run Pinocchio's articulated-body algorithm in its WORLD convention."""
    r = robot("panda")
    rng = np.random.default_rng(2)
    Q0 = np.array([r.random_configuration(rng) for _ in range(2)])
    V0 = rng.uniform(-1.0, 1.0, (2, r.nv))
    batch = simulate_batch(r, None, Q0, V0, 0.2, 1e-3, integrator, limits="ignore")
    for i in range(2):
        alone = simulate(r, None, Q0[i], V0[i], 0.2, 1e-3, integrator, limits="ignore")
        np.testing.assert_array_equal(alone.q, batch.q[:, i])
        np.testing.assert_array_equal(alone.v, batch.v[:, i])


# -------------------------------------------------------------------- SimulationError.kind
def test_the_kind_of_every_stop() -> None:
    r = robot("planar_2r_point_mass")

    def failing(t, q, v):
        raise RuntimeError("broken")

    with pytest.raises(SimulationError) as info:
        simulate(r, failing, [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3)
    assert info.value.kind == "raised" and not info.value.diverged
    with pytest.raises(SimulationError) as info:
        simulate(r, lambda t, q, v: np.full(2, np.nan), [0.0, 0.0], [0.0, 0.0], 0.1, 1e-3)
    assert info.value.kind == "diverged" and info.value.diverged
    arm = limited("planar_2r")
    with pytest.raises(SimulationError) as info:
        simulate(
            arm,
            lambda t, q, v: np.array([250.0, 0.0]),
            [0.0, 0.0],
            [0.0, 0.0],
            0.1,
            1e-3,
            limits="stop",
        )
    assert info.value.kind == "limit" and not info.value.diverged


def test_an_unsaid_kind_comes_from_the_cause() -> None:
    def stopped(cause: BaseException | None) -> SimulationError:
        try:
            raise SimulationError("why", 0.0, [0.0], [0.0], None) from cause
        except SimulationError as exc:
            return exc

    assert stopped(None).kind == "diverged"
    assert stopped(SingularityError("M(q)", "singular")).kind == "diverged"
    assert stopped(SingularityError("J(q)", "singular")).kind == "raised"
    assert stopped(KeyError("x")).kind == "raised"
    assert SimulationError("why", 0.0, [0.0], [0.0], None, "limit").kind == "limit"
    with pytest.raises(InputError) as info:
        SimulationError("why", 0.0, [0.0], [0.0], None, "exploded")
    assert info.value.argument == "kind"
