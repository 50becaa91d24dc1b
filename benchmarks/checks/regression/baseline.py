"""The baseline file of the metrics regression check: built from a table, read, written.

The baseline (``benchmarks/baseline/<profile>.json`` for a shipped profile, see
:func:`baseline_path`) holds every metric of every (method label, case) of a profile's
run, a tolerance per (method label, metric) by the rule of
:mod:`~benchmarks.checks.regression.tolerance`, and the CPU that made it.

Baseline format 2::

    {
      "format": 2,
      "profile": "quick",
      "profile_sha256": "...",
      "cpu": {"name": "AMD EPYC ...", "machine": "x86_64", "flags": [...], "class": "x86-avx2"},
      "tolerance_rule": {"rule": "...", "exact_tolerance": 1e-9, "floor": 1e-6, ...},
      "methods": {"<label>": {"method": "hed", "exact": false}, ...},
      "metrics": {"f1": {"higher_is_better": true, "unit": "fraction"}, ...},
      "tolerances": {"<label>": {"f1": 1e-6, ...}, ...},
      "spread": {"<label>": {"model": "...", "cpu": "x86-avx2", "date": "...",
                             "cases": 124, "variants": {"<variant>": {"f1": 0.0, ...}}}},
      "values": {"<label>": {"<case key>": {"f1": 0.61, ...}, ...}, ...}
    }

with case keys built by :func:`case_key`, e.g.
``default/shapes/rectangle/gaussian_noise=10/seed=0``. A format 1 file (one tolerance
per metric, no CPU) is read as format 2 with that tolerance for every method, and
marked ``"upgraded_from": 1``; ``--update-baseline`` rewrites it.

:func:`table_values` and :func:`metric_columns` read a results table the way the
baseline holds it; the comparison and the spread measurement use them too.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd

from bench_common.atomic import atomic_write_text
from bench_common.cpu import cpu_flags
from bench_common.naming import unknown_name_error
from bench_common.results import CASE_COLUMNS
from benchmarks.checks.regression.tolerance import (
    EXACT_TOLERANCE,
    is_exact,
    label_tolerances,
    tolerance_rule,
)
from benchmarks.metrics import get_metric
from benchmarks.running import provenance
from benchmarks.running.profiles import profile_names

__all__ = [
    "BASELINE_FORMAT",
    "EXCLUDED_COLUMNS",
    "KEY_COLUMNS",
    "baseline_from_table",
    "baseline_path",
    "case_key",
    "load_baseline",
    "metric_columns",
    "save_baseline",
    "table_values",
    "this_cpu",
]

BASELINE_FORMAT = 2

#: Columns that identify a case (with ``label``, the method); everything else but
#: :data:`EXCLUDED_COLUMNS` is a metric.
KEY_COLUMNS = tuple(c for c in CASE_COLUMNS if c not in ("method", "label"))

#: Columns never compared: ``time_s`` is wall time, ``method`` is implied by the label.
EXCLUDED_COLUMNS = ("time_s", "method", "label")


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


def metric_columns(table: pd.DataFrame) -> list[str]:
    """The metric columns of a results table: all but the :data:`KEY_COLUMNS` and
    :data:`EXCLUDED_COLUMNS`, in table order."""
    return [c for c in table.columns if c not in KEY_COLUMNS and c not in EXCLUDED_COLUMNS]


def table_values(table: pd.DataFrame) -> dict[str, dict[str, dict[str, float]]]:
    """``{label: {case key: {metric: value}}}`` of a results table; a metric that is NaN
    on a case (one that does not apply, such as the part recall of a flat shape) is left
    out of its entry, as JSON has no NaN."""
    if "label" not in table.columns:
        raise ValueError("Invalid table. Should have a 'label' column.")
    metrics = metric_columns(table)
    values: dict[str, dict[str, dict[str, float]]] = {}
    for row in table.to_dict("records"):
        key = case_key(row)
        cases = values.setdefault(str(row["label"]), {})
        if key in cases:
            raise ValueError(f"Invalid table: case {key!r} of {row['label']!r} appears twice.")
        cases[key] = {m: float(row[m]) for m in metrics if not math.isnan(float(row[m]))}
    return values


def _label_methods(table: pd.DataFrame) -> dict[str, str]:
    """``{label: registry name}`` of a results table."""
    if "method" not in table.columns:
        raise ValueError("Invalid table. Should have a 'method' column.")
    methods: dict[str, str] = {}
    for label, method in zip(table["label"], table["method"], strict=True):
        if methods.setdefault(str(label), str(method)) != str(method):
            raise ValueError(f"Invalid table: label {label!r} names two methods.")
    return methods


def this_cpu() -> dict:
    """This machine's CPU: ``name`` and :func:`bench_common.cpu.cpu_flags`."""
    return {"name": provenance.cpu_name(), **cpu_flags()}


