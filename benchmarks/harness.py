"""Shared helpers of pinarm's benchmarks: verify, time, summarize, record, compare.

Every benchmark script (``benchmarks/dynamics.py``, ``closed_form.py``, ``simulation.py``...)
fills a :class:`Benchmark` with cases and targets; :func:`runner` makes its
``run(quick, results_dir)``, which writes ``benchmarks/results/<name>.json``, and :func:`entry`
its command line::

    @harness.runner("dynamics")
    def run(bench: Benchmark, robots=ROBOTS) -> None:
        for robot, states in bench.robots(robots, (5, 20), seed=1):  # states (q, v, a)
            bench.case(
                "rnea", robot.name,
                [Variant("pin.rnea", pin.rnea, lambda s: (robot.model, robot.data, *s)),
                 Variant("robot.rnea", robot.rnea)],
                states,
            )
            bench.target(f"robot.rnea ÷ pin.rnea, {robot.name}", measured, "<=", 1.3)

    main = harness.entry(run, __doc__)

Its ``report(data)`` writes its RESULTS.md section from the JSON, ending with
:func:`targets_section` (the targets table and one plain statement per target).

A case is a list of :class:`Variant` computing the same quantity from the same inputs; the first
one is the reference unless ``reference=`` names another. Before any timing, :func:`verify` runs
every variant on every state and compares its output with the reference's: a variant whose
output differs by more than ``rtol`` (1e-10: ``max|x − ref| <= rtol · max(max|ref|, 1)``) stops
the benchmark with :class:`VerificationError`. Then each variant is warmed up, a batch size is
calibrated so that one batch of calls takes about ``Settings.batch_ns`` (calls are timed in
batches with :func:`time.perf_counter_ns` to amortize the timer), and the variants are timed in
``Settings.repeats`` rounds, each round timing one batch of every variant in a shuffled order
(interleaving: a load spike on this shared machine hits all variants alike). Per-call times are
batch time / batch size; each variant reports the median, the 95th percentile, the minimum and
the mean over the rounds, its ratio to the reference (ratio of medians) and the median of the
per-round ratios (``paired_ratio``). Each timed call includes the cost of one iteration of the
timing loop (``loop_overhead_ns`` in the results: a call of a no-op function).

The results file holds the machine (CPU model, cores, OS), the library versions (python, numpy,
pin, numba, roboticstoolbox, pinarm), the settings, the cases with their samples, the targets
and any benchmark-specific ``extra`` data. :func:`compare` prints the ratios between two results
files (``python -m benchmarks.compare A.json B.json``).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import gc
import importlib.metadata
import json
import math
import os
import platform
import random
import re
import statistics
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import repeat
from pathlib import Path
from typing import Any

import numpy as np

from pinarm.files import write_text

ROOT = Path(__file__).resolve().parent
RESULTS_DIR = ROOT / "results"
SCHEMA = 1
RTOL = 1e-10


class VerificationError(RuntimeError):
    """A variant disagrees with the reference: the benchmark stops before timing anything."""


# ----------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class Settings:
    """How hard to time.

    Attributes:
        repeats: rounds; every variant is timed once per round (shuffled order).
        batch_ns: target duration of one timed batch of calls [ns].
        warmup_ns: time spent calling a variant before calibrating it [ns].
        max_number: largest batch (calls per timed batch).
    """

    repeats: int
    batch_ns: int
    warmup_ns: int
    max_number: int = 1_000_000


# Short batches, many rounds: on a shared machine the scheduler takes the CPU away in slices of
# a few ms; a 0.2 ms batch is rarely interrupted, so the median over the rounds is the time of an
# uninterrupted batch (long batches are interrupted in proportion to their length, which biases
# the variants whose batches are longest).
QUICK = Settings(repeats=21, batch_ns=200_000, warmup_ns=2_000_000)
FULL = Settings(repeats=201, batch_ns=200_000, warmup_ns=20_000_000)


def settings_for(quick: bool) -> Settings:
    return QUICK if quick else FULL


# ----------------------------------------------------------------------------- variants
@dataclass(frozen=True)
class Variant:
    """One way of computing a case's quantity.

    Attributes:
        name: label in tables (``"pin.rnea"``, ``"robot.rnea"``...).
        fn: the callable that is timed.
        bind: state -> the argument tuple of ``fn`` (called once per state, outside timing).
        read: (return value, arguments) -> the output to verify; default: the return value
            (use ``lambda ret, args: args[-1]`` for a function that fills an ``out`` argument).
        note: what the variant does, for the report.
        timed: False for a variant that only checks the others (an independent but slow way
            of computing the quantity, used as the reference): verified, never timed.
    """

    name: str
    fn: Callable[..., Any]
    bind: Callable[[Any], tuple] = lambda state: tuple(state)
    read: Callable[[Any, tuple], Any] | None = None
    note: str = ""
    timed: bool = True

    def output(self, state: Any) -> np.ndarray:
        args = self.bind(state)
        ret = self.fn(*args)
        out = ret if self.read is None else self.read(ret, args)
        return np.array(out, dtype=np.float64, copy=True)


def _relative_error(x: np.ndarray, ref: np.ndarray) -> float:
    if x.shape != ref.shape:
        return math.inf
    if ref.size == 0:
        return 0.0
    diff = np.abs(x - ref)
    if not np.isfinite(diff).all():
        return math.inf
    return float(diff.max() / max(float(np.abs(ref).max()), 1.0))


def verify(
    variants: Sequence[Variant],
    states: Sequence[Any],
    reference: int = 0,
    rtol: float = RTOL,
    what: str = "",
) -> dict[str, float]:
    """Check that every variant gives the reference's numbers on every state.

    The error of a variant on a state is ``max|x − ref| / max(max|ref|, 1)`` (relative, with
    an absolute floor of ``rtol`` for outputs near zero); shapes must match.

    Returns:
        variant name -> largest error over the states.

    Raises:
        VerificationError: a variant's error exceeds ``rtol`` (or its shape differs, or it
            returns NaN/inf, or it raises). The message names the case, the variant, the
            state and both outputs.
    """
    if not states:
        raise ValueError("verify needs at least one state")
    ref_variant = variants[reference]
    worst = {v.name: 0.0 for v in variants}
    for index, state in enumerate(states):
        ref = ref_variant.output(state)
        if not np.isfinite(ref).all():
            raise VerificationError(f"{what}: the reference {ref_variant.name} gives {ref}")
        for variant in variants:
            if variant is ref_variant:
                continue
            try:
                out = variant.output(state)
            except Exception as exc:
                raise VerificationError(
                    f"{what}: variant {variant.name!r} raised {type(exc).__name__}: {exc} "
                    f"on state {index}"
                ) from exc
            error = _relative_error(out, ref)
            if not error <= rtol:
                raise VerificationError(
                    f"{what}: variant {variant.name!r} disagrees with {ref_variant.name!r} on "
                    f"state {index} (relative error {error:.3g} > {rtol:g}):\n"
                    f"  state: {_short(state)}\n  {variant.name}: {_short(out)}\n"
                    f"  {ref_variant.name}: {_short(ref)}"
                )
            worst[variant.name] = max(worst[variant.name], error)
    return worst


def _short(x: Any) -> str:
    if isinstance(x, tuple | list):
        return "(" + ", ".join(_short(e) for e in x) + ")"
    if isinstance(x, np.ndarray):
        return np.array2string(x, precision=12, threshold=20)
    return repr(x)


# ------------------------------------------------------------------------------ timing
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


# ----------------------------------------------------------------------- machine, versions
def machine() -> dict[str, Any]:
    """CPU model (from /proc/cpuinfo), logical cores, OS and Python build."""
    cpu = None
    mhz = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key == "model name" and cpu is None:
                cpu = value.strip()
            elif key == "cpu MHz" and mhz is None:
                mhz = float(value)
    except (OSError, ValueError):
        pass
    cpu = cpu or platform.processor() or platform.machine()
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        affinity = os.cpu_count()
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "cpu": cpu,
        "cpu_mhz": mhz,
        "cores": os.cpu_count(),
        "cores_available": affinity,
        "os": platform.platform(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "load_average": list(load) if load else None,
    }


VERSIONED = ("numpy", "pin", "numba", "llvmlite", "roboticstoolbox-python", "matplotlib", "pinarm")


def versions() -> dict[str, str | None]:
    """Versions of python and of the libraries timed (None where not installed)."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for dist in VERSIONED:
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = None
    try:  # pin's distribution version is also the library's; record what is imported
        import pinocchio

        out["pinocchio (imported)"] = pinocchio.__version__
    except ImportError:  # pragma: no cover - pin is a hard dependency
        out["pinocchio (imported)"] = None
    return out


