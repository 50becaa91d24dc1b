"""Loading a results directory for a report: the tables checked for what every report needs."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from bench_common.results import CASE_COLUMNS, read_results

from .tables import CHAINED, chained_groups

__all__ = ["REQUIRED_COLUMNS", "load_results", "method_labels"]


#: Columns without which no report can be built; other metric columns are optional
#: (the sections needing them say they are missing).
REQUIRED_COLUMNS = [*CASE_COLUMNS, "precision", "recall", "f1", "iou", "time_s"]


def load_results(results_dir) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """The results of ``results_dir``, checked: ``(table, tuning, metadata)``.

    Raises
    ------
    ValueError
        Not a results directory, an empty ``results.csv``, or required columns missing;
        a ``results.csv`` that is not the table ``metadata.json`` records, or a
        ``metadata.json`` a report cannot read (see :func:`bench_common.results.read_results`).
    """
    path = Path(results_dir)
    if not path.is_dir():
        raise ValueError(f"Not a results directory (no such directory): {str(path)!r}")
    try:
        table, tuning, metadata = read_results(path)
    except pd.errors.EmptyDataError:
        raise ValueError(f"Empty results table: {str(path / 'results.csv')!r}") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"results.csv in {str(path)!r} lacks columns: {', '.join(missing)}")
    if table.empty:
        raise ValueError(f"Empty results table: {str(path / 'results.csv')!r}")
    table.attrs[CHAINED] = chained_groups(metadata)  # their level 0 is not clean (is_clean)
    return table, tuning, metadata


def method_labels(table: pd.DataFrame, metadata: dict) -> list[str]:
    present = list(dict.fromkeys(table["label"]))
    profile = [
        m.get("label", m.get("name")) for m in metadata.get("profile", {}).get("methods", [])
    ]
    ordered = [lab for lab in dict.fromkeys(profile) if lab in present]
    return ordered + [lab for lab in present if lab not in ordered]
