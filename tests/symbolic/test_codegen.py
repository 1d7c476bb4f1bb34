"""pinarm.symbolic.codegen: generated functions against the symbolic expressions and Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import BUNDLED, close

import pinarm
from pinarm.symbolic import cache_directory, compile_dynamics, derive, generate


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("pinarm-cache")


@pytest.mark.parametrize("name", BUNDLED)
def test_generated_functions_equal_symbolic_and_pinocchio(name, cache):
    robot = pinarm.load(name)
    model, data = robot.model, robot.model.createData()
    dyn = compile_dynamics(robot, cache_dir=cache)
    d = derive(robot)
    assert dyn.nq == robot.nq and dyn.name == name and dyn.parameters == ()
    rng = np.random.default_rng(5)
    Q = np.array([robot.random_configuration(rng) for _ in range(4)])
    V, A = rng.normal(size=Q.shape), rng.normal(size=Q.shape)
    for q, v, a in zip(Q, V, A, strict=True):
        M, C, g = dyn.M(q), dyn.C(q, v), dyn.g(q)
        close(M, d.evaluate(d.M, q))
        close(C, d.evaluate(d.C, q, v))
        close(g, d.evaluate(d.g, q).ravel())
        close(M, robot.M(q))
        close(C, robot.C(q, v))
        close(g, robot.g(q))
        close(dyn.tau(q, v, a), pin.rnea(model, data, q, v, a))
        close(dyn.tau(list(q), tuple(v), list(a)), M @ a + C @ v + g)  # plain sequences too
    close(dyn.M_batch(Q), np.array([robot.M(q) for q in Q]))
    close(dyn.C_batch(Q, V), np.array([robot.C(q, v) for q, v in zip(Q, V, strict=True)]))
    close(dyn.g_batch(Q), np.array([robot.g(q) for q in Q]))
    expected = np.array([pin.rnea(model, data, *x) for x in zip(Q, V, A, strict=True)])
    close(dyn.tau_batch(Q, V, A), expected)


def test_parametric_functions_take_the_parameter_vector(cache):
    robot = pinarm.load("elbow_3r")
    dyn = compile_dynamics(robot, parametric=True, cache_dir=cache)
    d = derive(robot, numeric=False)
    assert dyn.parameters == tuple(s.name for s in d.parameters)
    p = np.array([d.parameters[s] for s in d.parameters])
    heavier = robot.with_scaled_inertias(1.3)  # masses and inertias × 1.3, CoMs unchanged
    scaled = np.where([n[0] in "mI" for n in dyn.parameters], 1.3 * p, p)
    rng = np.random.default_rng(9)
    for _ in range(3):
        q, v, a = robot.random_configuration(rng), rng.normal(size=3), rng.normal(size=3)
        close(dyn.M(q, p), robot.M(q))
        close(dyn.tau(q, v, a, p), pin.rnea(robot.model, robot.data, q, v, a))
        close(dyn.M(q, scaled), heavier.M(q))
        close(dyn.g(q, scaled), heavier.g(q))
        close(dyn.C_batch(q[None], v[None], scaled)[0], heavier.C(q, v))


def test_disk_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("PINARM_CACHE", str(tmp_path))
    assert cache_directory() == tmp_path / "symbolic"
    robot = pinarm.load("planar_2r_point_mass")
    first = compile_dynamics(robot)
    assert not first.from_cache and first.path is not None
    assert first.path.parent == tmp_path / "symbolic" and first.path.is_file()
    assert first.path.read_text().endswith(first.source) and first.key in first.source
    second = compile_dynamics(robot)
    assert second.from_cache and second.source == first.source
    q = [0.5, 0.2]
    close(second.M(q), first.M(q))
    # another gravity is another entry
    other = compile_dynamics(robot.with_gravity([0.0, 0.0, -9.81]))
    assert other.key != first.key and other.path != first.path
    close(other.g(q), [0.0, 0.0])
    # a damaged file is regenerated
    first.path.write_text("this is not python(")
    again = compile_dynamics(robot)
    assert not again.from_cache and again.source == first.source
    assert compile_dynamics(robot).from_cache
    assert not compile_dynamics(robot, cache=False).from_cache


def test_batch_shapes_are_checked_and_source_compiles_standalone():
    robot = pinarm.load("planar_2r")
    dyn = generate(derive(robot))
    assert dyn.path is None
    with pytest.raises(pinarm.InputError, match=r"Q: expected an array of shape \(N, 2\)"):
        dyn.M_batch(np.zeros(2))
    with pytest.raises(pinarm.InputError, match="V"):
        dyn.C_batch(np.zeros((3, 2)), np.zeros((4, 2)))
    namespace: dict = {}
    exec(compile(dyn.source, "<standalone>", "exec"), namespace)
    close(namespace["M"]([0.1, 0.2]), robot.M([0.1, 0.2]))
    with pytest.raises(pinarm.InputError, match="parametric"):
        generate(derive(robot), parametric=True)


def _closed_form_names():
    try:
        from pinarm.closed_form import ALIASES, MODULES
    except ImportError:  # pragma: no cover - the closed forms are written concurrently
        return []
    return [*MODULES, *ALIASES]


@pytest.mark.parametrize("name", _closed_form_names())
def test_generated_and_derived_equal_the_hand_written_closed_forms(name, cache):
    from pinarm.closed_form import for_robot

    robot = pinarm.load(name)
    closed = for_robot(robot, check=False)
    dyn = compile_dynamics(robot, cache_dir=cache)
    d = derive(robot)
    rng = np.random.default_rng(13)
    Q = np.array([robot.random_configuration(rng) for _ in range(3)])
    V = rng.normal(size=Q.shape)
    close(dyn.M_batch(Q), closed.M(Q))
    close(dyn.C_batch(Q, V), closed.C(Q, V))
    close(dyn.g_batch(Q), closed.g(Q))
    for q in Q[:2]:
        close(d.evaluate(d.christoffel, q), closed.christoffel(q))
