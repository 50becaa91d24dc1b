"""``csm-bench tune-defaults``: choose CSM's default preset by the paper's own procedure."""

from __future__ import annotations

from benchmarks.cli import CliError
from benchmarks.cli.common import check_out_dir

HELP = (
    "Choose CSM's defaults (baselines/presets/paper-ga.json) with the paper's GA and fitness "
    "on tuning scenes that no profile evaluates, without ground truth."
)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("tune-defaults", help=HELP, description=HELP)
    p.add_argument(
        "--out",
        default=None,
        metavar="FILE",
        help="preset JSON to write (default: baselines/presets/paper-ga.json of this tree)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a small budget and one seed (a smoke run; needs --out)",
    )
    p.add_argument("--workers", type=int, default=None, help="fitness worker processes")
    p.set_defaults(func=run)


def _configs_text(configs) -> str:
    return " + ".join(f"{c['m']}x{c['n']} @ {c['threshold']:.1f}" for c in configs)


def run(args) -> int:
    import time

    from bench_common.atomic import atomic_write_json
    from benchmarks.studies import tune_defaults as td

    if args.workers is not None and args.workers < 1:
        raise CliError(f"Invalid --workers. Should be >= 1. Got: {args.workers}")
    if args.quick and args.out is None:
        raise CliError(f"--quick needs --out: a smoke run must not replace {str(td.DEFAULT_OUT)!r}")
    out = td.DEFAULT_OUT if args.out is None else check_out_dir(args.out, file=True)
    started = time.perf_counter()
    budget = {}
    if args.quick:
        budget = {
            "population": 8,
            "generations": 3,
            "scenes": td.tuning_scenes(seeds=td.SEEDS[:1], noise=td.NOISE[:2]),
        }
    doc = td.tune(workers=args.workers, **budget)
    doc["procedure"]["elapsed_s"] = round(time.perf_counter() - started, 1)
    atomic_write_json(out, doc)
    print(f"{'variant':<13} {'paper fitness':>13} {'density':>8} {'tol F1*':>8}  configurations")
    for c in doc["candidates"]:
        print(
            f"{c['variant']:<13} {c['fitness']:>13.4f} {c['density']:>8.3f} "
            f"{c['information_tol_f1']:>8.3f}  {_configs_text(c['configs'])}"
        )
    print("* information only: against the true contours, not used for the choice")
    print(
        f"chosen {doc['procedure']['variant']}: {_configs_text(doc['configs'])}, "
        f"seams={doc['seams']}, paper fitness {doc['fitness']:.4f} -> {out}"
    )
    return 0
