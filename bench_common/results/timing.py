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
        If the file cannot be read or holds neither form.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"Invalid timing file {str(path)!r}: {exc}") from None
    if isinstance(data, list):
        return data, None
    if isinstance(data, dict) and isinstance(data.get("rows"), list):
        return data["rows"], data.get("source")
    raise ValueError(
        f"Invalid timing file {str(path)!r}. Should hold {{'source': ..., 'rows': [...]}}. "
        f"Got: {type(data).__name__}"
    )
