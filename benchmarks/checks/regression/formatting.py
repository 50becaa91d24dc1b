"""The text the metrics regression check prints: tables, CPUs, tolerances, summaries.

:func:`format_differences` and :func:`format_spread` are fixed-width tables of
:func:`~benchmarks.checks.regression.compare.compare`'s and
:func:`~benchmarks.checks.regression.spread.measure_spread`'s results;
:func:`format_cpus` names the CPU that made a baseline and this one;
:func:`describe_tolerances` says where a baseline's tolerances come from; and
:func:`summarize_update` what replacing a baseline changes.
"""

from __future__ import annotations

import math

import pandas as pd

from benchmarks.checks.regression.baseline import this_cpu
from benchmarks.checks.regression.compare import diff_values
from benchmarks.checks.regression.tolerance import EXACT_TOLERANCE, MODEL_FLOOR, SAFETY_FACTOR

__all__ = [
    "describe_tolerances",
    "format_cpu",
    "format_cpus",
    "format_differences",
    "format_spread",
    "summarize_update",
]


def format_cpu(cpu: dict | None) -> str:
    """One line: name, architecture, instruction-set class and flags."""
    if not cpu:
        return "not recorded"
    flags = " ".join(cpu.get("flags") or []) or "none of the recorded flags"
    where = f"{cpu.get('machine', '?')}, {cpu.get('class', '?')}"
    return f"{cpu.get('name', 'unknown')} ({where}: {flags})"


def format_cpus(baseline: dict) -> str:
    """The CPU that made ``baseline`` and this one, a line each (and a note if they differ)."""
    here = this_cpu()
    lines = [
        f"baseline made on: {format_cpu(baseline.get('cpu'))}",
        f"this CPU:         {format_cpu(here)}",
    ]
    theirs = (baseline.get("cpu") or {}).get("class")
    inexact = sorted(label for label, m in baseline["methods"].items() if not m["exact"])
    if theirs and theirs != here["class"] and inexact:
        lines.append(
            f"note: another instruction-set class; {', '.join(inexact)} are not exact across "
            "CPUs, and their tolerances come from the spread measured where the baseline was made."
        )
    return "\n".join(lines)


def _fmt(value: float, spec: str) -> str:
    return "" if math.isnan(value) else format(value, spec)


def _text_table(cells: list[list[str]], numeric: set[int]) -> list[str]:
    """Fixed-width lines of ``cells`` (the first row a header, ruled), numbers right-aligned."""
    widths = [max(len(row[i]) for row in cells) for i in range(len(cells[0]))]
    lines = []
    for n, row in enumerate(cells):
        lines.append(
            "  ".join(
                cell.rjust(widths[i]) if i in numeric else cell.ljust(widths[i])
                for i, cell in enumerate(row)
            ).rstrip()
        )
        if n == 0:
            lines.append("  ".join("-" * w for w in widths))
    return lines


def format_differences(diffs: pd.DataFrame, *, limit: int | None = None) -> str:
    """The differences as a fixed-width text table (every row unless ``limit``).

    Parameters
    ----------
    diffs : pandas.DataFrame
        The result of :func:`~benchmarks.checks.regression.compare.compare`.
    limit : int, optional
        Show at most this many rows and say how many were left out.

    Returns
    -------
    str
        "no differences" for an empty table.
    """
    if diffs.empty:
        return "no differences"
    shown = diffs if limit is None else diffs.iloc[:limit]
    cells = [["method", "case", "metric", "baseline", "now", "delta", "tolerance", "change"]]
    for r in shown.itertuples(index=False):
        cells.append(
            [
                str(r.method),
                str(r.case),
                str(r.metric),
                _fmt(r.baseline, ".10g"),
                _fmt(r.now, ".10g"),
                _fmt(r.delta, "+.3g"),
                _fmt(r.tolerance, ".3g"),
                str(r.change),
            ]
        )
    lines = _text_table(cells, {3, 4, 5, 6})
    if len(shown) < len(diffs):
        lines.append(f"... and {len(diffs) - len(shown)} more")
    return "\n".join(lines)