def optional(module: str) -> tuple[Any, str | None]:
    """Import ``module``; return (module, None) or (None, the reason it is unavailable)."""
    try:
        return __import__(module), None
    except Exception as exc:  # ImportError, or a broken install raising anything
        return None, f"{module} is not available: {type(exc).__name__}: {exc}"


# ---------------------------------------------------------------------------- benchmark
@dataclass
class Benchmark:
    """A named set of cases, their targets and extra data, written as one JSON file.

    Attributes:
        name: the results file is ``<results_dir>/<name>.json``.
        quick: use :data:`QUICK` settings instead of :data:`FULL`.
        settings: explicit settings (overrides ``quick``).
        seed: seeds the shuffling of the timing order.
        results_dir: where :meth:`write` puts the file.
    """

    name: str
    quick: bool = False
    settings: Settings | None = None
    seed: int = 0
    results_dir: Path = RESULTS_DIR
    cases: list[dict[str, Any]] = field(default_factory=list)
    targets: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.settings is None:
            self.settings = settings_for(self.quick)
        self._rng = random.Random(self.seed)
        self._started = time.perf_counter()
        self.created = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        self.load_at_start = machine()["load_average"]
        warm_up(_noop, (), 20 * self.settings.warmup_ns)  # let the CPU clock settle
        self.loop_overhead_ns = loop_overhead_ns(self.settings)

    # ------------------------------------------------------------------ robots
    def robots(
        self, names: Iterable[str], states: tuple[int, int], seed: int, **load: Any
    ) -> Iterator[tuple[Any, list[tuple]]]:
        """Each robot ``pinarm.load(name, **load)`` with its random states (q, v, a).

        ``states`` is (how many in a quick run, how many in a full one); see
        :func:`robot_states` for the distribution and ``seed``.
        """
        import pinarm

        count = states[0] if self.quick else states[1]
        for name in names:
            robot = pinarm.load(name, **load)
            yield robot, robot_states(robot, count, seed=seed)

    # ------------------------------------------------------------------- cases
    def case(
        self,
        group: str,
        subject: str,
        variants: Sequence[Variant],
        states: Sequence[Any],
        reference: str | None = None,
        rtol: float = RTOL,
        settings: Settings | None = None,
        timing_state: int = 0,
        **meta: Any,
    ) -> dict[str, Any]:
        """Verify the variants on ``states``, then time them side by side on one state.

        Args:
            group: what is computed (``"rnea"``, ``"M"``...).
            subject: on what (a robot name, ``"nv=7"``...).
            variants: the ways of computing it.
            states: input tuples (``(q, v, a)``...); all are verified, ``states[timing_state]``
                is timed.
            reference: name of the reference variant (default: the first).
            rtol: verification tolerance (see :func:`verify`).
            settings: override the benchmark's settings for this case (e.g. fewer repeats of
                a slow batch).
            meta: stored with the case (``nv=...``, ``note=...``).

        Returns:
            The case record (also appended to :attr:`cases`).

        Raises:
            VerificationError: a variant disagrees with the reference.
        """
        names = [v.name for v in variants]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate variant names in {group}/{subject}: {names}")
        ref_index = 0 if reference is None else names.index(reference)
        errors = verify(variants, states, ref_index, rtol, what=f"{self.name}/{group}/{subject}")
        timed_variants = [v for v in variants if v.timed]
        if not timed_variants:
            raise ValueError(f"{group}/{subject}: no timed variant")
        timed = time_interleaved(
            timed_variants, states[timing_state], settings or self.settings, self._rng
        )
        ratio_to = variants[ref_index] if variants[ref_index].timed else timed_variants[0]
        ref_samples = timed[timed_variants.index(ratio_to)][1]
        ref_median = float(np.median(ref_samples))
        records = []
        for variant, (number, samples) in zip(timed_variants, timed, strict=True):
            stats = summarize(samples)
            paired = [s / r for s, r in zip(samples, ref_samples, strict=True)]
            records.append(
                {
                    "name": variant.name,
                    **stats,
                    "ratio": stats["median_ns"] / ref_median,
                    "paired_ratio": float(np.median(paired)),
                    "number": number,
                    "repeats": len(samples),
                    "max_error": errors[variant.name],
                    "note": variant.note,
                    "samples_ns": [round(s, 1) for s in samples],
                }
            )
        record = {
            "group": group,
            "subject": subject,
            "reference": ratio_to.name,
            "verified": {
                "states": len(states),
                "rtol": rtol,
                "against": names[ref_index],
                "checks_only": [v.name for v in variants if not v.timed],
            },
            **meta,
            "variants": records,
        }
        self.cases.append(record)
        return record

    def measure(
        self,
        group: str,
        subject: str,
        variants: Sequence[Variant],
        state: Any = (),
        settings: Settings | None = None,
        **meta: Any,
    ) -> dict[str, Any]:
        """Time variants that compute nothing comparable (costs of single checks...).

        Not verified: use it only for parts of a computation, never for alternatives to
        compare (use :meth:`case` for those). The first variant is the ratios' reference.
        """
        timed = time_interleaved(variants, state, settings or self.settings, self._rng)
        ref_median = float(np.median(timed[0][1]))
        records = []
        for variant, (number, samples) in zip(variants, timed, strict=True):
            stats = summarize(samples)
            records.append(
                {
                    "name": variant.name,
                    **stats,
                    "ratio": stats["median_ns"] / ref_median,
                    "number": number,
                    "repeats": len(samples),
                    "note": variant.note,
                    "samples_ns": [round(s, 1) for s in samples],
                }
            )
        record = {
            "group": group,
            "subject": subject,
            "reference": variants[0].name,
            "verified": None,
            **meta,
            "variants": records,
        }
        self.cases.append(record)
        return record

    # ------------------------------------------------------------------ lookups
    def get(self, group: str, subject: str) -> dict[str, Any]:
        return find_case({"cases": self.cases}, group, subject)

    def median(self, group: str, subject: str, variant: str) -> float:
        return find_variant(self.get(group, subject), variant)["median_ns"]

    def ratio(self, group: str, subject: str, variant: str, reference: str) -> float:
        """median(variant) / median(reference) in one case."""
        case = self.get(group, subject)
        return find_variant(case, variant)["median_ns"] / find_variant(case, reference)["median_ns"]

    # ------------------------------------------------------------------ targets
    def target(
        self,
        what: str,
        measured: float,
        op: str,
        threshold: float,
        note: str = "",
        family: str | None = None,
        unit: str = "×",
    ) -> dict[str, Any]:
        """Record a target: ``measured op threshold`` (op is ``"<="`` or ``">="``).

        ``family`` groups the targets of one goal over several subjects in the summary
        (default: ``what``); ``unit`` is how the numbers read (``"×"`` for ratios and
        speed-ups, or ``"ns"``, ``"µs"``...).
        """
        if op not in ("<=", ">="):
            raise ValueError(f"op must be '<=' or '>=', not {op!r}")
        met = measured <= threshold if op == "<=" else measured >= threshold
        record = {
            "what": what,
            "measured": measured,
            "op": op,
            "threshold": threshold,
            "met": bool(met),
            "note": note,
            "family": family or what,
            "unit": unit,
        }
        self.targets.append(record)
        return record

    # ------------------------------------------------------------------ output
    def payload(self) -> dict[str, Any]:
        assert self.settings is not None
        return {
            "schema": SCHEMA,
            "name": self.name,
            "created": self.created,
            "duration_s": round(time.perf_counter() - self._started, 2),
            "quick": self.quick,
            "settings": {
                "repeats": self.settings.repeats,
                "batch_ns": self.settings.batch_ns,
                "warmup_ns": self.settings.warmup_ns,
                "loop_overhead_ns": self.loop_overhead_ns,
                "rtol": RTOL,
                "timer": "time.perf_counter_ns",
            },
            "machine": {**machine(), "load_average_at_start": self.load_at_start},
            "versions": versions(),
            "notes": self.notes,
            "targets": self.targets,
            "cases": self.cases,
            "extra": self.extra,
        }

    def write(self, directory: Path | str | None = None) -> Path:
        """Write ``<directory>/<name>.json`` (default :attr:`results_dir`); return its path."""
        directory = Path(directory or self.results_dir)
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"{self.name}.json"
        text = json.dumps(_jsonable(self.payload()), indent=1, allow_nan=False, ensure_ascii=False)
        write_text(path, _NUMBER_LIST.sub(_one_line, text) + "\n")
        return path


