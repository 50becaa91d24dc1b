"""The results tables of a run: their columns, their files, and writing and reading them whole.

A results directory holds ``results.csv`` (one row per case and method: :data:`CASE_COLUMNS`,
then the metric columns and ``time_s``), ``tuning.csv`` (the tuned protocol's sweep:
the case columns, ``label`` and :data:`TUNING_COLUMNS`), optional tables beside them
(the walking sequences, :mod:`bench_common.results.sequences`), and ``metadata.json``
(:mod:`bench_common.results.metadata`), written last: its presence marks a complete run,
and it records each table's row count and SHA-256, by which the reader knows the tables
are the ones the run wrote, whole.
"""

from __future__ import annotations

import csv
import hashlib
import io
import warnings
from pathlib import Path

import pandas as pd

from bench_common.atomic import atomic_path, atomic_write_csv, atomic_write_json

from .metadata import METADATA_FILE, metric_bounds, read_metadata

__all__ = [
    "CASE_COLUMNS",
    "RESULTS_FILE",
    "RESULTS_FORMAT",
    "TUNING_COLUMNS",
    "TUNING_FILE",
    "read_results",
    "read_side_table",
    "write_results",
]

#: The columns that identify a row of ``results.csv`` (a case and a method label).
CASE_COLUMNS = [
    "protocol",
    "group",
    "shape",
    "sweep",
    "sweep_value",
    "degradation",
    "level",
    "seed",
    "method",
    "label",
]
#: The version of the rows' form (also part of the runner's cache keys).
RESULTS_FORMAT = 1

#: The columns of ``tuning.csv`` after the case columns: the setting's index in the
#: method's tuning space, its parameters (JSON) and its scores on the case.
TUNING_COLUMNS = ["setting", "params", "tol_precision", "tol_recall", "tol_f1"]

#: The tables' file names in a results directory.
RESULTS_FILE = "results.csv"
TUNING_FILE = "tuning.csv"


def write_results(
    out: Path,
    table: pd.DataFrame,
    tuning: pd.DataFrame,
    metadata: dict,
    *,
    sequences=None,
) -> dict:
    """Write the results files atomically (metadata last: its presence marks a complete run).

    Returns the metadata written: ``metadata`` with ``rows``, ``results_sha256`` and
    ``tuning_sha256``, the row count of ``results.csv`` and the SHA-256 of both tables,
    by which :func:`read_results` knows they are the ones the run wrote, whole. Each
    table of ``sequences`` (name -> table, :mod:`bench_common.results.sequences`) is
    written as ``<name>.csv``, its SHA-256 recorded as ``<name>_sha256``
    (:func:`read_side_table` reads it).
    """
    out = Path(out)
    results = atomic_write_csv(out / RESULTS_FILE, table)
    tuning_file = atomic_write_csv(out / TUNING_FILE, tuning)
    metadata = {
        **metadata,
        "rows": len(table),
        "results_sha256": hashlib.sha256(results.read_bytes()).hexdigest(),
        "tuning_sha256": hashlib.sha256(tuning_file.read_bytes()).hexdigest(),
    }
    for name, side in (sequences or {}).items():
        side_file = atomic_write_csv(out / f"{name}.csv", side)
        metadata[f"{name}_sha256"] = hashlib.sha256(side_file.read_bytes()).hexdigest()
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        pass
    else:
        # Through a file object: pyarrow refuses a file name that is not valid UTF-8.
        with atomic_path(out / "results.parquet") as tmp, open(tmp, "wb") as fh:
            table.to_parquet(fh, index=False)
    atomic_write_json(out / METADATA_FILE, metadata)
    return metadata


def _read_csv(path: Path, data: bytes) -> pd.DataFrame:
    try:
        return pd.read_csv(io.BytesIO(data))
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ValueError(
            f"Invalid {path.name} {str(path)!r}: not a readable CSV table: {exc}"
        ) from None


