"""``csm-bench timing-table``: pytest-benchmark JSON -> the table of times and ratios."""

from __future__ import annotations

HELP = "Turn pytest-benchmark JSON into the table of times and ratios to cv2.Canny and cv2.Sobel."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "timing-table",
        help=HELP,
        description=HELP + " The JSON comes from pytest --benchmark-json on "
        "benchmarks/checks/bench_*.py (csm-bench bench runs them and does this itself).",
    )
    p.add_argument("json", metavar="JSON", help="the --benchmark-json file")
    p.add_argument("--out", default=None, help="results directory to write timing.json into")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    from bench_common.results.timing import write_timing
    from benchmarks.checks.timing import (
        format_markdown,
        load_benchmarks,
        timing_source,
        timing_table,
    )
    from benchmarks.cli.common import check_out_dir

    out = None if args.out is None else check_out_dir(args.out)
    data = load_benchmarks(Path(args.json))
    rows = timing_table(data, name=args.json)
    print(format_markdown(rows))
    if out is not None:
        print(f"timing: {write_timing(rows, out, source=timing_source(data))}")
    return 0
