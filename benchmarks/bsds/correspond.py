"""One-to-one matching of predicted boundary pixels to one annotator's boundary pixels.

The BSDS benchmark's ``correspondPixels`` (Martin, Fowlkes & Malik 2004) pairs the
pixels of a machine boundary map with those of a human one: a pair is allowed when the
pixels are at most ``maxDist`` apart (Euclidean, ``maxDist`` = ``max_dist`` times the
image diagonal), every pixel is used at most once, unpaired pixels are outliers with a
high cost, and the minimum-cost assignment is taken. With an outlier cost above any
possible saving in distance that is: the matching of maximum cardinality, and among
those the one of least total distance. This module solves exactly that problem.

How it is fast:

- The candidate pairs of one annotator are built once per image
  (:class:`CandidatePairs`): every pixel within ``maxDist`` of an annotator pixel, via
  a disc stencil, restricted to the pixels the thresholded maps can ever contain.
- Across the thresholds of one image, :class:`IncrementalMatching` keeps the optimal
  matching and its LP dual from one threshold to the next, and repairs them where
  predicted pixels left or came (compiled, :mod:`._kernels`): the maps of successive
  thresholds differ in few pixels, so each threshold costs a few short searches
  instead of a new assignment problem.
- A single map (:func:`correspond_pixels`) is solved by
  ``scipy.sparse.csgraph.min_weight_full_bipartite_matching`` on the graph augmented
  with outlier nodes (a perfect matching always exists there).
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import min_weight_full_bipartite_matching

from bench_common.checks import check_number
from benchmarks.bsds._kernels import update_matching

__all__ = ["CandidatePairs", "IncrementalMatching", "correspond_pixels", "match_radius"]


def match_radius(shape, *, max_dist: float = 0.0075) -> float:
    """The matching radius in pixels: ``max_dist`` times the image diagonal.

    Parameters
    ----------
    shape : tuple of int
        ``(H, W)`` of the image.
    max_dist : float, optional
        Tolerance as a fraction of the diagonal (the benchmark's default 0.0075).

    Returns
    -------
    float
        ``max_dist * sqrt(H**2 + W**2)``.

    Examples
    --------
    >>> round(match_radius((321, 481)), 3)
    4.337
    """
    max_dist = check_number(max_dist, name="max_dist", positive=True)
    return max_dist * float(np.hypot(shape[0], shape[1]))


#: Weight of the tie-break: a matched predicted pixel's priority (in [0, 1)) times this is
#: taken off its pair's distance. Far below the differences of total distance that the
#: benchmark's own C++ tells apart (its CSA solver takes distances in units of 0.01
#: pixel), far above float64's resolution of the sums the solvers form.
TIE_BREAK = 1e-7


@functools.lru_cache(maxsize=4)
def _priority(n_pixels: int) -> np.ndarray:
    # Fixed pseudo-random priorities per flat pixel index: a generic tie-break, so the
    # optimum's matched predicted pixels are unique.
    priority = np.random.default_rng(0).random(n_pixels)
    priority.setflags(write=False)
    return priority


def _disc(radius: float):
    k = int(np.floor(radius))
    dy, dx = np.mgrid[-k : k + 1, -k : k + 1]
    dist = np.hypot(dy, dx)
    # The benchmark accepts pairs at distance <= maxDist (inclusive).
    inside = dist <= radius
    return dy[inside], dx[inside], dist[inside]


class CandidatePairs:
    """All (predicted pixel, annotator pixel) pairs within the radius, for one annotator.

    Parameters
    ----------
    gt : ndarray of bool, shape (H, W)
        The annotator's boundary map.
    radius : float
        Matching radius in pixels (see :func:`match_radius`).
    support : ndarray of bool, shape (H, W), optional
        Pixels that predictions can ever contain (e.g. the map at the lowest
        threshold); pairs outside it are dropped up front. Default: every pixel.

    Notes
    -----
    Pairs are stored as flat pixel indices ``pred`` (into the image), annotator pixel
    numbers ``gt`` (0..n_gt-1), distances ``dist`` and the costs the solvers minimise,
    ``cost``: the distance less :data:`TIE_BREAK` times a fixed pseudo-random priority
    of the predicted pixel. Among the matchings of maximum cardinality and least total
    distance, the costs single out the one whose matched predicted pixels have the
    largest total priority: which predicted pixels are matched (so the benchmark's
    ``cnt_p``) depends on the maps alone, not on the solver, nor on the thresholds
    evaluated before; except where two such choices' total priorities differ by less
    than the solvers resolve (their costs by about 1e-9), where either may be taken.
    The priorities are the same for every annotator, so copies of one annotator match
    the same predicted pixels.
    """

    def __init__(self, gt, *, radius: float, support=None):
        gt = np.asarray(gt, dtype=bool)
        if gt.ndim != 2:
            raise ValueError(f"Invalid gt. Should be a 2-D boolean map. Got shape: {gt.shape!r}")
        height, width = gt.shape
        self.shape = gt.shape
        self.radius = float(radius)
        gy, gx = np.nonzero(gt)
        self.n_gt = int(gy.size)
        dy, dx, dist = _disc(self.radius)
        py = gy[:, None] + dy[None, :]
        px = gx[:, None] + dx[None, :]
        inside = (py >= 0) & (py < height) & (px >= 0) & (px < width)
        pred = (py * width + px)[inside]
        gtn = np.broadcast_to(np.arange(self.n_gt)[:, None], py.shape)[inside]
        dist = np.broadcast_to(dist[None, :], py.shape)[inside]
        if support is not None:
            keep = np.asarray(support, dtype=bool).ravel()[pred]
            pred, gtn, dist = pred[keep], gtn[keep], dist[keep]
        self.pred = pred.astype(np.int64)
        self.gt = gtn.astype(np.int64)
        self.dist = dist.astype(np.float64)
        self.cost = self.dist - TIE_BREAK * _priority(gt.size)[self.pred]


class IncrementalMatching:
    """One annotator's matching, updated map after map (the thresholds of one image).

    Parameters
    ----------
    pairs : CandidatePairs
        The annotator's candidate pairs; every map given to :meth:`update` must lie in
        their support.

    Notes
    -----
    The problem of :func:`correspond_pixels` as a maximum-weight matching: a pair of
    cost ``c`` (its distance, tie-break included) weighs ``big - c``, with ``big``
    above any total cost a larger matching could add, so the optimum is of maximum
    cardinality and, among those, of least total cost. The matching and an optimal LP
    dual are kept between calls; a call removes and adds the predicted pixels that
    changed and repairs optimality from each node it disturbed
    (:func:`._kernels.update_matching`). The result is the optimum of the map given,
    as a fresh solve finds it, whatever the maps before.
    """

    def __init__(self, pairs: CandidatePairs):
        self.pixels, local = np.unique(pairs.pred, return_inverse=True)
        n_pred = self.n_pred = self.pixels.size
        n = n_pred + pairs.n_gt
        big = (float(pairs.dist.max(initial=0.0)) + 1.0) * (min(n_pred, pairs.n_gt) + 1)
        weight = big - pairs.cost
        gt = n_pred + pairs.gt
        head = np.concatenate([local, gt])
        order = np.argsort(head, kind="stable")
        self._indptr = np.concatenate([[0], np.cumsum(np.bincount(head, minlength=n))])
        self._indices = np.concatenate([gt, local])[order].astype(np.int64)
        self._weight = np.concatenate([weight, weight])[order]
        self._active = np.zeros(n, dtype=bool)
        self._active[n_pred:] = True  # annotator pixels are always there
        self._mate = np.full(n, -1, dtype=np.int64)
        self._y = np.zeros(n)
        self._scratch = (np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64))
        self._counter = np.zeros(1, dtype=np.int64)

    def update(self, pred_flat) -> tuple[np.ndarray, np.ndarray]:
        """Match a new predicted map.

        Parameters
        ----------
        pred_flat : ndarray of bool, shape (H*W,)
            The (thinned) predicted map, flattened.

        Returns
        -------
        matched_pred : ndarray of int64
            Flat indices of the predicted pixels that are matched.
        matched_gt : ndarray of int64
            Their partners: annotator pixel numbers (as ``CandidatePairs.gt``).
        """
        on = pred_flat[self.pixels]
        was = self._active[: self.n_pred]
        update_matching(
            np.flatnonzero(was & ~on),
            np.flatnonzero(on & ~was),
            self._indptr,
            self._indices,
            self._weight,
            self._active,
            self._mate,
            self._y,
            *self._scratch,
            self._counter,
        )
        mate = self._mate[: self.n_pred]
        matched = mate >= 0
        return self.pixels[matched], mate[matched] - self.n_pred


def _solve(p, g, d):
    """Exact assignment with outliers; returns the matched (pred, gt) ids."""
    pred_ids, a = np.unique(p, return_inverse=True)
    gt_ids, b = np.unique(g, return_inverse=True)
    if gt_ids.size < pred_ids.size:
        # The solver's work grows with the number of rows: put the smaller side there.
        cols, rows = _assign(b, a, d, gt_ids.size, pred_ids.size)
    else:
        rows, cols = _assign(a, b, d, pred_ids.size, gt_ids.size)
    return pred_ids[rows], gt_ids[cols]


def _assign(a, b, d, n_a, n_b):
    # Rows are side A, columns side B followed by one private outlier per row, so a full
    # matching of the rows always exists. Leaving a pixel unmatched costs more than any
    # distance a larger matching can add, so the optimum has maximum cardinality and,
    # among those, least total distance. Weights are shifted by 1 (a constant per full
    # matching) to keep them strictly positive.
    outlier = (float(d.max()) + 1.0) * (min(n_a, n_b) + 1)
    rows = np.concatenate([a, np.arange(n_a)])
    cols = np.concatenate([b, n_b + np.arange(n_a)])
    weight = np.concatenate([d + 1.0, np.full(n_a, outlier + 1.0)])
    graph = csr_matrix((weight, (rows, cols)), shape=(n_a, n_b + n_a))
    row_ind, col_ind = min_weight_full_bipartite_matching(graph)
    real = col_ind < n_b
    return row_ind[real], col_ind[real]


def correspond_pixels(pred, gt, *, max_dist: float = 0.0075):
    """Match a predicted boundary map to one annotator's, as the benchmark's correspondPixels.

    Parameters
    ----------
    pred : ndarray of bool, shape (H, W)
        Predicted (thin) boundary map.
    gt : ndarray of bool, shape (H, W)
        Human boundary map.
    max_dist : float, optional
        Matching tolerance as a fraction of the image diagonal.

    Returns
    -------
    match_pred : ndarray of bool, shape (H, W)
        Predicted pixels that are matched.
    match_gt : ndarray of bool, shape (H, W)
        Human pixels that are matched.

    Notes
    -----
    Among the one-to-one matchings of pixel pairs at most ``max_dist * diagonal`` apart,
    the one of maximum cardinality and, among those, least total Euclidean distance.
    Among those, the matched predicted pixels are the ones of largest total priority
    (see :class:`CandidatePairs`); the matched annotator pixels of tied optima may
    differ, their number never does.

    References
    ----------
    .. [1] D. Martin, C. Fowlkes and J. Malik, "Learning to detect natural image
       boundaries using local brightness, color, and texture cues", IEEE TPAMI 26(5),
       2004.

    Examples
    --------
    >>> import numpy as np
    >>> gt = np.zeros((10, 10), bool); gt[5, :] = True
    >>> pred = np.roll(gt, 1, axis=0)
    >>> mp, mg = correspond_pixels(pred, gt)
    >>> int(mp.sum()), int(mg.sum())
    (0, 0)
    """
    pred = np.asarray(pred)
    gt = np.asarray(gt)
    if pred.ndim != 2 or pred.shape != gt.shape:
        raise ValueError(
            f"Invalid pred. Should be a 2-D map of the shape of gt {gt.shape!r}. "
            f"Got: {pred.shape!r}"
        )
    radius = match_radius(gt.shape, max_dist=max_dist)
    gt = gt.astype(bool)
    pairs = CandidatePairs(gt, radius=radius, support=pred.astype(bool))
    match_pred = np.zeros(gt.size, dtype=bool)
    match_gt = np.zeros(gt.shape, dtype=bool)
    if pairs.pred.size:
        sel_pred, sel_gt = _solve(pairs.pred, pairs.gt, pairs.cost)
        match_pred[sel_pred] = True
        gy, gx = np.nonzero(gt)
        match_gt[gy[sel_gt], gx[sel_gt]] = True
    return match_pred.reshape(gt.shape), match_gt
