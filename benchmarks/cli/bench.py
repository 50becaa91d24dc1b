"""``csm-bench bench``: the metrics regression check and the timing benchmarks (``tox -e bench``).

1. Run the profile (reusing the results cache in ``--out``) and compare every metric
   with the baseline; print every difference beyond tolerance, and the CPU that made
   the baseline beside this one. Any difference, improvements included, makes the exit
   code 1 until the new numbers are accepted with ``--update-baseline``. A shipped
   profile's baseline is ``benchmarks/baseline/<name>.json``; a profile file's is
   ``<file stem>.baseline.json`` beside the file (never in the source tree), unless
   ``--baseline`` names another.
   With ``--measure-spread``, the methods that are not exact across CPUs (ONNX models)
   run again under :data:`benchmarks.checks.regression.SPREAD_VARIANTS`, into
   ``--out/spread/``: with ``--update-baseline`` their spread sets their tolerances,
   without it the check also fails when a tolerance does not cover its spread.
2. With ``--timing`` (the default), run the pytest-benchmark files
   ``benchmarks/checks/bench_*.py`` single-threaded, save their JSON as
   ``benchmark.json``, print the table of ratios to ``cv2.Canny`` and write
   ``timing.json``; then build the report, which includes it.
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
from pathlib import Path

from benchmarks.cli import CliError
from benchmarks.cli.common import add_executor_args, check_out_dir, run_profile_from_args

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
        help="baseline JSON file (default: benchmarks/baseline/<name>.json for a shipped "
        "profile, <file stem>.baseline.json beside a profile file)",
    )
    p.add_argument(
        "--update-baseline",
        action="store_true",
        help="accept the numbers of this run: rewrite the baseline and say what changed",
    )
    p.add_argument(
        "--measure-spread",
        action="store_true",
        help="rerun the methods that are not exact across CPUs (ONNX models) with their "
        "float sums reordered, into OUT/spread/; record the spread of each metric (with "
        "--update-baseline) or check that the baseline's tolerances cover it",
    )
    timing = p.add_mutually_exclusive_group()
    timing.add_argument(
        "--timing",
        dest="timing",
        action="store_true",
        default=True,
        help="run the pytest-benchmark timings and write timing.json (the default)",
    )
    timing.add_argument("--no-timing", dest="timing", action="store_false", help="skip the timings")
    p.add_argument("--no-report", action="store_true", help="do not build the report")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    add_executor_args(p)
    p.set_defaults(func=run)


def _command(args, *flags: str, baseline: Path | None = None) -> str:
    """The ``csm-bench bench`` command line of this profile and baseline, plus ``flags``."""
    words = ["csm-bench", "bench", "--profile", str(args.profile)]
    baseline = baseline or args.baseline
    if baseline is not None:
        words += ["--baseline", str(baseline)]
    return " ".join(shlex.quote(w) for w in [*words, *flags])


def _baseline_file(args) -> Path:
    """The baseline file of this invocation, checked before anything runs."""
    from benchmarks.checks import regression

    default = regression.baseline_path(args.profile)
    path = args.baseline or default
    if path.is_dir():
        example = path / default.name
        raise CliError(
            f"--baseline is a directory: {str(path)!r}. It should be the baseline JSON file, "
            f"e.g. {str(example)!r}; create it with "
            f"`{_command(args, '--update-baseline', baseline=example)}`."
        )
    if args.update_baseline:  # written after the run: refuse a path below a file now
        check_out_dir(path, option="--baseline", file=True)
    elif not path.is_file():
        raise CliError(
            f"No baseline at {str(path)!r}: the metrics regression check of profile "
            f"{args.profile!r} expects its baseline JSON file there. Create it with "
            f"`{_command(args, '--update-baseline')}`."
        )
    return path


def _load(path: Path, args) -> dict:
    from benchmarks.checks import regression

    baseline = regression.load_baseline(path)
    if baseline.get("upgraded_from") == 1:
        print(
            f"note: {path} is a format 1 baseline (one tolerance per metric for every "
            "method, no CPU recorded); rewrite it as format 2 with "
            f"`{_command(args, '--update-baseline', '--measure-spread')}`.",
            file=sys.stderr,
        )
    return baseline


def _check(args) -> int:
    """Run the profile and compare (or update the baseline); the exit code."""
    from benchmarks.checks import regression
    from benchmarks.running.profiles import load_profile

    profile = load_profile(args.profile)
    check_out_dir(args.out)
    path = _baseline_file(args)
    old = _load(path, args) if path.is_file() else None  # fail before the run, not after
    result = run_profile_from_args(args, profile)
    print(f"{result.metadata['rows']} rows -> {args.out / 'results.csv'}")
    spread = None
    if args.measure_spread:
        spread = regression.measure_spread(
            profile,
            result,
            args.out / "spread",
            workers=args.workers,
            progress=not args.no_progress,
        )
        print(regression.format_spread(spread, None if args.update_baseline else old))

    if args.update_baseline:
        new = regression.baseline_from_table(
            result.table, metadata=result.metadata, previous=old, spread=spread
        )
        regression.save_baseline(path, new)
        print(f"{path}: {regression.summarize_update(old, new)}")
        print(regression.describe_tolerances(new))
        return 0

    if old.get("profile_sha256") not in (None, result.metadata["profile_sha256"]):
        print(
            f"note: profile {profile.name!r} changed since the baseline was recorded.",
            file=sys.stderr,
        )
    status = 0
    diffs = regression.compare(result.table, old)
    if diffs.empty:
        print(f"metrics regression check: every value matches {path} within tolerance.")
    else:
        counts = diffs["change"].value_counts()
        summary = ", ".join(f"{int(n)} {kind}" for kind, n in counts.items())
        print(f"metrics regression check FAILED against {path}: {summary}")
        print(regression.format_differences(diffs))
        status = 1
    gaps = regression.uncovered(spread, old) if spread is not None else None
    if gaps is not None and len(gaps):
        print(f"spread check FAILED: {len(gaps)} measured spreads exceed the tolerances of {path}:")
        print(gaps.to_string(index=False))
        status = 1
    if status:
        print(regression.format_cpus(old))
        print(
            "If the new numbers are intended, accept them with "
            f"`{_command(args, '--update-baseline')}` (add --measure-spread to measure the "
            "spread of the methods that are not exact across CPUs again)."
        )
    return status


def _timing(args) -> int:
    """Run the pytest-benchmark files and write the ratio table; the exit code."""
    from bench_common.results.timing import write_timing
    from benchmarks.checks import timing

    folder = Path(__file__).resolve().parents[1] / "checks"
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
    print(f"timing: {write_timing(rows, args.out, source=timing.timing_source(data))}")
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