def _table_bytes(path: Path) -> bytes:
    """The bytes of a table a run wrote, or a ValueError naming it and how to rewrite it."""
    try:
        return path.read_bytes()
    except OSError as exc:
        problem = "missing" if isinstance(exc, FileNotFoundError) else exc.strerror or str(exc)
        raise ValueError(
            f"Invalid results directory {str(path.parent)!r}: {path.name} is {problem} "
            f"({str(path)!r}); rerun `csm-bench run` into this directory (with the same "
            "profile) to rewrite it from its cache"
        ) from None


def _check_digest(path: Path, data: bytes, recorded: str) -> None:
    """A ValueError naming ``path`` unless ``data`` (its bytes) has the recorded SHA-256."""
    if hashlib.sha256(data).hexdigest() != recorded:
        raise ValueError(
            f"Invalid {path.name} {str(path)!r}: its SHA-256 differs from the one "
            "metadata.json records: it was changed after the run; rerun `csm-bench run` into "
            "this directory to rewrite it from its cache"
        )


def _metadata_of(out: Path) -> dict:
    meta_path = out / METADATA_FILE
    if not meta_path.is_file():
        raise ValueError(f"Not a results directory (no metadata.json): {str(out)!r}")
    return read_metadata(meta_path)


#: The case columns holding numbers (the others hold names).
_NUMERIC_CASE_COLUMNS = ("sweep_value", "level", "seed")


def _check_rows(path: Path, data: bytes, table: pd.DataFrame) -> None:
    """A ValueError naming ``path``, the row and the column unless every row of ``table``
    (parsed from ``data``) has a cell per column, every case column a value, and every
    other column (the metrics and ``time_s``) numbers or empty cells."""
    columns = list(table.columns)

    def bad(i: int, column: str, problem: str) -> ValueError:
        return ValueError(
            f"Invalid {path.name} {str(path)!r}: row {i} (line {i + 2}), column {column!r}: "
            f"{problem}; rerun `csm-bench run` into this directory to rewrite it from its cache"
        )

    reader = csv.reader(io.StringIO(data.decode("utf-8")))
    next(reader, None)  # the header
    for i, fields in enumerate(reader):
        if len(fields) < len(columns):
            raise bad(i, columns[len(fields)], f"missing (the row has {len(fields)} cells)")
    for column in columns:
        values = table[column]
        if column in CASE_COLUMNS:
            empty = values.isna()
            if empty.any():
                raise bad(int(empty.to_numpy().argmax()), column, "empty")
        if column not in CASE_COLUMNS or column in _NUMERIC_CASE_COLUMNS:
            if pd.api.types.is_numeric_dtype(values) and not pd.api.types.is_bool_dtype(values):
                continue
            wrong = pd.to_numeric(values, errors="coerce").isna() & values.notna()
            i = int(wrong.to_numpy().argmax())
            raise bad(i, column, f"not a number: {values.iloc[i]!r}")


def _check_metrics(path: Path, table: pd.DataFrame, metadata: dict) -> None:
    """A ValueError unless each metric column of ``table`` (``results.csv`` at ``path``) has
    a record in ``metadata["metrics"]`` and its values are within the bounds it reads by
    (:func:`~bench_common.results.metadata.metric_bounds`).

    Records are required when the metadata records some metric or the format of the rows
    (:data:`RESULTS_FORMAT`, which every run records); a directory with neither (written
    before either was recorded, or a hand-made one) is not checked for them."""
    metrics = metadata.get("metrics")
    names = [c for c in table.columns if c not in CASE_COLUMNS and c != "time_s"]
    if metrics or metadata.get("format") == RESULTS_FORMAT:
        unknown = [name for name in names if name not in (metrics or {})]
        if unknown:
            raise ValueError(
                f"Invalid {METADATA_FILE} {str(path.parent / METADATA_FILE)!r}: no record in "
                f"'metrics' of the metric {unknown[0]!r} (a column of {path.name}; all "
                f"unrecorded: {', '.join(unknown)}); rerun `csm-bench run` into this "
                "directory to rewrite it"
            )
    for name, (low, high) in metric_bounds(metadata).items():
        if name not in table.columns:
            continue
        values = table[name]
        outside = (values < low) | (values > high)
        if outside.any():
            i = int(outside.to_numpy().argmax())
            value = values.iloc[i]
            bound = f"low bound {low:g}" if value < low else f"high bound {high:g}"
            raise ValueError(
                f"Invalid {path.name} {str(path)!r}: row {i} (line {i + 2}), metric {name!r}: "
                f"{float(value)!r} is outside its {bound} (metrics.{name}.bounds [{low:g}, {high:g}] "
                f"in {METADATA_FILE}, or its unit's)"
            )


