"""One-pixel-wide contours from a soft edge map (for learned models such as HED).

Learned models answer with blurred ridges several pixels wide. :func:`thin_edges`
keeps the ridge crests (non-maximum suppression across the ridge), thresholds them
and thins what is left with :func:`skimage.morphology.thin`, so their maps can be
scored like those of every other method.

:func:`edge_nms` is the other suppression: the one of Dollar's Structured Edge
toolbox (``edgesNms``, as run by the HED, RCF and BDCN evaluation scripts before the
BSDS benchmark), which keeps the map's values on its crests.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage.morphology import thin

from bench_common.checks import check_int, check_number

__all__ = [
    "edge_nms",
    "edge_orientation",
    "non_maximum_suppression",
    "thin_edges",
    "thin_edges_sweep",
]

# Neighbour offsets (row, col) along the four quantised gradient directions
# 0, 45, 90 and 135 degrees, the angle measured from the column axis.
_OFFSETS = ((0, 1), (1, 1), (1, 0), (1, -1))


def non_maximum_suppression(strength, *, sigma: float = 1.5) -> np.ndarray:
    """Keep the pixels that are maxima of ``strength`` along the gradient direction.

    Parameters
    ----------
    strength : (H, W) array_like
        Soft edge map, larger = more edge-like.
    sigma : float, optional
        Gaussian scale of the structure tensor that gives the direction.

    Returns
    -------
    (H, W) bool ndarray
        True where the value is >= both neighbours along the direction.

    Notes
    -----
    The direction is the dominant orientation of the structure tensor of the map
    (the smoothed outer product of its gradient), not the raw gradient: on the crest of
    a symmetric ridge the gradient vanishes and its angle is meaningless, while the
    gradients on both flanks point across the ridge and agree once squared. The
    direction is quantised to 0, 45, 90 or 135 degrees; pixels outside the image
    count as minus infinity.
    """
    s = np.asarray(strength, dtype=np.float64)
    gy, gx = np.gradient(s) if min(s.shape) > 1 else (np.zeros_like(s), np.zeros_like(s))
    jxx = ndimage.gaussian_filter(gx * gx, sigma)
    jyy = ndimage.gaussian_filter(gy * gy, sigma)
    jxy = ndimage.gaussian_filter(gx * gy, sigma)
    theta = 0.5 * np.arctan2(2.0 * jxy, jxx - jyy)  # in (-pi/2, pi/2]
    direction = np.round(np.mod(theta, np.pi) / (np.pi / 4)).astype(np.intp) % 4
    padded = np.pad(s, 1, mode="constant", constant_values=-np.inf)
    h, w = s.shape
    keep = np.zeros(s.shape, dtype=bool)
    for index, (dr, dc) in enumerate(_OFFSETS):
        forward = padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
        backward = padded[1 - dr : 1 - dr + h, 1 - dc : 1 - dc + w]
        keep |= (direction == index) & (s >= forward) & (s >= backward)
    return keep


def thin_edges(strength, *, threshold: float) -> np.ndarray:
    """One-pixel-wide boolean contours from a soft edge map.

    Parameters
    ----------
    strength : (H, W) array_like
        Soft edge map (e.g. an edge probability), finite values.
    threshold : float
        Crest pixels with ``strength > threshold`` are kept.

    Returns
    -------
    (H, W) bool ndarray
        Non-maximum suppression along the gradient direction, thresholding, then
        :func:`skimage.morphology.thin` (which removes the doubled crests of ties).

    Raises
    ------
    ValueError
        When ``strength`` is not a non-empty finite 2-D array or ``threshold`` is not
        a finite number.

    Examples
    --------
    >>> import numpy as np
    >>> ridge = np.exp(-((np.arange(9) - 4.0) ** 2) / 4)[None, :].repeat(5, axis=0)
    >>> thin_edges(ridge, threshold=0.5).astype(int)[2]
    array([0, 0, 0, 0, 1, 0, 0, 0, 0])
    """
    return thin_edges_sweep(strength, [threshold])[0]


def _check_map(strength) -> np.ndarray:
    """``strength`` as an array, checked: non-empty, 2-D, finite real numbers."""
    s = np.asarray(strength)
    if s.ndim != 2 or s.size == 0:
        raise ValueError(f"Invalid strength. Should be a non-empty 2-D array. Got shape: {s.shape}")
    real = np.issubdtype(s.dtype, np.integer) or np.issubdtype(s.dtype, np.floating)
    if not real or not np.all(np.isfinite(s)):
        raise ValueError("Invalid strength. Should contain finite real numbers only.")
    return s


def thin_edges_sweep(strength, thresholds) -> list[np.ndarray]:
    """:func:`thin_edges` at several thresholds, suppressing non-maxima once.

    The crest pixels do not depend on the threshold, so a threshold sweep (the tuned
    protocol, the BSDS benchmark) pays for the non-maximum suppression once.
    """
    for threshold in thresholds:
        check_number(threshold, name="threshold")
    s = _check_map(strength)
    crest = non_maximum_suppression(s)
    return [thin(crest & (s > threshold)) for threshold in thresholds]


# Triangle-filter radii of the standard protocol (nms_process.m of HED): the map is
# smoothed with radius 1 before the suppression, and its orientation is measured on
# that map smoothed again with radius 4.
_NMS_SMOOTHING = 1
_ORIENTATION_SMOOTHING = 4


def _conv_tri(image: np.ndarray, radius: int) -> np.ndarray:
    """Dollar's ``convTri``: separable triangle filter [1 .. r+1 .. 1] / (r+1)^2.

    Borders are mirrored with the edge pixel repeated (MATLAB ``padarray`` "symmetric",
    scipy "reflect"). For r = 1 this is [1 2 1] / 4, the kernel ``convTri`` uses too.
    """
    kernel = (
        np.concatenate([np.arange(1, radius + 2), np.arange(radius, 0, -1)]) / (radius + 1) ** 2
    )
    out = ndimage.correlate1d(image, kernel, axis=0, mode="reflect")
    return ndimage.correlate1d(out, kernel, axis=1, mode="reflect")


def _gradient2(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dollar's ``gradient2``: (d/dx, d/dy), x along columns, central differences
    inside and one-sided differences on the border (MATLAB ``gradient``); zero along
    an axis of length 1.
    """
    grads = [
        np.gradient(image, axis=axis) if image.shape[axis] > 1 else np.zeros_like(image)
        for axis in (1, 0)
    ]
    return grads[0], grads[1]


