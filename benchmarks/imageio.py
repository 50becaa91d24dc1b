"""Reading images from disk for the CLI, with clear errors for files that are not images."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["IMAGE_SUFFIXES", "encode_png", "list_images", "read_image"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm")


def read_image(path) -> np.ndarray:
    """Read an image file as gray (H, W) or RGB (H, W, 3), uint8 or uint16.

    Palette images are expanded, alpha is dropped (gray-with-alpha becomes gray), CMYK
    JPEGs are converted to RGB; 16-bit PNGs stay uint16 (the detectors scale them).

    Raises
    ------
    ValueError
        If the file is missing, empty, truncated or not an image.
    """
    import cv2

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"Invalid image path: no such file {str(path)!r}")
    data = np.fromfile(path, dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    if image is None or image.size == 0:
        raise ValueError(
            f"Cannot read {str(path)!r} as an image (not an image, truncated or empty)"
        )
    if image.dtype not in (np.uint8, np.uint16):
        image = cv2.normalize(image.astype(np.float64), None, 0, 255, cv2.NORM_MINMAX).astype(
            np.uint8
        )
    if image.ndim == 3:
        channels = image.shape[2]
        if channels == 1:
            image = image[:, :, 0]
        elif channels == 2:  # gray + alpha
            image = image[:, :, 0]
        elif channels == 3:
            image = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
        else:
            image = cv2.cvtColor(image[:, :, :4], cv2.COLOR_BGRA2RGB)
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError(f"Cannot read {str(path)!r}: the image is empty")
    return np.ascontiguousarray(image)


def list_images(folder) -> list[Path]:
    """Image files directly inside ``folder``, sorted by name."""
    folder = Path(folder)
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())


def encode_png(array: np.ndarray) -> bytes:
    """PNG bytes of a gray or RGB uint8 array (RGB given in RGB order)."""
    import cv2

    array = np.ascontiguousarray(array)
    if array.ndim == 3:
        array = cv2.cvtColor(array, cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".png", array)
    if not ok:  # pragma: no cover - cv2 encodes any uint8 array
        raise ValueError("Could not encode PNG")
    return buf.tobytes()