def format_spread(spread: dict, baseline: dict | None = None) -> str:
    """The measured spreads as a text table: one row per (label, metric), one column per
    variant, and the tolerance of ``baseline`` when given.

    Returns
    -------
    str
        "no method that is not exact across CPUs" for an empty ``spread``.
    """
    if not spread:
        return "no method that is not exact across CPUs"
    variants = sorted({v for record in spread.values() for v in record["variants"]})
    header = ["method", "metric", *variants] + (["tolerance"] if baseline else [])
    cells = [header]
    for label, record in sorted(spread.items()):
        metrics = sorted({m for deltas in record["variants"].values() for m in deltas})
        for metric in metrics:
            row = [label, metric]
            row += [
                _fmt(record["variants"].get(v, {}).get(metric, math.nan), ".3g") for v in variants
            ]
            if baseline:
                tolerance = baseline["tolerances"].get(label, {}).get(metric, math.nan)
                row.append(_fmt(float(tolerance), ".3g"))
            cells.append(row)
    cases = ", ".join(f"{label} {record['cases']}" for label, record in sorted(spread.items()))
    title = f"spread: the largest |change| of each metric over every case ({cases}) per variant"
    return "\n".join([title, *_text_table(cells, set(range(2, len(header))))])


def describe_tolerances(baseline: dict) -> str:
    """One line per kind of tolerance: the exact methods', and each other method's range."""
    methods = baseline["methods"]
    exact = sorted(label for label, m in methods.items() if m["exact"])
    lines = []
    if exact:
        lines.append(f"tolerances: {EXACT_TOLERANCE:g} for {', '.join(exact)} (exact across CPUs)")
    for label in sorted(set(methods) - set(exact)):
        values = baseline["tolerances"][label].values()
        low, high = min(values), max(values)
        span = f"{low:.3g}" if low == high else f"{low:.3g} to {high:.3g}"
        record = baseline["spread"].get(label)
        if record is None:
            how = "the floor: no spread measured for this model; add --measure-spread"
        else:
            how = (
                f"max({MODEL_FLOOR:g}, {SAFETY_FACTOR:g} x spread), spread measured on "
                f"{record['cpu']} over {record['cases']} cases on {record['date']}"
            )
        lines.append(f"tolerances of {label}: {span} ({how})")
    return "\n".join(lines)


def _counts(diffs: pd.DataFrame) -> str:
    counts = diffs["change"].value_counts()
    return ", ".join(f"{int(n)} {kind}" for kind, n in counts.items())


def summarize_update(old: dict | None, new: dict, *, top: int = 10) -> str:
    """What replacing baseline ``old`` by ``new`` changes: counts and the largest moves.

    Parameters
    ----------
    old : dict or None
        The baseline being replaced (None when there was none).
    new : dict
        The new baseline.
    top : int, optional
        How many of the largest value changes to list.

    Returns
    -------
    str
    """
    n_values = sum(len(row) for cases in new["values"].values() for row in cases.values())
    n_cases = sum(len(cases) for cases in new["values"].values())
    size = f"{n_values} values of {n_cases} (method, case) pairs, {len(new['values'])} methods"
    if old is None:
        return f"baseline created: {size}."
    diffs = diff_values(new["values"], set(new["metrics"]), old)
    if diffs.empty:
        return f"baseline unchanged within tolerance: {size}."
    moved = diffs[diffs["change"].isin(["regression", "improvement", "changed"])]
    lines = [f"baseline updated: {size}; differences from the old one: {_counts(diffs)}."]
    if len(moved):
        order = moved["delta"].abs().sort_values(ascending=False, na_position="first").index
        lines.append(f"largest changes ({min(top, len(moved))} of {len(moved)}):")
        lines.append(format_differences(moved.loc[order], limit=top))
    rest = diffs[~diffs.index.isin(moved.index)]
    if len(rest):
        lines.append("cases, methods or metrics added or removed:")
        lines.append(format_differences(rest, limit=top))
    return "\n".join(lines)
