"""Tolerance scores: predicted and true edge pixels matched one-to-one within a distance.

A maximum-cardinality bipartite matching (Hopcroft-Karp, in scipy) on the sparse graph
of (predicted, true) pixel pairs at most ``max_dist`` apart. Each pixel is used at most
once, so two detections next to one true pixel count once (greedy nearest-neighbour
counting would count both).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_bipartite_matching
from scipy.spatial import cKDTree

from bench_common.checks import check_number
from benchmarks.metrics._checks import check_pair
from benchmarks.metrics._counts import f1_from, precision_recall

__all__ = ["BSDS_FRACTION", "boundary_scores", "bsds_max_dist", "match_edges"]

#: The BSDS benchmark's tolerance, as a fraction of the image diagonal.
BSDS_FRACTION = 0.0075

# The KD-tree query radius is widened by this much so that no pair at exactly
# ``max_dist`` is lost to rounding inside the tree; pairs are then filtered exactly.
_QUERY_SLACK = 1e-6


def bsds_max_dist(shape) -> float:
    """The BSDS matching tolerance for an image of ``shape``: 0.0075 x its diagonal.

    Parameters
    ----------
    shape : tuple of int
        (H, W) of the image (more trailing dimensions are ignored).

    Returns
    -------
    float
        ``0.0075 * hypot(H, W)``, in pixels (6.0 for 480 x 640).

    References
    ----------
    .. [1] D. Martin, C. Fowlkes, J. Malik, "Learning to detect natural image boundaries
       using local brightness, color, and texture cues", IEEE TPAMI 26(5), 2004.

    Examples
    --------
    >>> bsds_max_dist((480, 640))
    6.0
    """
    try:
        dims = tuple(shape)
    except TypeError:
        dims = ()
    if len(dims) < 2 or any(
        isinstance(d, bool) or not isinstance(d, (int, np.integer)) or d < 1 for d in dims[:2]
    ):
        raise ValueError(f"Invalid shape. Should be (H, W) with integers >= 1. Got: {shape!r}")
    return BSDS_FRACTION * math.hypot(dims[0], dims[1])


def _resolve_max_dist(max_dist, shape) -> float:
    if isinstance(max_dist, str):
        if max_dist != "bsds":
            raise ValueError(
                f"Invalid max_dist. Should be a number > 0 or 'bsds'. Got: {max_dist!r}"
            )
        return bsds_max_dist(shape)
    return check_number(max_dist, name="max_dist", positive=True)


def _maximum_matching(p: np.ndarray, g: np.ndarray, max_dist: float) -> tuple[np.ndarray, ...]:
    """Indices into ``p`` and ``g`` (N x 2 coordinates) of a maximum matching."""
    if len(p) == 0 or len(g) == 0:
        empty = np.empty(0, dtype=np.intp)
        return empty, empty
    pairs = cKDTree(p).sparse_distance_matrix(
        cKDTree(g), max_dist + _QUERY_SLACK, output_type="ndarray"
    )
    i = pairs["i"].astype(np.intp)
    j = pairs["j"].astype(np.intp)
    diff = p[i] - g[j]
    # The exact rule, independent of the tree's arithmetic: Euclidean distance <= max_dist.
    keep = np.hypot(diff[:, 0], diff[:, 1]) <= max_dist
    i, j = i[keep], j[keep]
    graph = csr_matrix((np.ones(i.size, dtype=np.int8), (i, j)), shape=(len(p), len(g)))
    # perm_type="column": entry k is the true pixel matched to predicted pixel k, or -1.
    match = maximum_bipartite_matching(graph, perm_type="column")
    matched_pred = np.flatnonzero(match >= 0)
    return matched_pred, match[matched_pred].astype(np.intp)


def match_edges(pred, gt, *, max_dist=1.0) -> tuple[np.ndarray, np.ndarray]:
    """A maximum one-to-one matching of predicted to true edge pixels within ``max_dist``.

    Parameters
    ----------
    pred, gt : array_like of bool, shape (H, W)
        Detected and true edge pixels (bool, or numeric holding only 0 and 1).
    max_dist : float or "bsds", optional
        Largest Euclidean distance, in pixels, at which two pixels may match (inclusive).
        ``"bsds"`` uses :func:`bsds_max_dist` of the image shape.

    Returns
    -------
    pred_rc, gt_rc : ndarray of int, shape (K, 2)
        Row/column coordinates of the K matched predicted pixels and, row for row,
        the true pixels they are matched to. K is the largest possible.

    Notes
    -----
    Candidate pairs come from a KD-tree query (cost proportional to the number of
    pairs); the matching is scipy's Hopcroft-Karp, O(E sqrt(V)). The matching has
    maximum cardinality but no particular total distance (BSDS's own benchmark uses a
    minimum-cost assignment; the counts, and hence the scores, are the same whenever
    the cost solver matches as many pairs as it can).

    Examples
    --------
    >>> import numpy as np
    >>> pred = np.array([[1, 1, 0]], dtype=bool)
    >>> gt = np.array([[0, 1, 0]], dtype=bool)
    >>> len(match_edges(pred, gt)[0])  # two detections, one true pixel: one match
    1
    """
    pred, gt = check_pair(pred, gt)
    p = np.argwhere(pred)
    g = np.argwhere(gt)
    ip, ig = _maximum_matching(p, g, _resolve_max_dist(max_dist, pred.shape))
    return p[ip], g[ig]


def boundary_scores(pred, gt, *, max_dist=1.0) -> dict[str, float]:
    """Precision, recall and F1 with a localisation tolerance, by one-to-one matching.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected edge pixels (bool, or numeric holding only 0 and 1).
    gt : array_like of bool, shape (H, W)
        True contour pixels, same shape as ``pred``.
    max_dist : float or "bsds", optional
        Matching tolerance in pixels, inclusive (default 1: a 4-neighbour matches,
        a diagonal neighbour at sqrt(2) does not). ``"bsds"`` gives the BSDS rule,
        0.0075 x the image diagonal (:func:`bsds_max_dist`).

    Returns
    -------
    dict of str to float
        ``precision`` = matched / |pred|, ``recall`` = matched / |gt| and ``f1``, where
        matched is the size of a maximum matching (:func:`match_edges`).

    Raises
    ------
    ValueError
        If an input is not a non-empty 2-D 0/1 array, the shapes differ, or
        ``max_dist`` is not a finite number > 0 nor ``"bsds"``.

    Notes
    -----
    Empty sets follow the table of :mod:`benchmarks.metrics`, as the pixel scores:
    both empty gives 1.0, exactly one empty gives 0.0. Swapping ``pred`` and ``gt``
    swaps precision and recall. For a 640 x 480 pair with 5,000 edge pixels each the
    call takes a few milliseconds.

    Examples
    --------
    >>> import numpy as np
    >>> gt = np.zeros((5, 5), dtype=bool); gt[2, :] = True
    >>> pred = np.roll(gt, 1, axis=0)  # one row off
    >>> boundary_scores(pred, gt)["f1"], boundary_scores(pred, gt, max_dist=0.5)["f1"]
    (1.0, 0.0)
    """
    pred, gt = check_pair(pred, gt)
    p = np.argwhere(pred)
    g = np.argwhere(gt)
    matched, _ = _maximum_matching(p, g, _resolve_max_dist(max_dist, pred.shape))
    precision, recall = precision_recall(len(matched), len(p), len(g))
    return {"precision": precision, "recall": recall, "f1": f1_from(precision, recall)}
