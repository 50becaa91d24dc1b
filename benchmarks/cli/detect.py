"""``csm-bench detect``: contour maps of any photo (or folder of photos) a user has."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from benchmarks.cli import CliError
from benchmarks.cli.common import add_method_args, check_out_dir
from benchmarks.files.limits import MAX_IMAGE_PIXELS, MAX_MODEL_PIXELS

HELP = (
    "Detect contours in an image or a folder of images and write maps, overlays and a "
    "contact sheet."
)
DESCRIPTION = (
    f"{HELP} Images may have up to {MAX_IMAGE_PIXELS} pixels (8192 x 8192). The learned "
    f"models (hed, hed-int8, onnx) run on the image scaled down to at most {MAX_MODEL_PIXELS} "
    "pixels (1920 x 1080 fits; HED then needs about 1.5 GB of memory), with a warning: "
    "their soft map is scaled back to the image size and thinned there."
)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("detect", help=HELP, description=DESCRIPTION)
    p.add_argument("input", type=Path, help="an image file or a folder of images")
    add_method_args(p)
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


def parse_params(items, methods) -> dict[str, dict]:
    """``[METHOD.]KEY=VALUE`` strings into per-method parameter dicts."""
    params = {m: {} for m in methods}
    for item in items:
        if "=" not in item:
            raise CliError(f"Invalid --param. Should be [METHOD.]KEY=VALUE. Got: {item!r}")
        key, raw = item.split("=", 1)
        try:
            value = json.loads(raw)
        except json.JSONDecodeError:
            value = raw
        if "." in key:
            method, key = key.split(".", 1)
            if method not in params:
                raise CliError(f"Invalid --param {item!r}: method {method!r} is not among --method")
            targets = [method]
        elif len(methods) == 1:
            targets = list(methods)
        else:
            raise CliError(
                f"Invalid --param {item!r}: with several methods, write METHOD.KEY=VALUE"
            )
        for method in targets:
            params[method][key] = value
    return params


def _overlay(image: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """The photo in gray with the contours in red."""
    from csm import as_gray

    gray = np.clip(as_gray(image), 0, 255).astype(np.uint8)
    rgb = np.repeat(gray[:, :, None], 3, axis=2)
    rgb[edges] = (255, 0, 0)
    return rgb


def _panel(tiles: list[np.ndarray], titles: list[str]) -> np.ndarray:
    """Tiles side by side, each with its title above it."""
    import cv2

    from benchmarks.files.imageio import ascii_text

    height = max(t.shape[0] for t in tiles)
    out = []
    for tile, title in zip(tiles, titles, strict=False):
        tile = tile if tile.ndim == 3 else np.repeat(tile[:, :, None], 3, axis=2)
        pad = np.full((height - tile.shape[0], tile.shape[1], 3), 255, np.uint8)
        band = np.full((24, tile.shape[1], 3), 255, np.uint8)
        text = ascii_text(title)  # a file name; Hershey fonts draw ASCII only
        cv2.putText(band, text, (4, 17), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        out.append(np.vstack([band, tile, pad]))
        out.append(np.full((height + 24, 4, 3), 255, np.uint8))
    return np.hstack(out[:-1])


def _detect(detector, image: np.ndarray, *, method: str, path: Path) -> np.ndarray:
    """``detector``'s contours on ``image``. A learned model runs on the image scaled down
    to at most MAX_MODEL_PIXELS pixels (its memory grows with them), with a warning on
    stderr; its soft map is scaled back to the image size and thinned there."""
    import cv2

    from baselines.onnx_model import SoftMapDetector
    from baselines.thinning import thin_edges
    from bench_common.naming import display_name

    height, width = image.shape[:2]
    scale = math.sqrt(MAX_MODEL_PIXELS / (height * width))
    if scale >= 1 or not isinstance(detector, SoftMapDetector):
        return detector.detect(image)
    small = (max(1, int(width * scale)), max(1, int(height * scale)))
    print(
        f"csm-bench detect: warning: {display_name(path.name)} is {width}x{height}; {method} "
        f"runs on it scaled to {small[0]}x{small[1]} (at most {MAX_MODEL_PIXELS} pixels)",
        file=sys.stderr,
    )
    strength = detector.strength(cv2.resize(image, small, interpolation=cv2.INTER_AREA))
    strength = cv2.resize(strength, (width, height), interpolation=cv2.INTER_LINEAR)
    return thin_edges(strength, threshold=detector.params["threshold"])


def _output_stems(paths: list[Path]) -> dict[Path, str]:
    """The prefix of each image's output files: its stem, or its whole name when another
    image has the same stem (``a.png`` and ``a.jpg`` would overwrite each other's maps)."""
    from collections import Counter

    counts = Counter(p.stem for p in paths)
    return {p: p.stem if counts[p.stem] == 1 else p.name for p in paths}


def _outputs(path: Path, image: np.ndarray, detectors: dict, stem: str) -> tuple[dict, np.ndarray]:
    """The files of one image (name -> PNG bytes) and its panel, all computed before
    any is written: an image that fails leaves no file."""
    from benchmarks.files.imageio import encode_png

    files = {}
    tiles, titles = [_overlay(image, np.zeros(image.shape[:2], bool))], [path.name]
    for name, detector in detectors.items():
        edges = _detect(detector, image, method=name, path=path)
        overlay = _overlay(image, edges)
        files[f"{stem}_{name}.png"] = encode_png(edges.astype(np.uint8) * 255)
        files[f"{stem}_{name}_overlay.png"] = encode_png(overlay)
        tiles.append(overlay)
        titles.append(name)
    panel = _panel(tiles, titles)
    files[f"{stem}_panel.png"] = encode_png(panel)
    return files, panel


def run(args) -> int:
    import baselines
    from bench_common.atomic import atomic_write_bytes
    from bench_common.naming import display_name
    from benchmarks.files.imageio import encode_png, list_images, read_image

    methods = args.method or ["csm"]
    if len(set(methods)) != len(methods):
        raise CliError(f"Invalid --method: repeated names in {methods}")
    params = parse_params(args.param, methods)
    detectors = {m: baselines.get(m, **params[m]) for m in methods}
    check_out_dir(args.out)
    if args.input.is_dir():
        paths = list_images(args.input)
        if not paths:
            raise CliError(f"No images found in {str(args.input)!r}")
    elif args.input.is_file():
        paths = [args.input]
    else:
        raise CliError(f"No such file or folder: {str(args.input)!r}")

    from tqdm.auto import tqdm

    stems = _output_stems(paths)
    sheet_rows, failures = [], []
    for path in tqdm(paths, desc="detect", unit="image", disable=len(paths) == 1):
        try:
            image = read_image(path)
        except ValueError as exc:
            if len(paths) == 1:
                raise
            failures.append(f"{display_name(path.name)}: {exc}")
            continue
        files, panel = _outputs(path, image, detectors, stems[path])
        for name, data in files.items():
            atomic_write_bytes(args.out / name, data)
        sheet_rows.append(_sheet_row(panel))
    if len(paths) > 1 and sheet_rows:
        sheet = _contact_sheet(sheet_rows)
        atomic_write_bytes(args.out / "contact_sheet.png", encode_png(sheet))
        print(f"contact sheet: {display_name(args.out / 'contact_sheet.png')}")
    for failure in failures:
        print(f"skipped {failure}")
    print(f"{len(sheet_rows)} image(s), methods {', '.join(methods)} -> {display_name(args.out)}")
    return 0 if sheet_rows else 2


def _sheet_row(panel: np.ndarray, width: int = 1200) -> np.ndarray:
    """A panel scaled to the contact sheet's width (kept instead of the panel: a folder of
    large photos would otherwise hold every full-size panel until the end)."""
    import cv2

    height = max(1, round(panel.shape[0] * width / panel.shape[1]))
    return cv2.resize(panel, (width, height), interpolation=cv2.INTER_AREA)


def _contact_sheet(rows: list[np.ndarray]) -> np.ndarray:
    """Rows of :func:`_sheet_row` stacked vertically, 8 white pixels apart."""
    gap = np.full((8, rows[0].shape[1], 3), 255, np.uint8)
    return np.vstack([part for row in rows for part in (row, gap)][:-1])
