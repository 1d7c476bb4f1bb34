"""Region of attraction: executors, pickling, the progress bar, refusals."""

from __future__ import annotations

import concurrent.futures
import sys

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.analysis import (
    RegionOfAttraction,
    StateFeedback,
    grid_samples,
    linearize,
    lqr,
    random_samples,
    region_of_attraction,
)
from pinarm.control import WorkspaceComputedTorque


@pytest.fixture(scope="module")
def loop() -> tuple[pinarm.Robot, StateFeedback, np.ndarray]:
    r = robot("pendubot")
    lin = linearize(r, r.configuration("upright"))
    K = lqr(lin.A, lin.B, np.diag([10.0, 10.0, 1.0, 1.0]), 1.0).K
    return r, StateFeedback.about(lin, K, wrap=[True, True]), lin.x0


def test_thread_pool_and_grid(loop: tuple) -> None:
    r, ctrl, x_eq = loop
    samples = grid_samples(x_eq, [0, 1], [0.05, 1.2], [1, 3])
    assert samples.shape == (3, 4)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        roa = region_of_attraction(r, ctrl, x_eq, samples, t_final=4.0, executor=pool, batch_size=1)
    # Δq2 = 0 is attracted; Δq2 = ±1.2 rad is far outside the linear design's basin
    assert roa.attracted.tolist() == [False, True, False]
    assert roa.fraction == pytest.approx(1 / 3)
    assert 0.05 <= roa.radius <= 1.2


def test_default_process_pool_with_progress(loop: tuple) -> None:
    r, ctrl, x_eq = loop
    samples = random_samples(x_eq, [0.05, 0.05, 0.0, 0.0], 4, rng=1)
    roa = region_of_attraction(r, ctrl, x_eq, samples, t_final=4.0, progress=True, batch_size=2)
    assert roa.attracted.all()
    assert (roa.final_error < 1e-3).all()


def test_unpicklable_controller_for_a_process_pool(loop: tuple) -> None:
    r, ctrl, x_eq = loop
    with pytest.raises(pinarm.InputError, match="ThreadPoolExecutor") as info:
        region_of_attraction(r, lambda t, q, v: ctrl(t, q, v), x_eq, x_eq[None, :], t_final=0.1)
    assert info.value.argument == "controller"


def test_a_lambda_runs_serially(loop: tuple) -> None:
    r, ctrl, x_eq = loop
    roa = region_of_attraction(
        r, lambda t, q, v: ctrl(t, q, v), x_eq, x_eq[None, :], t_final=0.1, executor="serial"
    )
    assert roa.attracted.tolist() == [True]


def test_divergence_is_not_attracted(loop: tuple) -> None:
    """Positive feedback (tau = +1e3 Δx) blows the state up past 1e100 within 10 s: the motion
    diverges, which counts as not attracted, and the sweep goes on."""
    r, ctrl, x_eq = loop
    unstable = StateFeedback(K=-1e3 * np.ones((1, 4)), x0=x_eq, u0=ctrl.u0)
    samples = x_eq + np.array([[0.01, 0.0, 0.0, 0.0], [0.0, -0.02, 0.0, 0.0]])
    roa = region_of_attraction(r, unstable, x_eq, samples, t_final=10.0, executor="serial")
    assert roa.attracted.tolist() == [False, False]
    assert (roa.final_error == np.inf).all()


class _WrongShape:
    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.zeros(3)


class _BrokenError(RuntimeError):
    pass


class _Raises:
    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        raise _BrokenError("broken controller")


class _Singular:
    """Raises SingularityError away from the equilibrium, as a workspace law at a singular J."""

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if abs(q[1]) > 0.01:
            raise pinarm.SingularityError("J(q)", f"singular at q = {q.tolist()}", q.copy())
        return np.zeros(1)


def test_a_controller_singularity_is_no_divergence(loop: tuple) -> None:
    """simulate_batch takes such a copy out of the batch; the sweep raises it, with its cause."""
    r, _, x_eq = loop
    samples = np.vstack([x_eq + np.array([0.0, 0.5, 0.0, 0.0]), x_eq])
    with pytest.raises(pinarm.SimulationError) as info:
        region_of_attraction(r, _Singular(), x_eq, samples, t_final=0.1, executor="serial")
    assert isinstance(info.value.__cause__, pinarm.SingularityError)
    assert info.value.__cause__.quantity == "J(q)"