# Lists of numbers (the samples) on one line each: readable diffs, files a third the size.
_NUMBER_LIST = re.compile(r"\[\s*(-?[\d.eE+-]+(?:,\s*-?[\d.eE+-]+)*)\s*\]")


def _one_line(match: re.Match[str]) -> str:
    return "[" + ", ".join(x.strip() for x in match.group(1).split(",")) + "]"


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return _jsonable(x.item())
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Path):
        return str(x)
    return x


# --------------------------------------------------------------------- reading results
def load(path: Path | str) -> dict[str, Any]:
    """Read a results file."""
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    if data.get("schema") != SCHEMA:
        raise ValueError(f"{path}: results schema {data.get('schema')!r}, expected {SCHEMA}")
    return data


def find_case(data: dict[str, Any], group: str, subject: str) -> dict[str, Any]:
    for case in data["cases"]:
        if case["group"] == group and case["subject"] == subject:
            return case
    raise KeyError(f"no case {group}/{subject}")


def find_variant(case: dict[str, Any], name: str) -> dict[str, Any]:
    for variant in case["variants"]:
        if variant["name"] == name:
            return variant
    raise KeyError(f"no variant {name!r} in {case['group']}/{case['subject']}")


def median_of(data: dict[str, Any], group: str, subject: str, variant: str) -> float:
    """The median time [ns] of one variant of one case of a results file."""
    return find_variant(find_case(data, group, subject), variant)["median_ns"]


