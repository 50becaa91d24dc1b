"""The metrics regression check: a results table against a committed baseline.

The baseline (``benchmarks/baseline/<profile>.json`` for a shipped profile) holds every
metric of every (method label, case) of a profile's run, a tolerance per (method label,
metric), and the CPU that made it. :func:`compare` lists every value that moved beyond
its tolerance, and every case, method or metric present on one side only. Improvements
fail like regressions (they must be accepted on purpose, with ``csm-bench bench
--update-baseline``), but are labelled as such. ``time_s`` is wall time and is never
compared.

Tolerance rule
--------------
Development and CI machines are not always the same CPU model, so a tolerance must
cover what changes from one x86-64 CPU to another, and nothing more:

- methods that are exact across CPUs (the detector class says so with
  ``deterministic_across_cpus``: CSM, Sobel and Canny, integer or float64
  arithmetic) get :data:`EXACT_TOLERANCE`, 1e-9, for every metric: nothing but float
  formatting;
- the others (ONNX models, whose kernels onnxruntime's MLAS picks by instruction set)
  get ``max(MODEL_FLOOR, SAFETY_FACTOR * spread)`` per metric, where ``spread`` is the
  largest |change| of that metric over every case of the profile when the model runs
  again under each of :data:`SPREAD_VARIANTS`. Each variant changes the order in which
  float sums are taken, as another CPU's kernels do; :func:`measure_spread` runs them
  (``csm-bench bench --update-baseline --measure-spread``) and records the result in
  the baseline with the model's fingerprint. An update without ``--measure-spread``
  keeps a spread measured on the same model file and drops it otherwise.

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
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import json
import math
import os
from pathlib import Path

import pandas as pd

from baselines.onnx_model import OPTIMIZATION_VARIABLE
from baselines.registry import detector_class
from bench_common.atomic import atomic_write_text
from bench_common.cpu import cpu_flags
from bench_common.naming import unknown_name_error
from bench_common.results import CASE_COLUMNS
from benchmarks.metrics import METRICS, get_metric
from benchmarks.running import provenance
from benchmarks.running.profiles import profile_names

__all__ = [
    "BASELINE_FORMAT",
    "EXACT_TOLERANCE",
    "EXCLUDED_COLUMNS",
    "KEY_COLUMNS",
    "MODEL_FLOOR",
    "SAFETY_FACTOR",
    "SPREAD_VARIANTS",
    "Variant",
    "baseline_from_table",
    "baseline_path",
    "case_key",
    "compare",
    "describe_tolerances",
    "format_cpu",
    "format_cpus",
    "format_differences",
    "format_spread",
    "is_exact",
    "load_baseline",
    "measure_spread",
    "save_baseline",
    "summarize_update",
    "this_cpu",
    "uncovered",
]

BASELINE_FORMAT = 2

#: Tolerance of every metric of a method that is exact across CPUs: float formatting only.
EXACT_TOLERANCE = 1e-9
#: Smallest tolerance of a method that is not (float32 arithmetic in its model).
MODEL_FLOOR = 1e-6
#: Tolerance = this many times the measured spread (a few variants sample the orders
#: another CPU may sum in; another CPU's order may move a metric somewhat further).
SAFETY_FACTOR = 2.0


@dataclasses.dataclass(frozen=True)
class Variant:
    """A rerun of the CPU-dependent methods that changes how their float sums are taken.

    Attributes
    ----------
    description : str
        What it changes and why that is what another CPU changes.
    environment : dict
        Environment variables set while it runs.
    params : dict
        Detector parameters it overrides.
    """

    description: str
    environment: dict = dataclasses.field(default_factory=dict)
    params: dict = dataclasses.field(default_factory=dict)


#: The variants :func:`measure_spread` runs. onnxruntime cannot be made to pick another
#: CPU's kernels, but what those kernels change is the order of float sums: MLAS's NCHWc
#: convolutions block the input channels by a size it picks by instruction set (8 with
#: AVX2, 16 with AVX512), and its thread partition could cut the sums elsewhere.
SPREAD_VARIANTS = {
    "optimization=extended": Variant(
        "onnxruntime graph optimisation 'extended': every fusion of the default 'all' "
        "(the quantised operators' too) but the NCHWc layout, so the float convolutions "
        "run as im2col and GEMM and sum in another order",
        environment={OPTIMIZATION_VARIABLE: "extended"},
    ),
    "threads=2": Variant(
        "2 intra-op threads instead of 1: MLAS partitions each operator's work in two",
        params={"threads": 2},
    ),
}

#: Columns that identify a case (with ``label``, the method); everything else but
#: :data:`EXCLUDED_COLUMNS` is a metric.
KEY_COLUMNS = tuple(c for c in CASE_COLUMNS if c not in ("method", "label"))

#: Columns never compared: ``time_s`` is wall time, ``method`` is implied by the label.
EXCLUDED_COLUMNS = ("time_s", "method", "label")

#: Columns of the table :func:`compare` returns.
DIFF_COLUMNS = ["method", "case", "metric", "baseline", "now", "delta", "tolerance", "change"]

#: Columns of the table :func:`uncovered` returns.
SPREAD_COLUMNS = ["method", "metric", "variant", "spread", "tolerance"]

_RULE = (
    "per (method label, metric): EXACT_TOLERANCE for methods whose detector is "
    "deterministic_across_cpus, else max(floor, safety_factor x spread), spread = the "
    "largest |change| of the metric over every case of the profile between the normal "
    "run and each variant (a spread of 0 when none was measured)"
)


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
    """``{label: {case key: {metric: value}}}`` of a results table; a metric that is NaN
    on a case (one that does not apply, such as the part recall of a flat shape) is left
    out of its entry, as JSON has no NaN."""
    if "label" not in table.columns:
        raise ValueError("Invalid table. Should have a 'label' column.")
    metrics = _metric_columns(table)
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


def is_exact(method: str) -> bool:
    """Whether the registered ``method`` gives the same maps on every x86-64 CPU."""
    return bool(detector_class(method).deterministic_across_cpus)


def this_cpu() -> dict:
    """This machine's CPU: ``name`` and :func:`bench_common.cpu.cpu_flags`."""
    return {"name": provenance.cpu_name(), **cpu_flags()}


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


