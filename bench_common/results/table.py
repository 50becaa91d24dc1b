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

import hashlib
import io
import warnings
from pathlib import Path

import pandas as pd

from bench_common.atomic import atomic_path, atomic_write_csv, atomic_write_json

from .metadata import METADATA_FILE, read_metadata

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
        CSV table, or not the table the run wrote (truncated, edited or from another run).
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
