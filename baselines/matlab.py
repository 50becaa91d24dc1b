"""Building blocks that reproduce MATLAB's ``edge`` defaults for the Sobel and Canny baselines.

Everything here is re-implemented in numpy/scipy from the documented behaviour of the
Image Processing Toolbox (the ``edge``, ``imfilter`` and ``imhist`` reference pages and
the algorithm they describe); no MATLAB code is used or copied. The paper's baselines
were run in MATLAB with default settings, so these rules decide which pixels the
paper counted as Sobel and Canny edges.

Conventions: arrays are (rows, cols); ``gx`` is the derivative along columns (x,
increasing to the right), ``gy`` along rows (y, increasing downwards).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

__all__ = [
    "canny_local_maxima",
    "canny_thresholds",
    "derivative_of_gaussian_kernels",
    "hysteresis",
    "imfilter_1d",
    "imhist_counts",
    "smooth_gradient",
    "sobel_thinning",
]

#: 8-connectivity, as ``bwselect(E, c, r, 8)`` in MATLAB's Canny.
_EIGHT = np.ones((3, 3), dtype=bool)


def imfilter_1d(image: np.ndarray, kernel: np.ndarray, *, axis: int) -> np.ndarray:
    """``imfilter(image, kernel, 'conv', 'replicate')`` for a 1-D kernel along ``axis``.

    MATLAB rotates the kernel for ``'conv'`` and then correlates with its centre at
    index ``floor((L + 1) / 2)`` (1-based), which is also the alignment of
    ``conv2(image, kernel, 'same')``. For even ``L`` that centre is left of the
    middle, so the output is sampled half a pixel towards larger indices; this matters
    for the even-length Canny kernels and is why OpenCV's default anchor is not used.
    """
    kernel = np.asarray(kernel, dtype=np.float64)[::-1]  # 'conv' = correlate with the flip
    length = kernel.size
    before = (length + 1) // 2 - 1  # taps before the centre, 0-based
    pad = [(0, 0)] * image.ndim
    pad[axis] = (before, length - 1 - before)
    padded = np.pad(np.asarray(image, dtype=np.float64), pad, mode="edge")
    n = image.shape[axis]

    def tap(k: int) -> np.ndarray:
        index = [slice(None)] * image.ndim
        index[axis] = slice(k, k + n)
        return padded[tuple(index)]

    out = np.zeros(image.shape, dtype=np.float64)
    if np.array_equal(kernel, -kernel[::-1]):
        # Antisymmetric (derivative) kernel: pair the taps, so that a flat region gives
        # exactly 0 rather than rounding residue (which normalisation by the maximum
        # would blow up to 1 on a flat image). Same sum, in another order.
        for k in range(length // 2):
            out += kernel[k] * (tap(k) - tap(length - 1 - k))
        return out
    for k in range(length):  # a loop over the few taps, not over pixels
        out += kernel[k] * tap(k)
    return out


def sobel_thinning(b: np.ndarray, gx: np.ndarray, gy: np.ndarray, cutoff: float) -> np.ndarray:
    """MATLAB's Sobel thinning: ``b > cutoff`` and a local maximum across the gradient.

    Parameters
    ----------
    b : ndarray, shape (H, W)
        Squared gradient magnitude ``gx**2 + gy**2`` (any common scale).
    gx, gy : ndarray, shape (H, W)
        The two derivative images (only their absolute values are used).
    cutoff : float
        Threshold on ``b``, in the same scale.

    Returns
    -------
    edges : ndarray of bool, shape (H, W)
        Where ``|gx| >= |gy|`` a pixel must satisfy ``b[r, c-1] <= b[r, c] > b[r, c+1]``;
        where ``|gy| >= |gx|``, ``b[r-1, c] <= b[r, c] > b[r+1, c]`` (either suffices
        when both hold). The one-pixel image border is never an edge.
    """
    edges = np.zeros(b.shape, dtype=bool)
    if b.shape[0] < 3 or b.shape[1] < 3:
        return edges
    centre = b[1:-1, 1:-1]
    ax = np.abs(gx[1:-1, 1:-1])
    ay = np.abs(gy[1:-1, 1:-1])
    across_x = (ax >= ay) & (b[1:-1, :-2] <= centre) & (centre > b[1:-1, 2:])
    across_y = (ay >= ax) & (b[:-2, 1:-1] <= centre) & (centre > b[2:, 1:-1])
    edges[1:-1, 1:-1] = (centre > cutoff) & (across_x | across_y)
    return edges


def derivative_of_gaussian_kernels(sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """The even-length 1-D Gaussian and derivative-of-Gaussian kernels of MATLAB's Canny.

    Length ``L = 8 * ceil(sigma)`` taps at positions ``x = -(L-1)/2 .. (L-1)/2`` (16 taps
    at half-integers for the default sigma = sqrt(2)); the Gaussian is normalised to sum
    to one; the derivative is the central difference of that Gaussian (one-sided at the
    two ends, as MATLAB's ``gradient``), its positive and negative taps each rescaled
    to sum to +1 and -1.

    Returns
    -------
    gauss, deriv : ndarray of float64, shape (L,)
    """
    length = 8 * int(np.ceil(sigma))
    x = np.arange(length, dtype=np.float64) - (length - 1) / 2.0
    # Shifted so the central taps are exp(0) = 1: the normalised kernel is the same, and
    # a tiny sigma cannot underflow every tap to 0 (a 0/0 kernel).
    shifted = x**2 - x[length // 2] ** 2
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        gauss = np.exp(np.where(shifted == 0, 0.0, -shifted / (2.0 * sigma**2)))
    gauss /= gauss.sum()
    deriv = np.gradient(gauss)
    # The central difference of a symmetric kernel is exactly antisymmetric, so one
    # divisor gives both halves their unit sums and keeps the antisymmetry exact.
    deriv /= deriv[deriv > 0].sum()
    return gauss, deriv


def smooth_gradient(image: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """Derivative-of-Gaussian gradients ``(gx, gy)`` as MATLAB's Canny computes them.

    ``gx``: Gaussian along columns (down the rows), then the derivative kernel along
    rows; ``gy`` the transpose; each pass is ``imfilter(..., 'conv', 'replicate')``.
    Both are positive where intensity increases to the right / downwards.
    """
    gauss, deriv = derivative_of_gaussian_kernels(sigma)
    gx = imfilter_1d(imfilter_1d(image, gauss, axis=0), deriv, axis=1)
    gy = imfilter_1d(imfilter_1d(image, gauss, axis=1), deriv, axis=0)
    return gx, gy


def imhist_counts(values: np.ndarray, nbins: int) -> np.ndarray:
    """``imhist(values, nbins)`` for floating point data in [0, 1].

    imhist documents its bin locations for floating point images as ``nbins`` evenly
    spaced centres from 0 to 1 (``linspace(0, 1, nbins)``); each value is counted in
    the bin of the nearest centre, halves rounding up.
    """
    idx = np.floor(np.asarray(values, dtype=np.float64).ravel() * (nbins - 1) + 0.5)
    idx = np.clip(idx, 0, nbins - 1).astype(np.intp)
    return np.bincount(idx, minlength=nbins)


def canny_thresholds(
    magnitude: np.ndarray, *, percent_not_edges: float = 0.7, threshold_ratio: float = 0.4
) -> tuple[float, float]:
    """MATLAB's automatic Canny thresholds on a magnitude normalised to [0, 1].

    ``high = k / 64`` where ``k`` is the first (1-based) bin of the 64-bin imhist whose
    cumulative count exceeds ``percent_not_edges`` of the pixels; ``low = threshold_ratio
    * high``.
    """
    nbins = 64
    cumulative = np.cumsum(imhist_counts(magnitude, nbins))
    k = int(np.argmax(cumulative > percent_not_edges * magnitude.size)) + 1
    high = k / nbins
    return threshold_ratio * high, high


def canny_local_maxima(gx: np.ndarray, gy: np.ndarray, magnitude: np.ndarray) -> np.ndarray:
    """MATLAB's Canny non-maximum suppression, with linear interpolation of neighbours.

    The gradient direction falls in one of four 45-degree sectors (each with its
    opposite). The magnitude on either side along the gradient is interpolated between
    the axis neighbour and the diagonal neighbour of that sector with weight ``d`` =
    ``|gy/gx|`` (sectors nearer the x axis) or ``|gx/gy|`` (nearer the y axis); a pixel
    is kept when its magnitude is ``>=`` both interpolated values (ties survive). Pixels
    with a zero gradient and the one-pixel border are never kept.
    """
    h, w = magnitude.shape
    keep = np.zeros((h, w), dtype=bool)
    if h < 3 or w < 3:
        return keep
    ix, iy = gx[1:-1, 1:-1], gy[1:-1, 1:-1]
    mag = magnitude[1:-1, 1:-1]

    def at(dr: int, dc: int) -> np.ndarray:
        # The neighbour at offset (dr, dc) of every interior pixel.
        return magnitude[1 + dr : h - 1 + dr, 1 + dc : w - 1 + dc]

    # The four sectors, each with its opposite; "up" is row - 1, gy > 0 points down.
    masks = (
        (iy <= 0) & (ix > -iy) | (iy >= 0) & (ix < -iy),  # near x, up-right / down-left
        (ix > 0) & (-iy >= ix) | (ix < 0) & (-iy <= ix),  # near y, up-right / down-left
        (ix <= 0) & (ix > iy) | (ix >= 0) & (ix < iy),  # near y, up-left / down-right
        (iy < 0) & (ix <= iy) | (iy > 0) & (ix >= iy),  # near x, up-left / down-right
    )
    near_x = (True, False, False, True)  # the weight is |gy/gx| near x, |gx/gy| near y
    # (axis, diagonal) neighbour offsets on the two sides of the pixel.
    sides = (
        (((0, 1), (-1, 1)), ((0, -1), (1, -1))),
        (((-1, 0), (-1, 1)), ((1, 0), (1, -1))),
        (((-1, 0), (-1, -1)), ((1, 0), (1, 1))),
        (((0, -1), (-1, -1)), ((0, 1), (1, 1))),
    )
    inner = np.zeros(mag.shape, dtype=bool)
    for mask, x_axis, ((axis1, diag1), (axis2, diag2)) in zip(masks, near_x, sides, strict=True):
        num, den = (iy, ix) if x_axis else (ix, iy)
        d = np.abs(num[mask] / den[mask])  # den is never 0 inside its sector
        side1 = at(*axis1)[mask] * (1 - d) + at(*diag1)[mask] * d
        side2 = at(*axis2)[mask] * (1 - d) + at(*diag2)[mask] * d
        m = mag[mask]
        inner[mask] |= (m >= side1) & (m >= side2)
    keep[1:-1, 1:-1] = inner
    return keep


def hysteresis(weak: np.ndarray, strong: np.ndarray) -> np.ndarray:
    """Pixels of ``weak`` whose 8-connected component in ``weak`` meets ``strong``."""
    labels, count = ndi.label(weak, structure=_EIGHT)
    if count == 0:
        return np.zeros(weak.shape, dtype=bool)
    hit = np.zeros(count + 1, dtype=bool)
    hit[labels[strong & weak]] = True
    hit[0] = False
    return hit[labels]
