"""``csm-bench stream``: contour detection on a video or camera, timed per method.

With ``--truth DIR`` (the folder of ``csm-bench generate --sequence``) every frame of
every method is also scored against the frame's ground truth, by the code of the runner's
walking sequences (:func:`benchmarks.running.sequences.score_maps`).
"""

from __future__ import annotations

from pathlib import Path

from benchmarks.cli import CliError
from benchmarks.cli.common import add_method_args, check_out_dir
from benchmarks.cli.detect import parse_params
from benchmarks.files.limits import MAX_FRAME_SIDE, MAX_MODEL_PIXELS

HELP = "Run methods on each frame of a video or camera; report fps and write an annotated video."
DESCRIPTION = (
    f"{HELP} Each method first runs once on the first frame, timed apart (first ms): one-off "
    "start-up, such as numba loading the compiled CSM kernel, is left out of fps, mean and p95. "
    "With --truth DIR (written by `csm-bench generate --sequence`), every frame is also scored "
    "against its ground truth: tolerance F1, part recall, flicker, false contours on the "
    "ground, and the distance at which the first step's nosing (or the obstacle's first part) "
    "is found and then kept."
)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("stream", help=HELP, description=DESCRIPTION)
    p.add_argument("source", metavar="VIDEO_OR_CAMERA_INDEX", help="video file or camera index")
    add_method_args(p)
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="annotated video (.mp4, .avi, .mkv); the speed table is saved beside it "
        "as <name>_stats.json and <name>_stats.csv, and with --truth the scores as "
        "<name>_sequences.csv (per frame) and <name>_sequence_parts.csv (per part)",
    )
    p.add_argument(
        "--truth",
        type=Path,
        default=None,
        metavar="DIR",
        help="score every frame against the ground truth in DIR (csm-bench generate "
        "--sequence); the frames are given as gray (--input gray) unless --input rgb, as "
        "generated; not with --size",
    )
    p.add_argument(
        "--max-frames",
        type=int,
        default=None,
        help="stop after N frames (default: whole video; 300 for a camera)",
    )
    p.add_argument(
        "--size",
        default=None,
        metavar="WxH",
        help=f"resize frames, e.g. 640x480; each side at most {MAX_FRAME_SIDE}, and at most "
        f"{MAX_MODEL_PIXELS} pixels (1920x1080 fits) for the learned models (hed, hed-int8, "
        "onnx)",
    )
    p.add_argument(
        "--input",
        choices=["rgb", "gray"],
        default=None,
        help="the frame every method is given: rgb (default; csm, sobel and canny turn it "
        "into float64 gray in their timed call) or gray (uint8 luma, cv2.COLOR_BGR2GRAY, "
        "converted once per frame outside the timed calls; csm then runs its compiled "
        "kernel; the default with --truth: the generated frames are gray). The learned "
        "models (hed, hed-int8, onnx) need colour: gray is refused for them",
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=run)


def format_table(stats) -> str:
    """The speed table as aligned text; ``first ms`` is the warm-up call, not a frame."""
    header = f"{'method':<12} {'frames':>7} " + " ".join(
        f"{c:>9}" for c in ("fps", "mean ms", "p95 ms", "first ms")
    )
    lines = [header, "-" * len(header)]
    for s in stats:
        lines.append(
            f"{s.method:<12} {s.frames:>7d} {s.fps:>9.1f} {s.mean_ms:>9.2f} {s.p95_ms:>9.2f} "
            f"{s.first_ms:>9.2f}"
        )
    return "\n".join(lines)


def _headline(parts) -> tuple[str, dict]:
    """The part a summary reports: the critical one (the first step's nosing), else the
    obstacle's first (nearest) part."""
    critical = parts[parts["critical"]]
    row = (critical if len(critical) else parts).iloc[0]  # every obstacle has parts
    return str(row["part"]), row


def format_scores(tables: dict) -> str:
    """The sequence scores per method as aligned text: means over the frames, and the
    distance at which the headline part (:func:`_headline`) is first found and kept."""
    frames, parts = tables["sequences"], tables["sequence_parts"]
    name, _ = _headline(parts[parts["method"] == parts["method"].iloc[0]])
    header = (
        f"{'method':<12} {'tol F1':>7} {'parts':>6} {'flicker':>8} {'ground':>7} "
        f"{name + ' found m':>16} {'kept m':>7}"
    )
    lines = [header, "-" * len(header)]
    for method, rows in frames.groupby("method", sort=False):
        _, part = _headline(parts[parts["method"] == method])

        def metres(value):
            return "never" if value != value else f"{value:.2f}"  # NaN: never

        lines.append(
            f"{method:<12} {rows['tol_f1'].mean():>7.3f} {rows['part_recall'].mean():>6.3f} "
            f"{rows['flicker'].mean():>8.3f} {rows['ground_false_rate'].mean():>7.4f} "
            f"{metres(part['found_distance_m']):>16} {metres(part['kept_distance_m']):>7}"
        )
    return "\n".join(lines)


