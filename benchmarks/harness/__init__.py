"""Shared helpers of pinarm's benchmarks: verify, time, summarize, record, compare.

One module per concept, all names re-exported here (``from benchmarks import harness``;
``harness.runner``, ``harness.Benchmark``...): :mod:`.settings` (how hard to time),
:mod:`.verification` (variants and their check against the reference), :mod:`.timing`,
:mod:`.environment` (machine, versions, optional peers), :mod:`.results` (the Benchmark and its
JSON file), :mod:`.report` (markdown for RESULTS.md), :mod:`.cli` (a script's ``run`` and
command line), :mod:`.states` (shared robots and random states).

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

from benchmarks.harness.cli import entry, runner, script_main
from benchmarks.harness.environment import VERSIONED, machine, optional, versions
from benchmarks.harness.report import (
    case_table,
    fmt_ns,
    fmt_ratio,
    fmt_value,
    format_compare,
    markdown_table,
    target_statements,
    targets_section,
    targets_table,
)
from benchmarks.harness.results import (
    RESULTS_DIR,
    ROOT,
    SCHEMA,
    Benchmark,
    compare,
    find_case,
    find_variant,
    load,
    median_of,
)
from benchmarks.harness.settings import FULL, QUICK, TINY, Settings, settings_for
from benchmarks.harness.states import closed_form_robots, robot_states
from benchmarks.harness.timing import (
    calibrate,
    loop_overhead_ns,
    summarize,
    time_batch,
    time_interleaved,
    warm_up,
)
from benchmarks.harness.verification import RTOL, Variant, VerificationError, verify

__all__ = [
    "FULL",
    "QUICK",
    "RESULTS_DIR",
    "ROOT",
    "RTOL",
    "SCHEMA",
    "TINY",
    "VERSIONED",
    "Benchmark",
    "Settings",
    "Variant",
    "VerificationError",
    "calibrate",
    "case_table",
    "closed_form_robots",
    "compare",
    "entry",
    "find_case",
    "find_variant",
    "fmt_ns",
    "fmt_ratio",
    "fmt_value",
    "format_compare",
    "load",
    "loop_overhead_ns",
    "machine",
    "markdown_table",
    "median_of",
    "optional",
    "robot_states",
    "runner",
    "script_main",
    "settings_for",
    "summarize",
    "target_statements",
    "targets_section",
    "targets_table",
    "time_batch",
    "time_interleaved",
    "verify",
    "versions",
    "warm_up",
]
