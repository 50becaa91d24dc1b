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

__all__ = ["CliError", "console", "interrupted_status", "main", "on_repeated_interrupt"]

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
    "tune_defaults",
    "timing_table",
    "memory",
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

#: Whether this invocation was interrupted already, and what a further Ctrl-C does.
_interrupt = {"seen": False, "repeat": []}


def interrupted_status() -> int:
    """The exit status of an interrupted command: 128 + the signal's number."""
    return 128 + int(_interrupted_by)


def on_repeated_interrupt(action):
    """Call ``action()`` (no arguments, from the signal handler) on every Ctrl-C after the
    first, while the returned context is open.

    A command that waits for work to end after the first Ctrl-C (running tasks) gives the
    second one a meaning this way, for example ``executor.kill``.
    """

    @contextlib.contextmanager
    def registered():
        _interrupt["repeat"].append(action)
        try:
            yield
        finally:
            _interrupt["repeat"].remove(action)

    return registered()


def _sigint(signum, frame) -> None:
    """Ctrl-C: the first raises KeyboardInterrupt; every later one only runs the actions of
    :func:`on_repeated_interrupt`.

    A second KeyboardInterrupt would break the clean-up the first started (waiting for
    running tasks, removing temporary files, the one-line message), or escape as a
    traceback while the interpreter shuts down.
    """
    if not _interrupt["seen"]:
        _interrupt["seen"] = True
        raise KeyboardInterrupt
    for action in list(_interrupt["repeat"]):
        action()


def _terminate_as_interrupt(signum, frame) -> None:
    """SIGTERM takes Ctrl-C's path: the same message, cache and clean-up.

    It calls SIGINT's current handler rather than raising: while an atomic write holds
    Ctrl-C (bench_common.atomic), that handler holds SIGTERM too until the file is whole.
    """
    global _interrupted_by
    if not _interrupt["seen"]:
        _interrupted_by = signal.SIGTERM
    handler = signal.getsignal(signal.SIGINT)
    if callable(handler):
        handler(signal.SIGINT, frame)
    else:  # SIGINT ignored (a background job of a script): interrupt anyway
        _sigint(signal.SIGINT, frame)


@contextlib.contextmanager
def _interrupt_handling(*, final: bool):
    """Ctrl-C and SIGTERM by :func:`_sigint`'s rule while a command runs.

    On leaving, the previous handlers come back, unless ``final`` (the program itself,
    about to exit) and the command was interrupted: then Ctrl-C stays ignored, so that
    no moment is left in which a further one could raise.
    """
    global _interrupted_by
    _interrupted_by = signal.SIGINT
    _interrupt["seen"] = False
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers belong to the main thread
        return
    previous = signal.signal(signal.SIGTERM, _terminate_as_interrupt)
    previous_sigint = signal.signal(signal.SIGINT, _sigint)
    try:
        yield
    finally:
        if final and _interrupt["seen"]:
            # _sigint no longer raises once seen, so switching it off leaves no gap.
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        else:
            signal.signal(signal.SIGTERM, previous)
            signal.signal(signal.SIGINT, previous_sigint)


def main(argv: list[str] | None = None) -> int:
    """Run the command of ``argv`` (default: ``sys.argv[1:]``) and return its exit status."""
    return _run(argv, final=False)


def _run(argv, *, final: bool) -> int:
    # The handling starts before the parser: building it imports every subcommand's
    # module, long enough for a Ctrl-C at start-up to land there.
    with _interrupt_handling(final=final):
        try:
            args = build_parser().parse_args(argv)
            try:
                return int(args.func(args) or 0)
            except (CliError, ValueError, OSError) as exc:
                print(f"csm-bench {args.command}: error: {exc}", file=sys.stderr)
                return 2
        except KeyboardInterrupt:
            _interrupt["seen"] = True  # also when raised by code, not by the signal
            print("csm-bench: interrupted.", file=sys.stderr)
            return interrupted_status()


def console() -> None:
    """The ``csm-bench`` program: :func:`main`, then exit with its status.

    After an interrupted command every further Ctrl-C or SIGTERM is ignored: the command
    has stopped its workers and said so.
    """
    try:
        status = _run(None, final=True)
    except SystemExit as exc:  # a command's own exit (an interrupted run's status)
        status = exc.code
    sys.exit(status)


if __name__ == "__main__":  # pragma: no cover
    console()
