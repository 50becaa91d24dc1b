"""The ``csm-bench`` command line.

Each subcommand lives in its own module of this package with a function
``add_parser(subparsers)`` that adds its parser and sets ``func`` (a callable taking
the parsed arguments and returning an exit code). Errors a user can fix are raised as
:class:`CliError` or ``ValueError``/``OSError`` and printed as one line, exit code 2:
never a traceback. SIGTERM (``kill``, ``timeout``, systemd) is handled as Ctrl-C is:
one line, exit code 143 (130 for Ctrl-C).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
import threading

__all__ = ["CliError", "console", "interrupted_status", "main"]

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
    "fit_paper",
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


#: The signal that interrupted this invocation (SIGINT unless SIGTERM came).
_interrupted_by = signal.SIGINT


def interrupted_status() -> int:
    """The exit status of an interrupted command: 128 + the signal's number."""
    return 128 + int(_interrupted_by)


def _terminate_as_interrupt(signum, frame) -> None:
    """SIGTERM takes Ctrl-C's path: the same message, cache and clean-up.

    It calls SIGINT's current handler rather than raising: while an atomic write holds
    Ctrl-C (bench_common.atomic), that handler holds SIGTERM too until the file is whole.
    """
    global _interrupted_by
    _interrupted_by = signal.SIGTERM
    handler = signal.getsignal(signal.SIGINT)
    if callable(handler):
        handler(signal.SIGINT, frame)
    else:  # SIGINT ignored (a background job of a script): interrupt anyway
        raise KeyboardInterrupt


@contextlib.contextmanager
def _sigterm_as_interrupt():
    global _interrupted_by
    _interrupted_by = signal.SIGINT
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers belong to the main thread
        return
    previous = signal.signal(signal.SIGTERM, _terminate_as_interrupt)
    previous_sigint = signal.getsignal(signal.SIGINT)  # a command may replace it
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_sigint)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    with _sigterm_as_interrupt():
        try:
            return int(args.func(args) or 0)
        except KeyboardInterrupt:
            print("csm-bench: interrupted.", file=sys.stderr)
            return interrupted_status()
        except (CliError, ValueError, OSError) as exc:
            print(f"csm-bench {args.command}: error: {exc}", file=sys.stderr)
            return 2


def console() -> None:
    """The ``csm-bench`` program: :func:`main`, then exit with its status.

    After an interrupted command a further Ctrl-C is ignored: the command has stopped
    its workers and said so, and a KeyboardInterrupt raised while the interpreter shuts
    down could only print a traceback or kill the process by the signal.
    """
    try:
        status = main()
    except SystemExit as exc:  # a command's own exit (an interrupted run's status)
        status = exc.code
    if status == interrupted_status():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(status)


if __name__ == "__main__":  # pragma: no cover
    console()
