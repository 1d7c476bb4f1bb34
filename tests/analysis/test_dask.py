"""The sweeps on a Dask cluster of two worker processes give the serial results, to the bit, and
the cluster leaves no process behind."""

from __future__ import annotations

import concurrent.futures
from multiprocessing import resource_tracker

import numpy as np
import psutil
import pytest
from helpers import robot

from pinarm.analysis import (
    Perturbations,
    StateFeedback,
    linearize,
    lqr,
    monte_carlo,
    random_samples,
    region_of_attraction,
)
from pinarm.control import ComputedTorque, Sinusoid


def _children() -> set[int]:
    return {p.pid for p in psutil.Process().children(recursive=True)}


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal to 1e-12, inf (diverged) at the same places."""
    finite = np.isfinite(b)
    return bool(
        np.array_equal(np.isfinite(a), finite) and np.all(np.abs(a[finite] - b[finite]) <= 1e-12)
    )


@pytest.mark.slow  # starting two worker processes takes ~10 s on a loaded 2-core machine
def test_serial_process_pool_and_local_cluster_agree() -> None:
    distributed = __import__("distributed")  # the dask extra, installed by make test
    r = robot("pendubot")
    lin = linearize(r, r.configuration("upright"))
    ctrl = StateFeedback.about(lin, lqr(lin.A, lin.B, np.diag([10.0, 10.0, 1.0, 1.0])).K)
    states = random_samples(lin.x0, [0.4, 0.4, 0.3, 0.3], 12, rng=5)
    roa_args = {"t_final": 3.0, "wrap": [True, True]}
    arm = robot("planar_2r")
    ct = ComputedTorque(arm, Sinusoid([0.4, 0.3], 2.0), 100.0, 20.0)
    mc_args = {"samples": 6, "seed": 11, "t_final": 0.5, "dt": 2e-3}
    p = Perturbations(inertia=0.1, com_shift=0.01, viscous=0.1, payload=(0.0, 0.5))

    serial = region_of_attraction(r, ctrl, lin.x0, states, executor="serial", **roa_args)
    serial_mc = monte_carlo(arm, ct, p, executor="serial", **mc_args)
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        pooled = region_of_attraction(r, ctrl, lin.x0, states, executor=pool, **roa_args)
        pooled_mc = monte_carlo(arm, ct, p, executor=pool, **mc_args)

    # Python's resource tracker, which spawned processes share, lives as long as this process
    # (it ends when its pipe closes): start it first, so that it is not counted as the cluster's.
    resource_tracker.ensure_running()
    before = _children()
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        assert len(_children() - before) >= 2  # the two worker processes
        on_cluster = region_of_attraction(r, ctrl, lin.x0, states, executor=client, **roa_args)
        on_executor = region_of_attraction(
            r, ctrl, lin.x0, states, executor=client.get_executor(), batch_size=5, **roa_args
        )
        cluster_mc = monte_carlo(arm, ct, p, executor=client, **mc_args)
    assert _children() - before == set()  # workers and nannies are gone

    assert 0 < serial.fraction < 1  # both outcomes occur
    for other in (pooled, on_cluster, on_executor):
        np.testing.assert_array_equal(other.attracted, serial.attracted)
        assert _same(other.final_error, serial.final_error)
    for other in (pooled_mc, cluster_mc):
        assert _same(other.error, serial_mc.error) and _same(other.effort, serial_mc.effort)
