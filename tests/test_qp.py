"""pinarm.qp: the proxsuite wrapper against numpy's KKT solutions; warm starts; error paths."""

from __future__ import annotations

import numpy as np
import pytest
from proxsuite import proxqp

from pinarm.errors import InputError, PinarmError, QPError
from pinarm.qp import (
    DenseQP,
    QPData,
    kkt_residuals,
    parse_bounds,
    raise_for_status,
    solve_qp,
)


def random_qp(rng: np.random.Generator, n: int, m: int, k: int) -> QPData:
    """A strictly convex, feasible QP: m equalities and k two-sided inequalities that the
    point x0 meets (with margins of 0.3 to 1.0 on the inequalities)."""
    R = rng.standard_normal((n, n))
    H = R @ R.T + n * np.eye(n)
    x0 = rng.standard_normal(n)
    A = rng.standard_normal((m, n))
    C = rng.standard_normal((k, n))
    center = C @ x0
    return QPData(
        H=H,
        g_vec=rng.standard_normal(n) * 5,
        A=A,
        b=A @ x0,
        C=C,
        l=center - rng.uniform(0.3, 1.0, k),
        u=center + rng.uniform(0.3, 1.0, k),
    )


def kkt_solution(data: QPData) -> np.ndarray:
    """Equality-only QP: x from the KKT system [[H, Aᵀ], [A, 0]]."""
    n, m = data.n, data.n_eq
    K = np.block([[data.H, data.A.T], [data.A, np.zeros((m, m))]])
    return np.linalg.solve(K, np.concatenate([-data.g_vec, data.b]))[:n]


def test_equality_qp_equals_the_kkt_solution() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        d = random_qp(rng, 5, 2, 0)
        data = QPData(d.H, d.g_vec, d.A, d.b)
        result = solve_qp(data)
        assert result.found and result.status == "solved"
        assert np.allclose(result.x, kkt_solution(data), rtol=0, atol=1e-9)
        res = kkt_residuals(data, result)
        assert res.max() < 1e-9


def test_inequality_qp_meets_its_kkt_conditions() -> None:
    rng = np.random.default_rng(2)
    active = 0
    for _ in range(30):
        data = random_qp(rng, 6, 2, 6)
        result = solve_qp(data)
        assert result.found
        res = kkt_residuals(data, result)
        assert res.primal < 1e-9 and res.stationarity < 1e-8 and res.complementarity < 1e-8
        active += int(np.count_nonzero(np.abs(result.z) > 1e-9))
    assert active > 10  # the bounds were active in many of them


def test_settings_are_fixed_before_init() -> None:
    qp = DenseQP(2, 1, 0)
    settings = qp._qp.settings
    assert settings.initial_guess == proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
    assert settings.eps_abs == 1e-10
    assert settings.check_duality_gap
    assert not qp.initialized
    qp.solve(H=np.eye(2), g_vec=np.ones(2), A=np.ones((1, 2)), b=np.zeros(1))
    assert qp.initialized
    cold = DenseQP(2, warm_start=False)
    assert cold._qp.settings.initial_guess != proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT


def test_warm_started_solves_equal_cold_solves() -> None:
    """A sequence of updates that activates and deactivates bounds: warm == cold to 1e-9."""
    rng = np.random.default_rng(3)
    base = random_qp(rng, 4, 1, 4)
    warm = DenseQP(4, 1, 4)
    patterns = set()
    for i in range(40):
        g_vec = base.g_vec + rng.standard_normal(4) * (3 if i % 3 else 0.1)
        b = base.b + base.A @ (0.02 * rng.standard_normal(4))  # x0 + δ stays feasible
        data = QPData(base.H, g_vec, base.A, b, base.C, base.l, base.u)
        w = warm.solve_data(data) if i == 0 else warm.solve(g_vec=g_vec, b=b)
        c = DenseQP(4, 1, 4, warm_start=False).solve_data(data)
        assert w.found and c.found
        assert np.max(np.abs(w.x - c.x)) < 1e-9, i
        patterns.add(tuple(np.sign(np.round(c.z, 9))))
    assert len(patterns) >= 3  # the active set changed along the sequence


def test_warm_start_after_a_bound_becomes_inactive() -> None:
    """The pitfall check_duality_gap fixes: an active bound released by an update."""
    H, g_vec = np.eye(2), np.array([2.0, -2.0])
    A, b = np.array([[0.0, 1.0]]), np.array([3.0])
    C = np.eye(2)
    qp = DenseQP(2, 0, 2)
    tight = qp.solve(H=H, g_vec=g_vec, C=C, l=np.full(2, -10.0), u=np.array([10.0, 1.0]))
    assert np.allclose(tight.x, [-2.0, 1.0], atol=1e-9)
    loose = qp.solve(u=np.array([10.0, 10.0]))
    assert np.allclose(loose.x, [-2.0, 2.0], atol=1e-9)
    eq = DenseQP(2, 1, 2)
    first = eq.solve(H=H, g_vec=g_vec, A=A, b=b, C=C, l=np.full(2, -10.0), u=np.full(2, 2.5))
    assert first.status == "primal_infeasible"
    again = eq.solve(u=np.full(2, 10.0))
    assert again.found and np.allclose(again.x, [-2.0, 3.0], atol=1e-9)