def compare(a: Path | str | dict, b: Path | str | dict) -> list[dict[str, Any]]:
    """Match the variants of two results files; return rows with both medians and b / a.

    Rows: ``{"group", "subject", "variant", "a_ns", "b_ns", "ratio"}`` for every variant present
    in both (same benchmark name, group, subject and variant name).
    """
    da = a if isinstance(a, dict) else load(a)
    db = b if isinstance(b, dict) else load(b)
    index = {
        (c["group"], c["subject"], v["name"]): v["median_ns"]
        for c in db["cases"]
        for v in c["variants"]
    }
    rows = []
    for case in da["cases"]:
        for variant in case["variants"]:
            key = (case["group"], case["subject"], variant["name"])
            if key in index:
                rows.append(
                    {
                        "group": key[0],
                        "subject": key[1],
                        "variant": key[2],
                        "a_ns": variant["median_ns"],
                        "b_ns": index[key],
                        "ratio": index[key] / variant["median_ns"],
                    }
                )
    return rows


def format_compare(rows: Iterable[dict[str, Any]], a_label: str = "A", b_label: str = "B") -> str:
    rows = list(rows)
    table = markdown_table(
        ["group", "subject", "variant", f"{a_label} median", f"{b_label} median", "B / A"],
        [
            [
                r["group"],
                r["subject"],
                r["variant"],
                fmt_ns(r["a_ns"]),
                fmt_ns(r["b_ns"]),
                f"{r['ratio']:.2f}×",
            ]
            for r in rows
        ],
        align="lllrrr",
    )
    if not rows:
        return "no common variants\n"
    ratios = [r["ratio"] for r in rows]
    geo = math.exp(sum(math.log(x) for x in ratios) / len(ratios))
    return table + f"\n{len(rows)} variants; geometric mean of B / A: {geo:.3f}×\n"


