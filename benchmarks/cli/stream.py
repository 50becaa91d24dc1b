"""``csm-bench stream``: contour detection on a video or camera, timed per method."""

from __future__ import annotations

from pathlib import Path

from ..limits import MAX_FRAME_SIDE, MAX_MODEL_PIXELS
from . import CliError
from .common import add_method_args, check_out_dir
from .detect import parse_params

HELP = "Run methods on each frame of a video or camera; report fps and write an annotated video."
DESCRIPTION = (
    f"{HELP} Each method first runs once on the first frame, timed apart (first ms): one-off "
    "start-up, such as numba loading the compiled CSM kernel, is left out of fps, mean and p95."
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
        "as <name>_stats.json and <name>_stats.csv",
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
        default="rgb",
        help="the frame every method is given: rgb (default; csm, sobel and canny turn it "
        "into float64 gray in their timed call) or gray (uint8 luma, cv2.COLOR_BGR2GRAY, "
        "converted once per frame outside the timed calls; csm then runs its compiled "
        "kernel). The learned models (hed, hed-int8, onnx) need colour: gray is refused "
        "for them",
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


def run(args) -> int:
    import baselines
    from bench_common.atomic import atomic_write_csv, atomic_write_json
    from benchmarks.imageio import display_name
    from benchmarks.video import parse_size, stream

    methods = list(dict.fromkeys(args.method or ["csm"]))
    if args.max_frames is not None and args.max_frames < 1:
        raise CliError(f"Invalid --max-frames. Should be >= 1. Got: {args.max_frames}")
    size = parse_size(args.size) if args.size is not None else None
    params = parse_params(args.param, methods)
    detectors = {m: baselines.get(m, **params[m]) for m in methods}
    if args.out is not None:
        check_out_dir(args.out, file=True)
    stats = stream(
        args.source,
        detectors,
        out=args.out,
        max_frames=args.max_frames,
        size=size,
        input=args.input,
        progress=not args.no_progress,
    )
    print(format_table(stats))
    if args.out is not None:
        rows = [s.to_dict() for s in stats]
        base = args.out.with_name(args.out.stem + "_stats")
        meta = {
            "source": args.source,
            "size": args.size,
            "input": args.input,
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
    return 0
