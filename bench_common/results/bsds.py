"""The files of one ``csm-bench eval-bsds`` run folder, written and read back whole.

A run folder holds ``summary.json`` (label, split, scores, protocol, provenance),
``summary.csv`` (the same scores, one row), ``thresholds.csv`` (the dataset-level curve:
threshold, recall, precision, F), ``per_image.csv`` and ``per_image.json`` (each image's
best threshold, and its counts) and ``pr_curve.png``. :func:`write_bsds_run` writes the
tables (the figure is drawn by :mod:`benchmarks.bsds.plots`); :func:`read_bsds_run` reads
back what a comparison of runs needs, checked.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from bench_common.atomic import atomic_write_csv, atomic_write_json

__all__ = [
    "PER_IMAGE_CSV",
    "PER_IMAGE_JSON",
    "PR_CURVE",
    "SUMMARY_CSV",
    "SUMMARY_JSON",
    "THRESHOLDS_CSV",
    "THRESHOLD_COLUMNS",
    "read_bsds_run",
    "write_bsds_run",
]

#: The files' names in a run folder.
SUMMARY_JSON = "summary.json"
SUMMARY_CSV = "summary.csv"
THRESHOLDS_CSV = "thresholds.csv"
PER_IMAGE_CSV = "per_image.csv"
PER_IMAGE_JSON = "per_image.json"
PR_CURVE = "pr_curve.png"
#: The columns of ``thresholds.csv``, in order.
THRESHOLD_COLUMNS = ("threshold", "recall", "precision", "f")


def write_bsds_run(
    out, *, summary: dict, scores: dict, thresholds: list[dict], per_image: list[dict], counts
) -> None:
    """Write the tables of a run folder atomically.

    Parameters
    ----------
    out : Path
        The run folder.
    summary : dict
        ``summary.json``'s record (``label`` and ``split`` among its keys).
    scores : dict
        The scores, written with ``label`` and ``split`` as ``summary.csv``'s one row.
    thresholds : list of dict
        ``thresholds.csv``'s rows (:data:`THRESHOLD_COLUMNS`).
    per_image : list of dict
        ``per_image.csv``'s rows, one per image.
    counts : list of dict
        Each image's counts, in the order of ``per_image``, added to its row in
        ``per_image.json``.
    """
    out = Path(out)
    atomic_write_csv(out / PER_IMAGE_CSV, per_image)
    atomic_write_json(
        out / PER_IMAGE_JSON,
        [{**row, "counts": c} for row, c in zip(per_image, counts, strict=True)],
    )
    atomic_write_csv(out / THRESHOLDS_CSV, thresholds)
    atomic_write_json(out / SUMMARY_JSON, summary)
    flat = {"label": summary["label"], "split": summary["split"], **scores}
    atomic_write_csv(out / SUMMARY_CSV, [flat])


def _check_record(record) -> None:
    """A TypeError unless ``record`` has the types a comparison of runs reads."""
    if not isinstance(record, dict) or not isinstance(record.get("label"), str):
        raise TypeError("summary.json should be an object with a 'label' string")
    for key in ("protocol", "provenance"):
        if not isinstance(record.get(key, {}), dict):
            raise TypeError(f"summary.json's {key!r} should be an object. Got: {record[key]!r}")
    git = record.get("provenance", {}).get("git") or {}
    if not isinstance(git, dict) or not isinstance(git.get("commit", ""), str):
        raise TypeError(f"summary.json's 'provenance.git' is malformed. Got: {git!r}")


def read_bsds_run(directory) -> tuple[dict, np.ndarray]:
    """``summary.json``'s record and ``thresholds.csv``'s curve (one row per threshold,
    the columns of :data:`THRESHOLD_COLUMNS`) of one run folder.

    Raises
    ------
    ValueError
        When the folder does not hold a readable ``summary.json`` (an object with a
        ``label`` string, ``protocol`` and ``provenance`` objects) and a ``thresholds.csv``
        of at least one row; the message names the folder and what is wrong.
    """
    directory = Path(directory)
    try:
        record = json.loads((directory / SUMMARY_JSON).read_text(encoding="utf-8"))
        _check_record(record)
        with warnings.catch_warnings():  # an empty table: refused below, not warned about
            warnings.simplefilter("ignore", UserWarning)
            curve = np.loadtxt(directory / THRESHOLDS_CSV, delimiter=",", skiprows=1, ndmin=2)
        if curve.shape[0] == 0:
            raise ValueError("thresholds.csv holds no row")
        if curve.shape[1] != len(THRESHOLD_COLUMNS):
            raise ValueError(
                f"thresholds.csv should have {len(THRESHOLD_COLUMNS)} columns. "
                f"Got: {curve.shape[1]}"
            )
    except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
        raise ValueError(
            f"Invalid run folder {str(directory)!r}: not the output of csm-bench eval-bsds "
            f"({type(exc).__name__}: {exc})"
        ) from None
    return record, curve
