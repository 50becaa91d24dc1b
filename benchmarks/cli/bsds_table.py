"""``csm-bench bsds-table``: one table and one PR figure from several eval-bsds runs."""

from __future__ import annotations

from benchmarks.cli.common import check_out_dir

HELP = "Put several eval-bsds results side by side: a table (CSV, Markdown) and PR curves."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "bsds-table",
        help=HELP,
        description=HELP + " Nothing is recomputed; the runs must share split and protocol.",
    )
    p.add_argument("runs", nargs="+", metavar="RUN_DIR", help="output folders of eval-bsds")
    p.add_argument("--out", required=True, help="folder for table.csv, table.md, pr_curves.png")
    p.set_defaults(func=run)


def run(args) -> int:
    from bench_common.naming import display_name
    from benchmarks.bsds.compare import write_comparison

    rows = write_comparison(args.runs, check_out_dir(args.out))
    width = max(len(r["method"]) for r in rows)
    for r in rows:
        print(
            f"{r['method']:<{width}}  ODS={r['ODS']:.3f} OIS={r['OIS']:.3f} "
            f"AP={r['AP']:.3f} R50={r['R50']:.3f}  ({r['images']} images)"
        )
    print(f"table and PR curves in {display_name(args.out)}")
    return 0
