"""The controllers' unchecked entry ``unchecked(t, q, v)``: bit for bit ``__call__`` on random
states (hypothesis), read-only inputs left alone, a new float64 array of shape (nu,); the batched
``unchecked_batch`` equals ``batch``; ``__call__`` still refuses what it refused."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import hybrid_law, robot
from hypothesis import given, settings
from hypothesis import strategies as st
from sim.conftest import CONTINUOUS_URDF

import pinarm
from pinarm.analysis import StateFeedback, linearize, lqr
from pinarm.control import (
    PD,
    AugmentedPD,
    ComputedTorque,
    NaiveStateFeedback,
    PDGravityCompensation,
    RedundancyController,
    Sinusoid,
    UncheckedController,
    WorkspaceComputedTorque,
)
from pinarm.errors import InputError

GAIN_3 = [[50.0, 5.0, 0.0], [5.0, 40.0, -2.0], [0.0, -2.0, 30.0]]


def joint_laws(r: pinarm.Robot, q_d: np.ndarray) -> list:
    """The joint-space laws of ``r``: set-points, a moving reference, diagonal and full gains."""
    moving = Sinusoid(np.full(r.nq, 0.3), 2.0, offset=q_d)
    kp = GAIN_3 if r.nv == 3 else np.linspace(20.0, 30.0, r.nv)
    return [
        PD(r, q_d, kp, 4.0),
        PD(r, moving, 9.0, np.arange(1.0, r.nv + 1.0)),
        PDGravityCompensation(r, q_d, kp, 3.0),
        PDGravityCompensation(r, moving, 25.0, GAIN_3 if r.nv == 3 else 3.0),
        ComputedTorque(r, q_d, 100.0, 20.0),
        ComputedTorque(r, moving, kp, 10.0),
        AugmentedPD(r, moving, 25.0, 5.0),
        NaiveStateFeedback.from_gains(r, moving, 100.0, 20.0),
    ]


def frozen_state(r: pinarm.Robot, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    q = np.array(r.random_configuration(rng), dtype=float)
    v = rng.uniform(-2.0, 2.0, r.nv)
    q.flags.writeable = False  # the entry must not write (it raises ValueError if it tries)
    v.flags.writeable = False
    return q, v


def assert_same(law, t: float, q: np.ndarray, v: np.ndarray) -> None:
    tau = law.unchecked(t, q, v)
    assert type(tau) is np.ndarray and tau.dtype == np.float64
    assert tau.shape == (law.robot.nu,) if hasattr(law, "robot") else tau.ndim == 1
    np.testing.assert_array_equal(tau, law(t, q, v))  # bit for bit
    assert tau is not law.unchecked(t, q, v)  # a new array at every call


@pytest.mark.parametrize("name", ["planar_2r", "elbow_3r", "two_mass_elastic", "pendubot", "panda"])
@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), t=st.floats(0.0, 10.0))
def test_unchecked_equals_the_checked_call(name: str, seed: int, t: float) -> None:
    """Force elements (two_mass_elastic, panda), nu < nv (pendubot, two_mass_elastic), full
    gains (elbow_3r), set-points (the reference-free path) and a moving reference."""
    r = robot(name)
    rng = np.random.default_rng(seed)
    q, v = frozen_state(r, rng)
    for law in joint_laws(r, r.random_configuration(rng)):
        assert isinstance(law, UncheckedController)
        assert_same(law, t, q, v)


def test_the_set_point_path_equals_the_reference_path() -> None:
    """A Constant set-point skips the reference call; a callable giving the same constant
    triple goes the general way: the same efforts, bit for bit."""
    r = robot("panda")
    rng = np.random.default_rng(3)
    q_d = r.random_configuration(rng)
    triple = (q_d, np.zeros(r.nv), np.zeros(r.nv))
    for cls in (PD, PDGravityCompensation, ComputedTorque):
        fast, general = cls(r, q_d, 30.0, 6.0), cls(r, lambda t: triple, 30.0, 6.0)
        assert fast._set_point is not None and general._set_point is None
        for _ in range(5):
            q, v = frozen_state(r, rng)
            np.testing.assert_array_equal(fast.unchecked(0.3, q, v), general.unchecked(0.3, q, v))


def test_gravity_compensation_is_pd_plus_g_bit_for_bit() -> None:
    """PDGravityCompensation inlines PD's set-point line: pinned equal to PD + g."""
    r = robot("panda")
    rng = np.random.default_rng(4)
    q_d = r.random_configuration(rng)
    pd, pdg = PD(r, q_d, 40.0, 8.0), PDGravityCompensation(r, q_d, 40.0, 8.0)
    for _ in range(5):
        q, v = frozen_state(r, rng)
        np.testing.assert_array_equal(pdg.unchecked(0.0, q, v), pd.unchecked(0.0, q, v) + r.g(q))


