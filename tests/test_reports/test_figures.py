"""The contour-map mosaic of the report keeps every contour pixel."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from reports import figures as F

# Map heights from the smallest scene to well past the shipped profiles (128, 256).
HEIGHTS = (8, 64, 100, 128, 160, 161, 256, 300, 512, 1024)


def _features(size: int) -> dict[str, np.ndarray]:
    """Binary maps (0/255) of one 1-px line or one pixel each, off the block grid."""
    maps = {}
    for name in ("horizontal", "vertical", "diagonal", "antidiagonal", "pixel"):
        image = np.zeros((size, size), np.uint8)
        k = size // 2 + 1  # odd offsets: never on a block boundary of even factors
        if name == "horizontal":
            image[k, :] = 255
        elif name == "vertical":
            image[:, k] = 255
        elif name == "diagonal":
            np.fill_diagonal(image, 255)
        elif name == "antidiagonal":
            image[np.arange(size), size - 1 - np.arange(size)] = 255
        else:
            image[k, size // 3] = 255
        maps[name] = image
    return maps


def _expected(image: np.ndarray, factor: int) -> np.ndarray:
    """Every lit pixel lights the thumbnail pixel of its block, and nothing else is lit."""
    h, w = image.shape
    out = np.zeros((-(-h // factor), -(-w // factor)), np.uint8)
    rows, cols = np.nonzero(image)
    out[rows // factor, cols // factor] = 255
    return out


@pytest.mark.parametrize("height", HEIGHTS)
def test_factor_keeps_tiles_at_most_tile_pixels(height):
    factor = F.thumbnail_factor(height)
    assert factor >= 1
    assert -(-height // factor) <= F.TILE_PIXELS
    assert factor == 1 or -(-height // (factor - 1)) > F.TILE_PIXELS  # the smallest such


@pytest.mark.parametrize("factor", [1, 2, 3, 4, 5, 7, 8])
@pytest.mark.parametrize("size", [8, 37, 128, 256])
def test_thumbnail_keeps_every_line_and_pixel(size, factor):
    for name, image in _features(size).items():
        thumb = F.thumbnail(image, factor)
        assert np.array_equal(thumb, _expected(image, factor)), name


@pytest.mark.parametrize("height", HEIGHTS)
def test_every_factor_the_report_uses_keeps_every_pixel(height):
    factor = F.thumbnail_factor(height)
    for name, image in _features(height).items():
        assert np.array_equal(F.thumbnail(image, factor), _expected(image, factor)), name


def test_gray_images_are_averaged():
    image = np.array([[10, 20], [30, 41]], np.uint8)
    assert F.thumbnail(image, 2).tolist() == [[25]]


@pytest.mark.parametrize(
    "factor, image, match",
    [
        (0, np.zeros((4, 4), np.uint8), "factor"),
        (2.0, np.zeros((4, 4), np.uint8), "factor"),
        (2, np.zeros((4, 4), np.float32), "image"),
        (2, np.zeros((4, 4, 3), np.uint8), "image"),
    ],
)
def test_thumbnail_rejects_bad_input(factor, image, match):
    with pytest.raises(ValueError, match=f"Invalid {match}"):
        F.thumbnail(image, factor)


def _decoded(fig) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(F.png_bytes(fig), np.uint8), cv2.IMREAD_GRAYSCALE)


@pytest.mark.parametrize("size", [128, 256, 300])
def test_rendered_mosaic_shows_every_contour_pixel(size):
    """The PNG holds each tile's thumbnail pixel for pixel: the renderer resamples nothing."""
    maps = _features(size)
    gray = np.full((size, size), 90, np.uint8)
    grid = [
        (name, [("image", gray), ("map", image), ("missing", None)]) for name, image in maps.items()
    ]
    png = _decoded(F.maps_figure(grid))
    factor = F.thumbnail_factor(size)
    for name, image in maps.items():
        thumb = _expected(image, factor)
        # matchTemplate's float sums only locate the tile; the comparison is exact.
        found = cv2.matchTemplate(png, thumb, cv2.TM_SQDIFF)
        y, x = np.unravel_index(found.argmin(), found.shape)
        assert np.array_equal(png[y : y + thumb.shape[0], x : x + thumb.shape[1]], thumb), name
