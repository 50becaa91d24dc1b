"""``csm-bench bench``: the metrics regression check and the timing benchmarks (``tox -e bench``).

1. Run the profile (reusing the results cache in ``--out``) and compare every metric
   with the committed baseline; print every difference beyond tolerance. Any
   difference, improvements included, makes the exit code 1 until the new numbers are
   accepted with ``--update-baseline``.
2. With ``--timing`` (the default), run the pytest-benchmark files
   ``benchmarks/bench_*.py`` single-threaded, save their JSON as
   ``benchmark.json``, print the table of ratios to ``cv2.Canny`` and write
   ``timing.json``; then build the report, which includes it.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from . import CliError
from .common import add_executor_args, run_profile_from_args

HELP = "Check the metrics against the committed baseline and run the timing benchmarks."

# BLAS and OpenMP read these when they load, so they must be set in the pytest process's
# environment before numpy is imported there.
_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("bench", help=HELP, description=HELP)
    p.add_argument(
        "--profile",
        default="quick",
        help="a shipped profile name or a TOML file (default: quick)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("results/quick"),
        help="results directory; its cache is reused (default: results/quick)",
    )
    p.add_argument(
        "--baseline",
        type=Path,
        default=None,
        help="baseline JSON (default: benchmarks/baseline/<profile name>.json)",
    )
    p.add_argument(
        "--update-baseline",
        action="store_true",
        help="accept the numbers of this run: rewrite the baseline and say what changed",
    )
    p.add_argument(
        "--timing",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="run the pytest-benchmark timings and write timing.json (default: on)",
    )
    p.add_argument("--no-report", action="store_true", help="do not build the report")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    add_executor_args(p)
    p.set_defaults(func=run)


def _check(args) -> int:
    """Run the profile and compare (or update the baseline); the exit code."""
    from .. import regression
    from ..profiles import load_profile

    profile = load_profile(args.profile)
    if args.out.exists() and not args.out.is_dir():
        raise CliError(f"--out exists and is not a directory: {str(args.out)!r}")
    path = args.baseline or regression.baseline_path(profile.name)
    if not args.update_baseline:
        baseline = regression.load_baseline(path)  # fail before the run, not after
    result = run_profile_from_args(args, profile)
    print(f"{result.metadata['rows']} rows -> {args.out / 'results.csv'}")

    if args.update_baseline:
        old = regression.load_baseline(path) if path.is_file() else None
        new = regression.baseline_from_table(result.table, metadata=result.metadata, previous=old)
        regression.save_baseline(path, new)
        print(f"{path}: {regression.summarize_update(old, new)}")
        return 0

    if baseline.get("profile_sha256") not in (None, result.metadata["profile_sha256"]):
        print(
            f"note: profile {profile.name!r} changed since the baseline was recorded.",
            file=sys.stderr,
        )
    diffs = regression.compare(result.table, baseline)
    if diffs.empty:
        print(f"metrics regression check: every value matches {path} within tolerance.")
        return 0
    counts = diffs["change"].value_counts()
    summary = ", ".join(f"{int(n)} {kind}" for kind, n in counts.items())
    print(f"metrics regression check FAILED against {path}: {summary}")
    print(regression.format_differences(diffs))
    print(
        "If the new numbers are intended, accept them with "
        f"`csm-bench bench --profile {args.profile} --update-baseline`."
    )
    return 1


def _timing(args) -> int:
    """Run the pytest-benchmark files and write the ratio table; the exit code."""
    from .. import timing

    folder = Path(__file__).resolve().parent.parent
    files = sorted(str(p) for p in folder.glob("bench_*.py"))
    if not files:
        raise CliError(f"no benchmark files bench_*.py in {str(folder)!r}")
    args.out.mkdir(parents=True, exist_ok=True)
    json_path = args.out / "benchmark.json"
    json_path.unlink(missing_ok=True)  # never report a previous run's timings
    env = dict(os.environ)
    for name in _THREAD_VARIABLES:
        env.setdefault(name, "1")
    env.setdefault("MPLBACKEND", "Agg")
    command = [
        sys.executable,
        "-m",
        "pytest",
        *files,
        "-q",
        "-p",
        "no:cacheprovider",
        "--benchmark-only",
        f"--benchmark-json={json_path}",
    ]
    print("timing:", " ".join(command), flush=True)
    code = subprocess.run(command, env=env, check=False).returncode
    if code != 0:
        print(f"timing benchmarks FAILED (pytest exit code {code}).")
    if not json_path.is_file():
        return 1
    data = timing.load_benchmarks(json_path)
    rows = timing.timing_table(data)
    print(timing.format_markdown(rows))
    print(f"timing: {timing.write_timing(rows, args.out, source=timing.timing_source(data))}")
    return 0 if code == 0 else 1


def run(args) -> int:
    status = _check(args)
    if args.timing:
        status = max(status, _timing(args))
    if not args.no_report:
        from reports import build_report

        paths = build_report(args.out, out=args.out / "report")
        print(f"report: {paths['markdown']}")
    return status
