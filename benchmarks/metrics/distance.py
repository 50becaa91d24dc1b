"""Localisation measures: Pratt's figure of merit, and distances to the analytic contour.

Distances are from each detected pixel centre to the nearest point of the contour,
either the analytic geometry of a synthetic scene (vectorised point-to-segment and
point-to-circle distances, exact) or a map of true contour pixels (Euclidean distance
transform). Coordinates: pixel (row r, column c) is the point (x = c, y = r).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from scipy.ndimage import distance_transform_edt

from bench_common.checks import check_number
from bench_common.naming import unknown_name_error
from benchmarks.metrics._checks import check_edge_map, check_pair, check_same_shape

__all__ = [
    "GEOMETRY_KINDS",
    "contour_distances",
    "distance_scores",
    "hausdorff_distance",
    "mean_distance",
    "pratt_fom",
]

GEOMETRY_KINDS = ("circle", "polygon", "polygons")

# Points per block in the (points x segments) distance matrix, to bound its memory.
_BLOCK = 1 << 14


def _distances_to_pixels(points: np.ndarray, contour: np.ndarray) -> np.ndarray:
    """Distance from each (row, col) point to the nearest True pixel of ``contour``."""
    if not contour.any():
        return np.full(len(points), np.inf)
    field = distance_transform_edt(~contour)
    return field[points[:, 0], points[:, 1]]


def _vertices(polygon, *, where: str) -> np.ndarray:
    try:
        xy = np.asarray(polygon, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"Invalid {where}. Should be a list of (x, y) vertices. Got: {polygon!r}"
        ) from None
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) < 3 or not np.isfinite(xy).all():
        raise ValueError(
            f"Invalid {where}. Should be at least 3 finite (x, y) vertices. Got: {polygon!r}"
        )
    return xy


def _segments(geometry: Mapping) -> tuple[np.ndarray, np.ndarray]:
    """Start points and end points (x, y) of every edge of the closed polygon(s)."""
    if geometry["kind"] == "polygon":
        polygons = [_vertices(geometry.get("vertices"), where="geometry['vertices']")]
    else:
        raw = geometry.get("polygons")
        if not isinstance(raw, (list, tuple)) or not raw:
            raise ValueError(
                f"Invalid geometry['polygons']. Should be a non-empty list of polygons. "
                f"Got: {raw!r}"
            )
        polygons = [_vertices(v, where=f"geometry['polygons'][{k}]") for k, v in enumerate(raw)]
    starts = np.concatenate(polygons)
    ends = np.concatenate([np.roll(v, -1, axis=0) for v in polygons])
    return starts, ends


def _distances_to_segments(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each point of ``xy`` (N, 2) to the nearest segment [a_k, b_k]."""
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    # A zero-length edge (repeated vertex) is a point: t = 0 reaches it.
    inv = np.divide(1.0, length2, out=np.zeros_like(length2), where=length2 > 0)
    out = np.empty(len(xy))
    for start in range(0, len(xy), _BLOCK):
        p = xy[start : start + _BLOCK, None, :] - a[None, :, :]
        t = np.clip(np.einsum("nkj,kj->nk", p, ab) * inv, 0.0, 1.0)
        closest = p - t[..., None] * ab[None, :, :]
        out[start : start + _BLOCK] = np.sqrt(np.einsum("nkj,nkj->nk", closest, closest).min(1))
    return out


def _distances_to_geometry(points: np.ndarray, geometry) -> np.ndarray:
    if not isinstance(geometry, Mapping) or "kind" not in geometry:
        raise ValueError(
            f"Invalid geometry. Should be a dict with a 'kind' or a contour map. Got: {geometry!r}"
        )
    kind = geometry["kind"]
    if kind not in GEOMETRY_KINDS:
        raise unknown_name_error("geometry kind", kind, GEOMETRY_KINDS)
    xy = points[:, ::-1].astype(np.float64)  # (row, col) -> (x, y)
    if kind == "circle":
        try:
            center = np.asarray(geometry["center"], dtype=np.float64).reshape(2)
        except (KeyError, TypeError, ValueError):
            raise ValueError(
                f"Invalid geometry['center']. Should be (x, y). Got: {geometry.get('center')!r}"
            ) from None
        if not np.isfinite(center).all():
            raise ValueError(f"Invalid geometry['center']. Should be finite. Got: {center!r}")
        radius = check_number(geometry.get("radius"), name="geometry['radius']", positive=True)
        return np.abs(np.hypot(xy[:, 0] - center[0], xy[:, 1] - center[1]) - radius)
    return _distances_to_segments(xy, *_segments(geometry))


