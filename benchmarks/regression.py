"""The metrics regression check: a results table against a committed baseline.

The baseline (``benchmarks/baseline/<profile>.json``) holds every metric of every
(method label, case) of a profile's run, with a tolerance and a direction per metric.
:func:`compare` lists every value that moved beyond its tolerance, and every case,
method or metric present on one side only. Improvements fail like regressions (they
must be accepted on purpose, with ``csm-bench bench --update-baseline``), but are
labelled as such.

Results are bit-for-bit deterministic on one machine (every random draw is seeded,
OpenCV and onnxruntime run single-threaded), so the default tolerance is 1e-9 absolute
for every metric, enough to absorb nothing but float formatting. ``time_s`` is wall
time and is never compared.

Baseline format::

    {
      "format": 1,
      "profile": "quick",
      "profile_sha256": "...",
      "metrics": {"f1": {"higher_is_better": true, "unit": "fraction", "tolerance": 1e-9}, ...},
      "values": {"<label>": {"<case key>": {"f1": 0.61, ...}, ...}, ...}
    }

with case keys built by :func:`case_key`, e.g.
``default/shapes/rectangle/gaussian_noise=10/seed=0``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd

from bench_common.atomic import atomic_write_text

from .metrics import METRICS, get_metric
from .runner import CASE_COLUMNS

__all__ = [
    "BASELINE_FORMAT",
    "DEFAULT_TOLERANCE",
    "EXCLUDED_COLUMNS",
    "KEY_COLUMNS",
    "baseline_from_table",
    "baseline_path",
    "case_key",
    "compare",
    "format_differences",
    "load_baseline",
    "save_baseline",
    "summarize_update",
]

BASELINE_FORMAT = 1

#: Absolute tolerance of every metric: runs are deterministic, so only float noise.
DEFAULT_TOLERANCE = 1e-9

#: Columns that identify a case (with ``label``, the method); everything else but
#: :data:`EXCLUDED_COLUMNS` is a metric.
KEY_COLUMNS = tuple(c for c in CASE_COLUMNS if c not in ("method", "label"))

#: Columns never compared: ``time_s`` is wall time, ``method`` is implied by the label.
EXCLUDED_COLUMNS = ("time_s", "method", "label")

#: Columns of the table :func:`compare` returns.
DIFF_COLUMNS = ["method", "case", "metric", "baseline", "now", "delta", "tolerance", "change"]


def _num(value) -> str:
    """A number as short as it reads unambiguously: 10.0 -> "10", 0.02 -> "0.02"."""
    value = float(value)
    return str(int(value)) if value.is_integer() else repr(value)


def case_key(row) -> str:
    """The readable key of one case: ``protocol/group/shape[/sweep=v]/degradation=l/seed=s``.

    Parameters
    ----------
    row : mapping
        A results row (or anything with the :data:`KEY_COLUMNS`).

    Returns
    -------
    str

    Examples
    --------
    >>> case_key({"protocol": "default", "group": "orientation", "shape": "rectangle",
    ...           "sweep": "rotation", "sweep_value": 15.0, "degradation": "none",
    ...           "level": 0.0, "seed": 1})
    'default/orientation/rectangle/rotation=15/none=0/seed=1'
    """
    missing = [c for c in KEY_COLUMNS if c not in row]
    if missing:
        raise ValueError(f"Invalid row. Should have the case columns; missing {missing}.")
    parts = [str(row["protocol"]), str(row["group"]), str(row["shape"])]
    if str(row["sweep"]) != "none":
        parts.append(f"{row['sweep']}={_num(row['sweep_value'])}")
    parts.append(f"{row['degradation']}={_num(row['level'])}")
    parts.append(f"seed={int(row['seed'])}")
    return "/".join(parts)


def _metric_columns(table: pd.DataFrame) -> list[str]:
    return [c for c in table.columns if c not in KEY_COLUMNS and c not in EXCLUDED_COLUMNS]


def _values(table: pd.DataFrame) -> dict[str, dict[str, dict[str, float]]]:
    """``{label: {case key: {metric: value}}}`` of a results table."""
    if "label" not in table.columns:
        raise ValueError("Invalid table. Should have a 'label' column.")
    metrics = _metric_columns(table)
    values: dict[str, dict[str, dict[str, float]]] = {}
    for row in table.to_dict("records"):
        key = case_key(row)
        cases = values.setdefault(str(row["label"]), {})
        if key in cases:
            raise ValueError(f"Invalid table: case {key!r} of {row['label']!r} appears twice.")
        cases[key] = {m: float(row[m]) for m in metrics}
    return values


def baseline_from_table(table: pd.DataFrame, *, metadata=None, previous=None) -> dict:
    """The baseline of a results table.

    Parameters
    ----------
    table : pandas.DataFrame
        A results table (``RunResult.table`` or ``results.csv``).
    metadata : dict, optional
        The run's ``metadata.json``; its profile name and hash are recorded.
    previous : dict, optional
        The baseline being replaced: its per-metric tolerances are kept (so a
        tolerance loosened by hand survives an update); new metrics get
        :data:`DEFAULT_TOLERANCE`.

    Returns
    -------
    dict
        The baseline, ready for :func:`save_baseline`.
    """
    metadata = metadata or {}
    kept = (previous or {}).get("metrics", {})
    metrics = {}
    for name in _metric_columns(table):
        spec = get_metric(name)
        tolerance = kept.get(name, {}).get("tolerance", DEFAULT_TOLERANCE)
        metrics[name] = {
            "higher_is_better": spec.higher_is_better,
            "unit": spec.unit,
            "tolerance": float(tolerance),
        }
    return {
        "format": BASELINE_FORMAT,
        "profile": metadata.get("profile", {}).get("name"),
        "profile_sha256": metadata.get("profile_sha256"),
        "metrics": metrics,
        "values": _values(table),
    }


def baseline_path(profile_name: str) -> Path:
    """The committed baseline of a shipped profile, in the source tree."""
    return Path(__file__).resolve().parent / "baseline" / f"{profile_name}.json"


def load_baseline(path) -> dict:
    """Read and check a baseline file.

    Raises
    ------
    ValueError
        If the file is missing, not JSON or not a baseline of this format.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(
            f"No baseline at {str(path)!r}; create it with `csm-bench bench --update-baseline`."
        )
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except ValueError as exc:
        raise ValueError(f"Invalid baseline {str(path)!r}: not valid JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != BASELINE_FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise ValueError(
            f"Invalid baseline {str(path)!r}. Should have format {BASELINE_FORMAT}. Got: {got!r}"
        )
    for key in ("metrics", "values"):
        if not isinstance(data.get(key), dict):
            raise ValueError(f"Invalid baseline {str(path)!r}: missing or malformed {key!r}.")
    return data