def baseline_from_table(table: pd.DataFrame, *, metadata=None, previous=None, spread=None) -> dict:
    """The baseline of a results table, with the tolerances of the tolerance rule.

    Parameters
    ----------
    table : pandas.DataFrame
        A results table (``RunResult.table`` or ``results.csv``).
    metadata : dict, optional
        The run's ``metadata.json``: its profile name and hash are recorded, and its
        model fingerprints say which previous spreads still hold.
    previous : dict, optional
        The baseline being replaced: the spread it records for a label is kept when it
        was measured on the same model file (the fingerprint in ``metadata``).
    spread : dict, optional
        Spreads just measured
        (:func:`~benchmarks.checks.regression.spread.measure_spread`); they replace kept ones.

    Returns
    -------
    dict
        The baseline, ready for :func:`save_baseline`.
    """
    metadata = metadata or {}
    metric_names = metric_columns(table)
    methods = {
        label: {"method": name, "exact": is_exact(name)}
        for label, name in _label_methods(table).items()
    }
    models = metadata.get("provenance", {}).get("models", {})
    kept = {
        label: record
        for label, record in (previous or {}).get("spread", {}).items()
        if record.get("model") == models.get(label)
    }
    records = {
        label: record
        for label, record in {**kept, **(spread or {})}.items()
        if label in methods and not methods[label]["exact"]
    }
    return {
        "format": BASELINE_FORMAT,
        "profile": metadata.get("profile", {}).get("name"),
        "profile_sha256": metadata.get("profile_sha256"),
        "cpu": this_cpu(),
        "tolerance_rule": tolerance_rule(),
        "methods": methods,
        "metrics": {
            name: {
                "higher_is_better": get_metric(name).higher_is_better,
                "unit": get_metric(name).unit,
            }
            for name in metric_names
        },
        "tolerances": {
            label: label_tolerances(spec["exact"], metric_names, records.get(label))
            for label, spec in methods.items()
        },
        "spread": records,
        "values": table_values(table),
    }


def baseline_path(profile) -> Path:
    """The default baseline file of a profile, given as :func:`load_profile` takes it.

    A shipped profile's (a name) is committed in the source tree,
    ``benchmarks/baseline/<name>.json``. A profile file's lies beside it,
    ``<file stem>.baseline.json``: a custom profile never writes into the source tree,
    and the ``name`` inside a profile never becomes part of a path.

    Raises
    ------
    ValueError
        For a name that is neither a file nor a shipped profile.
    """
    here = Path(__file__).resolve().parents[2]  # benchmarks/: profiles/ and baseline/
    path = Path(profile)
    if path.is_file() and path.resolve().parent != here / "profiles":
        return path.with_name(f"{path.stem}.baseline.json")
    name = path.stem if path.is_file() else str(profile)
    names = profile_names()
    if name not in names:
        raise unknown_name_error("profile", name, names)
    return here / "baseline" / f"{name}.json"


def _upgrade(data: dict) -> dict:
    """A format 1 baseline as format 2: its per-metric tolerances for every method."""
    tolerances = {m: float(s.get("tolerance", EXACT_TOLERANCE)) for m, s in data["metrics"].items()}
    return {
        **data,
        "format": BASELINE_FORMAT,
        "upgraded_from": 1,
        "cpu": None,
        "tolerance_rule": {"rule": "format 1: one tolerance per metric, for every method"},
        "methods": {},
        "metrics": {
            m: {k: v for k, v in spec.items() if k != "tolerance"}
            for m, spec in data["metrics"].items()
        },
        "tolerances": {label: dict(tolerances) for label in data["values"]},
        "spread": {},
    }


