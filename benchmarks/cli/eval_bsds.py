"""``csm-bench eval-bsds``: the BSDS500 boundary benchmark for a method or PNG maps."""

from __future__ import annotations

from pathlib import Path

from benchmarks.cli import CliError
from benchmarks.cli.common import add_executor_args, check_out_dir, locked_out
from benchmarks.cli.detect import parse_params
from benchmarks.files.limits import MAX_BSDS_MAX_DIST, MAX_THRESHOLDS
from benchmarks.running import provenance

HELP = "Evaluate a method (or a folder of PNG maps) on BSDS500: ODS, OIS, AP, R50."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "eval-bsds",
        help=HELP,
        description=HELP + " The last line printed is 'ODS=... OIS=... AP=... R50=...'.",
    )
    p.add_argument(
        "--root", required=True, type=Path, help="BSDS500 folder (images/, groundTruth/)"
    )
    p.add_argument("--split", default="val", help="split folder name (default: val)")
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--method", help="registered detector, see `csm-bench methods`")
    source.add_argument(
        "--predictions",
        type=Path,
        help="folder of <image_id>.png soft maps, 0-255 (255 = surest boundary)",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="detector parameter; VALUE is parsed as JSON when it can be",
    )
    p.add_argument("--out", required=True, type=Path, help="output directory")
    add_executor_args(p)
    p.add_argument("--limit", type=int, default=None, help="evaluate only the first N images")
    p.add_argument("--force", action="store_true", help="recompute cached images")
    p.add_argument(
        "--thresholds",
        type=int,
        default=99,
        help=f"number of thresholds, 1 to {MAX_THRESHOLDS} (default: 99)",
    )
    p.add_argument(
        "--max-dist",
        type=float,
        default=0.0075,
        help=f"matching tolerance, fraction of the image diagonal, at most {MAX_BSDS_MAX_DIST} "
        "(default: 0.0075)",
    )
    p.add_argument(
        "--nms",
        action="store_true",
        help="apply the standard edge NMS of HED/RCF/BDCN evaluations (Dollar's edgesNms: "
        "convTri smoothing, r=1, s=5, m=1.01) to the soft maps before thresholding; "
        "works with --method and --predictions",
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.param and args.predictions is not None:
        raise CliError("--param applies to --method, not to --predictions")
    if args.limit is not None and args.limit < 1:
        raise CliError(f"Invalid --limit. Should be >= 1. Got: {args.limit}")
    if not 1 <= args.thresholds <= MAX_THRESHOLDS:
        raise CliError(
            f"Invalid --thresholds. Should be in [1, {MAX_THRESHOLDS}] (the standard is 99). "
            f"Got: {args.thresholds}"
        )
    if not 0 < args.max_dist <= MAX_BSDS_MAX_DIST:  # NaN fails too
        raise CliError(
            f"Invalid --max-dist. Should be in (0, {MAX_BSDS_MAX_DIST}] (the standard is "
            f"0.0075; the memory grows with its square). Got: {args.max_dist}"
        )
    check_out_dir(args.out)
    params = parse_params(args.param, [args.method])[args.method] if args.method else None
    with locked_out(args.out):
        return _evaluate(args, params)


def _evaluate(args, params) -> int:
    """Evaluate into ``args.out`` (locked by the caller) and write the results files."""
    from bench_common.naming import display_name
    from bench_common.results.bsds import PR_CURVE, write_bsds_run
    from benchmarks.bsds.evaluate import image_best
    from benchmarks.bsds.plots import plot_pr_curves
    from benchmarks.bsds.runner import evaluate_split

    out: Path = args.out
    result = evaluate_split(
        args.root,
        args.split,
        method=args.method,
        params=params,
        predictions=args.predictions,
        cache_dir=out / "cache",
        workers=args.workers,
        executor=args.executor,
        scheduler=args.scheduler,
        limit=args.limit,
        force=args.force,
        n_thresholds=args.thresholds,
        max_dist=args.max_dist,
        nms=args.nms,
        progress=not args.no_progress,
    )
    s = result.summary
    label = args.method or display_name(args.predictions.name)
    per_image = []
    for r in result.per_image:
        best = image_best(r["counts"])
        per_image.append(
            {
                "image_id": r["image_id"],
                "threshold": round(best["threshold"], 6),
                "recall": round(best["recall"], 6),
                "precision": round(best["precision"], 6),
                "f": round(best["f"], 6),
                "cpu_seconds": round(r["seconds"], 3),
                "cached": r["cached"],
            }
        )
    thr_rows = [
        {"threshold": round(float(t), 6), "recall": float(r), "precision": float(p), "f": float(f)}
        for t, r, p, f in zip(s.thresholds, s.recall, s.precision, s.f)
    ]
    scores = s.scores()
    summary = {
        "label": label,
        "source": result.source,
        "split": args.split,
        "root": str(args.root),
        **scores,
        "protocol": {
            **result.protocol,
            "thresholds": "k/(n+1), k=1..n, bmap = pb >= t",
            "thinning": "skimage.morphology.thin",
            "matching": "min-cost max-cardinality one-to-one within max_dist * diagonal",
            "ods": "collect_eval_bdry.m maxF: 100-step linear interpolation between thresholds",
            "ois": "per-image first argmax F over thresholds (no interpolation), counts summed",
            "ap": "collect_eval_bdry.m Area_PR: interp1 at recall 0:0.01:1, NaN->0, sum*0.01",
            "r50": "edgesEvalDir.m: recall interpolated at precision max(min P, 0.5)",
            "normalisation": "strength_range if the detector has one, else / image max; PNG / 255",
        },
        "provenance": provenance.collect(
            arguments={k: str(v) for k, v in vars(args).items() if k != "func"},
            cpu_seconds_total=round(sum(r["seconds"] for r in result.per_image), 3),
            images_from_cache=sum(bool(r["cached"]) for r in result.per_image),
        ),
    }
    write_bsds_run(
        out,
        summary=summary,
        scores=scores,
        thresholds=thr_rows,
        per_image=per_image,
        counts=[r["counts"].to_dict() for r in result.per_image],
    )
    plot_pr_curves({label: s}, out / PR_CURVE, title=f"BSDS500 {args.split}")
    print(f"{s.n_images} images; results in {display_name(out)}")
    print(s.line())
    return 0