def test_manifold_workspace_redundancy_hybrid_and_state_feedback(tmp_path: Path) -> None:
    path = tmp_path / "wheel_pendulum.urdf"
    path.write_text(CONTINUOUS_URDF)
    wheel = pinarm.load(path)  # nq = 2, nv = 1
    angle = 0.7
    q = np.array([np.cos(angle), np.sin(angle)])
    v = np.array([0.4])
    for law in (
        PD(wheel, wheel.neutral(), 5.0, 1.0),
        PDGravityCompensation(wheel, wheel.neutral(), 5.0, 1.0),
        ComputedTorque(wheel, wheel.neutral(), 5.0, 1.0),
    ):
        assert_same(law, 0.0, q, v)
    arm = robot("planar_2r")
    q, v = frozen_state(arm, np.random.default_rng(5))
    assert_same(WorkspaceComputedTorque(arm, [1.0, 0.8], 100.0, 20.0), 0.1, q, v)
    assert_same(RedundancyController(arm, [1.2], Kv=2.0, KP=25.0, KD=10.0), 0.1, q, v)
    assert_same(hybrid_law(), 0.1, q, v)
    pendubot = robot("pendubot")
    lin = linearize(pendubot, pendubot.configuration("upright"))
    feedback = StateFeedback.about(lin, lqr(lin.A, lin.B, 10.0, 1.0).K, wrap=[True, True])
    assert isinstance(feedback, UncheckedController)
    q, v = frozen_state(pendubot, np.random.default_rng(6))
    np.testing.assert_array_equal(feedback.unchecked(0.0, q, v), feedback(0.0, q, v))


@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e101])
def test_the_call_still_refuses_bad_states(bad: float) -> None:
    """__call__ keeps every check (wrong shape, NaN, inf, out of range), StateFeedback's too."""
    r = robot("planar_2r")
    feedback = StateFeedback(K=np.ones((2, 4)), x0=np.zeros(4), u0=np.zeros(2))
    laws = [*joint_laws(r, np.zeros(2)), feedback]
    for law in laws:
        with pytest.raises(InputError) as info:
            law(0.0, np.array([bad, 0.0]), np.zeros(2))
        assert info.value.argument == "q"
        with pytest.raises(InputError) as info:
            law(0.0, np.zeros(2), np.array([0.0, bad]))
        assert info.value.argument == "v"
        with pytest.raises(InputError) as info:
            law(0.0, np.zeros(3), np.zeros(2))
        assert info.value.argument == "q"


@settings(max_examples=8, deadline=None)
@given(n=st.integers(1, 10), seed=st.integers(0, 2**32 - 1), t=st.floats(0.0, 10.0))
def test_unchecked_batch_equals_batch(n: int, seed: int, t: float) -> None:
    r = robot("two_mass_elastic")
    rng = np.random.default_rng(seed)
    Q = np.array([r.random_configuration(rng) for _ in range(n)])
    V = rng.uniform(-2.0, 2.0, (n, r.nv))
    Q.flags.writeable = False
    V.flags.writeable = False
    for law in joint_laws(r, Q[0])[:6]:
        np.testing.assert_array_equal(law.unchecked_batch(t, Q, V), law.batch(t, Q, V))
    feedback = StateFeedback(K=np.ones((r.nu, 2 * r.nv)), x0=np.zeros(2 * r.nv), u0=np.ones(r.nu))
    np.testing.assert_array_equal(feedback.unchecked_batch(t, Q, V), feedback.batch(t, Q, V))
