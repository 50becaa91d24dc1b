"""``timing.json``: the timing benchmarks' table in a results directory.

:mod:`benchmarks.checks.timing` builds the rows from pytest-benchmark JSON and writes them here;
the report reads them back.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from bench_common.atomic import atomic_write_text

__all__ = ["REFERENCE", "SOBEL", "TIMING_FILE", "read_timing", "write_timing"]

#: The file's name in a results directory.
TIMING_FILE = "timing.json"

#: The ``method`` of the two references every time is divided by: single-threaded
#: ``cv2.Canny`` (thresholds 100, 200) and ``cv2.Sobel`` dx plus dy (two CV_16S calls,
#: 3x3) on the same frame. Names of rows of the file, so the reader knows them too.
REFERENCE = "cv2.Canny"
SOBEL = "cv2.Sobel dx+dy"


def write_timing(rows: list[dict], out, *, source: dict | None = None) -> Path:
    """Write ``timing.json`` into the results directory ``out``.

    The file holds ``{"source": source, "rows": rows}``: ``source`` as given by
    :func:`benchmarks.checks.timing.timing_source` (None if unknown), and the rows NaN-free,
    each with those of :func:`benchmarks.checks.timing.timing_table`.
    """
    clean = [
        {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
        for r in rows
    ]
    # Key order kept (not sorted): the report shows the columns in this order.
    text = json.dumps({"source": source, "rows": clean}, indent=2, allow_nan=False)
    return atomic_write_text(Path(out) / TIMING_FILE, text + "\n")


def read_timing(path) -> tuple[list[dict], dict | None]:
    """The rows and source of a ``timing.json``; an older file (a bare list of rows)
    has no source (None).

    Raises
    ------
    ValueError
        If the file cannot be read or holds neither form, or a row is not an object with
        ``method`` (a string) and ``time_s`` (a finite number), or its ``size`` or ``frame``
        is not a string: the message names the file, the row and the field.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"Invalid timing file {str(path)!r}: {exc}") from None
    if isinstance(data, list):
        rows, source = data, None
    elif isinstance(data, dict) and isinstance(data.get("rows"), list):
        rows, source = data["rows"], data.get("source")
    else:
        raise ValueError(
            f"Invalid timing file {str(path)!r}. Should hold {{'source': ..., 'rows': [...]}}. "
            f"Got: {type(data).__name__}"
        )
    if source is not None and not isinstance(source, dict):
        raise ValueError(
            f"Invalid timing file {str(path)!r}: 'source' should be an object or null. "
            f"Got: {source!r}"
        )
    for i, row in enumerate(rows):
        _check_row(path, i, row)
    return rows, source


#: The fields of a row of ``timing.json`` (:func:`benchmarks.checks.timing.timing_table`)
#: with their types: ``method`` and ``time_s`` in every row, ``size`` and ``frame`` where
#: recorded (not in the oldest files); the others (quartiles, rounds, ratios) are not read.
_ROW_FIELDS = {"method": str, "time_s": float, "size": str, "frame": str}
_REQUIRED_FIELDS = ("method", "time_s")


def _check_row(path: Path, index: int, row) -> None:
    """A ValueError naming ``path``, the row and the field unless ``row`` is a timing row:
    an object with :data:`_REQUIRED_FIELDS`, each field of :data:`_ROW_FIELDS` of its type
    (``time_s`` a finite number)."""
    where = f"Invalid timing file {str(path)!r}: row {index}"
    if not isinstance(row, dict):
        raise ValueError(f"{where} should be an object. Got: {row!r}")
    for field, kind in _ROW_FIELDS.items():
        if field not in row:
            if field in _REQUIRED_FIELDS:
                raise ValueError(f"{where} lacks the field {field!r}. Got: {row!r}")
            continue
        value = row[field]
        if kind is float:
            ok = (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
            )
            expected = "a finite number"
        else:
            ok, expected = isinstance(value, kind), "a string"
        if not ok:
            raise ValueError(f"{where}: field {field!r} should be {expected}. Got: {value!r}")
