"""The files of ``csm-bench fit-paper --out DIR`` in a results directory, and reading them back.

``fit_paper_conditions.csv`` holds every condition of the grid: a column per key of
:data:`CONDITION_KEYS`, its numbers (cells reproduced, error sum) and a column per cell of
the fit; ``fit_paper.json`` the best condition, its cells against the paper's, the CSM fit, and
the record of the conditions table (its row count and SHA-256), by which a reader knows the
table is the one the fit wrote. The readers return ``(None, problem)`` for a file a report
cannot use, so that the report says what is wrong instead of failing.
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["CONDITIONS_CSV", "CONDITION_KEYS", "FIT_JSON", "read_conditions", "read_fit"]

#: The files' names in a results directory.
FIT_JSON = "fit_paper.json"
CONDITIONS_CSV = "fit_paper_conditions.csv"
#: The keys of a condition of the grid (columns of the conditions table).
CONDITION_KEYS = ("contour", "size", "noise_sigma", "sobel_thinning")

#: What a report reads of ``fit_paper.json``: top-level keys, and keys of ``best``,
#: of each of its cells and of ``conditions_csv`` (the record of the conditions table).
_FIT_KEYS = ("best", "tolerance", "relative_tolerance", "rule", "strict_rule", "conditions_csv")
_BEST_KEYS = ("label", "reproduced", "reproduced_strict", "cells_compared", "cells")
_CELL_KEYS = ("shape", "method", "metric", "ours", "paper", "within", "within_relative")
_CSV_KEYS = ("rows", "sha256")
#: Columns of ``fit_paper_conditions.csv`` besides one per cell of the fit (numbers).
_NUMBER_COLUMNS = (
    "index",
    "size",
    "noise_sigma",
    "reproduced",
    "reproduced_strict",
    "abs_error_sum",
)
_CONDITION_COLUMNS = ("index", *CONDITION_KEYS, *_NUMBER_COLUMNS[1:])


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def read_fit(path: Path) -> tuple[dict | None, str]:
    """``fit_paper.json``, or None and what is wrong with it (a file of an older
    csm-bench, or not one of ``fit-paper``'s)."""
    try:
        fit = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        return None, f"not JSON ({exc})"
    missing = [k for k in _FIT_KEYS if not isinstance(fit, dict) or k not in fit]
    if not missing:
        missing = [f"best.{k}" for k in _BEST_KEYS if k not in (fit["best"] or {})]
    if not missing:
        record = fit["conditions_csv"] if isinstance(fit["conditions_csv"], dict) else {}
        missing = [f"conditions_csv.{k}" for k in _CSV_KEYS if k not in record]
    if missing:
        return None, f"no {', '.join(missing)} (written by an older csm-bench?)"
    for key in ("tolerance", "relative_tolerance"):
        if not _is_number(fit[key]):
            return None, f"{key} should be a number. Got: {fit[key]!r}"
    cells = fit["best"]["cells"]
    if not isinstance(cells, list) or not cells:
        return None, f"best.cells should be a non-empty list. Got: {cells!r}"
    for i, cell in enumerate(cells):
        if (
            not isinstance(cell, dict)
            or any(k not in cell for k in _CELL_KEYS)
            or not all(isinstance(cell[k], str) for k in ("shape", "method", "metric"))
        ):
            return (
                None,
                f"best.cells[{i}] should have the keys {', '.join(_CELL_KEYS)}. Got: {cell!r}",
            )
    record = fit["conditions_csv"]
    if isinstance(record["rows"], bool) or not isinstance(record["rows"], int):
        return None, f"conditions_csv.rows should be an integer. Got: {record['rows']!r}"
    return fit, ""


def read_conditions(path: Path, fit: dict) -> tuple[pd.DataFrame | None, str]:
    """``fit_paper_conditions.csv``, or None and what is wrong with it: missing, not a CSV
    table, without a column the section reads, a cell not a finite number, or not the
    table ``fit_paper.json`` records (``conditions_csv``: its row count and SHA-256)."""
    record = fit["conditions_csv"]
    try:
        data = path.read_bytes()
    except OSError as exc:
        return None, "it is missing" if isinstance(exc, FileNotFoundError) else str(exc)
    try:
        conditions = pd.read_csv(io.BytesIO(data))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        return None, f"not a CSV table ({exc})"
    cells = fit["best"]["cells"]
    values = list(dict.fromkeys("_".join((c["shape"], c["method"], c["metric"])) for c in cells))
    missing = [c for c in (*_CONDITION_COLUMNS, *values) if c not in conditions.columns]
    if missing:
        return None, f"no column {', '.join(map(repr, missing))}"
    if conditions.empty:
        return None, "no rows"
    if len(conditions) != record["rows"]:
        return None, (
            f"{len(conditions)} rows, but {FIT_JSON} records {record['rows']} "
            "(conditions_csv.rows): the table is truncated, edited or from another fit"
        )
    for column in (*values, *_NUMBER_COLUMNS):
        numbers = pd.to_numeric(conditions[column], errors="coerce")
        bad = ~np.isfinite(numbers.to_numpy(dtype=float))
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            return None, (
                f"column {column!r} should hold finite numbers. Got: "
                f"{conditions[column].tolist()[row]!r} (row {row + 1})"
            )
    digest = hashlib.sha256(data).hexdigest()
    if digest != record["sha256"]:
        return None, (
            f"its SHA-256 is {digest}, but {FIT_JSON} records {record['sha256']!r} "
            "(conditions_csv.sha256): the table was edited or comes from another fit"
        )
    return conditions, ""
