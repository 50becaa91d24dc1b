"""The public functions of the submatrix method (SM) and the combined submatrix method (CSM).

Poliarus & Poliakov (2026), section 4: the frame is split into m x n submatrices
(tiles); inside each tile the Euclidean distance between every pair of adjacent rows
and, separately, every pair of adjacent columns is computed, and where it exceeds a
threshold a horizontal (rows) or vertical (columns) line is drawn across the tile.
CSM superimposes the lines of several (block, threshold) configurations.

This module checks the arguments and hands each call to its implementation
(:mod:`csm.backends`): the compiled kernel (:mod:`csm._kernel`) or the numpy reference
(:class:`csm.PairDifferences`), which give the same maps bit for bit.
"""

from __future__ import annotations

import numpy as np

from .backends import kernel_for
from .configs import (
    FLOAT32_MAX,
    check_mode,
    check_seams,
    check_threshold,
    coerce_configs,
    float32_threshold,
)
from .differences import PairDifferences, check_differences, one_shot_edges
from .sums import squared_cutoff

__all__ = [
    "combined_edges",
    "combined_strength",
    "submatrix_edges",
    "submatrix_strength",
]


def submatrix_strength(image, *, block, threshold_mode="raw", seams=False) -> np.ndarray:
    """Line strength of the submatrix method for one block size.

    Parameters
    ----------
    image : array_like
        2-D grayscale or (H, W, 3) RGB image (RGBA drops alpha). ``uint8`` is used as
        is, ``uint16`` is scaled to [0, 255], floats are assumed in [0, 1] and scaled
        to [0, 255]; RGB is converted with the BT.601 weights.
    block : tuple of int
        ``(m, n)``: tiles of m rows by n columns, starting at (0, 0); the last tiles of
        a row or column are partial when the image size is not a multiple.
    threshold_mode : {"raw", "rms"}, optional
        ``"raw"`` gives the Euclidean distance itself (the paper); ``"rms"`` divides it
        by sqrt(L), L the number of pixels in each compared vector.
    seams : bool, optional
        If False (the paper), only pairs of rows (columns) inside a tile are compared.
        If True, pairs that straddle two tiles are compared too, and their line is
        drawn in the upper (left) tile's span.

    Returns
    -------
    strength : ndarray of float32, shape (H, W)
        At each pixel, the largest distance of a line drawn through it, 0 where no
        pair covers it. ``submatrix_edges(image, block=b, threshold=t)`` equals
        ``submatrix_strength(image, block=b) > t`` exactly.

    Notes
    -----
    For a tile with rows [r0, r1) and columns [c0, c1), row pair (i, i + 1),
    r0 <= i < r1 - 1, has distance d = sqrt(sum_{c0 <= j < c1} (f[i+1, j] - f[i, j])^2)
    and draws on pixels (i, c0..c1-1). Column pair (j, j + 1) draws on column j over
    the tile's rows.

    References
    ----------
    .. [1] Poliarus, O. and Poliakov, Y. (2026). A method for determining obstacle contours using
       wearable video cameras for orienting blind and visually impaired people in urban
       environment. Smart Wearable Technology.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((4, 4), dtype=np.uint8)
    >>> img[2:] = 10
    >>> submatrix_strength(img, block=(4, 4))[:, 0]
    array([ 0., 20.,  0.,  0.], dtype=float32)
    """
    return PairDifferences(image).strength(block, threshold_mode=threshold_mode, seams=seams)


def submatrix_edges(image, *, block, threshold, threshold_mode="raw", seams=False) -> np.ndarray:
    """Contour map of the submatrix method: lines whose distance exceeds ``threshold``.

    Parameters are those of :func:`submatrix_strength`, plus ``threshold`` (>= 0).

    Returns
    -------
    edges : ndarray of bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((4, 4), dtype=np.uint8)
    >>> img[2:] = 10
    >>> submatrix_edges(img, block=(4, 4), threshold=15).astype(int)
    array([[0, 0, 0, 0],
           [1, 1, 1, 1],
           [0, 0, 0, 0],
           [0, 0, 0, 0]])
    """
    threshold = check_threshold(threshold)
    strength = submatrix_strength(image, block=block, threshold_mode=threshold_mode, seams=seams)
    return strength > float32_threshold(threshold)


