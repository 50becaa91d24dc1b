"""The paper's Figure 10-11 measures: cosine and angle to the image, Jaccard to reference edges.

With the cosine's reference of the same edge density: :func:`chance_cosine` and
:func:`cosine_excess`.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from benchmarks.metrics._checks import check_pair, check_same_shape
from benchmarks.metrics._counts import iou_from
from csm.image import as_gray

__all__ = [
    "angle_degrees",
    "angle_from_cosine",
    "chance_cosine",
    "cosine_excess",
    "cosine_similarity",
    "jaccard",
]


def _check_contour_map(contour_map) -> np.ndarray:
    arr = np.asarray(contour_map)
    if arr.ndim != 2 or arr.size == 0:
        raise ValueError(
            f"Invalid contour_map. Should be a non-empty 2-D array. Got: shape {arr.shape}"
        )
    if not (
        arr.dtype == np.bool_
        or np.issubdtype(arr.dtype, np.integer)
        or np.issubdtype(arr.dtype, np.floating)
    ):
        raise ValueError(f"Invalid contour_map dtype. Should be bool or numeric. Got: {arr.dtype}")
    arr = arr.astype(np.float64)
    if not np.isfinite(arr).all():
        raise ValueError("Invalid contour_map: it contains NaN or inf values.")
    return arr


def cosine_similarity(contour_map, image) -> float:
    """Cosine of the angle between the contour matrix and the image, both flattened.

    Parameters
    ----------
    contour_map : array_like, shape (H, W)
        The contour matrix: a bool edge map (as 0/1) or any finite soft map.
    image : array_like
        The original image: 2-D gray, (H, W, 3) RGB or (H, W, 4) RGBA, in any dtype
        :func:`csm.image.as_gray` accepts; it is converted to gray levels in [0, 255].

    Returns
    -------
    float
        ``<a, b> / (|a| |b|)`` in [-1, 1] (in [0, 1] for non-negative maps). Two zero
        matrices give 1.0 (identical); exactly one zero matrix gives 0.0.

    Raises
    ------
    ValueError
        If either input is invalid or their (H, W) differ.

    Notes
    -----
    The paper's criterion (Section 6, Figures 10-11, and the GA's fitness). It is
    invariant to scaling either matrix, so a 0/1 map and a 0/255 map score the same.
    Computed in float64; the result is clipped to [-1, 1] against rounding.

    Examples
    --------
    >>> import numpy as np
    >>> cosine_similarity(np.array([[1, 0], [0, 0]]), np.array([[255, 0], [0, 0]], np.uint8))
    1.0
    """
    a, b = _flat_pair(contour_map, image)
    norm_a, norm_b = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if norm_a == 0.0 or norm_b == 0.0:
        return float(norm_a == norm_b)
    return float(np.clip(np.dot(a, b) / (norm_a * norm_b), -1.0, 1.0))


def _flat_pair(contour_map, image) -> tuple[np.ndarray, np.ndarray]:
    """The contour matrix and the gray image, checked, as flat float64 vectors."""
    a = _check_contour_map(contour_map)
    b = as_gray(image).astype(np.float64, copy=False)
    check_same_shape(b, name="image", like=a, like_name="contour_map")
    return a.ravel(), b.ravel()


def chance_cosine(contour_map, image) -> float:
    """The cosine that the same map with its pixels placed at random has on average.

    The reference of the same edge density for :func:`cosine_similarity`: a map that
    flags k pixels anywhere scores about ``sqrt(k) mean(image) / |image|`` by chance,
    so the cosine of two maps can only be compared beside the density of each.

    Parameters
    ----------
    contour_map, image : array_like
        As for :func:`cosine_similarity`.

    Returns
    -------
    float
        The expectation of ``cosine_similarity(P(contour_map), image)`` over a uniformly
        random permutation P of the map's pixels; for a binary map with k flagged pixels,
        the expected cosine of a uniformly random k-pixel map. In [-1, 1] (in [0, 1] for
        non-negative maps). An all-zero map or image gives what
        :func:`cosine_similarity` gives it (every permutation scores the same).

    Raises
    ------
    ValueError
        If either input is invalid or their (H, W) differ.

    Notes
    -----
    Let ``a`` be the map and ``b`` the gray image, flattened, with N pixels, and
    ``cos(a, b) = <a, b> / (|a| |b|)`` as :func:`cosine_similarity` computes it. A
    permutation keeps the norm, ``|P a| = |a|``, so only the dot product is random, and
    every pixel of ``P a`` takes each value of ``a`` with probability 1/N::

        E[cos(P a, b)] = E[<P a, b>] / (|a| |b|)
                       = sum_i mean(a) b_i / (|a| |b|)
                       = sum(a) sum(b) / (N |a| |b|).

    The expectation is exact (no approximation of a ratio of random variables). For a
    binary map with k ones, ``sum(a) = k`` and ``|a| = sqrt(k)``, so the reference is
    ``sqrt(k) mean(b) / |b|``: it grows as the square root of the number of flagged
    pixels, and a full map (k = N) scores ``sum(b) / (sqrt(N) |b|)``, which is its own
    cosine. The result is clipped to [-1, 1] against rounding (Cauchy-Schwarz bounds it).

    Examples
    --------
    >>> import numpy as np
    >>> image = np.array([[200, 0], [0, 0]], np.uint8)
    >>> chance_cosine(np.array([[1, 0], [0, 0]]), image)  # 1 of 4 pixels: sqrt(1) * 50 / 200
    0.25
    >>> chance_cosine(np.ones((2, 2)), image) == cosine_similarity(np.ones((2, 2)), image)
    True
    """
    a, b = _flat_pair(contour_map, image)
    norm_a, norm_b = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if norm_a == 0.0 or norm_b == 0.0:
        return float(norm_a == norm_b)
    expected = float(a.sum()) * float(b.sum()) / (a.size * norm_a * norm_b)
    return float(np.clip(expected, -1.0, 1.0))


def cosine_excess(contour_map, image) -> float:
    """The cosine of the map to the image above the cosine of its density by chance.

    Parameters
    ----------
    contour_map, image : array_like
        As for :func:`cosine_similarity`.

    Returns
    -------
    float
        ``cosine_similarity(contour_map, image) - chance_cosine(contour_map, image)``,
        in [-1, 1]. Positive when the flagged pixels sit on brighter pixels of the image
        than the same number of pixels placed at random; 0 for a full map, an empty map
        or a black image.

    Raises
    ------
    ValueError
        If either input is invalid or their (H, W) differ.

    Notes
    -----
    The paper's cosine grows with the number of pixels a binary map flags (see
    :func:`chance_cosine`), so a denser map scores higher whatever its contours. The
    difference with the chance level keeps the cosine's scale and sign and is defined
    for every map, an empty one included (a ratio would not be).

    Examples
    --------
    >>> import numpy as np
    >>> image = np.array([[200, 0], [0, 0]], np.uint8)
    >>> cosine_excess(np.array([[1, 0], [0, 0]]), image)  # cosine 1.0, chance 0.25
    0.75
    """
    return cosine_similarity(contour_map, image) - chance_cosine(contour_map, image)


def angle_degrees(contour_map, image) -> float:
    """The angle between the contour matrix and the image, in degrees (Figure 11).

    Parameters
    ----------
    contour_map, image : array_like
        As for :func:`cosine_similarity`.

    Returns
    -------
    float
        ``degrees(arccos(cosine_similarity(contour_map, image)))`` in [0, 180]: 0 for two
        zero matrices, 90 when exactly one is zero. Smaller is more similar.

    Examples
    --------
    >>> import numpy as np
    >>> round(angle_degrees(np.array([[1, 0]]), np.array([[1, 1]], np.uint8)), 6)
    45.0
    """
    return angle_from_cosine(cosine_similarity(contour_map, image))


def angle_from_cosine(cosine: float) -> float:
    """``degrees(arccos(cosine))``, the cosine clipped to [-1, 1] against rounding."""
    if (
        isinstance(cosine, (bool, np.bool_))
        or not isinstance(cosine, numbers.Real)
        or not math.isfinite(cosine)
    ):
        raise ValueError(f"Invalid cosine. Should be a finite real number. Got: {cosine!r}")
    return float(math.degrees(math.acos(min(1.0, max(-1.0, cosine)))))


def jaccard(pred, reference) -> float:
    """Jaccard similarity |pred & reference| / |pred | reference| of two edge maps.

    Parameters
    ----------
    pred, reference : array_like of bool, shape (H, W)
        Two edge maps (bool, or numeric holding only 0 and 1); the paper compares each
        method's contours with reference edges, and methods with each other.

    Returns
    -------
    float
        In [0, 1]; 1.0 when both maps are empty.

    Examples
    --------
    >>> import numpy as np
    >>> jaccard(np.array([[1, 1, 0]]), np.array([[0, 1, 1]]))
    0.3333333333333333
    """
    pred, reference = check_pair(pred, reference, gt_name="reference")
    intersection = int(np.count_nonzero(pred & reference))
    union = int(np.count_nonzero(pred | reference))
    return iou_from(intersection, union)
