"""The metrics regression check: a results table against a committed baseline.

The baseline (``benchmarks/baseline/<profile>.json`` for a shipped profile) holds every
metric of every (method label, case) of a profile's run, a tolerance per (method label,
metric), and the CPU that made it. :func:`compare` lists every value that moved beyond
its tolerance, and every case, method or metric present on one side only. Improvements
fail like regressions (they must be accepted on purpose, with ``csm-bench bench
--update-baseline``), but are labelled as such. ``time_s`` is wall time and is never
compared.

One module per job, their public names re-exported here:

``tolerance``
    the tolerance rule: which methods are exact across CPUs, the constants, and the
    variants that sample another CPU's order of float sums;
``baseline``
    the baseline file: built from a results table, its path, read (format 1 upgraded),
    checked and written; the case keys;
``compare``
    the differences between a results table and a baseline;
``spread``
    the measurement of the spread of the CPU-dependent methods over the variants, and
    the spreads a baseline does not cover;
``formatting``
    the text printed: tables of differences and spreads, CPUs, tolerances, the summary of
    a baseline update.
"""

from benchmarks.checks.regression.baseline import (
    BASELINE_FORMAT,
    EXCLUDED_COLUMNS,
    KEY_COLUMNS,
    baseline_from_table,
    baseline_path,
    case_key,
    load_baseline,
    save_baseline,
    this_cpu,
)
from benchmarks.checks.regression.compare import DIFF_COLUMNS, compare
from benchmarks.checks.regression.formatting import (
    describe_tolerances,
    format_cpu,
    format_cpus,
    format_differences,
    format_spread,
    summarize_update,
)
from benchmarks.checks.regression.spread import SPREAD_COLUMNS, measure_spread, uncovered
from benchmarks.checks.regression.tolerance import (
    EXACT_TOLERANCE,
    MODEL_FLOOR,
    SAFETY_FACTOR,
    SPREAD_VARIANTS,
    Variant,
    is_exact,
)

__all__ = [
    "BASELINE_FORMAT",
    "DIFF_COLUMNS",
    "EXACT_TOLERANCE",
    "EXCLUDED_COLUMNS",
    "KEY_COLUMNS",
    "MODEL_FLOOR",
    "SAFETY_FACTOR",
    "SPREAD_COLUMNS",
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
