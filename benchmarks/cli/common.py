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
