"""Every PinarmError pickles with its message and fields; a worker's error crosses a process
pool as that error; an executor that drops, repeats or mixes up results is refused."""

from __future__ import annotations

import concurrent.futures
import importlib
import inspect
import pickle
import pkgutil

import numpy as np
import pytest
from helpers import robot

import pinarm
from pinarm.analysis import Perturbations, monte_carlo
from pinarm.errors import InputError, PinarmError, SimulationError

# Values for the constructors' parameters, by name (any other parameter gets a string).
_VALUES = {
    "t": 1.5,
    "q": [0.1, 0.2],
    "v": [0.3, -0.4],
    "trajectory": None,
    "kind": "raised",
    "rank": 1,
    "n": 2,
    "residual": 0.25,
    "estimate": 3.0e9,
    "value": 2.0,
    "distance": 3.0,
    "reach": (0.2, 1.8),
    "valid": ["alpha", "beta"],
    "close": ["alpha"],
    "state": [1.0, 2.0],
    "result": None,
}


def _subclasses() -> list[type[PinarmError]]:
    for module in pkgutil.walk_packages(pinarm.__path__, "pinarm."):
        try:
            importlib.import_module(module.name)
        except ImportError:  # an optional dependency (the module cannot define errors then)
            continue
    found, pending = [], [PinarmError]
    while pending:
        cls = pending.pop()
        found.append(cls)
        pending += cls.__subclasses__()
    return sorted(set(found), key=lambda c: c.__qualname__)


def _instance(cls: type[PinarmError]) -> PinarmError:
    try:
        parameters = list(inspect.signature(cls).parameters.values())
    except ValueError:  # Exception's own constructor: a message
        return cls("a message")
    args = [
        _VALUES.get(p.name, f"some {p.name}")
        for p in parameters
        if p.default is inspect.Parameter.empty and p.kind is not p.VAR_POSITIONAL
    ]
    return cls(*args)


SUBCLASSES = _subclasses()


def test_the_hierarchy_is_walked() -> None:
    names = {c.__name__ for c in SUBCLASSES}
    expected = {"InputError", "URDFError", "QPError", "ResourceLimitError", "SingularityError"}
    assert expected | {"UncontrollableError", "UnknownNameError", "SimulationError"} <= names


@pytest.mark.parametrize("cls", SUBCLASSES, ids=lambda c: c.__name__)
def test_every_error_round_trips_through_pickle(cls: type[PinarmError]) -> None:
    error = _instance(cls)
    error.__cause__ = InputError("tau", "numbers", "text")
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is cls
    assert str(copy) == str(error) and copy.args == error.args
    assert copy.__dict__.keys() == error.__dict__.keys()
    for name, value in vars(error).items():
        assert getattr(copy, name) == value, name
    assert isinstance(copy.__cause__, InputError) and str(copy.__cause__) == str(error.__cause__)


class _Refuses:
    """A controller raising an InputError after a few steps (picklable: module level)."""

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if t > 0.01:
            raise InputError("tau", "a real effort", "the controller's own refusal")
        return np.zeros(2)


class _Zero:
    """Zero efforts (picklable: module level)."""

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.zeros(2)


def _study(executor: object, controller: object, samples: int = 8) -> object:
    return monte_carlo(
        robot("planar_2r"),
        controller,
        Perturbations(inertia=0.1),
        samples=samples,
        t_final=0.03,
        dt=0.01,
        reference=np.zeros(2),
        executor=executor,
        batch_size=2,
    )


def test_a_controller_error_crosses_a_process_pool_as_that_error() -> None:
    with pytest.raises(SimulationError) as serial:
        _study("serial", _Refuses(), samples=2)
    with (
        concurrent.futures.ProcessPoolExecutor(1) as pool,
        pytest.raises(SimulationError) as pooled,
    ):
        _study(pool, _Refuses(), samples=2)
    assert str(pooled.value) == str(serial.value) and pooled.value.kind == "raised"
    assert "the controller raised InputError: tau: expected a real effort" in str(pooled.value)
    assert pooled.value.trajectory.t[-1] == serial.value.trajectory.t[-1]


class _Faulty(concurrent.futures.Executor):
    """Runs each task at once in this process, then spoils what some futures return."""

    def __init__(self, fault: str) -> None:
        self.fault = fault
        self.count = 0
        self.previous: concurrent.futures.Future | None = None

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
        self.count += 1
        if self.fault == "stale" and self.count % 2 == 0 and self.previous is not None:
            return self.previous  # the future of the task before, in place of this one's
        future: concurrent.futures.Future = concurrent.futures.Future()
        result = fn(*args, **kwargs)
        if self.fault == "drop" and self.count % 2 == 0:
            result = result[:0]
        elif self.fault == "repeat" and self.count % 2 == 0:
            result = result + result
        future.set_result(result)
        self.previous = future
        return future


@pytest.mark.parametrize("fault", ["drop", "repeat", "stale"])
def test_an_executor_that_spoils_results_is_refused(fault: str) -> None:
    """On main these returned 4, 12 and 8 (the wrong ones) of 8 samples, silently."""
    with pytest.raises(InputError, match="executor") as caught:
        _study(_Faulty(fault), _Zero())
    assert "results of rows" in str(caught.value)


def test_a_faithful_executor_gives_every_sample() -> None:
    study = _study(_Faulty("none"), _Zero())
    assert study.error.shape[0] == 8 and study.parameters.scale.shape[0] == 8
