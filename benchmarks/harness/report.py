"""Markdown for RESULTS.md: times, ratios, tables, the targets table and its statements."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any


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
    return f"{x:.3g} {unit}".rstrip()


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
