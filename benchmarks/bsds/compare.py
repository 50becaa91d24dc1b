"""One table and one PR figure from several ``csm-bench eval-bsds`` output folders.

Each run folder holds ``summary.json`` (scores, protocol, provenance) and
``thresholds.csv`` (the dataset-level curve; :mod:`bench_common.results.bsds` reads them);
nothing is recomputed. Runs are only put
side by side when they were scored on the same split under the same protocol
(thresholds, tolerance, thinning); the NMS may differ and is part of each row's name.
"""

from __future__ import annotations

from pathlib import Path

from bench_common.atomic import atomic_write_text
from bench_common.results.bsds import read_bsds_run
from benchmarks.bsds.evaluate import Summary
from benchmarks.bsds.plots import plot_pr_curves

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
    """The ``summary.json`` record and the :class:`Summary` of one eval-bsds folder
    (:func:`bench_common.results.bsds.read_bsds_run`).

    Raises
    ------
    ValueError
        When the folder does not hold a readable ``summary.json`` and ``thresholds.csv``.
    """
    record, curve = read_bsds_run(directory)
    try:
        scores = {k: record[k] for k in Summary.__dataclass_fields__ if k in record}
        summary = Summary(
            **scores,
            thresholds=curve[:, 0],
            recall=curve[:, 1],
            precision=curve[:, 2],
            f=curve[:, 3],
        )
    except (ValueError, TypeError) as exc:
        raise ValueError(
            f"Invalid run folder {str(directory)!r}: not the output of csm-bench eval-bsds "
            f"({type(exc).__name__}: {exc})"
        ) from None
    return record, summary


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