def edge_orientation(strength, *, smoothing: int = _ORIENTATION_SMOOTHING) -> np.ndarray:
    """Orientation of the normal to the ridges of a soft edge map, as ``edgesNms`` wants it.

    Parameters
    ----------
    strength : (H, W) array_like
        Soft edge map, finite values.
    smoothing : int, optional
        Radius of the triangle filter (``convTri``) applied before differentiating;
        0 differentiates the map itself.

    Returns
    -------
    (H, W) float64 ndarray
        Angle O in [0, pi] (pi only by rounding) of the ridge normal (cos O, sin O),
        x along columns and y along rows (down).

    Raises
    ------
    ValueError
        When ``strength`` is not a non-empty finite 2-D array or ``smoothing`` is not
        an integer >= 0.

    Notes
    -----
    The formula of the HED/RCF/BDCN evaluation scripts (``nms_process.m``): with
    ``(Ox, Oy)`` the central-difference gradient of the smoothed map, ``Oxx = d Ox/dx``,
    ``Oxy = d Oy/dx``, ``Oyy = d Oy/dy``,
    ``O = mod(atan(Oyy * sign(-Oxy) / (Oxx + 1e-5)), pi)``. It is the direction of
    strongest curvature, which on a ridge crest points across the ridge.

    One deliberate difference: where ``Oxy`` is exactly 0, ``sign(-Oxy)`` is taken
    as +1, not 0. Taken literally, 0 makes O = 0 on a ridge that is exactly
    horizontal (constant along its rows, so ``Oy`` is too and ``Oxy = 0``): the
    normal of a vertical ridge, and :func:`edge_nms` would keep the whole band. The
    reference never meets the tie on such ridges: its ``convTri`` (running sums in
    single precision) leaves rounding noise along the rows, so ``Oxy`` is a tiny
    number of either sign and O = pi/2 whichever it is; with +1 a horizontal ridge
    gets O = pi/2 here too. A 0 / 0 (never seen on real maps) gives O = 0.

    References
    ----------
    .. [1] P. Dollar and C. L. Zitnick, "Fast Edge Detection Using Structured
       Forests", IEEE TPAMI 37(8), 2015 (Structured Edge Detection Toolbox).
    .. [2] S. Xie and Z. Tu, "Holistically-Nested Edge Detection", ICCV 2015.

    Examples
    --------
    >>> import numpy as np
    >>> ridge = np.exp(-((np.arange(15) - 7.0) ** 2) / 8)[None, :].repeat(9, axis=0)
    >>> float(edge_orientation(ridge)[4, 7])  # vertical ridge: normal along x
    0.0
    """
    s = _check_map(strength).astype(np.float64)
    smoothing = check_int(smoothing, name="smoothing", minimum=0)
    smoothed = _conv_tri(s, smoothing) if smoothing else s
    ox, oy = _gradient2(smoothed)
    oxx, _ = _gradient2(ox)
    oxy, oyy = _gradient2(oy)
    # sign(-Oxy), a tie (Oxy == 0) counted as +1: see Notes.
    sign = np.where(oxy > 0, -1.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        angle = np.arctan(oyy * sign / (oxx + 1e-5))
    return np.mod(np.nan_to_num(angle, nan=0.0), np.pi)


def edge_nms(strength, *, radius: int = 1, border: int = 5, multiplier: float = 1.01) -> np.ndarray:
    """Standard non-maximum suppression of a soft edge map (Dollar's ``edgesNms``).

    What the HED, RCF and BDCN evaluation scripts (``nms_process.m``) do to a network's
    map before the BSDS benchmark: smooth, suppress the pixels that are not maxima
    across the ridge, fade the border.

    Parameters
    ----------
    strength : (H, W) array_like
        Soft edge map (e.g. an edge probability in [0, 1]), finite values.
    radius : int, optional
        Suppression radius r: a pixel is compared with the map at distances
        d = +-1 .. +-r along the ridge normal.
    border : int, optional
        Width s of the faded border: a pixel at distance x < s from a border (x = 0 on
        the border) is multiplied by x / s; s is capped at half the image's sides.
    multiplier : float, optional
        m > 0: a pixel is suppressed when its value times m is below a neighbour's
        (m > 1 keeps near-ties, e.g. the two pixels of a crest between them).

    Returns
    -------
    (H, W) float64 ndarray
        The smoothed map on its crests (faded near the border), 0 elsewhere.

    Raises
    ------
    ValueError
        When ``strength`` is not a non-empty finite 2-D array, ``radius`` is not an
        integer >= 1, ``border`` not an integer >= 0 or ``multiplier`` not a finite
        number > 0.

    Notes
    -----
    1. ``E = convTri(strength, 1)``: triangle filter [1 2 1] / 4 in both directions,
       mirrored borders.
    2. ``O = edge_orientation(E)`` (which smooths E again with radius 4).
    3. A pixel is set to 0 when ``m * E < E(p + d (cos O, sin O))`` for some
       d = +-1 .. +-r, ``E`` at non-integer places interpolated bilinearly, with the
       coordinates clamped to [0, W - 1.001] x [0, H - 1.001] as in ``edgesNmsMex``
       (every comparison is with the unsuppressed E).
    4. The border fade of step ``border`` (corners are faded by both sides).

    The computation is in float64, where the reference uses single precision; the
    two can disagree on near-ties of tiny values, far below any benchmark threshold.

    References
    ----------
    .. [1] P. Dollar and C. L. Zitnick, "Fast Edge Detection Using Structured
       Forests", IEEE TPAMI 37(8), 2015 (Structured Edge Detection Toolbox,
       ``edgesNms``).
    .. [2] S. Xie and Z. Tu, "Holistically-Nested Edge Detection", ICCV 2015
       (evaluation script ``nms_process.m``).

    Examples
    --------
    >>> import numpy as np
    >>> ridge = np.exp(-((np.arange(15) - 7.0) ** 2) / 8)[None, :].repeat(13, axis=0)
    >>> np.flatnonzero(edge_nms(ridge)[6])
    array([7])
    """
    s = _check_map(strength).astype(np.float64)
    radius = check_int(radius, name="radius")
    border = check_int(border, name="border", minimum=0)
    multiplier = check_number(multiplier, name="multiplier", positive=True)
    e = _conv_tri(s, _NMS_SMOOTHING)
    angle = edge_orientation(e)
    h, w = e.shape
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    cos, sin = np.cos(angle), np.sin(angle)
    scaled = e * multiplier
    suppressed = np.zeros(e.shape, dtype=bool)
    for d in (d for d in range(-radius, radius + 1) if d):
        # The clamp of edgesNmsMex (max 0 for a side of one pixel).
        x = np.clip(cols + d * cos, 0.0, max(w - 1.001, 0.0))
        y = np.clip(rows + d * sin, 0.0, max(h - 1.001, 0.0))
        neighbour = ndimage.map_coordinates(e, [y, x], order=1, mode="nearest")
        suppressed |= scaled < neighbour
    out = np.where(suppressed, 0.0, e)
    width = min(border, w // 2, h // 2)
    if width > 0:
        out *= _fade(h, width)[:, None] * _fade(w, width)[None, :]
    return out


def _fade(n: int, width: int) -> np.ndarray:
    """Border weights of edgesNmsMex along a side of n pixels: x / width at distance
    x < width from either end, else 1."""
    x = np.arange(n)
    return np.minimum(np.minimum(x, n - 1 - x), width) / width