def _distances(pred, geometry) -> tuple[np.ndarray, bool, tuple[int, int]]:
    """Distances of the detected pixels, whether the contour is empty, and the shape."""
    pred = check_edge_map(pred, name="pred")
    points = np.argwhere(pred)
    if isinstance(geometry, Mapping):
        return _distances_to_geometry(points, geometry), False, pred.shape
    if geometry is None or isinstance(geometry, (str, bytes)):
        raise ValueError(
            f"Invalid geometry. Should be a dict with a 'kind' or a contour map. Got: {geometry!r}"
        )
    contour = check_edge_map(geometry, name="geometry")
    check_same_shape(contour, name="geometry", like=pred, like_name="pred")
    return _distances_to_pixels(points, contour), not contour.any(), pred.shape


def contour_distances(pred, geometry) -> np.ndarray:
    """Distance from every detected pixel to the true contour.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected edge pixels (bool, or numeric holding only 0 and 1).
    geometry : dict or array_like of bool
        The analytic contour of a synthetic scene, x = column, y = row:
        ``{"kind": "polygon", "vertices": [(x, y), ...]}`` (closed),
        ``{"kind": "circle", "center": (x, y), "radius": r}``, or
        ``{"kind": "polygons", "polygons": [[(x, y), ...], ...]}`` (the union of the
        polygons' boundaries). Or a (H, W) map of true contour pixels, for scenes
        without geometry (distances to the nearest true pixel centre).

    Returns
    -------
    ndarray of float64, shape (N,)
        One distance per detected pixel, in row-major order of the pixels. ``inf`` for
        every pixel when ``geometry`` is an empty contour map.

    Raises
    ------
    ValueError
        If ``pred`` is invalid, or ``geometry`` is neither a valid geometry dict nor a
        contour map of the same shape.

    Examples
    --------
    >>> import numpy as np
    >>> pred = np.zeros((4, 4), bool); pred[0, 0] = pred[3, 3] = True
    >>> contour_distances(pred, {"kind": "circle", "center": (0, 0), "radius": 1})
    array([1.        , 3.24264069])
    """
    return _distances(pred, geometry)[0]


def _summary(distances: np.ndarray, contour_empty: bool, shape, reduce) -> float:
    if distances.size == 0 and contour_empty:
        return 0.0  # nothing detected, nothing to detect: perfect agreement
    if distances.size == 0 or contour_empty:
        return float(math.hypot(*shape))  # the worst case: the image diagonal
    return float(reduce(distances))


def mean_distance(pred, geometry) -> float:
    """Mean distance, in pixels, from the detected pixels to the true contour.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected edge pixels.
    geometry : dict or array_like of bool
        The analytic contour or a contour map, as for :func:`contour_distances`.

    Returns
    -------
    float
        Lower is better. With nothing detected it is the worst case, the image diagonal
        ``hypot(H, W)``; likewise when a contour map is empty but ``pred`` is not. Both
        ``pred`` and the contour map empty gives 0.0.

    Examples
    --------
    >>> import numpy as np
    >>> pred = np.zeros((5, 5), bool); pred[1, 1] = pred[2, 1] = True
    >>> mean_distance(pred, {"kind": "polygon", "vertices": [(0, 0), (4, 0), (4, 4), (0, 4)]})
    1.0
    """
    return _summary(*_distances(pred, geometry), np.mean)


