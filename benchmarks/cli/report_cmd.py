"""``csm-bench report``: build the report of a results directory, running nothing."""

from __future__ import annotations

from pathlib import Path

from .common import check_out_dir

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
    from reports import build_report

    from ..imageio import display_name

    if args.out is not None:
        check_out_dir(args.out)
    paths = build_report(args.results_dir, out=args.out)
    print(f"report: {display_name(paths['markdown'])}")
    print(f"report: {display_name(paths['html'])}")
    return 0
