"""One-pixel-wide contours from a soft edge map (for learned models such as HED).

Learned models answer with blurred ridges several pixels wide. :func:`thin_edges`
keeps the ridge crests (non-maximum suppression across the ridge), thresholds them
and thins what is left with :func:`skimage.morphology.thin`, so their maps can be
scored like those of every other method.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from skimage.morphology import thin

__all__ = ["non_maximum_suppression", "thin_edges", "thin_edges_sweep"]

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


def _check_threshold(threshold) -> None:
    if isinstance(threshold, bool) or not isinstance(threshold, (int, float, np.number)):
        raise ValueError(f"Invalid threshold. Should be a number. Got: {threshold!r}")
    if not math.isfinite(threshold):
        raise ValueError(f"Invalid threshold. Should be finite. Got: {threshold!r}")


def thin_edges_sweep(strength, thresholds) -> list[np.ndarray]:
    """:func:`thin_edges` at several thresholds, suppressing non-maxima once.

    The crest pixels do not depend on the threshold, so a threshold sweep (the tuned
    protocol, the BSDS benchmark) pays for the non-maximum suppression once.
    """
    for threshold in thresholds:
        _check_threshold(threshold)
    s = np.asarray(strength)
    if s.ndim != 2 or s.size == 0:
        raise ValueError(f"Invalid strength. Should be a non-empty 2-D array. Got shape: {s.shape}")
    if not np.issubdtype(s.dtype, np.number) or not np.all(np.isfinite(s)):
        raise ValueError("Invalid strength. Should contain finite numbers only.")
    crest = non_maximum_suppression(s)
    return [thin(crest & (s > threshold)) for threshold in thresholds]
