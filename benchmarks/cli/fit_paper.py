"""``csm-bench fit-paper``: the conditions under which the paper's Table 1 comes out.

Writes, atomically, into ``--out``:

* ``fit_paper_conditions.csv`` -- every condition of the grid: its Sobel and Canny
  precision and recall per shape, how many of the paper's values it reproduces within
  the tolerance (``reproduced``), how many of those also within the relative tolerance
  (``reproduced_strict``) and the sum of its absolute errors;
* ``fit_paper.json`` -- the best condition, its values cell by cell against the paper's,
  K of 12 and the strict count, the ranking rule, the grid, and, under the best
  condition, the CSM setting that reproduces most of the paper's CSM values (ties: the
  smallest sum of absolute errors), ``conditions_csv`` (the CSV's row count and SHA-256,
  by which the report knows it is the table of this fit, whole) and ``provenance``
  (commit, code version, packages, machine, date: :func:`benchmarks.running.provenance.collect`).

``--grid`` is a shipped grid's name (whatever the working directory holds), or a file:
an argument with a path separator or ending in ``.toml``, or a name no grid is shipped
under; the first line printed says which grid was read.

The summary prints both counts; the last line stays
``best: <conditions> reproduced=K/12 within 0.01``.

The paper's values are read here (``reports.paper``) and handed to
:func:`benchmarks.studies.fit_paper.fit_paper`, which knows no report.
"""

from __future__ import annotations

import time
from pathlib import Path

from bench_common.results.fit_paper import CONDITIONS_CSV, FIT_JSON
from benchmarks.cli.common import check_out_dir, locked_out

HELP = "Search the conditions (ground truth, size, noise, thinning) that reproduce Table 1."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("fit-paper", help=HELP, description=HELP)
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--grid",
        default="paper",
        help="a shipped grid name (paper, small) or a TOML file of the same form "
        "(default: paper, benchmarks/grids/paper.toml)",
    )
    p.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: all cores)"
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.set_defaults(func=run)


def paper_target() -> dict:
    """Table 1 as ``{shape: {method: {metric: value}}}`` with our method names."""
    from reports.paper import PAPER_METHOD, load_paper_table1

    ours = {paper: name for name, paper in PAPER_METHOD.items()}
    target: dict = {}
    for row in load_paper_table1().itertuples():
        method = ours[row.method]
        target.setdefault(row.shape, {})[method] = {
            "precision": float(row.precision),
            "recall": float(row.recall),
        }
    return target


def run(args) -> int:
    import hashlib

    from bench_common.atomic import atomic_write_csv, atomic_write_json
    from benchmarks.cli import CliError
    from benchmarks.running import provenance
    from benchmarks.running.executor import LocalExecutor
    from benchmarks.studies.fit_paper import fit_paper, load_grid

    if not str(args.out).strip():
        raise CliError(f"Invalid --out. Should be a directory path. Got: {args.out!r}")
    grid = load_grid(args.grid)
    out = check_out_dir(Path(args.out))
    target = paper_target()
    print(f"grid: {grid.source}")
    start = time.perf_counter()
    with LocalExecutor(workers=args.workers) as executor, locked_out(out):
        fit = fit_paper(grid, target, executor=executor, progress=not args.no_progress)
        fit["elapsed_s"] = time.perf_counter() - start
        fit["workers"] = executor.workers
        rows = fit.pop("rows")
        written = atomic_write_csv(out / CONDITIONS_CSV, rows)
        # By which the report knows the table is the one this fit wrote, whole.
        fit["conditions_csv"] = {
            "file": CONDITIONS_CSV,
            "rows": len(rows),
            "sha256": hashlib.sha256(written.read_bytes()).hexdigest(),
        }
        fit["provenance"] = provenance.collect(
            executor=type(executor).__name__, workers=executor.workers
        )
        atomic_write_json(out / FIT_JSON, fit)
    best = fit["best"]
    print(f"{len(grid.conditions())} conditions in {fit['elapsed_s']:.1f} s -> {out}")
    if fit["csm"] is not None:
        csm = fit["csm"]["best"]
        print(
            f"csm under the best condition: configs={csm['configs']} {_counts(csm, grid)} "
            f"(sum of absolute errors {csm['abs_error_sum']:.4f})"
        )
    print(f"best condition: {_counts(best, grid)}")
    print(
        f"best: {best['label']} reproduced={best['reproduced']}/{best['cells_compared']} "
        f"within {grid.tolerance:g}"
    )
    return 0


def _counts(best: dict, grid) -> str:
    """``reproduced=8/12 within 0.01 (5/12 also within 25% of the paper's value)``."""
    total = best["cells_compared"]
    return (
        f"reproduced={best['reproduced']}/{total} within {grid.tolerance:g} "
        f"({best['reproduced_strict']}/{total} also within {100 * grid.relative_tolerance:g}% "
        "of the paper's value)"
    )