def hausdorff_distance(pred, geometry) -> float:
    """One-sided Hausdorff distance: the largest distance from a detected pixel to the contour.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected edge pixels.
    geometry : dict or array_like of bool
        The analytic contour or a contour map, as for :func:`contour_distances`.

    Returns
    -------
    float
        ``max`` over detected pixels of the distance to the contour; the empty cases as
        for :func:`mean_distance`. It measures false detections far from the contour,
        not missed parts of the contour (that is recall's job).

    Examples
    --------
    >>> import numpy as np
    >>> pred = np.zeros((5, 5), bool); pred[1, 1] = pred[2, 2] = True
    >>> hausdorff_distance(pred, {"kind": "circle", "center": (2, 2), "radius": 2})
    2.0
    """
    return _summary(*_distances(pred, geometry), np.max)


def pratt_fom(pred, gt, *, alpha=1 / 9) -> float:
    """Pratt's figure of merit of the detected pixels against the true contour pixels.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected edge pixels.
    gt : array_like of bool, shape (H, W)
        True contour pixels, same shape.
    alpha : float, optional
        Penalty on displacement, > 0 (default 1/9, Pratt's value).

    Returns
    -------
    float
        ``sum_i 1 / (1 + alpha d_i^2) / max(|pred|, |gt|)`` in [0, 1], d_i the distance
        from detected pixel i to the nearest true pixel (Euclidean distance transform).
        1.0 when both maps are empty; 0.0 when exactly one is.

    Raises
    ------
    ValueError
        If an input is invalid or ``alpha`` is not a finite number > 0.

    References
    ----------
    .. [1] W. K. Pratt, Digital Image Processing, Wiley, 1978 (figure of merit);
       I. E. Abdou and W. K. Pratt, "Quantitative design and evaluation of
       enhancement/thresholding edge detectors", Proc. IEEE 67(5), 1979.

    Examples
    --------
    >>> import numpy as np
    >>> gt = np.zeros((3, 4), bool); gt[1] = True
    >>> round(pratt_fom(np.roll(gt, 1, axis=0), gt), 12)  # each pixel one off: 1 / (1 + 1/9)
    0.9
    """
    pred, gt = check_pair(pred, gt)
    alpha = check_number(alpha, name="alpha", positive=True)
    return _pratt(_distances_to_pixels(np.argwhere(pred), gt), int(np.count_nonzero(gt)), alpha)


def _pratt(d: np.ndarray, n_gt: int, alpha: float) -> float:
    """Pratt's FOM from the distances ``d`` of the detected pixels to the true pixels."""
    if d.size == 0 or n_gt == 0:
        return float(d.size == n_gt)
    return float(np.sum(1.0 / (1.0 + alpha * d * d)) / max(d.size, n_gt))


def distance_scores(pred, gt, *, geometry=None, alpha=1 / 9) -> dict[str, float]:
    """Pratt's FOM, mean and Hausdorff distances at once, with one distance transform.

    Parameters
    ----------
    pred, gt : array_like of bool, shape (H, W)
        Detected and true contour pixels.
    geometry : dict, optional
        The analytic contour for the mean and Hausdorff distances (see
        :func:`contour_distances`); None measures them to the ``gt`` pixels.
    alpha : float, optional
        Pratt's penalty, > 0.

    Returns
    -------
    dict of str to float
        ``pratt_fom``, ``mean_dist`` and ``hausdorff``, equal to :func:`pratt_fom`,
        :func:`mean_distance` and :func:`hausdorff_distance` called one by one.

    Examples
    --------
    >>> import numpy as np
    >>> gt = np.zeros((3, 3), bool); gt[1] = True
    >>> distance_scores(gt, gt)
    {'pratt_fom': 1.0, 'mean_dist': 0.0, 'hausdorff': 0.0}
    """
    pred, gt = check_pair(pred, gt)
    alpha = check_number(alpha, name="alpha", positive=True)
    to_gt = _distances_to_pixels(np.argwhere(pred), gt)
    if geometry is None:
        located = (to_gt, not gt.any(), gt.shape)
    else:
        located = _distances(pred, geometry)
    return {
        "pratt_fom": _pratt(to_gt, int(np.count_nonzero(gt)), alpha),
        "mean_dist": _summary(*located, np.mean),
        "hausdorff": _summary(*located, np.max),
    }
