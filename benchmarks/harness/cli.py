"""A benchmark script's ``run`` (:func:`runner`) and command line (:func:`entry`)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from benchmarks.harness.results import RESULTS_DIR, Benchmark
from benchmarks.harness.settings import Settings
from benchmarks.harness.verification import VerificationError


def runner(
    name: str, settings: Callable[[bool], Settings] | None = None
) -> Callable[[Callable[..., Any]], Callable[..., Path]]:
    """Make a script's ``run(quick=False, results_dir=RESULTS_DIR, tiny=False, **options)``.

    Decorates ``body(bench, **options)``: ``run`` builds the :class:`Benchmark` ``name`` (with
    ``settings(quick)`` if given, else the quick or full defaults; :data:`TINY` with ``tiny``)
    in ``results_dir``, lets the body add its cases, targets and notes, and writes
    ``<results_dir>/<name>.json``, whose path it returns.
    """

    def decorate(body: Callable[..., Any]) -> Callable[..., Path]:
        def run(
            quick: bool = False,
            results_dir: Path | str = RESULTS_DIR,
            tiny: bool = False,
            **options: Any,
        ) -> Path:
            bench = Benchmark(
                name,
                quick=quick,
                tiny=tiny,
                settings=None if settings is None or tiny else settings(quick),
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
