"""pinarm.parallel: batched RNEA/ABA equal to per-state Pinocchio calls, and their input checks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import close, robot
from hypothesis import given, settings
from hypothesis import strategies as st

import pinarm
from pinarm.parallel import MAX_DEFAULT_THREADS, ParallelDynamics, default_threads

NAMES = ("planar_2r", "elbow_3r", "panda", "ur5")


def batch_of(r: pinarm.Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    Q = np.array([r.random_configuration(rng) for _ in range(n)]).reshape(n, r.nq)
    return Q, rng.uniform(-3, 3, (n, r.nv)), rng.uniform(-3, 3, (n, r.nv))


@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=10, deadline=None)
@given(n=st.integers(0, 40), seed=st.integers(0, 2**32 - 1), threads=st.integers(1, 3))
def test_rows_equal_per_state_calls(name: str, n: int, seed: int, threads: int) -> None:
    r = robot(name)
    model, data = r.model, r.model.createData()
    Q, V, A = batch_of(r, n, seed)
    batch = ParallelDynamics(model, threads)
    TAU = batch.rnea(Q, V, A)
    assert TAU.shape == (n, r.nv) and TAU.flags.c_contiguous
    for i in range(n):
        np.testing.assert_array_equal(TAU[i], pin.rnea(model, data, Q[i], V[i], A[i]))
    ACC = batch.aba(Q, V, TAU)
    world = pin.Convention.WORLD
    for i in range(n):
        np.testing.assert_array_equal(ACC[i], pin.aba(model, data, Q[i], V[i], TAU[i], world))
        close(ACC[i], pin.aba(model, data, Q[i], V[i], TAU[i]), 1e-8)  # LOCAL: to rounding
    np.testing.assert_allclose(ACC, A, atol=1e-8 * max(1.0, float(np.abs(TAU).max(initial=0))))


def test_views_and_column_major_inputs_give_the_same_rows() -> None:
    r = robot("panda")
    Q, V, A = batch_of(r, 30, 3)
    batch = ParallelDynamics(r.model, 2)
    expected = batch.rnea(Q, V, A)
    wide = np.zeros((60, r.nv))
    wide[::2] = A
    np.testing.assert_array_equal(batch.rnea(np.asfortranarray(Q), V, wide[::2]), expected)
    np.testing.assert_array_equal(batch.rnea(Q.tolist(), V.tolist(), A.tolist()), expected)


def test_default_threads_are_the_cores_up_to_eight() -> None:
    assert 1 <= default_threads() <= MAX_DEFAULT_THREADS
    batch = ParallelDynamics(robot("ur5").model)
    assert batch.threads == default_threads() and batch.pool.size() == batch.threads


@pytest.mark.parametrize("threads", [0, -1, 1.5, True, "2"])
def test_bad_thread_counts(threads) -> None:
    with pytest.raises(pinarm.InputError, match="threads"):
        ParallelDynamics(robot("ur5").model, threads)


def _with(X: np.ndarray, index: int, value: float) -> np.ndarray:
    X = X.copy()
    X.flat[index] = value
    return X


@pytest.mark.parametrize(
    ("change", "argument", "text"),
    [
        (lambda Q, V, A: (Q[:, :3], V, A), "Q", r"shape \(N, 9\)"),
        (lambda Q, V, A: (Q, V[:4], A), "V", "as many as Q"),
        (lambda Q, V, A: (Q, V, A[0]), "third", "2-D"),
        (lambda Q, V, A: (Q, V, "text"), "third", "numbers"),
        (lambda Q, V, A: (Q, V.astype(complex), A), "V", "real"),
        (lambda Q, V, A: (Q, V, _with(A, 11, np.nan)), "third", "row 1: nan at index 2"),
        (lambda Q, V, A: (Q, _with(V, 30, -np.inf), A), "V", "row 3: -inf at index 3"),
        (lambda Q, V, A: (Q, _with(V, 40, 1e120), A), "V", "row 4: norm 1e"),
    ],
)
def test_bad_batches_raise_input_error(change, argument: str, text: str) -> None:
    r = robot("panda")
    batch = ParallelDynamics(r.model, 1)
    args = change(*batch_of(r, 5, 0))
    for method, third in ((batch.rnea, "A"), (batch.aba, "F")):
        with pytest.raises(pinarm.InputError, match=text) as info:
            method(*args)
        assert info.value.argument == (third if argument == "third" else argument)


def test_unnormalized_quaternions_are_refused() -> None:
    model = pin.buildModelFromXML(
        "<robot name='ball'><link name='base'/><link name='bob'><inertial><mass value='1'/>"
        "<origin xyz='0 0 -1'/><inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/>"
        "</inertial></link><joint name='j' type='floating'><parent link='base'/>"
        "<child link='bob'/></joint></robot>"
    )
    assert model.nq == model.nv + 1
    Q = np.tile(pin.neutral(model), (3, 1))
    Q[2, 3:] *= 2.0
    zeros = np.zeros((3, model.nv))
    with pytest.raises(pinarm.InputError, match="row 2"):
        ParallelDynamics(model, 1).rnea(Q, zeros, zeros)


def test_singular_mass_matrix_names_the_row() -> None:
    r = robot("spherical_pendulum")
    Q = np.array([[0.3, 0.4], [0.1, 0.0], [0.2, 0.5]])
    zeros = np.zeros((3, 2))
    with pytest.raises(pinarm.SingularityError, match="row 1"):
        ParallelDynamics(r.model, 2).aba(Q, zeros, zeros)
