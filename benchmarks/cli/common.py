"""Arguments shared by several subcommands."""

from __future__ import annotations


def add_executor_args(parser) -> None:
    """``--workers``, ``--executor`` and ``--scheduler``."""
    parser.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: all cores)"
    )
    parser.add_argument(
        "--executor",
        choices=["local", "dask"],
        default="local",
        help="local process pool (default) or a dask.distributed cluster",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="address of an existing dask scheduler (implies --executor dask)",
    )


def executor_from_args(args):
    from ..executor import make_executor

    return make_executor(args.executor, workers=args.workers, scheduler=args.scheduler)


def run_profile_from_args(args, profile, *, force: bool = False):
    """Run ``profile`` into ``args.out`` with the executor options of ``args``.

    On Ctrl-C, prints one line saying how much finished (it is cached) and how to
    resume, and exits with status 130.
    """
    import sys

    from ..runner import RunInterrupted, run_profile
    from . import CliError

    if args.out.exists() and not args.out.is_dir():
        raise CliError(f"--out exists and is not a directory: {str(args.out)!r}")
    executor = executor_from_args(args)
    try:
        return run_profile(
            profile, args.out, executor=executor, force=force, progress=not args.no_progress
        )
    except RunInterrupted as exc:
        print(
            f"csm-bench {args.command}: interrupted: {exc.done}/{exc.total} tasks finished and "
            f"cached in {args.out / 'cache'}; run the same command again to resume.",
            file=sys.stderr,
        )
        raise SystemExit(130) from None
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