def load_baseline(path) -> dict:
    """Read and check a baseline file (format 1 files are upgraded, see the module docstring).

    Raises
    ------
    ValueError
        If the file is missing, a directory, not JSON, or not a baseline of format 1 or 2.
    """
    path = Path(path)
    where = repr(str(path))
    if path.is_dir():
        raise ValueError(
            f"Invalid baseline {where}: a directory. Should be a baseline JSON file, "
            f"e.g. {str(path / 'quick.json')!r}."
        )
    if not path.is_file():
        raise ValueError(
            f"No baseline at {where}; create it with `csm-bench bench --update-baseline`."
        )
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except ValueError as exc:
        raise ValueError(f"Invalid baseline {where}: not valid JSON ({exc})") from None
    got = data.get("format") if isinstance(data, dict) else type(data).__name__
    if got not in (1, BASELINE_FORMAT):
        raise ValueError(f"Invalid baseline {where}. Should have format 1 or 2. Got: {got!r}")
    keys = (
        ("metrics", "values")
        if got == 1
        else ("metrics", "values", "methods", "tolerances", "spread")
    )
    for key in keys:
        if not isinstance(data.get(key), dict):
            raise ValueError(f"Invalid baseline {where}: missing or malformed {key!r}.")
    if got == 1:
        data = _upgrade(data)
    if not isinstance(data.get("cpu", {}), (dict, type(None))):
        raise ValueError(
            f"Invalid baseline {where}: 'cpu' should be an object. Got: {data['cpu']!r}"
        )
    for key in ("metrics", "methods", "spread"):
        for name, item in data.get(key, {}).items():
            if not isinstance(item, dict):
                raise ValueError(
                    f"Invalid baseline {where}: '{key}.{name}' should be an object. Got: {item!r}"
                )
            if key == "methods" and not isinstance(item.get("exact"), bool):
                raise ValueError(
                    f"Invalid baseline {where}: 'methods.{name}.exact' should be true or false. "
                    f"Got: {item.get('exact')!r}"
                )
    for label, cases in data["values"].items():
        tolerances = data["tolerances"].get(label)
        if not isinstance(tolerances, dict) or set(data["metrics"]) - set(tolerances):
            raise ValueError(
                f"Invalid baseline {where}: no tolerance of every metric for {label!r}."
            )
        for metric in data["metrics"]:
            _check_number_at(where, f"tolerances.{label}.{metric}", tolerances[metric], low=0)
        if not isinstance(cases, dict):
            raise ValueError(
                f"Invalid baseline {where}: 'values.{label}' should be an object. Got: {cases!r}"
            )
        for key, row in cases.items():
            if not isinstance(row, dict):
                raise ValueError(
                    f"Invalid baseline {where}: 'values.{label}.{key}' should be an object. "
                    f"Got: {row!r}"
                )
            for metric, value in row.items():
                _check_number_at(where, f"values.{label}.{key}.{metric}", value)
    return data


def _check_number_at(where: str, key: str, value, *, low=None) -> None:
    """A ValueError naming the baseline and ``key`` unless ``value`` is a number (>= ``low``).

    Values are finite (:func:`save_baseline` writes no NaN); a value the run left NaN
    would have been refused when the baseline was written.
    """
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or (low is not None and value < low):
        bound = "a finite number" if low is None else f"a finite number >= {low}"
        raise ValueError(f"Invalid baseline {where}: {key!r} should be {bound}. Got: {value!r}")


def save_baseline(path, baseline: dict) -> Path:
    """Write ``baseline`` atomically, one line per (method, case) so diffs stay readable."""
    head = {k: v for k, v in baseline.items() if k not in ("values", "upgraded_from")}
    lines = ["{"]
    for key in sorted(head):
        value = head[key]
        if isinstance(value, dict) and value:
            items = sorted(value)
            lines.append(f"  {json.dumps(key)}: {{")
            for j, name in enumerate(items):
                item = json.dumps(value[name], sort_keys=True, allow_nan=False)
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
