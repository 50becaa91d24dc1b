"""Reading images from disk for the CLI, with clear errors for files that are not images.

Every image and video file goes through here or through :func:`opencv_path`, never as a
raw name to OpenCV: OpenCV's Python bindings crash (a segmentation fault) on a file name
that is not valid UTF-8, in any call that takes one (``cv2.imread``, ``cv2.VideoCapture``,
``cv2.putText``...).
"""

from __future__ import annotations

import contextlib
import tempfile
import warnings
from pathlib import Path

import numpy as np

from bench_common.naming import display_name
from benchmarks.files.limits import MAX_IMAGE_PIXELS

__all__ = [
    "IMAGE_SUFFIXES",
    "ascii_text",
    "decode_image",
    "encode_png",
    "list_images",
    "opencv_path",
    "read_image",
]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm")


def ascii_text(text) -> str:
    r"""``text`` with every non-ASCII character escaped, for ``cv2.putText``.

    Examples
    --------
    >>> import os
    >>> ascii_text("café.png"), ascii_text(os.fsdecode(b"caf\xe9.png"))
    ('caf\\xe9.png', 'caf\\xe9.png')
    """
    return display_name(text).encode("ascii", "backslashreplace").decode("ascii")


@contextlib.contextmanager
def opencv_path(path):
    """``with opencv_path(path) as name``: a name of ``path`` OpenCV can open.

    ``str(path)`` itself when it is valid UTF-8; otherwise an ASCII symbolic link to
    ``path`` (with its suffix, which picks a video container) in a temporary folder,
    removed when the block ends. ``path`` need not exist yet: a writer opened on the
    link creates it. OpenCV opens its file when a capture or writer is created, so the
    block need only hold that call.
    """
    path = Path(path)
    if _is_utf8(str(path)):
        yield str(path)
        return
    suffix = path.suffix if path.suffix.isascii() else ""
    with tempfile.TemporaryDirectory(prefix="csm-bench-") as folder:
        link = Path(folder) / f"file{suffix}"
        link.symlink_to(path.absolute())
        yield str(link)


def _is_utf8(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:  # undecodable bytes of a file name, as lone surrogates
        return False
    return True


def _check_pixels(path: Path, width: int, height: int) -> None:
    if width * height > MAX_IMAGE_PIXELS:
        raise ValueError(
            f"Invalid image {str(path)!r}. Should have at most {MAX_IMAGE_PIXELS} pixels "
            f"(8192 x 8192). Got: {width}x{height}"
        )


def _check_header(path: Path) -> None:
    """Refuse an image too large to decode from its header, before decoding it."""
    from PIL import Image

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        try:
            with Image.open(path) as image:  # reads the header only
                width, height = image.size
        except Image.DecompressionBombError:
            # Pillow refuses twice its own limit without telling the size.
            raise ValueError(
                f"Invalid image {str(path)!r}. Should have at most {MAX_IMAGE_PIXELS} pixels "
                f"(8192 x 8192). Got: over {2 * Image.MAX_IMAGE_PIXELS} pixels"
            ) from None
        except Exception:  # a format Pillow does not know: checked after decoding
            return
    _check_pixels(path, width, height)


def decode_image(path) -> np.ndarray:
    """The pixels of an image file as OpenCV decodes them (``cv2.IMREAD_UNCHANGED``:
    any depth, colour in BGR order), read through bytes.

    Raises
    ------
    ValueError
        If the file is missing, empty, truncated, not an image, or has more than
        :data:`~benchmarks.files.limits.MAX_IMAGE_PIXELS` pixels (checked from the header
        before decoding when Pillow knows the format).
    """
    import cv2

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"Invalid image path: no such file {str(path)!r}")
    _check_header(path)
    data = np.fromfile(path, dtype=np.uint8)
    try:
        image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    except MemoryError:
        raise ValueError(f"Cannot read {str(path)!r}: not enough memory to decode it") from None
    except cv2.error:  # OpenCV's own checks of the header
        image = None
    if image is None or image.size == 0:
        raise ValueError(
            f"Cannot read {str(path)!r} as an image (not an image, truncated or empty)"
        )
    _check_pixels(path, image.shape[1], image.shape[0])
    return image


def read_image(path) -> np.ndarray:
    """Read an image file as gray (H, W) or RGB (H, W, 3), uint8 or uint16.

    Palette images are expanded, alpha is dropped (gray-with-alpha becomes gray), CMYK
    JPEGs are converted to RGB; 16-bit PNGs stay uint16 (the detectors scale them);
    other depths (float TIFFs) are scaled to uint8 from their minimum to their maximum.

    Raises
    ------
    ValueError
        As :func:`decode_image`, and for an image holding NaN or infinite values.
    """
    import cv2

    image = decode_image(path)
    if image.dtype not in (np.uint8, np.uint16):
        if not np.isfinite(image).all():
            raise ValueError(
                f"Invalid image {str(path)!r}. Should hold finite values. Got: NaN or infinity"
            )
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
