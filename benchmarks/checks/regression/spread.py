"""The spread measurement of the metrics regression check, over the variants.

:func:`measure_spread` reruns a profile's methods that are not exact across CPUs under
each of :data:`~benchmarks.checks.regression.tolerance.SPREAD_VARIANTS` and records how
far each metric moves: the ``spread`` of the tolerance rule
(:mod:`~benchmarks.checks.regression.tolerance`). :func:`uncovered` lists the spreads
that a baseline's tolerances do not cover.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import math
import os
from pathlib import Path

import pandas as pd

from bench_common.cpu import cpu_flags
from benchmarks.checks.regression.baseline import table_values
from benchmarks.checks.regression.tolerance import SPREAD_VARIANTS, is_exact

__all__ = ["SPREAD_COLUMNS", "measure_spread", "uncovered"]

#: Columns of the table :func:`uncovered` returns.
SPREAD_COLUMNS = ["method", "metric", "variant", "spread", "tolerance"]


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
        ``{name: Variant}``; default
        :data:`~benchmarks.checks.regression.tolerance.SPREAD_VARIANTS`.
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
    expected = table_values(table[table["label"].isin(labels)])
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
        for label, deltas in _max_deltas(expected, table_values(run.table), variant=name).items():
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
