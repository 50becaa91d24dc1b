"""``csm-bench memory``: peak memory of a command and of every process it starts."""

from __future__ import annotations

import argparse
import sys

from benchmarks.cli import CliError

HELP = "Peak memory (RSS and PSS summed over the process tree) of a command."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "memory",
        help=HELP,
        description=HELP + " Linux only (/proc). Example: csm-bench memory -- csm-bench run "
        "--profile quick --out /tmp/q",
    )
    p.add_argument("--interval", type=float, default=0.2, help="seconds between samples")
    p.add_argument("--json", default=None, metavar="FILE", help="also write the figures here")
    p.add_argument("command_line", nargs=argparse.REMAINDER, help="-- COMMAND [ARGS...]")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    from bench_common.atomic import atomic_write_json
    from benchmarks.checks.memory import measure
    from benchmarks.cli.common import check_out_dir

    command = args.command_line[1:] if args.command_line[:1] == ["--"] else args.command_line
    if not command:
        raise CliError("no command to measure: give it after --, e.g. -- csm-bench run ...")
    if args.json is not None:
        check_out_dir(args.json, option="--json", file=True)
    result = measure(command, interval=args.interval)
    if result["samples"]:
        figures = (
            f"peak RSS {result['peak_rss_mb']} MB, peak PSS {result['peak_pss_mb']} MB "
            f"(tree of up to {result['peak_processes']} processes, {result['samples']} samples), "
            f"largest single process (VmHWM) {result['max_process_hwm_mb']} MB"
        )
    else:
        figures = (
            "warning: no sample taken, the command ended before the first one; "
            "samples: 0, peak figures null"
        )
    print(f"{figures}, {result['elapsed_s']:.1f} s, exit {result['returncode']}", file=sys.stderr)
    if args.json is not None:
        atomic_write_json(Path(args.json), result)
    return 0 if result["returncode"] == 0 else int(result["returncode"] or 1)