# -------------------------------------------------------------------------- formatting
def fmt_ns(ns: float | None) -> str:
    """A time for tables: 340 ns, 1.29 µs, 12.3 ms."""
    if ns is None or not math.isfinite(ns):
        return "—"
    if ns < 1_000:
        return f"{ns:.0f} ns"
    if ns < 1_000_000:
        return f"{ns / 1e3:.3g} µs" if ns < 100_000 else f"{ns / 1e3:.0f} µs"
    if ns < 1_000_000_000:
        return f"{ns / 1e6:.3g} ms"
    return f"{ns / 1e9:.3g} s"


def fmt_ratio(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x:.2f}×" if x < 100 else f"{x:.0f}×"


def markdown_table(headers: Sequence[str], rows: Iterable[Sequence[Any]], align: str = "") -> str:
    """A GitHub-flavoured markdown table; ``align`` holds one of l/r/c per column."""
    align = align or "l" * len(headers)
    marks = {"l": "---", "r": "---:", "c": ":---:"}
    lines = [
        "| " + " | ".join(str(h) for h in headers) + " |",
        "| " + " | ".join(marks[a] for a in align) + " |",
    ]
    for row in rows:
        lines.append("| " + " | ".join(str(c) for c in row) + " |")
    return "\n".join(lines) + "\n"


