"""One table and one PR figure from several ``csm-bench eval-bsds`` output folders.

Each run folder holds ``summary.json`` (scores, protocol, provenance) and
``thresholds.csv`` (the dataset-level curve); nothing is recomputed. Runs are only put
side by side when they were scored on the same split under the same protocol
(thresholds, tolerance, thinning); the NMS may differ and is part of each row's name.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from bench_common.atomic import atomic_write_text

from .evaluate import Summary
from .plots import plot_pr_curves

__all__ = ["COLUMNS", "compare_runs", "load_run", "write_comparison"]

#: The table's columns, in order.
COLUMNS = (
    "method",
    "split",
    "images",
    "ODS",
    "OIS",
    "AP",
    "R50",
    "ODS threshold",
    "commit",
    "date",
)
# Protocol keys that must agree between runs compared in one table.
_SHARED = ("n_thresholds", "max_dist", "thin")


def load_run(directory) -> tuple[dict, Summary]:
    """The ``summary.json`` record and the :class:`Summary` of one eval-bsds folder.

    Raises
    ------
    ValueError
        When the folder does not hold a readable ``summary.json`` and ``thresholds.csv``.
    """
    directory = Path(directory)
    try:
        record = json.loads((directory / "summary.json").read_text(encoding="utf-8"))
        _check_record(record)
        with warnings.catch_warnings():  # an empty table: refused below, not warned about
            warnings.simplefilter("ignore", UserWarning)
            curve = np.loadtxt(directory / "thresholds.csv", delimiter=",", skiprows=1, ndmin=2)
        if curve.shape[0] == 0:
            raise ValueError("thresholds.csv holds no row")
        scores = {k: record[k] for k in Summary.__dataclass_fields__ if k in record}
        summary = Summary(
            **scores,
            thresholds=curve[:, 0],
            recall=curve[:, 1],
            precision=curve[:, 2],
            f=curve[:, 3],
        )
    except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
        raise ValueError(
            f"Invalid run folder {str(directory)!r}: not the output of csm-bench eval-bsds "
            f"({type(exc).__name__}: {exc})"
        ) from None
    return record, summary


def _check_record(record) -> None:
    """A TypeError unless ``record`` has the types :func:`compare_runs` reads."""
    if not isinstance(record, dict) or not isinstance(record.get("label"), str):
        raise TypeError("summary.json should be an object with a 'label' string")
    for key in ("protocol", "provenance"):
        if not isinstance(record.get(key, {}), dict):
            raise TypeError(f"summary.json's {key!r} should be an object. Got: {record[key]!r}")
    git = record.get("provenance", {}).get("git") or {}
    if not isinstance(git, dict) or not isinstance(git.get("commit", ""), str):
        raise TypeError(f"summary.json's 'provenance.git' is malformed. Got: {git!r}")


def _name(record: dict) -> str:
    return record["label"] + (" + NMS" if record.get("protocol", {}).get("nms") else "")


def compare_runs(directories) -> tuple[list[dict], dict[str, Summary]]:
    """The table rows (:data:`COLUMNS`) and the curves of several runs, in the given order.

    Raises
    ------
    ValueError
        When no folder is given, a folder is not a run, two runs have the same name, or
        the runs differ in split or protocol.
    """
    directories = [Path(d) for d in directories]
    if not directories:
        raise ValueError("Invalid runs. Should name at least one eval-bsds folder. Got: []")
    rows, curves, first = [], {}, None
    for directory in directories:
        record, summary = load_run(directory)
        name = _name(record)
        if name in curves:
            raise ValueError(f"Two runs are both named {name!r}; the second is {str(directory)!r}")
        protocol = record.get("protocol", {})
        key = {"split": record.get("split"), **{k: protocol.get(k) for k in _SHARED}}
        if first is None:
            first = (directory, key)
        elif key != first[1]:
            raise ValueError(
                f"Runs scored differently cannot share a table: {str(first[0])!r} has {first[1]}, "
                f"{str(directory)!r} has {key}"
            )
        provenance = record.get("provenance", {})
        git = provenance.get("git") or {}
        commit = git.get("commit", "unknown")[:12]  # enough to name a commit
        if git.get("dirty"):
            commit += " (uncommitted changes)"
        rows.append(
            dict(
                zip(
                    COLUMNS,
                    (
                        name,
                        record.get("split"),
                        summary.n_images,
                        summary.ods,
                        summary.ois,
                        summary.ap,
                        summary.r50,
                        summary.ods_threshold,
                        commit,
                        provenance.get("date", "unknown"),
                    ),
                    strict=True,
                )
            )
        )
        curves[name] = summary
    return rows, curves


def _markdown(rows: list[dict]) -> str:
    def cell(value):
        return f"{value:.3f}" if isinstance(value, float) else str(value)

    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(cell(r[c]) for c in COLUMNS) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_comparison(directories, out) -> list[dict]:
    """Write ``table.csv``, ``table.md`` and ``pr_curves.png`` of several runs into ``out``.

    Returns
    -------
    list of dict
        The rows, as in :func:`compare_runs`.
    """
    import pandas as pd

    rows, curves = compare_runs(directories)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "table.csv", pd.DataFrame(rows, columns=COLUMNS).to_csv(index=False))
    atomic_write_text(out / "table.md", _markdown(rows))
    split = rows[0]["split"]
    plot_pr_curves(curves, out / "pr_curves.png", title=f"BSDS500 {split}")
    return rows
