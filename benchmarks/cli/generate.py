"""``csm-bench generate``: write a dataset of synthetic scenes with exact ground truth.

Each scene is four files in ``--out``: ``<shape>_<seed>.png`` (image),
``<shape>_<seed>_contour.png``, ``<shape>_<seed>_mask.png`` and ``<shape>_<seed>.json``
(every parameter, the seed and the degradations); ``synthetic.read_scene`` loads one back.

With ``--sequence OBSTACLE --frames N`` it writes a walk towards an obstacle instead
(:func:`synthetic.walk.make_sequence`): a lossless video and every frame's ground truth
(:mod:`benchmarks.files.sequence_files`), which ``csm-bench stream VIDEO --truth DIR`` scores.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from tqdm import tqdm

from bench_common.atomic import atomic_write_bytes
from bench_common.naming import unknown_name_error
from benchmarks.cli import CliError
from benchmarks.cli.common import check_out_dir

DEFAULT_SHAPES = "rectangle,triangle,circle"
DEFAULT_SIZE = "256x256"
#: The default size of a sequence's frames (a quarter of 480x640).
DEFAULT_SEQUENCE_SIZE = "240x320"


def _distances() -> str:
    """Each obstacle's default distance, from the registry."""
    from synthetic.obstacles import OBSTACLES

    return ", ".join(f"{k} {v.params['distance'][0]:g} m" for k, v in OBSTACLES.items())


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "generate",
        help="Write synthetic scenes (image, mask, contour, JSON sidecar).",
        description="Write synthetic scenes with exact ground truth: for each shape and "
        "each of COUNT seeds (SEED, SEED+1, ...), an image PNG, a contour PNG, a mask PNG "
        "(0/255) and a JSON sidecar with every parameter. With --sequence OBSTACLE "
        "--frames N: a walk towards an obstacle at 1.4 m/s with bob, sway and roll, as a "
        "lossless video (sequence.mkv, FFV1) plus every frame's files (frame_NNNN*.png, "
        "frame_NNNN.json with the critical parts), motion.npz (where each pixel of a frame "
        "is in the next) and sequence.json (time, camera and distance of every frame); "
        "`csm-bench stream DIR/sequence.mkv --truth DIR` scores it.",
    )
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--shapes",
        default=None,
        metavar="LIST",
        help=f"comma-separated scenes (default: {DEFAULT_SHAPES}; also staircase, door, and "
        "the obstacles in perspective stairs_up, stairs_down, curb, pole, bollard, "
        "wall_door, pillar)",
    )
    parser.add_argument("--count", default=None, metavar="N", help="scenes per shape (default: 1)")
    parser.add_argument(
        "--sequence",
        default=None,
        metavar="OBSTACLE",
        help="write a walking sequence towards this obstacle instead of scenes (stairs_up, "
        "stairs_down, curb, pole, bollard, wall_door, pillar); needs --frames",
    )
    parser.add_argument(
        "--frames",
        default=None,
        metavar="N",
        help="frames of the --sequence, at least 1 (the walk, 1.4 m/s, must end at least "
        "0.5 m before the obstacle, which stands --distance ahead)",
    )
    parser.add_argument(
        "--distance",
        default=None,
        metavar="M",
        help="metres from the first frame's camera to the obstacle's front (default: the "
        f"obstacle's own: {_distances()}); the wearable profile's walks give theirs in "
        "params.distance",
    )
    parser.add_argument(
        "--fps", default="30", metavar="F", help="frames per second of the --sequence (default: 30)"
    )
    parser.add_argument(
        "--size",
        default=None,
        metavar="HxW",
        help=f"image size as HEIGHTxWIDTH in pixels, or one number for a square (default: "
        f"{DEFAULT_SIZE}; {DEFAULT_SEQUENCE_SIZE} for a --sequence)",
    )
    parser.add_argument(
        "--seed",
        default="0",
        metavar="S",
        help="seed of the first scene; scene i of a shape uses S+i, which also seeds "
        "its degradations; a --sequence's textures and noise (default: 0)",
    )
    parser.add_argument(
        "--antialias",
        default=None,
        metavar="K",
        help="supersampling per axis for the image only (default: 1 for the flat shapes; "
        "for obstacles and a --sequence the renderer's default, as in the profiles)",
    )
    parser.add_argument(
        "--degrade",
        action="append",
        default=[],
        metavar="KIND=LEVEL[,OPTION=VALUE...]",
        help="degradation applied after rendering, repeatable, applied in order "
        "(kinds: gaussian_noise, salt_pepper, blur, illumination, jpeg, and the body-camera "
        "motion_blur_vertical, motion_blur_horizontal, motion_blur (option angle in degrees, "
        "[0, 180), counter-clockwise, 0 horizontal: motion_blur=5,angle=30), defocus, "
        "low_light, over_exposure, vignetting)",
    )
    parser.set_defaults(func=run)
    return parser


