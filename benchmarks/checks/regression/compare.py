"""The comparison of the metrics regression check: a results table against a baseline.

:func:`compare` lists every value that moved beyond its tolerance, and every case,
method or metric present on one side only. Improvements fail like regressions (they
must be accepted on purpose, with ``csm-bench bench --update-baseline``), but are
labelled as such. ``time_s`` is wall time and is never compared. :func:`diff_values`
does the same on values already read, such as those of two baselines.
"""

from __future__ import annotations

import math

import pandas as pd

from benchmarks.checks.regression.baseline import metric_columns, table_values
from benchmarks.metrics import METRICS

__all__ = ["DIFF_COLUMNS", "compare", "diff_values"]

#: Columns of the table :func:`compare` returns.
DIFF_COLUMNS = ["method", "case", "metric", "baseline", "now", "delta", "tolerance", "change"]


def _direction(metric: str, baseline: dict) -> bool | None:
    spec = baseline["metrics"].get(metric)
    if spec is not None and "higher_is_better" in spec:
        return bool(spec["higher_is_better"])
    return METRICS[metric].higher_is_better if metric in METRICS else None


def _change(delta: float, higher_is_better: bool | None) -> str:
    if math.isnan(delta) or higher_is_better is None:
        return "changed"
    return "improvement" if (delta > 0) == higher_is_better else "regression"


def compare(table: pd.DataFrame, baseline: dict) -> pd.DataFrame:
    """Every difference between a results table and a baseline.

    Parameters
    ----------
    table : pandas.DataFrame
        The results of the run being checked.
    baseline : dict
        A baseline (:func:`~benchmarks.checks.regression.baseline.load_baseline` or
        :func:`~benchmarks.checks.regression.baseline.baseline_from_table`).

    Returns
    -------
    pandas.DataFrame
        Columns ``method, case, metric, baseline, now, delta, tolerance, change``,
        one row per difference, empty when the table matches. A value differs when it
        moved by more than the baseline's tolerance for its (method label, metric).
        ``change`` is "regression" or "improvement" (by the metric's direction) for
        such a value, "changed" for a value that became or stopped being NaN,
        "missing" / "extra" for a method, case or metric present only in the baseline
        / only in the table (``metric`` is "*" for a whole case, ``case`` is "*" for a
        whole method or metric).

    Examples
    --------
    >>> import pandas as pd
    >>> from benchmarks.checks.regression import baseline_from_table
    >>> row = {"protocol": "default", "group": "g", "shape": "circle", "sweep": "none",
    ...        "sweep_value": 0.0, "degradation": "none", "level": 0.0, "seed": 0,
    ...        "method": "canny", "label": "canny", "f1": 0.5}
    >>> base = baseline_from_table(pd.DataFrame([row]))
    >>> compare(pd.DataFrame([{**row, "f1": 0.4}]), base)[["metric", "delta", "change"]]
      metric  delta      change
    0     f1   -0.1  regression
    """
    return diff_values(table_values(table), set(metric_columns(table)), baseline)


def diff_values(now: dict, now_metrics: set, baseline: dict) -> pd.DataFrame:
    """:func:`compare` on ``{label: {case: {metric: value}}}`` with metrics ``now_metrics``."""
    then = baseline["values"]
    known = set(baseline["metrics"])
    rows = []

    def add(method, case, metric, old, new, change, tolerance=math.nan):
        rows.append([method, case, metric, old, new, new - old, tolerance, change])

    for metric in sorted(known - now_metrics):
        add("*", "*", metric, math.nan, math.nan, "missing")
    for metric in sorted(now_metrics - known):
        add("*", "*", metric, math.nan, math.nan, "extra")
    shared = [m for m in baseline["metrics"] if m in now_metrics]

    for label in sorted(set(then) | set(now)):
        if label not in now:
            add(label, "*", "*", math.nan, math.nan, "missing")
            continue
        if label not in then:
            add(label, "*", "*", math.nan, math.nan, "extra")
            continue
        tolerances = baseline["tolerances"][label]
        old_cases, new_cases = then[label], now[label]
        for key in sorted(set(old_cases) | set(new_cases)):
            if key not in new_cases:
                add(label, key, "*", math.nan, math.nan, "missing")
                continue
            if key not in old_cases:
                add(label, key, "*", math.nan, math.nan, "extra")
                continue
            old_row, new_row = old_cases[key], new_cases[key]
            for metric in shared:
                old = float(old_row.get(metric, math.nan))
                new = float(new_row.get(metric, math.nan))
                tol = float(tolerances[metric])
                if math.isnan(old) and math.isnan(new):
                    continue
                if math.isnan(old) or math.isnan(new):
                    add(label, key, metric, old, new, "changed", tol)
                elif abs(new - old) > tol:
                    change = _change(new - old, _direction(metric, baseline))
                    add(label, key, metric, old, new, change, tol)
    return pd.DataFrame(rows, columns=DIFF_COLUMNS)