def read_results(out) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """Load ``results.csv``, ``tuning.csv`` and ``metadata.json`` from a results directory.

    ``results.csv`` must have the row count and the SHA-256 that ``metadata.json``
    records. A directory written before the hash was recorded is read with a
    ``UserWarning``, its table checked by the row count alone.

    Raises
    ------
    ValueError
        No ``metadata.json``; ``metadata.json`` not JSON, or a key of the wrong type
        (the message names the file and the key); ``results.csv`` or ``tuning.csv``
        missing or unreadable (the message names the file and how to rewrite it), not a
        CSV table, or not the table the run wrote (truncated, edited or from another run);
        a row of ``results.csv`` with a missing or empty case cell, or a metric that is not
        a number (the message names the file, the row and the column, checked whether or
        not a SHA-256 is recorded); a metric column without a record in ``metadata.json``
        (when it records some metric or ``format``), or a value outside the metric's
        bounds (the message names the metric, the bound and the value).
    """
    out = Path(out)
    metadata = _metadata_of(out)
    results_path = out / RESULTS_FILE
    data = _table_bytes(results_path)  # hashed and parsed once: both see the same bytes
    table = _read_csv(results_path, data)
    if len(table) != metadata["rows"]:
        raise ValueError(
            f"Invalid results.csv {str(results_path)!r}: {len(table)} rows, but metadata.json "
            f"records {metadata['rows']}: the table is truncated or was edited; rerun "
            "`csm-bench run` into this directory to rewrite it from its cache"
        )
    recorded = metadata.get("results_sha256")
    if recorded is None:
        warnings.warn(
            f"{str(out / METADATA_FILE)!r} records no results_sha256 (written by an older "
            "csm-bench): results.csv is checked by its row count only",
            UserWarning,
            stacklevel=2,
        )
    else:
        _check_digest(results_path, data, recorded)
    _check_rows(results_path, data, table)
    _check_metrics(results_path, table, metadata)
    tuning_path = out / TUNING_FILE
    tuning_data = _table_bytes(tuning_path)
    if "tuning_sha256" in metadata:  # recorded since the tuning table is checked too
        _check_digest(tuning_path, tuning_data, metadata["tuning_sha256"])
    tuning = _read_csv(tuning_path, tuning_data) if len(tuning_data) > 1 else pd.DataFrame()
    return table, tuning, metadata


def read_side_table(out, name: str) -> pd.DataFrame | None:
    """A table a run wrote beside ``results.csv`` (``sequences.csv``: ``name="sequences"``), checked
    against the SHA-256 ``metadata.json`` records for it (``<name>_sha256``).

    Returns None when the metadata records none (the run had nothing to write there; a
    file without a record is another run's and is not read).

    Raises
    ------
    ValueError
        No ``metadata.json``, the file missing although recorded, not a CSV table, or not
        the one the run wrote.
    """
    out = Path(out)
    recorded = _metadata_of(out).get(f"{name}_sha256")
    if recorded is None:
        return None
    path = out / f"{name}.csv"
    if not path.is_file():
        raise ValueError(
            f"Missing {path.name} {str(path)!r}: metadata.json records it; rerun `csm-bench "
            "run` into this directory to rewrite it from its cache"
        )
    data = path.read_bytes()
    _check_digest(path, data, recorded)
    return _read_csv(path, data)