def _integer(text: str, option: str, *, minimum: int) -> int:
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value < minimum:
        raise CliError(f"Invalid {option}. Should be an integer >= {minimum}. Got: {text!r}")
    return value


def _size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    try:
        numbers = [int(p) for p in parts]
    except ValueError:
        numbers = []
    if len(numbers) == 1:
        numbers *= 2
    if len(numbers) != 2:
        raise CliError(f"Invalid --size. Should be HEIGHTxWIDTH, e.g. 256x256. Got: {text!r}")
    return numbers[0], numbers[1]


def _steps(items: list[str]) -> list[tuple]:
    """Each ``--degrade KIND=LEVEL[,OPTION=VALUE...]`` as a checked step of
    :func:`synthetic.apply_degradations`: a ``(kind, level)`` pair, or a ``(kind, level,
    options)`` triple when options are given."""
    import synthetic

    steps = []
    for item in items:
        pairs = []
        for part in item.split(","):
            name, sep, text = part.partition("=")
            try:
                value = float(text)
            except ValueError:
                value = None
            pairs.append((name.strip(), value if sep else None))
        names = [name for name, _ in pairs]
        if any(not name or value is None for name, value in pairs):
            raise CliError(
                "Invalid --degrade. Should be KIND=LEVEL[,OPTION=VALUE...], e.g. blur=1.5 or "
                f"motion_blur=5,angle=30. Got: {item!r}"
            )
        repeated = [name for k, name in enumerate(names) if k and name in names[1:k]]
        if repeated:
            raise CliError(
                f"Invalid --degrade. Should not repeat an option ({repeated[0]!r}). Got: {item!r}"
            )
        (kind, level), *options = pairs
        step = (kind, level, dict(options)) if options else (kind, level)
        try:
            steps += synthetic.check_steps([step])
        except ValueError as exc:
            raise CliError(f"Invalid --degrade {item!r}: {exc}") from None
    return steps


def _check_room(
    out: Path, *, count: int, shapes: int, size: tuple[int, int], per_pixel=3, option="--count"
) -> None:
    """A CliError naming ``option`` when the scenes cannot fit on the disk that holds ``out``.

    A scene's files (image, contour, mask PNGs and a JSON sidecar) take at most about
    three bytes a pixel (``per_pixel``): PNG never grows uint8 data by more than a few
    bytes per row.
    """
    folder = next(f for f in (out, *out.parents) if f.exists())
    free = shutil.disk_usage(folder).free
    need = count * shapes * (per_pixel * size[0] * size[1] + 4096)
    if need > free:
        raise CliError(
            f"Invalid {option}. {count * shapes} scenes of {size[0]}x{size[1]} need up to "
            f"{need / 1e9:.3g} GB and {str(folder)!r} has {free / 1e9:.3g} GB free. "
            f"Got: {count} for {shapes} shape(s)"
        )


#: Bytes a pixel of a sequence's frame may take on disk: four PNGs (image, contour, mask,
#: ground), the video's frame (three channels, FFV1 compresses) and the motion field
#: (two float64).
SEQUENCE_BYTES_PER_PIXEL = 4 + 3 + 16


def _number(text: str, option: str, low: float, high: float) -> float:
    try:
        value = float(text)
    except ValueError:
        value = None
    if value is None or not low <= value <= high:
        raise CliError(
            f"Invalid {option}. Should be a number in [{low:g}, {high:g}]. Got: {text!r}"
        )
    return value