def case_table(case: dict[str, Any], reference_label: str | None = None) -> str:
    """The variants of one case: median, p95, ratio to the reference."""
    ref = reference_label or case["reference"]
    return markdown_table(
        ["variant", "median", "p95", f"÷ {ref}"],
        [
            [f"`{v['name']}`", fmt_ns(v["median_ns"]), fmt_ns(v["p95_ns"]), fmt_ratio(v["ratio"])]
            for v in case["variants"]
        ],
        align="lrrr",
    )


def fmt_value(x: float | None, unit: str = "×") -> str:
    """A target's number: a ratio (``"×"``) or a quantity with its unit."""
    if unit == "×":
        return fmt_ratio(x)
    if x is None or not math.isfinite(x):
        return "—"
    if unit == "ns":
        return fmt_ns(x)
    return f"{x:.3g} {unit}"


def targets_table(targets: Iterable[dict[str, Any]]) -> str:
    return markdown_table(
        ["target", "measured", "wanted", "met"],
        [
            [
                t["what"],
                fmt_value(t["measured"], t.get("unit", "×")),
                f"{t['op']} {fmt_value(t['threshold'], t.get('unit', '×'))}",
                "yes" if t["met"] else "**no**",
            ]
            for t in targets
        ],
        align="lrrc",
    )


def _shortfall(target: dict[str, Any]) -> float:
    """measured ÷ threshold (``<=``) or threshold ÷ measured (``>=``): above 1, missed by it."""
    measured, threshold = target["measured"], target["threshold"]
    return measured / threshold if target["op"] == "<=" else threshold / measured


def target_statements(targets: Iterable[dict[str, Any]], over: str = "robots") -> list[str]:
    """One plain line per target family: met on how many, the measured range, the margin.

    The margin is that of the worst target of the family (the largest :func:`_shortfall`):
    by what factor it misses, or how much of its threshold it has to spare.
    """
    families: dict[str, list[dict[str, Any]]] = {}
    for t in targets:
        families.setdefault(t.get("family") or t["what"], []).append(t)
    lines = []
    for family, group in families.items():
        unit = group[0].get("unit", "×")
        worst = max(group, key=_shortfall)
        op, threshold, measured = worst["op"], worst["threshold"], worst["measured"]
        met = sum(t["met"] for t in group)
        values = [t["measured"] for t in group]
        low, high = fmt_value(min(values), unit), fmt_value(max(values), unit)
        if len(group) == 1:
            verdict = "**met**" if met else "**missed**"
        elif met in (0, len(group)):
            every = f"both {over}" if len(group) == 2 else f"all {len(group)} {over}"
            verdict = f"**{'met' if met else 'missed'}** on {every}"
        else:
            verdict = f"**partly met**: on {met} of {len(group)} {over}"
        wanted = f"{'≤' if op == '<=' else '≥'} {fmt_value(threshold, unit)}"
        label = family if ("≤" in family or "≥" in family) else f"{family} {wanted}"
        value = fmt_value(measured, unit)
        if worst["met"]:
            spare = abs(measured - threshold) / threshold
            margin = f"{value}, has {100 * spare:.0f} % to spare"
        elif _shortfall(worst) < 1.5:
            margin = f"{value}, misses it by {100 * (_shortfall(worst) - 1):.1f} %"
        else:
            margin = f"{value}, misses it by a factor {_shortfall(worst):.2f}"
        measured_text = low if low == high else f"{low} to {high}"
        worst_text = f"; the worst, {margin}" if len(group) > 1 else f": {margin}"
        lines.append(
            f"- Target «{label}»: {verdict}; measured {measured_text}{worst_text}."
            if len(group) > 1
            else f"- Target «{label}»: {verdict}{worst_text}."
        )
    return lines