def _tolerances(exact: bool, metrics, record: dict | None) -> dict[str, float]:
    """The tolerance rule (module docstring) for one method label."""
    if exact:
        return {m: EXACT_TOLERANCE for m in metrics}
    runs = list((record or {}).get("variants", {}).values())
    return {
        m: max(MODEL_FLOOR, SAFETY_FACTOR * max((r.get(m, 0.0) for r in runs), default=0.0))
        for m in metrics
    }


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
        Spreads just measured (:func:`measure_spread`); they replace kept ones.

    Returns
    -------
    dict
        The baseline, ready for :func:`save_baseline`.
    """
    metadata = metadata or {}
    metric_names = _metric_columns(table)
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
        "tolerance_rule": {
            "rule": _RULE,
            "exact_tolerance": EXACT_TOLERANCE,
            "floor": MODEL_FLOOR,
            "safety_factor": SAFETY_FACTOR,
            "variants": {name: v.description for name, v in SPREAD_VARIANTS.items()},
            "command": "csm-bench bench --profile PROFILE --update-baseline --measure-spread",
        },
        "methods": methods,
        "metrics": {
            name: {
                "higher_is_better": get_metric(name).higher_is_better,
                "unit": get_metric(name).unit,
            }
            for name in metric_names
        },
        "tolerances": {
            label: _tolerances(spec["exact"], metric_names, records.get(label))
            for label, spec in methods.items()
        },
        "spread": records,
        "values": _values(table),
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
    here = Path(__file__).resolve().parents[1]  # benchmarks/: profiles/ and baseline/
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


@contextlib.contextmanager
def _environment(variables: dict):
    """Set environment ``variables`` for the duration of the block, then restore them."""
    saved = {name: os.environ.get(name) for name in variables}
    os.environ.update({name: str(value) for name, value in variables.items()})
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _max_deltas(reference: dict, now: dict, *, variant: str) -> dict[str, dict[str, float]]:
    """``{label: {metric: max |now - reference|}}`` over every case of ``reference``."""
    out: dict[str, dict[str, float]] = {}
    for label, cases in reference.items():
        got = now.get(label, {})
        if set(got) != set(cases):
            raise ValueError(
                f"Invalid spread measurement: variant {variant!r} of {label!r} ran other "
                "cases than the reference run."
            )
        worst = out.setdefault(label, {})
        for key, row in cases.items():
            for metric, old in row.items():
                new = got[key].get(metric, math.nan)
                if math.isnan(old) != math.isnan(new):
                    raise ValueError(
                        f"Invalid spread measurement: {metric} of {label!r} on {key} is NaN "
                        f"in one run only (variant {variant!r}); no tolerance covers that."
                    )
                delta = 0.0 if math.isnan(old) else abs(new - old)
                worst[metric] = max(worst.get(metric, 0.0), delta)
    return out


def measure_spread(profile, reference, out, *, workers=None, variants=None, progress=False) -> dict:
    """How far the metrics of the CPU-dependent methods move when float sums reorder.

    Runs ``profile``'s methods that are not exact across CPUs (ONNX models) again under
    each variant, into ``out/<variant>`` (each with its own results cache, so a rerun
    is cheap), and compares every metric of every case with ``reference``.

    Parameters
    ----------
    profile : benchmarks.running.profiles.Profile
        The profile of the reference run.
    reference : benchmarks.running.runner.RunResult
        The normal run of ``profile`` (its table and metadata).
    out : path-like
        Folder of the variant runs.
    workers : int, optional
        Worker processes of each variant run (default: all cores).
    variants : dict, optional
        ``{name: Variant}``; default :data:`SPREAD_VARIANTS`.
    progress : bool, optional
        Show each run's progress bar.

    Returns
    -------
    dict
        ``{label: {"model", "cpu", "date", "cases", "variants": {name: {metric:
        max |change|}}}}``, empty for a profile whose methods are all exact.

    Raises
    ------
    ValueError
        When ``reference`` has no rows of such a method, or a variant changes which
        cases ran or makes a metric NaN on one side only.
    """
    from benchmarks.running.executor import LocalExecutor
    from benchmarks.running.runner import run_profile

    variants = SPREAD_VARIANTS if variants is None else variants
    methods = tuple(m for m in profile.methods if not is_exact(m.name))
    labels = {m.label for m in methods}
    table = reference.table
    expected = _values(table[table["label"].isin(labels)])
    if labels - set(expected):
        missing = ", ".join(sorted(labels - set(expected)))
        raise ValueError(f"Invalid reference run: no rows of {missing}.")
    measured: dict[str, dict] = {label: {} for label in labels}
    for name, variant in variants.items():
        specs = tuple(
            dataclasses.replace(m, params={**m.params, **variant.params}) for m in methods
        )
        with _environment(variant.environment), LocalExecutor(workers=workers) as executor:
            run = run_profile(
                dataclasses.replace(profile, methods=specs),
                Path(out) / name,
                executor=executor,
                progress=progress,
                save_maps=False,
            )
        for label, deltas in _max_deltas(expected, _values(run.table), variant=name).items():
            measured[label][name] = deltas
    models = reference.metadata.get("provenance", {}).get("models", {})
    common = {
        "cpu": cpu_flags()["class"],
        "date": _dt.datetime.now(_dt.timezone.utc).date().isoformat(),
    }
    return {
        label: {
            "model": models.get(label),
            **common,
            "cases": len(expected[label]),
            "variants": measured[label],
        }
        for label in sorted(labels)
    }


def uncovered(spread: dict, baseline: dict) -> pd.DataFrame:
    """The measured spreads that a baseline's tolerances do not cover.

    Parameters
    ----------
    spread : dict
        :func:`measure_spread`'s result.
    baseline : dict
        A baseline.

    Returns
    -------
    pandas.DataFrame
        Columns ``method, metric, variant, spread, tolerance``: one row per (label,
        metric, variant) whose spread exceeds the tolerance (or that has none), empty
        when every tolerance covers its spread.
    """
    rows = []
    for label, record in sorted(spread.items()):
        tolerances = baseline["tolerances"].get(label, {})
        for variant, deltas in sorted(record["variants"].items()):
            for metric, value in sorted(deltas.items()):
                tolerance = float(tolerances.get(metric, math.nan))
                if not value <= tolerance:
                    rows.append([label, metric, variant, value, tolerance])
    return pd.DataFrame(rows, columns=SPREAD_COLUMNS)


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
