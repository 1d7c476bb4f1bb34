"""Compare two benchmark results files: ``python -m benchmarks.compare A.json B.json``.

Prints, for every variant present in both (same group, subject and variant name), the median
time in A, in B and the ratio B ÷ A (below 1: B is faster), then the geometric mean of the
ratios. Typical use: copy ``benchmarks/results`` aside, change something, run the benchmark
again, and compare the two files.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

if __package__ in (None, ""):  # run as a file (python benchmarks/x.py): put the repo on the path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks import harness


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.compare", description=__doc__.splitlines()[0]
    )
    parser.add_argument("a", type=Path, help="results file A (the baseline)")
    parser.add_argument("b", type=Path, help="results file B")
    parser.add_argument("--group", help="only this group (rnea, M, ...)")
    args = parser.parse_args(argv)
    try:
        rows = harness.compare(args.a, args.b)
    except (OSError, ValueError, KeyError) as exc:
        print(f"compare: {exc}", file=sys.stderr)
        return 2
    if args.group:
        rows = [r for r in rows if r["group"] == args.group]
    print(f"A = {args.a}\nB = {args.b}\n")
    print(harness.format_compare(rows), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
