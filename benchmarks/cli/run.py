"""``csm-bench run``: run a profile's grid and write results (and the report)."""

from __future__ import annotations

from pathlib import Path

from benchmarks.cli.common import add_executor_args, run_profile_from_args

HELP = "Run a benchmark profile and write its results table, provenance and report."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("run", help=HELP, description=HELP)
    p.add_argument(
        "--profile",
        default="quick",
        help="a shipped profile name (quick, full, wearable) or a TOML file (default: quick)",
    )
    p.add_argument("--out", required=True, type=Path, help="results directory")
    p.add_argument(
        "--force", action="store_true", help="recompute every case, ignoring cached results"
    )
    p.add_argument("--no-report", action="store_true", help="do not build the report")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    add_executor_args(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from bench_common.naming import display_name
    from benchmarks.running.profiles import load_profile

    result = run_profile_from_args(args, load_profile(args.profile), force=args.force)
    meta = result.metadata
    tasks = meta["tasks"]
    print(
        f"{meta['rows']} rows in {meta['elapsed_s']:.1f} s ({tasks['total']} tasks: "
        f"{tasks['computed']} computed, {tasks['cached']} cached) -> "
        f"{display_name(args.out / 'results.csv')}"
    )
    if not args.no_report:
        from reports import build_report

        paths = build_report(args.out, out=args.out / "report")
        print(f"report: {display_name(paths['markdown'])}")
        print(f"report: {display_name(paths['html'])}")
    return 0