def _truth_lead(manifest: dict) -> dict:
    """The leading columns of a generated sequence's tables, from its manifest: one
    degradation gives its kind and level, none ``"none"`` and 0, several their kinds
    joined by "+" and a NaN level."""
    steps = manifest.get("degradations", [])
    kind, level = "none", 0.0
    if len(steps) == 1:
        kind, level = steps[0]["kind"], float(steps[0]["level"])
    elif steps:
        kind, level = "+".join(s["kind"] for s in steps), float("nan")
    return {
        "obstacle": manifest["obstacle"],
        "seed": manifest["seed"],
        "degradation": kind,
        "level": level,
    }


def _score_truth(maps: dict, truth, manifest: dict, max_frames) -> dict:
    """Both sequence tables of every method's maps (``csm-bench stream --truth``)."""
    import pandas as pd

    from benchmarks.running.sequence_runner import labelled_tables
    from benchmarks.running.sequences import score_maps

    expected = len(truth) if max_frames is None else min(max_frames, len(truth))
    counts = {len(m) for m in maps.values()}
    if counts != {expected}:
        raise CliError(
            f"Invalid --truth. The video should have {expected} frames, as the truth. "
            f"Got: {counts.pop()} frames read"
        )
    shape = next(iter(maps.values()))[0].shape
    if shape != truth[0].contour.shape:
        raise CliError(
            f"Invalid --truth. The video's frames should be {truth[0].contour.shape[1]}x"
            f"{truth[0].contour.shape[0]}, as the truth. Got: {shape[1]}x{shape[0]}"
        )
    tables = {}
    lead = _truth_lead(manifest)
    for method, method_maps in maps.items():
        scores = score_maps(method_maps, truth[:expected])
        for name, table in labelled_tables(scores, {"method": method, **lead}).items():
            tables.setdefault(name, []).append(table)
    return {name: pd.concat(parts, ignore_index=True) for name, parts in tables.items()}


def run(args) -> int:
    import baselines
    from bench_common.atomic import atomic_write_csv, atomic_write_json
    from bench_common.naming import display_name
    from benchmarks.files.sequence_files import check_video, read_sequence
    from benchmarks.running.video import parse_size, stream

    methods = list(dict.fromkeys(args.method or ["csm"]))
    if args.max_frames is not None and args.max_frames < 1:
        raise CliError(f"Invalid --max-frames. Should be >= 1. Got: {args.max_frames}")
    if args.truth is not None and args.size is not None:
        raise CliError(
            f"Invalid --size. The truth is at the generated size: give no --size with "
            f"--truth. Got: {args.size!r}"
        )
    size = parse_size(args.size) if args.size is not None else None
    params = parse_params(args.param, methods)
    detectors = {m: baselines.get(m, **params[m]) for m in methods}
    if args.out is not None:
        check_out_dir(args.out, file=True)
    truth = manifest = None
    if args.truth is not None:
        truth, manifest = read_sequence(args.truth)
        check_video(args.source, args.truth, truth)
    input = args.input or ("gray" if truth is not None else "rgb")
    maps = {m: [] for m in methods}
    stats = stream(
        args.source,
        detectors,
        out=args.out,
        max_frames=args.max_frames,
        size=size,
        input=input,
        progress=not args.no_progress,
        on_frame=None if truth is None else lambda name, edges: maps[name].append(edges),
    )
    print(format_table(stats))
    tables = None
    if truth is not None:
        tables = _score_truth(maps, truth, manifest, args.max_frames)
        print()
        print(format_scores(tables))
    if args.out is not None:
        rows = [s.to_dict() for s in stats]
        base = args.out.with_name(args.out.stem + "_stats")
        meta = {
            "source": args.source,
            "size": args.size,
            "input": input,
            "threads": 1,
            "methods": {m: d.spec() for m, d in detectors.items()},
            "stats": rows,
        }
        atomic_write_json(base.with_suffix(".json"), meta)
        atomic_write_csv(base.with_suffix(".csv"), rows)
        print(
            f"annotated video: {display_name(args.out)}; "
            f"stats: {display_name(base.with_suffix('.json'))}"
        )
        for name, table in (tables or {}).items():
            path = args.out.with_name(f"{args.out.stem}_{name}.csv")
            atomic_write_csv(path, table)
            print(f"{name.replace('_', ' ')}: {display_name(path)}")
    return 0
