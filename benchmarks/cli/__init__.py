"""The ``csm-bench`` command line.

Each subcommand lives in its own module of this package with a function
``add_parser(subparsers)`` that adds its parser and sets ``func`` (a callable taking
the parsed arguments and returning an exit code). Errors a user can fix are raised as
:class:`CliError` or ``ValueError``/``OSError`` and printed as one line, exit code 2:
never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["CliError", "main"]

#: Subcommand modules, in the order ``--help`` lists them.
COMMANDS = [
    "run",
    "report_cmd",
    "detect",
    "generate",
    "methods",
    "models",
    "optimize",
    "bench",
    "eval_bsds",
    "bsds_table",
    "stream",
]


class CliError(Exception):
    """An error in the user's input, printed without a traceback."""


def build_parser() -> argparse.ArgumentParser:
    from importlib.metadata import PackageNotFoundError, version

    try:
        ver = version("csm-bench")
    except PackageNotFoundError:  # running from a source tree
        ver = "unknown"
    parser = argparse.ArgumentParser(
        prog="csm-bench",
        description="Benchmark of the combined submatrix method (CSM) of contour detection "
        "against Sobel, Canny and learned edge models.",
    )
    parser.add_argument("--version", action="version", version=f"csm-bench {ver}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("csm-bench: interrupted.", file=sys.stderr)
        return 130
    except (CliError, ValueError, OSError) as exc:
        print(f"csm-bench {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
