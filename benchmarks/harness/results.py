"""A benchmark's cases and targets, written as one JSON results file, and reading them back."""

from __future__ import annotations

import datetime as _dt
import json
import math
import random
import re
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.harness.environment import machine, versions
from benchmarks.harness.settings import Settings, settings_for
from benchmarks.harness.states import robot_states
from benchmarks.harness.timing import _noop, loop_overhead_ns, summarize, time_interleaved, warm_up
from benchmarks.harness.verification import RTOL, Variant, verify

ROOT = Path(__file__).resolve().parents[1]
RESULTS_DIR = ROOT / "results"
SCHEMA = 1


@dataclass
class Benchmark:
    """A named set of cases, their targets and extra data, written as one JSON file.

    Attributes:
        name: the results file is ``<results_dir>/<name>.json``.
        quick: use :data:`QUICK` settings instead of :data:`FULL`.
        tiny: the smallest run that exercises everything (:data:`TINY` settings, implies
            ``quick``; benchmark bodies may also shrink their data for it).
        settings: explicit settings (overrides ``quick`` and ``tiny``).
        seed: seeds the shuffling of the timing order.
        results_dir: where :meth:`write` puts the file.
    """

    name: str
    quick: bool = False
    tiny: bool = False
    settings: Settings | None = None
    seed: int = 0
    results_dir: Path = RESULTS_DIR
    cases: list[dict[str, Any]] = field(default_factory=list)
    targets: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.quick = self.quick or self.tiny
        if self.settings is None:
            self.settings = settings_for(self.quick, self.tiny)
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

        count = min(states[0], 2) if self.tiny else states[0] if self.quick else states[1]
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
            "tiny": self.tiny,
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
        path.write_text(_NUMBER_LIST.sub(_one_line, text) + "\n", encoding="utf-8")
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
