"""Arguments and checks shared by several subcommands."""

from __future__ import annotations

import contextlib
from pathlib import Path


def check_out_dir(path, *, option: str = "--out", file: bool = False) -> Path:
    """``path`` as a Path, or a CliError naming ``option`` when it cannot be written.

    ``path`` is an output directory (or, with ``file``, an output file): it must not be
    an existing file (a directory), and the nearest of its folders that exists must be
    a directory, else the first write would fail with a bare "[Errno 17] File exists"
    or "[Errno 20] Not a directory".
    """
    from benchmarks.cli import CliError

    path = Path(path)
    if file and path.is_dir():
        raise CliError(f"Invalid {option}. Should be a file. Got a directory: {str(path)!r}")
    for folder in (path, *path.parents):
        if folder.is_dir():
            break
        if folder == path and file:
            continue  # an existing file is replaced, a missing one created
        if folder.exists() or folder.is_symlink():
            if folder == path:
                raise CliError(
                    f"Invalid {option}. Should be a directory. Got a file: {str(path)!r}"
                )
            raise CliError(
                f"Invalid {option}. Should be in a directory, and {str(folder)!r} is a file. "
                f"Got: {str(path)!r}"
            )
    return path


@contextlib.contextmanager
def locked_out(folder, *, name: str = "out"):
    """``with locked_out(folder)``: create ``folder`` and hold its lock while the block runs.

    Another csm-bench process writing the same folder is refused at once
    (:func:`bench_common.lock.lock_directory`). A folder this call created is removed
    again when the block fails before writing anything into it.
    """
    from bench_common.lock import lock_directory

    folder = Path(folder)
    created = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    try:
        with lock_directory(folder, name=name):
            yield folder
    except BaseException:
        if created:
            with contextlib.suppress(OSError):  # not empty: keep what was written
                folder.rmdir()
        raise


def add_executor_args(parser) -> None:
    """``--workers``, ``--executor`` and ``--scheduler``."""
    parser.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: all cores)"
    )
    parser.add_argument(
        "--executor",
        choices=["local", "dask"],
        default=None,
        help="local process pool (default) or a dask.distributed cluster",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="address of an existing dask scheduler (implies --executor dask; "
        "an error with --executor local)",
    )


def executor_from_args(args):
    from benchmarks.running.executor import make_executor

    return make_executor(args.executor, workers=args.workers, scheduler=args.scheduler)


def run_profile_from_args(args, profile, *, force: bool = False):
    """Run ``profile`` into ``args.out`` with the executor options of ``args``.

    On Ctrl-C or SIGTERM, prints one line saying how much finished (it is cached) and
    how to resume, and exits with status 130 (143 for SIGTERM).
    """
    import sys

    from benchmarks.cli import interrupted_status, on_repeated_interrupt
    from benchmarks.running.engine import RunInterrupted
    from benchmarks.running.runner import run_profile

    check_out_dir(args.out)
    executor = executor_from_args(args)
    # The first Ctrl-C waits for the running tasks; a further one, even while the pool
    # shuts down, ends them at once.
    with on_repeated_interrupt(executor.kill):
        try:
            return run_profile(
                profile, args.out, executor=executor, force=force, progress=not args.no_progress
            )
        except RunInterrupted as exc:
            print(
                f"csm-bench {args.command}: interrupted: {exc.done}/{exc.total} tasks finished "
                f"and cached in {args.out / 'cache'}; run the same command again to resume.",
                file=sys.stderr,
            )
            raise SystemExit(interrupted_status()) from None
        finally:
            executor.close()


def add_method_args(parser) -> None:
    """``--method`` (repeatable, default csm) and ``--param [METHOD.]KEY=VALUE``."""
    parser.add_argument(
        "--method",
        action="append",
        default=None,
        help="detector name (repeatable; default: csm). See `csm-bench methods`.",
    )
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="[METHOD.]KEY=VALUE",
        help="detector parameter; VALUE is parsed as JSON when it can be "
        "(e.g. --param canny.thresholds=[50,150])",
    )