def _run_sequence(args) -> int:
    """``--sequence``: render the walk, degrade it and write it, frame by frame
    (benchmarks.files.sequence_files)."""
    from bench_common.naming import display_name
    from benchmarks.files.sequence_files import MANIFEST, VIDEO, write_sequence
    from benchmarks.running.cases import degradation_seed
    from benchmarks.running.sequences import degrade_frames, degrade_sequence
    from synthetic.obstacles import OBSTACLES
    from synthetic.walk import iter_sequence, make_sequence

    for option, value in (("--shapes", args.shapes), ("--count", args.count)):
        if value is not None:
            raise CliError(f"Invalid {option}. A --sequence has one obstacle. Got: {value!r}")
    if args.sequence not in OBSTACLES:
        raise unknown_name_error("obstacle", args.sequence, OBSTACLES)
    if args.frames is None:
        raise CliError("Invalid --sequence. Should come with --frames N. Got: no --frames")
    frames = _integer(args.frames, "--frames", minimum=1)
    fps = _number(args.fps, "--fps", 1.0, 1000.0)
    seed = _integer(args.seed, "--seed", minimum=0)
    scene = {}
    if args.antialias is not None:
        scene["antialias"] = _integer(args.antialias, "--antialias", minimum=1)
    if args.distance is not None:
        low, high = OBSTACLES[args.sequence].params["distance"][1:3]
        scene["distance"] = _number(args.distance, "--distance", low, high)
    size = _size(args.size or DEFAULT_SEQUENCE_SIZE)
    steps = _steps(args.degrade)
    # The noise of the profiles' walks (benchmarks.running.sequence_runner): one degradation on a
    # walk of seed S reproduces that walk's frames.
    noise_seed = degradation_seed(seed, "+".join(step[0] for step in steps), stream=2)
    # Fail on a walk into the obstacle (the walk made at the smallest size), a bad size or
    # a bad level (one plain frame at that size) before anything is written.
    make_sequence(args.sequence, frames=frames, fps=fps, **{**scene, "size": (8, 8)})
    probe = make_sequence(
        args.sequence, frames=1, size=size, shadows=False, **{**scene, "antialias": 1}
    )
    degrade_sequence(probe, steps, seed=noise_seed)
    out = check_out_dir(args.out)
    _check_room(
        out,
        count=frames,
        shapes=1,
        size=size,
        per_pixel=SEQUENCE_BYTES_PER_PIXEL,
        option="--frames",
    )
    print(f"Rendering {frames} frames of {args.sequence} at {size[0]}x{size[1]}", file=sys.stderr)
    # Rendered, degraded and written frame by frame: a few frames in memory, whatever --frames.
    walk = iter_sequence(args.sequence, frames=frames, fps=fps, size=size, seed=seed, **scene)
    walk = degrade_frames(walk, steps, seed=noise_seed)
    with tqdm(total=frames, desc="write", unit="frame", file=sys.stderr) as bar:
        write_sequence(walk, out, fps=fps, seed=seed, progress=bar.update)
    print(
        f"Wrote a sequence of {frames} frames of {args.sequence} to {display_name(out)}: "
        f"{VIDEO} (lossless) and the truth of every frame ({MANIFEST})"
    )
    return 0


def run(args) -> int:
    import synthetic
    from bench_common.naming import display_name

    if args.sequence is not None:
        return _run_sequence(args)
    if args.frames is not None:
        raise CliError(f"Invalid --frames. Should come with --sequence. Got: {args.frames!r}")
    if args.distance is not None:
        raise CliError(f"Invalid --distance. Should come with --sequence. Got: {args.distance!r}")
    shapes_text = DEFAULT_SHAPES if args.shapes is None else args.shapes
    shapes = [s.strip() for s in shapes_text.split(",") if s.strip()]
    if not shapes:
        raise CliError(f"Invalid --shapes. Should name at least one shape. Got: {shapes_text!r}")
    for shape in shapes:
        if shape not in synthetic.SCENES:
            raise unknown_name_error("shape", shape, synthetic.SCENES)
    if len(set(shapes)) != len(shapes):  # the same files would be written twice
        raise CliError(f"Invalid --shapes. Should not repeat a shape. Got: {shapes_text!r}")
    count = _integer("1" if args.count is None else args.count, "--count", minimum=1)
    seed = _integer(args.seed, "--seed", minimum=0)
    # None: each shape's own default (1 for the flat shapes, the renderer's for obstacles).
    antialias = (
        None if args.antialias is None else _integer(args.antialias, "--antialias", minimum=1)
    )
    size = _size(args.size or DEFAULT_SIZE)
    steps = _steps(args.degrade)
    # Fail on a bad size, level or shape parameter before anything is written.
    synthetic.apply_degradations(
        synthetic.make_scene(shapes[0], size=size, seed=seed, antialias=antialias).image,
        steps,
        seed=seed,
    )

    out = check_out_dir(args.out)
    _check_room(out, count=count, shapes=len(shapes), size=size)
    written = 0
    with tqdm(total=len(shapes) * count, desc="generate", unit="scene", file=sys.stderr) as bar:
        for shape in shapes:
            for index in range(count):
                scene_seed = seed + index
                scene = synthetic.make_scene(shape, size=size, seed=scene_seed, antialias=antialias)
                if steps:
                    scene = synthetic.degrade_scene(scene, steps, seed=scene_seed)
                for name, data in synthetic.scene_files(scene, f"{shape}_{scene_seed:04d}").items():
                    atomic_write_bytes(out / name, data)
                    written += 1
                bar.update()
    print(f"Wrote {len(shapes) * count} scenes ({written} files) to {display_name(out)}")
    return 0
