"""``csm-bench detect``: contour maps of any photo (or folder of photos) a user has."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import CliError
from .common import add_method_args

HELP = "Detect contours in an image or a folder of images and write maps, overlays and a contact sheet."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("detect", help=HELP, description=HELP)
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

    height = max(t.shape[0] for t in tiles)
    out = []
    for tile, title in zip(tiles, titles, strict=False):
        tile = tile if tile.ndim == 3 else np.repeat(tile[:, :, None], 3, axis=2)
        pad = np.full((height - tile.shape[0], tile.shape[1], 3), 255, np.uint8)
        band = np.full((24, tile.shape[1], 3), 255, np.uint8)
        cv2.putText(band, title, (4, 17), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        out.append(np.vstack([band, tile, pad]))
        out.append(np.full((height + 24, 4, 3), 255, np.uint8))
    return np.hstack(out[:-1])


def run(args) -> int:
    import baselines
    from bench_common.atomic import atomic_write_bytes
    from benchmarks.imageio import encode_png, list_images, read_image

    methods = args.method or ["csm"]
    if len(set(methods)) != len(methods):
        raise CliError(f"Invalid --method: repeated names in {methods}")
    params = parse_params(args.param, methods)
    detectors = {m: baselines.get(m, **params[m]) for m in methods}
    if args.input.is_dir():
        paths = list_images(args.input)
        if not paths:
            raise CliError(f"No images found in {str(args.input)!r}")
    elif args.input.is_file():
        paths = [args.input]
    else:
        raise CliError(f"No such file or folder: {str(args.input)!r}")

    from tqdm.auto import tqdm

    panels, failures = [], []
    for path in tqdm(paths, desc="detect", unit="image", disable=len(paths) == 1):
        try:
            image = read_image(path)
        except ValueError as exc:
            if len(paths) == 1:
                raise
            failures.append(f"{path.name}: {exc}")
            continue
        tiles, titles = [_overlay(image, np.zeros(image.shape[:2], bool))], [path.name]
        for name, detector in detectors.items():
            edges = detector.detect(image)
            atomic_write_bytes(
                args.out / f"{path.stem}_{name}.png", encode_png(edges.astype(np.uint8) * 255)
            )
            overlay = _overlay(image, edges)
            atomic_write_bytes(args.out / f"{path.stem}_{name}_overlay.png", encode_png(overlay))
            tiles.append(overlay)
            titles.append(name)
        panel = _panel(tiles, titles)
        atomic_write_bytes(args.out / f"{path.stem}_panel.png", encode_png(panel))
        panels.append(panel)
    if len(paths) > 1 and panels:
        sheet = _contact_sheet(panels)
        atomic_write_bytes(args.out / "contact_sheet.png", encode_png(sheet))
        print(f"contact sheet: {args.out / 'contact_sheet.png'}")
    for failure in failures:
        print(f"skipped {failure}")
    print(f"{len(panels)} image(s), methods {', '.join(methods)} -> {args.out}")
    return 0 if panels else 2


def _contact_sheet(panels: list[np.ndarray], width: int = 1200) -> np.ndarray:
    """Panels scaled to one width and stacked vertically."""
    import cv2

    rows = []
    for panel in panels:
        scale = width / panel.shape[1]
        rows.append(
            cv2.resize(
                panel, (width, max(1, round(panel.shape[0] * scale))), interpolation=cv2.INTER_AREA
            )
        )
        rows.append(np.full((8, width, 3), 255, np.uint8))
    return np.vstack(rows[:-1])