def save_baseline(path, baseline: dict) -> Path:
    """Write ``baseline`` atomically, one line per (method, case) so diffs stay readable."""
    head = {k: v for k, v in baseline.items() if k != "values"}
    lines = ["{"]
    for key in sorted(head):
        value = head[key]
        if isinstance(value, dict) and value:
            items = sorted(value)
            lines.append(f"  {json.dumps(key)}: {{")
            for j, name in enumerate(items):
                item = json.dumps(value[name], sort_keys=True)
                lines.append(f"    {json.dumps(name)}: {item}{',' if j < len(items) - 1 else ''}")
            lines.append("  },")
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value, sort_keys=True)},")
    lines.append('  "values": {')
    labels = sorted(baseline["values"])
    for i, label in enumerate(labels):
        cases = baseline["values"][label]
        lines.append(f"    {json.dumps(label)}: {{")
        keys = sorted(cases)
        for j, key in enumerate(keys):
            row = json.dumps(cases[key], allow_nan=False)
            lines.append(f"      {json.dumps(key)}: {row}{',' if j < len(keys) - 1 else ''}")
        lines.append(f"    }}{',' if i < len(labels) - 1 else ''}")
    lines += ["  }", "}"]
    return atomic_write_text(path, "\n".join(lines) + "\n")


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
        A baseline (:func:`load_baseline` or :func:`baseline_from_table`).

    Returns
    -------
    pandas.DataFrame
        Columns ``method, case, metric, baseline, now, delta, tolerance, change``,
        one row per difference, empty when the table matches. ``change`` is
        "regression" or "improvement" (by the metric's direction) for a value that
        moved by more than its tolerance, "changed" for a value that became or
        stopped being NaN, "missing" / "extra" for a method, case or metric present
        only in the baseline / only in the table (``metric`` is "*" for a whole
        case, ``case`` is "*" for a whole method or metric).

    Examples
    --------
    >>> import pandas as pd
    >>> row = {"protocol": "default", "group": "g", "shape": "circle", "sweep": "none",
    ...        "sweep_value": 0.0, "degradation": "none", "level": 0.0, "seed": 0,
    ...        "method": "canny", "label": "canny", "f1": 0.5}
    >>> base = baseline_from_table(pd.DataFrame([row]))
    >>> compare(pd.DataFrame([{**row, "f1": 0.4}]), base)[["metric", "delta", "change"]]
      metric  delta      change
    0     f1   -0.1  regression
    """
    return _diff(_values(table), set(_metric_columns(table)), baseline)


def _diff(now: dict, now_metrics: set, baseline: dict) -> pd.DataFrame:
    """:func:`compare` on ``{label: {case: {metric: value}}}`` with metrics ``now_metrics``."""
    then = baseline["values"]
    tolerances = {
        m: float(spec.get("tolerance", DEFAULT_TOLERANCE))
        for m, spec in baseline["metrics"].items()
    }
    rows = []

    def add(method, case, metric, old, new, change, tolerance=math.nan):
        rows.append([method, case, metric, old, new, new - old, tolerance, change])

    for metric in sorted(set(tolerances) - now_metrics):
        add("*", "*", metric, math.nan, math.nan, "missing")
    for metric in sorted(now_metrics - set(tolerances)):
        add("*", "*", metric, math.nan, math.nan, "extra")
    shared = [m for m in tolerances if m in now_metrics]

    for label in sorted(set(then) | set(now)):
        if label not in now:
            add(label, "*", "*", math.nan, math.nan, "missing")
            continue
        if label not in then:
            add(label, "*", "*", math.nan, math.nan, "extra")
            continue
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
                new = float(new_row[metric])
                tol = tolerances[metric]
                if math.isnan(old) and math.isnan(new):
                    continue
                if math.isnan(old) or math.isnan(new):
                    add(label, key, metric, old, new, "changed", tol)
                elif abs(new - old) > tol:
                    change = _change(new - old, _direction(metric, baseline))
                    add(label, key, metric, old, new, change, tol)
    return pd.DataFrame(rows, columns=DIFF_COLUMNS)


def _fmt(value: float, spec: str) -> str:
    return "" if math.isnan(value) else format(value, spec)


def format_differences(diffs: pd.DataFrame, *, limit: int | None = None) -> str:
    """The differences as a fixed-width text table (every row unless ``limit``).

    Parameters
    ----------
    diffs : pandas.DataFrame
        The result of :func:`compare`.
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
    cells = [["method", "case", "metric", "baseline", "now", "delta", "change"]]
    for r in shown.itertuples(index=False):
        cells.append(
            [
                str(r.method),
                str(r.case),
                str(r.metric),
                _fmt(r.baseline, ".10g"),
                _fmt(r.now, ".10g"),
                _fmt(r.delta, "+.3g"),
                str(r.change),
            ]
        )
    widths = [max(len(row[i]) for row in cells) for i in range(len(cells[0]))]
    numeric = {3, 4, 5}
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
    if len(shown) < len(diffs):
        lines.append(f"... and {len(diffs) - len(shown)} more")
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
    diffs = _diff(new["values"], set(new["metrics"]), old)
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
