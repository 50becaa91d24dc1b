"""The paper's Figure 10-11 measures: cosine and angle to the image, Jaccard to reference edges."""

from __future__ import annotations

import math
import numbers

import numpy as np

from csm.image import as_gray

from ._checks import check_pair, check_same_shape
from ._counts import iou_from

__all__ = ["angle_degrees", "angle_from_cosine", "cosine_similarity", "jaccard"]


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
    a = _check_contour_map(contour_map)
    b = as_gray(image).astype(np.float64, copy=False)
    check_same_shape(b, name="image", like=a, like_name="contour_map")
    a, b = a.ravel(), b.ravel()
    norm_a, norm_b = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if norm_a == 0.0 or norm_b == 0.0:
        return float(norm_a == norm_b)
    return float(np.clip(np.dot(a, b) / (norm_a * norm_b), -1.0, 1.0))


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
