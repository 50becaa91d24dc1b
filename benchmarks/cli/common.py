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
