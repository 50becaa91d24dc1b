"""The walking sequences' two tables in a results directory, and reading them back.

:func:`benchmarks.running.sequence_runner.run_sequences` scores every method on every walking
sequence; the run writes two tables beside ``results.csv``
(:func:`bench_common.results.write_results`, their SHA-256 in ``metadata.json``):

``sequences.csv``
    :data:`LEAD_COLUMNS` then :data:`FRAME_COLUMNS`, one row per method, case and frame;
``sequence_parts.csv``
    :data:`LEAD_COLUMNS` then :data:`PART_COLUMNS`, one row per method, case and part of
    the obstacle (``critical`` marks the obstacle's critical part).

:func:`frame_table` and :func:`part_table` give a table of records its dtypes, for the
writer and for :func:`read_sequences` alike.
"""

from __future__ import annotations

import pandas as pd

from .table import read_side_table

__all__ = [
    "FRAMES_TABLE",
    "FRAME_COLUMNS",
    "LEAD_COLUMNS",
    "PARTS_TABLE",
    "PART_COLUMNS",
    "UNFLOODED",
    "frame_table",
    "lead_typed",
    "part_table",
    "read_sequences",
]

#: The names of the two tables (``<name>.csv``, ``<name>_sha256`` in metadata.json).
FRAMES_TABLE = "sequences"
PARTS_TABLE = "sequence_parts"
#: The columns before the scores in both tables (``method`` is the method's label).
LEAD_COLUMNS = ["method", "obstacle", "seed", "degradation", "level"]
#: The columns of the per-frame table, in order.
FRAME_COLUMNS = [
    "frame",
    "time_s",
    "distance_m",
    "tol_precision",
    "tol_recall",
    "tol_f1",
    "part_recall",
    "flicker",
    "ground_false_rate",
]
#: The suffix of a flood-aware column (:mod:`bench_common.results.rules`): a part not
#: found in a frame whose map floods the ground.
UNFLOODED = "_unflooded"
#: When and where a part is found and kept: the raw columns (a part found by its matched
#: fraction) and the flood-aware ones.
_WHEN = ["found_frame", "kept_frame", "found_distance_m", "kept_distance_m"]
#: The columns of the per-part table, in order.
PART_COLUMNS = ["part", "critical", *_WHEN, *(c + UNFLOODED for c in _WHEN)]


def _columns(rows: list[dict], tail: list[str]) -> list[str]:
    lead = [c for c in (rows[0] if rows else {}) if c not in tail]
    return [*lead, *tail]


def frame_table(rows: list[dict]) -> pd.DataFrame:
    """The per-frame table of records (:data:`FRAME_COLUMNS` and any leading columns),
    with its dtypes: ``frame`` int64, the scores float64 (NaN for a missing flicker)."""
    table = pd.DataFrame(rows, columns=_columns(rows, FRAME_COLUMNS))
    return table.astype({"frame": "int64", **{c: "float64" for c in FRAME_COLUMNS[1:]}})


def part_table(rows: list[dict]) -> pd.DataFrame:
    """The per-part table of records (:data:`PART_COLUMNS` and any leading columns), with
    its dtypes: ``critical`` bool, the frames nullable Int64 (``<NA>`` for never), the
    distances float64 (NaN for never)."""
    table = pd.DataFrame(rows, columns=_columns(rows, PART_COLUMNS))
    for column in PART_COLUMNS:
        if column.startswith(("found_frame", "kept_frame")):
            table[column] = pd.array(
                [pd.NA if pd.isna(v) else int(v) for v in table[column]], dtype="Int64"
            )
    distances = {c: "float64" for c in PART_COLUMNS if "_distance_m" in c}
    return table.astype({"critical": "bool", **distances})


def lead_typed(build, records: list[dict]) -> pd.DataFrame:
    """``build(records)`` (:func:`frame_table` or :func:`part_table`) with the dtypes of
    :data:`LEAD_COLUMNS`."""
    table = build(records)
    return table.astype({"seed": "int64", "level": "float64"}) if len(table) else table


def read_sequences(out) -> dict[str, pd.DataFrame] | None:
    """The two sequence tables of a results directory, checked against the SHA-256 that
    ``metadata.json`` records, with the dtypes the run wrote them with
    (``found_frame`` and ``kept_frame`` nullable Int64).

    Returns
    -------
    dict of str to pandas.DataFrame, or None
        ``{"sequences": ..., "sequence_parts": ...}``; None for a run without sequences.

    Raises
    ------
    ValueError
        As :func:`bench_common.results.read_side_table`.
    """
    frames = read_side_table(out, FRAMES_TABLE)
    parts = read_side_table(out, PARTS_TABLE)
    if frames is None or parts is None:
        return None
    return {
        FRAMES_TABLE: lead_typed(frame_table, frames.to_dict("records")),
        PARTS_TABLE: lead_typed(part_table, parts.to_dict("records")),
    }
