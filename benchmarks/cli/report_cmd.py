"""``csm-bench report``: build the report of a results directory, running nothing."""

from __future__ import annotations

import contextlib
from pathlib import Path

from bench_common.lock import lock_directory
from benchmarks.cli.common import check_out_dir

HELP = "Build report.md, report.html and tables/*.csv from a results directory."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("report", help=HELP, description=HELP)
    p.add_argument(
        "results_dir",
        type=Path,
        metavar="RESULTS_DIR",
        help="a directory written by `csm-bench run`",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="where to write the report (default: RESULTS_DIR/report)",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from bench_common.naming import display_name
    from reports import build_report

    if args.out is not None:
        check_out_dir(args.out)
    results_dir = Path(args.results_dir)
    out = results_dir / "report" if args.out is None else Path(args.out)
    # A report written into its results directory waits for no run: one writing there
    # holds the directory's lock, and the report is refused rather than mixed with it.
    inside = results_dir.is_dir() and out.resolve().is_relative_to(results_dir.resolve())
    with lock_directory(results_dir, name="RESULTS_DIR") if inside else contextlib.nullcontext():
        paths = build_report(results_dir, out=out)
    print(f"report: {display_name(paths['markdown'])}")
    print(f"report: {display_name(paths['html'])}")
    return 0
