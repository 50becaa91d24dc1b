"""``csm-bench generate``: write a dataset of synthetic scenes with exact ground truth.

Each scene is four files in ``--out``: ``<shape>_<seed>.png`` (image),
``<shape>_<seed>_contour.png``, ``<shape>_<seed>_mask.png`` and ``<shape>_<seed>.json``
(every parameter, the seed and the degradations); ``synthetic.read_scene`` loads one back.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from tqdm import tqdm

from bench_common.atomic import atomic_write_bytes
from bench_common.naming import unknown_name_error

from . import CliError
from .common import check_out_dir

DEFAULT_SHAPES = "rectangle,triangle,circle"


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "generate",
        help="Write synthetic scenes (image, mask, contour, JSON sidecar).",
        description="Write synthetic scenes with exact ground truth: for each shape and "
        "each of COUNT seeds (SEED, SEED+1, ...), an image PNG, a contour PNG, a mask PNG "
        "(0/255) and a JSON sidecar with every parameter.",
    )
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--shapes",
        default=DEFAULT_SHAPES,
        metavar="LIST",
        help=f"comma-separated scenes (default: {DEFAULT_SHAPES}; also staircase, door, and "
        "the obstacles in perspective stairs_up, stairs_down, curb, pole, bollard, "
        "wall_door, pillar)",
    )
    parser.add_argument("--count", default="1", metavar="N", help="scenes per shape (default: 1)")
    parser.add_argument(
        "--size",
        default="256x256",
        metavar="HxW",
        help="image size as HEIGHTxWIDTH in pixels, or one number for a square (default: 256x256)",
    )
    parser.add_argument(
        "--seed",
        default="0",
        metavar="S",
        help="seed of the first scene; scene i of a shape uses S+i, which also seeds "
        "its degradations (default: 0)",
    )
    parser.add_argument(
        "--antialias",
        default="1",
        metavar="K",
        help="supersampling per axis for the image only (default: 1, none)",
    )
    parser.add_argument(
        "--degrade",
        action="append",
        default=[],
        metavar="KIND=LEVEL",
        help="degradation applied after rendering, repeatable, applied in order "
        "(kinds: gaussian_noise, salt_pepper, blur, illumination, jpeg, and the body-camera "
        "motion_blur_vertical, motion_blur_horizontal, defocus, low_light, over_exposure, "
        "vignetting)",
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


def _steps(items: list[str]) -> list[tuple[str, float]]:
    steps = []
    for item in items:
        kind, sep, level = item.partition("=")
        try:
            value = float(level)
        except ValueError:
            value = None
        if not sep or not kind or value is None:
            raise CliError(f"Invalid --degrade. Should be KIND=LEVEL, e.g. blur=1.5. Got: {item!r}")
        steps.append((kind.strip(), value))
    return steps


def _check_room(out: Path, *, count: int, shapes: int, size: tuple[int, int]) -> None:
    """A CliError naming --count when the scenes cannot fit on the disk that holds ``out``.

    A scene's files (image, contour, mask PNGs and a JSON sidecar) take at most about
    three bytes a pixel: PNG never grows uint8 data by more than a few bytes per row.
    """
    folder = next(f for f in (out, *out.parents) if f.exists())
    free = shutil.disk_usage(folder).free
    need = count * shapes * (3 * size[0] * size[1] + 4096)
    if need > free:
        raise CliError(
            f"Invalid --count. {count * shapes} scenes of {size[0]}x{size[1]} need up to "
            f"{need / 1e9:.3g} GB and {str(folder)!r} has {free / 1e9:.3g} GB free. "
            f"Got: {count} for {shapes} shape(s)"
        )


def run(args) -> int:
    import synthetic
    from benchmarks.imageio import display_name

    shapes = [s.strip() for s in args.shapes.split(",") if s.strip()]
    if not shapes:
        raise CliError(f"Invalid --shapes. Should name at least one shape. Got: {args.shapes!r}")
    for shape in shapes:
        if shape not in synthetic.SCENES:
            raise unknown_name_error("shape", shape, synthetic.SCENES)
    if len(set(shapes)) != len(shapes):  # the same files would be written twice
        raise CliError(f"Invalid --shapes. Should not repeat a shape. Got: {args.shapes!r}")
    count = _integer(args.count, "--count", minimum=1)
    seed = _integer(args.seed, "--seed", minimum=0)
    antialias = _integer(args.antialias, "--antialias", minimum=1)
    size = _size(args.size)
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