def targets_section(
    data: dict[str, Any],
    reasons: Sequence[str] = (),
    *,
    over: str = "robots",
    heading: str = "What the numbers say:",
    after: str = "",
) -> str:
    """The end of a benchmark's RESULTS.md section.

    Its targets table, then under ``heading`` one plain statement per target family
    (:func:`target_statements`), the benchmark's own ``reasons`` (bullet lines) and an
    ``after`` paragraph.
    """
    out = ["", "### Targets", "", targets_table(data["targets"])]
    statements = [*target_statements(data["targets"], over), *reasons]
    if statements:
        out += [heading, "", *statements, ""]
    if after:
        out += [after, ""]
    return "\n".join(out)


# ------------------------------------------------------------------------- script entry
def runner(
    name: str, settings: Callable[[bool], Settings] | None = None
) -> Callable[[Callable[..., Any]], Callable[..., Path]]:
    """Make a script's ``run(quick=False, results_dir=RESULTS_DIR, **options) -> Path``.

    Decorates ``body(bench, **options)``: ``run`` builds the :class:`Benchmark` ``name`` (with
    ``settings(quick)`` if given, else the quick or full defaults) in ``results_dir``, lets
    the body add its cases, targets and notes, and writes ``<results_dir>/<name>.json``.
    """

    def decorate(body: Callable[..., Any]) -> Callable[..., Path]:
        def run(quick: bool = False, results_dir: Path | str = RESULTS_DIR, **options: Any) -> Path:
            bench = Benchmark(
                name,
                quick=quick,
                settings=None if settings is None else settings(quick),
                results_dir=Path(results_dir),
            )
            body(bench, **options)
            return bench.write()

        run.__name__, run.__qualname__ = body.__name__, body.__qualname__
        run.__module__, run.__doc__ = body.__module__, body.__doc__
        return run

    return decorate


def entry(run: Callable[..., Any], doc: str | None) -> Callable[..., int]:
    """The ``main(argv)`` of a benchmark script: :func:`script_main` with its docstring."""
    description = (doc or "").strip().splitlines()[0] if doc else ""

    def main(argv: Sequence[str] | None = None) -> int:
        return script_main(run, argv, description)

    return main


def script_main(run: Callable[..., Any], argv: Sequence[str] | None, description: str) -> int:
    """``python -m benchmarks.<name> [--quick] [--out DIR]``: run one benchmark script."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help="fewer, shorter repetitions")
    parser.add_argument("--out", type=Path, default=RESULTS_DIR, help="results directory")
    args = parser.parse_args(argv)
    try:
        path = run(quick=args.quick, results_dir=args.out)
    except VerificationError as exc:
        print(f"benchmark stopped: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path}")
    return 0


# ------------------------------------------------------------------------------ robots
def closed_form_robots() -> tuple[str, ...]:
    """The bundled robots that have a closed form, in ``pinarm.catalog.bundled()``'s order.

    The one list of robot names the benchmarks share (tests/ keeps its own: benchmarks must not
    import tests).
    """
    from pinarm.catalog import bundled
    from pinarm.closed_form import MODULES

    return tuple(name for name in bundled() if name in MODULES)


def robot_states(robot: Any, n: int, seed: int = 0, scale: float = 2.0) -> list[tuple]:
    """n states (q, v, a) of a pinarm Robot: q within the joint limits, v, a in [−scale, scale]."""
    rng = np.random.default_rng(seed)
    return [
        (
            robot.random_configuration(rng),
            rng.uniform(-scale, scale, robot.nv),
            rng.uniform(-scale, scale, robot.nv),
        )
        for _ in range(n)
    ]
