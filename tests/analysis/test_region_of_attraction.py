"""Region of attraction: executors, pickling, the progress bar, refusals."""

from __future__ import annotations

import concurrent.futures

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.analysis import (
    StateFeedback,
    grid_samples,
    linearize,
    lqr,
    random_samples,
    region_of_attraction,
)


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


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"samples": np.zeros((2, 3))}, "samples"),
        ({"samples": np.full((1, 4), np.nan)}, "samples"),
        ({"x_eq": np.zeros(3)}, "x_eq"),
        ({"t_final": -1.0}, "t_final"),
        ({"wrap": [True]}, "wrap"),
        ({"batch_size": 0}, "batch_size"),
    ],
)
def test_bad_arguments(loop: tuple, kwargs: dict, argument: str) -> None:
    r, ctrl, x_eq = loop
    args = {"samples": x_eq[None, :], "x_eq": x_eq, **kwargs}
    x = args.pop("x_eq")
    s = args.pop("samples")
    with pytest.raises(pinarm.InputError) as info:
        region_of_attraction(
            r, ctrl, x, s, executor=concurrent.futures.ThreadPoolExecutor(1), **args
        )
    assert info.value.argument == argument
