"""Batches through Robot.rnea/aba/nle/g/M equal per-state calls; the single-state fast paths still
refuse every bad value with the same InputError; Pinocchio's crba returns a symmetric M."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import ALL_BUNDLED, close, robot
from hypothesis import given, settings
from hypothesis import strategies as st

import pinarm

# Force elements (two_mass_elastic: spring, damper, friction; panda: URDF damping), nu < nv
# (pendubot, two_mass_elastic), nq > nv (kinova's continuous joints).
NAMES = ("planar_2r", "two_mass_elastic", "pendubot", "panda", "ur5", "kinova")


def batch(r: pinarm.Robot, n: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    Q = np.array([r.random_configuration(rng) for _ in range(n)]).reshape(n, r.nq)
    return (
        Q,
        rng.uniform(-2, 2, (n, r.nv)),
        rng.uniform(-2, 2, (n, r.nv)),
        rng.uniform(-5, 5, (n, r.nu)),
    )


@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=8, deadline=None)
@given(n=st.integers(0, 12), seed=st.integers(0, 2**32 - 1), threads=st.sampled_from([None, 1, 2]))
def test_batches_equal_per_state_calls(name: str, n: int, seed: int, threads) -> None:
    r = robot(name)
    Q, V, A, TAU = batch(r, n, seed)
    results = {
        "rnea": (r.rnea(Q, V, A, threads=threads), lambda i: r.rnea(Q[i], V[i], A[i])),
        "nle": (r.nle(Q, V, threads=threads), lambda i: r.nle(Q[i], V[i])),
        "g": (r.g(Q, threads=threads), lambda i: r.g(Q[i])),
        "aba": (r.aba(Q, V, TAU, threads=threads), lambda i: r.aba(Q[i], V[i], TAU[i])),
        "M": (r.M(Q), lambda i: r.M(Q[i])),
    }
    for method, (out, single) in results.items():
        expected_shape = (n, r.nv, r.nv) if method == "M" else (n, r.nv)
        assert out.shape == expected_shape, method
        for i in range(n):
            close(out[i], single(i), 1e-12)


def test_lists_of_rows_are_batches_too() -> None:
    r = robot("planar_2r")
    Q, V, A, _ = batch(r, 3, 1)
    np.testing.assert_array_equal(r.rnea(Q.tolist(), V.tolist(), A.tolist()), r.rnea(Q, V, A))
    assert r.M([[0.1, 0.2]]).shape == (1, 2, 2)


def test_parallel_engines_are_made_once_per_thread_count() -> None:
    r = pinarm.load("ur5")
    assert r.parallel(2) is r.parallel(2)
    assert r.parallel(1) is not r.parallel(2)
    assert r.parallel().threads == pinarm.parallel.default_threads()


@pytest.mark.parametrize(
    ("method", "args", "argument", "match"),
    [
        ("rnea", lambda Q, V, A, T: (Q, V[:2], A), "v", "3 rows, as many as q"),
        ("rnea", lambda Q, V, A, T: (Q, V, A[:, :1]), "a", r"shape \(N, 2\)"),
        ("rnea", lambda Q, V, A, T: (Q, V, V[0]), "a", "2-D"),
        ("nle", lambda Q, V, A, T: (Q, np.where(V > 1, np.nan, V)), "v", "row"),
        ("g", lambda Q, V, A, T: (np.full((3, 2), np.inf),), "q", "row 0: inf"),
        ("aba", lambda Q, V, A, T: (Q, V, T[:1]), "tau", "as many as q"),
        ("M", lambda Q, V, A, T: (np.vstack([Q[:2], [1e120, 0.0]]),), "q", "row 2: norm"),
        ("rnea", lambda Q, V, A, T: (Q, V, A, 0), "threads", "integer >= 1"),
    ],
)
def test_bad_batches_name_the_argument(method, args, argument: str, match: str) -> None:
    r = robot("planar_2r")
    Q, V, A, T = batch(r, 3, 2)
    V[1, 0] = 1.5  # at least one value above 1 for the NaN case
    with pytest.raises(pinarm.InputError, match=match) as info:
        getattr(r, method)(*args(Q, V, A, T))
    assert info.value.argument == argument


def test_batch_singularity_names_the_row() -> None:
    r = robot("spherical_pendulum")
    Q = np.array([[0.3, 0.4], [0.1, 0.0]])
    with pytest.raises(pinarm.SingularityError, match="row 1"):
        r.aba(Q, np.zeros((2, 2)), np.zeros((2, r.nu)))


def test_unnormalized_rows_are_refused() -> None:
    r = robot("kinova")
    Q = np.tile(r.neutral(), (2, 1))
    Q[1, :2] = [2.0, 0.0]
    with pytest.raises(pinarm.InputError, match="row 1") as info:
        r.M(Q)
    assert info.value.argument == "q"


# ------------------------------------------------------------------ single-state fast paths
SIZES = {"M": "q", "g": "q", "nle": "qv", "rnea": "qvv", "aba": "qvu"}


@pytest.mark.parametrize("name", ALL_BUNDLED)
@pytest.mark.parametrize("method", sorted(SIZES))
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_a_nan_or_inf_anywhere_raises_input_error(name: str, method: str, data) -> None:
    """Pinocchio propagates NaN and inf to the result (M: the argument is tested): each bad
    coordinate of each argument gives the InputError naming that argument."""
    r = robot(name)
    sizes = {"q": r.nq, "v": r.nv, "u": r.nu}
    names = {"q": "q", "v": "v", "u": "tau"}
    kinds = SIZES[method]
    args = [r.neutral() if k == "q" else np.zeros(sizes[k]) for k in kinds]
    names_of = ["q", "v", "a"] if method == "rnea" else [names[k] for k in kinds]
    which = data.draw(st.integers(0, len(args) - 1), label="argument")
    index = data.draw(st.integers(0, args[which].size - 1), label="index")
    args[which][index] = data.draw(st.sampled_from([np.nan, np.inf, -np.inf]), label="value")
    with pytest.raises(pinarm.InputError, match="finite values") as info:
        getattr(r, method)(*args)
    assert info.value.argument == names_of[which]


@pytest.mark.parametrize("name", ["planar_2r", "panda", "ur5"])
def test_overflowing_magnitudes_raise_the_same_input_error(name: str) -> None:
    r = robot(name)
    q, v = r.neutral(), np.zeros(r.nv)
    v[0] = 1e200
    for method, args in (("rnea", (q, v, v * 0)), ("nle", (q, v)), ("aba", (q, v, v[: r.nu] * 0))):
        with pytest.raises(pinarm.InputError, match=r"^v: .*norm at most 1e\+100") as info:
            getattr(r, method)(*args)
        assert info.value.received == "norm 1e+200"


@pytest.mark.parametrize("name", ["planar_2r_point_mass", "panda"])
def test_fast_path_conversions_give_the_checked_results(name: str) -> None:
    r = robot(name)
    q = r.neutral() + 1
    v = np.arange(r.nv, dtype=float)
    expected = r.rnea(q, v, v)
    for convert in (list, lambda x: x.astype(np.float32), lambda x: x.astype(np.int64)):
        close(r.rnea(convert(q), convert(v), convert(v)), expected, 1e-6)
    close(r.aba(q, v, list(expected)), v, 1e-9)


@pytest.mark.parametrize("name", ["planar_2r", "elbow_3r", "panda", "ur5", "kinova"])
def test_pinocchio_crba_returns_the_full_symmetric_matrix(name: str) -> None:
    """Robot.M returns crba's matrix as is: a Pinocchio that fills one triangle again fails."""
    r = robot(name)
    rng = np.random.default_rng(3)
    for _ in range(3):
        M = pin.crba(r.model, r.model.createData(), r.random_configuration(rng))
        np.testing.assert_array_equal(M, M.T)
        assert np.abs(np.tril(M, -1)).max() > 0  # the lower triangle is filled, not zero
