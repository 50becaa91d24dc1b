"""Body-camera degradations: what a chest-worn camera does to a frame while its wearer walks.

These are models of the optics and the sensor, so they work in linear light: the 8-bit
frame is decoded with a display gamma of :data:`GAMMA`, degraded, and encoded again (the
caller rounds and clips to 8 bits). Each function has the signature of
:attr:`synthetic.Degradation.apply`: ``(image as float64 gray levels, level, rng) ->
float64 gray levels``, plus the kind's options as keywords (the ``angle`` of
:func:`motion_blur`). None of them moves the geometry, so the ground truth of a scene
stays exact.

References
----------
.. [1] S. W. Hasinoff, F. Durand and W. T. Freeman, "Noise-optimal capture for high
       dynamic range photography", CVPR 2010 (the Poisson-Gaussian sensor model).
.. [2] M. Aggarwal, H. Hua and N. Ahuja, "On cosine-fourth and vignetting effects in real
       lenses", ICCV 2001.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = [
    "FULL_WELL",
    "GAMMA",
    "MAX_DEFOCUS",
    "MAX_MOTION",
    "READ_NOISE",
    "defocus",
    "low_light",
    "motion_blur",
    "motion_blur_horizontal",
    "motion_blur_vertical",
    "over_exposure",
    "vignetting",
]

#: Display gamma between the 8-bit frame and linear light.
GAMMA = 2.2
#: Photo-electrons collected at white for a well-exposed frame (a small wearable sensor's
#: pixel holds a few thousand to about ten thousand).
FULL_WELL = 10_000.0
#: Read noise of the sensor, in electrons (standard deviation).
READ_NOISE = 2.0
#: Longest motion-blur streak, in pixels: a third of a second of walking sway at 640 px.
MAX_MOTION = 101.0
#: Largest defocus disk radius, in pixels.
MAX_DEFOCUS = 50.0


def _linear(image: np.ndarray) -> np.ndarray:
    return (image / 255.0) ** GAMMA


def _encoded(linear: np.ndarray) -> np.ndarray:
    return 255.0 * np.clip(linear, 0.0, 1.0) ** (1.0 / GAMMA)


def _filtered(image: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    # Blur integrates light, so it runs on linear values; mirrored borders as for "blur".
    out = cv2.filter2D(
        _linear(image).astype(np.float32),
        -1,
        kernel.astype(np.float32),
        borderType=cv2.BORDER_REFLECT_101,
    )
    return _encoded(out.astype(np.float64))


def motion_blur_vertical(image, length, rng):
    """Vertical motion blur of ``length`` pixels: the camera bobbing with each step."""
    return _filtered(image, _segment(length, 90))


def motion_blur_horizontal(image, length, rng):
    """Horizontal motion blur of ``length`` pixels: the lateral sway of a walk."""
    return _filtered(image, _segment(length, 0))


def _segment(length: float, angle: float) -> np.ndarray:
    """A centred segment of ``length`` pixels at ``angle`` degrees, as a normalised 2-D kernel.

    Each cell weighs the length of the segment inside it (slab clipping of the segment's
    parameter against the cell's rows and columns), so the kernel is exact at every angle;
    at 0 and 90 degrees it is a centred 1-D box along a row or a column, with fractional
    weights at both ends. The angle is counter-clockwise as seen in the image (rows grow
    downwards).
    """
    theta = np.deg2rad(angle)
    direction = (-np.sin(theta), np.cos(theta))  # (row, column) of a unit step along the streak
    # Odd sides, so the segment stays centred; an axis the segment does not
    # move along (a zero component) has one cell, which holds the whole segment.
    halves = [int(np.ceil((length * abs(d) - 1) / 2)) for d in direction]
    start = np.full([2 * h + 1 for h in halves], -length / 2)
    stop = np.full_like(start, length / 2)
    for axis, (half, d) in enumerate(zip(halves, direction, strict=True)):
        if not d:
            continue
        centres = np.expand_dims(np.arange(-half, half + 1), 1 - axis)
        # The segment's parameter t is inside the cell's slab [c - 1/2, c + 1/2] on this axis.
        low, high = (centres - 0.5) / d, (centres + 0.5) / d
        start = np.maximum(start, np.minimum(low, high))
        stop = np.minimum(stop, np.maximum(low, high))
    weights = np.clip(stop - start, 0, None)
    return weights / weights.sum()


def motion_blur(image, length, rng, *, angle):
    """Motion blur of ``length`` pixels along ``angle`` degrees (0 horizontal, 90 vertical,
    counter-clockwise as seen): the sway and bob of a walk together."""
    return _filtered(image, _segment(length, angle))


def _disk(radius: float, supersample: int = 16) -> np.ndarray:
    """A normalised disk of ``radius`` pixels, each cell weighted by the area it covers."""
    half = int(np.ceil(radius - 0.5)) if radius > 0.5 else 0
    side = 2 * half + 1
    # Sample points at the centres of a supersample x supersample grid inside each cell.
    offsets = (np.arange(supersample) + 0.5) / supersample - 0.5
    grid = np.arange(side) - half
    ys = (grid[:, None] + offsets[None, :]).reshape(-1)
    inside = ys[:, None] ** 2 + ys[None, :] ** 2 <= radius**2
    cover = inside.reshape(side, supersample, side, supersample).mean(axis=(1, 3))
    if cover.sum() == 0:  # a radius below the sampling: a point
        cover[half, half] = 1.0
    return cover / cover.sum()


def defocus(image, radius, rng):
    """Defocus: the image convolved with a uniform disk of ``radius`` pixels."""
    return _filtered(image, _disk(radius))


def low_light(image, stops, rng):
    """Poisson-Gaussian sensor noise after an exposure ``stops`` EV below a full one.

    White collects ``FULL_WELL * 2**-stops`` photo-electrons; each pixel's count is drawn
    from a Poisson law, read noise of :data:`READ_NOISE` electrons is added, and the
    camera's gain brings white back to full scale before gamma and 8-bit quantisation.
    """
    scale = FULL_WELL * 2.0 ** (-stops)
    electrons = rng.poisson(_linear(image) * scale).astype(np.float64)
    electrons += rng.normal(0.0, READ_NOISE, size=image.shape)
    return _encoded(electrons / scale)


def over_exposure(image, stops, rng):
    """An exposure ``stops`` EV too long: linear light times 2**stops, clipped at white."""
    return _encoded(_linear(image) * 2.0**stops)


def vignetting(image, loss, rng):
    """Vignetting (cos^4 law) that loses a fraction ``loss`` of light at the corners.

    ``loss`` is the whole falloff of the lens simulated, relative to the frame as
    rendered: the scenes of :mod:`synthetic` are rendered with none (as from an ideal,
    flat-field corrected camera), whatever their camera's field of view. It is not tied to
    that field of view: a bare lens whose falloff is its natural cos^4 law alone loses
    ``1 - cos(theta_c)**4`` at a corner ``theta_c`` off axis, 0.57 for the default street
    camera (:class:`synthetic.pinhole.Camera`: 60 degrees wide, 4:3, corners 35.8 degrees
    off axis). Levels below that are a partly corrected lens, above it a lens that
    vignettes more (its mount or hood). The unit is a fraction of the light, the range
    [0, 0.99] (:data:`synthetic.DEGRADATIONS`).

    The pixel at radius ``r`` from the centre keeps ``cos(theta)**4`` of its light, with
    ``tan(theta) = r / f``; the focal length ``f`` is the one that makes the corner pixels
    (the farthest pixel centres) keep exactly ``1 - loss``.
    """
    h, w = image.shape
    y = np.arange(h) - (h - 1) / 2
    x = np.arange(w) - (w - 1) / 2
    r2 = y[:, None] ** 2 + x[None, :] ** 2
    corner2 = r2.max()
    if corner2 == 0:  # a single pixel is the centre
        return image.copy()
    # cos^4(atan(t)) = 1 / (1 + t^2)^2, so the corner keeps 1 - loss when
    # t_corner^2 = 1 / sqrt(1 - loss) - 1.
    t_corner2 = 1.0 / np.sqrt(1.0 - loss) - 1.0
    keep = 1.0 / (1.0 + r2 / corner2 * t_corner2) ** 2
    return _encoded(_linear(image) * keep)