@pytest.mark.parametrize("executor", ["serial", "threads"])
def test_errors_of_the_set_up_reach_the_caller(loop: tuple, executor: str) -> None:
    """Before, each of these read as "not attracted" and the sweep returned fraction 0."""
    r, ctrl, x_eq = loop
    pool = concurrent.futures.ThreadPoolExecutor(2) if executor == "threads" else "serial"
    samples = np.tile(x_eq, (3, 1))
    try:
        with pytest.raises(pinarm.UnknownNameError):
            region_of_attraction(r, ctrl, x_eq, samples, integrator="rk5", executor=pool)
        with pytest.raises(pinarm.InputError) as info:
            region_of_attraction(r, _WrongShape(), x_eq, samples, t_final=0.1, executor=pool)
        assert info.value.argument == "controller"
        with pytest.raises((_BrokenError, pinarm.SimulationError)) as failed:
            region_of_attraction(r, _Raises(), x_eq, samples, t_final=0.1, executor=pool)
        assert isinstance(failed.value, _BrokenError) or isinstance(
            failed.value.__cause__, _BrokenError
        )
    finally:
        if executor == "threads":
            pool.shutdown()


def test_threads_work_on_their_own_controller_copy() -> None:
    """WorkspaceComputedTorque keeps kinematics in its robot's Data between Pinocchio calls;
    before, four threads shared one and some final errors differed from the serial run."""
    r = robot("planar_2r")
    q_bar = np.array([0.4, 1.2])
    ctrl = WorkspaceComputedTorque(r, r.tip_position(q_bar)[:2], 25.0, 10.0)
    x_eq = np.concatenate([q_bar, np.zeros(2)])
    samples = random_samples(x_eq, [0.3, 0.3, 0.5, 0.5], 48, rng=2)
    serial = region_of_attraction(r, ctrl, x_eq, samples, t_final=0.5, executor="serial")
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # switch threads often, inside the controller's calls
    try:
        with concurrent.futures.ThreadPoolExecutor(4) as pool:
            threads = region_of_attraction(
                r, ctrl, x_eq, samples, t_final=0.5, executor=pool, batch_size=1
            )
    finally:
        sys.setswitchinterval(interval)
    np.testing.assert_array_equal(threads.final_error, serial.final_error)


def test_chunking_and_executors_agree(loop: tuple) -> None:
    r, ctrl, x_eq = loop
    samples = random_samples(x_eq, [0.4, 0.4, 0.5, 0.5], 6, rng=4)
    runs: list[RegionOfAttraction] = [
        region_of_attraction(r, ctrl, x_eq, samples, t_final=2.0, executor="serial"),
        region_of_attraction(r, ctrl, x_eq, samples, t_final=2.0, executor="serial", batch_size=4),
    ]
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        runs.append(region_of_attraction(r, ctrl, x_eq, samples, t_final=2.0, executor=pool))
    # the same chunks on another executor: the same numbers; other chunks: rounding only
    np.testing.assert_array_equal(runs[2].final_error, runs[0].final_error)
    np.testing.assert_allclose(runs[1].final_error, runs[0].final_error, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"samples": np.zeros((2, 3))}, "samples"),
        ({"samples": np.full((1, 4), np.nan)}, "samples"),
        ({"x_eq": np.zeros(3)}, "x_eq"),
        ({"t_final": -1.0}, "t_final"),
        ({"wrap": [True]}, "wrap"),
        ({"batch_size": 0}, "batch_size"),
        ({"executor": "cluster"}, "executor"),
        ({"executor": object()}, "executor"),
        ({"progress": 1}, "progress"),
    ],
)
def test_bad_arguments(loop: tuple, kwargs: dict, argument: str) -> None:
    r, ctrl, x_eq = loop
    args = {"samples": x_eq[None, :], "x_eq": x_eq, **kwargs}
    x = args.pop("x_eq")
    s = args.pop("samples")
    args.setdefault("executor", "serial")
    with pytest.raises(pinarm.InputError) as info:
        region_of_attraction(r, ctrl, x, s, **args)
    assert info.value.argument == argument
