"""Timing: batches of calls with perf_counter_ns, warm-up, calibration, interleaved rounds."""

from __future__ import annotations

import gc
import random
import statistics
import time
from collections.abc import Callable, Sequence
from itertools import repeat
from typing import Any

import numpy as np

from benchmarks.harness.settings import Settings
from benchmarks.harness.verification import Variant

_LOOPS: dict[int, Callable[..., int]] = {}


def _loop(arity: int) -> Callable[..., int]:
    """A function timing ``number`` calls fn(a0, ..., a{arity-1}) [ns], as timeit does."""
    loop = _LOOPS.get(arity)
    if loop is None:
        names = [f"a{i}" for i in range(arity)]
        unpack = f"    {', '.join(names)}{',' if arity == 1 else ''} = args\n" if arity else ""
        source = (
            "def loop(fn, args, number, _timer=_timer, _repeat=_repeat):\n"
            f"{unpack}"
            "    t0 = _timer()\n"
            "    for _ in _repeat(None, number):\n"
            f"        fn({', '.join(names)})\n"
            "    return _timer() - t0\n"
        )
        namespace: dict[str, Any] = {"_timer": time.perf_counter_ns, "_repeat": repeat}
        exec(compile(source, f"<benchmark loop/{arity}>", "exec"), namespace)
        loop = namespace["loop"]
        _LOOPS[arity] = loop
    return loop


def time_batch(fn: Callable[..., Any], args: tuple, number: int) -> int:
    """Duration of ``number`` calls ``fn(*args)`` [ns] (garbage collector off meanwhile)."""
    loop = _loop(len(args))
    enabled = gc.isenabled()
    gc.disable()
    try:
        return loop(fn, args, number)
    finally:
        if enabled:
            gc.enable()


def warm_up(fn: Callable[..., Any], args: tuple, duration_ns: int) -> None:
    """Call ``fn(*args)`` for about ``duration_ns`` (caches, branch predictors, JIT)."""
    end = time.perf_counter_ns() + duration_ns
    number = 1
    while time.perf_counter_ns() < end:
        time_batch(fn, args, number)
        number = min(number * 2, 10_000)


def calibrate(fn: Callable[..., Any], args: tuple, settings: Settings) -> int:
    """Calls per batch so that one batch takes about ``settings.batch_ns``."""
    number = 1
    while True:
        elapsed = time_batch(fn, args, number)
        if elapsed >= settings.batch_ns / 4 or number >= settings.max_number:
            break
        number *= 4 if elapsed < settings.batch_ns / 64 else 2
    if elapsed < settings.batch_ns * 10:  # cheap enough: take the least disturbed of 3
        elapsed = min(elapsed, time_batch(fn, args, number), time_batch(fn, args, number))
    per_call = elapsed / number
    return int(max(1, min(settings.max_number, round(settings.batch_ns / max(per_call, 1.0)))))


def _noop() -> None:
    return None


def loop_overhead_ns(settings: Settings) -> float:
    """Per-call time of a no-op Python function in the timing loop [ns] (median of 9 batches)."""
    number = calibrate(_noop, (), settings)
    return statistics.median(time_batch(_noop, (), number) / number for _ in range(9))


def summarize(samples: Sequence[float]) -> dict[str, float]:
    """Median, 95th percentile (linear interpolation), minimum and mean of per-call times [ns]."""
    arr = np.asarray(samples, dtype=np.float64)
    return {
        "median_ns": float(np.median(arr)),
        "p95_ns": float(np.percentile(arr, 95)),
        "min_ns": float(arr.min()),
        "mean_ns": float(arr.mean()),
    }


def time_interleaved(
    variants: Sequence[Variant],
    state: Any,
    settings: Settings,
    rng: random.Random,
    numbers: Sequence[int] | None = None,
) -> list[tuple[int, list[float]]]:
    """Warm up, calibrate and time the variants in interleaved rounds on one state.

    Returns:
        per variant: (calls per batch, per-call times of the rounds [ns]).
    """
    argss = [v.bind(state) for v in variants]
    for v, args in zip(variants, argss, strict=True):
        warm_up(v.fn, args, settings.warmup_ns)
    if numbers is None:
        numbers = [calibrate(v.fn, args, settings) for v, args in zip(variants, argss, strict=True)]
    samples: list[list[float]] = [[] for _ in variants]
    order = list(range(len(variants)))
    for _ in range(settings.repeats):
        rng.shuffle(order)
        for i in order:
            elapsed = time_batch(variants[i].fn, argss[i], numbers[i])
            samples[i].append(elapsed / numbers[i])
    return list(zip(numbers, samples, strict=True))