def test_infeasible_qp_reports_its_status_and_raises_on_request() -> None:
    data = QPData(
        H=np.eye(2),
        g_vec=np.zeros(2),
        A=np.array([[1.0, 1.0]]),
        b=np.array([5.0]),
        C=np.eye(2),
        l=np.full(2, -1.0),
        u=np.full(2, 1.0),
    )
    result = DenseQP(2, 1, 2).solve_data(data)
    assert not result.found
    assert result.status == "primal_infeasible"
    with pytest.raises(QPError) as info:
        raise_for_status(result, "test QP")
    assert info.value.status == "primal_infeasible"
    assert info.value.result is result
    assert isinstance(info.value, PinarmError)
    assert "primal_infeasible" in str(info.value)
    with pytest.raises(QPError, match="primal_infeasible"):
        solve_qp(data, problem="test QP")


def test_infinite_bounds_are_allowed() -> None:
    data = QPData(
        H=np.eye(2),
        g_vec=np.array([-3.0, -3.0]),
        C=np.eye(2),
        l=np.array([-np.inf, -np.inf]),
        u=np.array([1.0, np.inf]),
    )
    result = solve_qp(data)
    assert np.allclose(result.x, [1.0, 3.0], atol=1e-9)
    assert kkt_residuals(data, result).max() < 1e-9


def test_result_arrays_are_copies() -> None:
    qp = DenseQP(1)
    first = qp.solve(H=np.eye(1), g_vec=np.array([-1.0]))
    qp.solve(g_vec=np.array([-5.0]))
    assert first.x[0] == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"H": np.eye(3), "g_vec": np.zeros(2)}, "H"),
        ({"H": np.eye(2), "g_vec": np.zeros(3)}, "g_vec"),
        ({"H": np.eye(2), "g_vec": "zeros"}, "g_vec"),
        ({"H": np.eye(2), "g_vec": np.array([np.nan, 0.0])}, "g_vec"),
    ],
)
def test_bad_terms_are_refused(kwargs: dict, argument: str) -> None:
    with pytest.raises(InputError) as info:
        DenseQP(2).solve(**kwargs)
    assert info.value.argument == argument


def test_bad_terms_on_a_later_update_are_refused() -> None:
    qp = DenseQP(2, 1)
    qp.solve(H=np.eye(2), g_vec=np.zeros(2), A=np.ones((1, 2)), b=np.zeros(1))
    with pytest.raises(InputError) as info:
        qp.solve(g_vec=np.zeros(3))
    assert info.value.argument == "g_vec"
    with pytest.raises(InputError) as info:
        qp.solve(A=np.ones((2, 2)))
    assert info.value.argument == "A"
    assert qp.solve(g_vec=np.array([1.0, -1.0])).found  # still usable


def test_missing_terms_and_inconsistent_bounds() -> None:
    with pytest.raises(InputError, match="A, b"):
        DenseQP(2, 1).solve(H=np.eye(2), g_vec=np.zeros(2))
    with pytest.raises(InputError, match="l <= u"):
        DenseQP(1, 0, 1).solve(
            H=np.eye(1), g_vec=np.zeros(1), C=np.eye(1), l=np.ones(1), u=np.zeros(1)
        )
    with pytest.raises(InputError):
        DenseQP(0)
    with pytest.raises(InputError):
        DenseQP(2, eps_abs=0.0)


def test_non_finite_update_is_a_status_not_a_crash() -> None:
    qp = DenseQP(2)
    qp.solve(H=np.eye(2), g_vec=np.zeros(2))
    result = qp.solve(g_vec=np.array([np.nan, 0.0]))
    assert not result.found and result.status == "non_finite"


def test_parse_bounds() -> None:
    lower, upper = parse_bounds(2.0, 3, "limit")
    assert lower.tolist() == [-2.0] * 3 and upper.tolist() == [2.0] * 3
    lower, upper = parse_bounds((-1.0, [1.0, 2.0]), 2, "limit")
    assert lower.tolist() == [-1.0, -1.0] and upper.tolist() == [1.0, 2.0]
    assert parse_bounds(None, 2, "limit") is None
    with pytest.raises(InputError):
        parse_bounds(-1.0, 2, "limit")
    with pytest.raises(InputError):
        parse_bounds((1.0, 0.0), 2, "limit")
    with pytest.raises(InputError):
        parse_bounds([1.0, 2.0, 3.0], 2, "limit")