def _dispatch(image, configs, threshold_mode, seams, differences, backend):
    """The checked configs, and the compiled kernel with its gray frame (or None, None).

    The checks are those of :func:`combined_edges` and :func:`combined_strength`,
    whichever backend computes the call.
    """
    configs = coerce_configs(configs)
    check_mode(threshold_mode)
    check_seams(seams)
    check_differences(differences, image)
    kernel, gray = kernel_for(image, backend, differences)
    return configs, kernel, gray


def combined_strength(
    image,
    configs,
    *,
    threshold_mode="raw",
    seams=False,
    differences: PairDifferences | None = None,
    backend="auto",
) -> np.ndarray:
    """Normalised strength of CSM: the largest ``strength / threshold`` over configs.

    ``combined_strength(img, cfgs) > 1`` equals ``combined_edges(img, cfgs)``. Ratios
    too large for float32 (a threshold of 0 or nearly 0) saturate at the largest float32,
    so the map is always finite. Parameters are those of :func:`combined_edges`.

    Returns
    -------
    ndarray of float32, shape (H, W)
    """
    configs, kernel, gray = _dispatch(image, configs, threshold_mode, seams, differences, backend)
    if kernel is not None:
        return kernel.combined_strength(
            gray,
            tuple(configs),
            threshold_mode=check_mode(threshold_mode),
            seams=bool(seams),
            float32_threshold=float32_threshold,
        )
    diffs = differences if differences is not None else PairDifferences(image)
    out = np.zeros(diffs.shape, dtype=np.float32)
    # A ratio overflowing to inf (a subnormal threshold) saturates at the largest float32.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for cfg in configs:
            s = diffs.strength(cfg.block, threshold_mode=threshold_mode, seams=seams)
            ratio = np.where(s > 0, s / float32_threshold(cfg.threshold), np.float32(0))
            np.maximum(out, np.minimum(ratio, np.float32(FLOAT32_MAX)), out=out)
    return out


def combined_edges(
    image,
    configs,
    *,
    threshold_mode="raw",
    seams=False,
    differences: PairDifferences | None = None,
    backend="auto",
) -> np.ndarray:
    """Contour map of the combined submatrix method (CSM).

    Parameters
    ----------
    image : array_like
        Any image accepted by :func:`submatrix_strength`.
    configs : iterable of Config or (m, n, threshold)
        The configurations whose lines are superimposed (logical OR). The paper's
        default pairs an m x n block with an n x m block.
    threshold_mode, seams
        As in :func:`submatrix_strength`, shared by every configuration.
    differences : PairDifferences, optional
        Precomputed differences of ``image``, to reuse them across calls (numpy's path).
        Differences of an image of another shape or dtype are refused; those of another
        array of the same shape and dtype are not detected (pixels are not compared).
    backend : {"auto", "numba", "numpy"}, optional
        ``"numba"``: the compiled kernel (:mod:`csm._kernel`), for uint8 gray frames
        without ``differences``; ``"numpy"``: the vectorised numpy reference;
        ``"auto"`` (default): the kernel wherever it applies, numpy elsewhere. Both give
        the same map, bit for bit.

    Returns
    -------
    edges : ndarray of bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((6, 6), dtype=np.uint8)
    >>> img[3:, 3:] = 200
    >>> combined_edges(img, [(6, 2, 100), (2, 6, 100)]).sum()
    np.int64(11)
    """
    configs, kernel, gray = _dispatch(image, configs, threshold_mode, seams, differences, backend)
    if kernel is not None:
        return kernel.combined_edges(
            gray,
            tuple(configs),
            threshold_mode=check_mode(threshold_mode),
            seams=bool(seams),
            squared_cutoff=squared_cutoff,
            float32_threshold=float32_threshold,
        )
    if differences is None:
        return one_shot_edges(image, configs, threshold_mode=threshold_mode, seams=seams)
    return differences.edges(configs, threshold_mode=threshold_mode, seams=seams)
