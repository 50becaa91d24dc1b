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
  Each threshold then only selects the pairs whose predicted pixel is on.
- The bipartite graph splits into connected components. Components with one pixel on
  either side are solved in closed form (vectorised); the rest are solved together by
  ``scipy.sparse.csgraph.min_weight_full_bipartite_matching`` on the graph augmented
  with outlier nodes (a perfect matching always exists there).
- Components are memoised by their exact content, so a component that does not change
  between thresholds is never solved twice.
"""

from __future__ import annotations

import hashlib

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components, min_weight_full_bipartite_matching

from bench_common.checks import check_number

__all__ = ["CandidatePairs", "correspond_pixels", "match_radius"]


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
    numbers ``gt`` (0..n_gt-1) and distances ``dist``.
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
        self._memo: dict[bytes, np.ndarray] = {}

    def match(self, pred_flat) -> tuple[np.ndarray, int]:
        """Match a predicted map against this annotator.

        Parameters
        ----------
        pred_flat : ndarray of bool, shape (H*W,)
            The (thinned) predicted map, flattened.

        Returns
        -------
        matched_pred : ndarray of int64
            Flat indices of the predicted pixels that are matched.
        n_matched : int
            Number of matched pairs (= matched annotator pixels).
        """
        on = pred_flat[self.pred]
        return _min_cost_matching(self.pred[on], self.gt[on], self.dist[on], self._memo)


def _min_cost_matching(pred, gt, dist, memo=None):
    """Minimum-distance maximum-cardinality matching of the pairs ``(pred[k], gt[k])``."""
    if pred.size == 0:
        return np.empty(0, dtype=np.int64), 0
    pred_ids, p = np.unique(pred, return_inverse=True)
    gt_ids, g = np.unique(gt, return_inverse=True)
    n_p, n_g = pred_ids.size, gt_ids.size
    graph = coo_matrix((np.ones(p.size), (p, g + n_p)), shape=(n_p + n_g, n_p + n_g))
    n_comp, label = connected_components(graph, directed=False)
    p_label, g_label = label[:n_p], label[n_p:]
    p_count = np.bincount(p_label, minlength=n_comp)
    g_count = np.bincount(g_label, minlength=n_comp)
    edge_comp = p_label[p]
    matched = []

    # One predicted pixel: it is matched (to its nearest annotator pixel).
    single_p = p_count == 1
    n_matched = int(single_p.sum())
    matched.append(pred_ids[single_p[p_label]])

    # One annotator pixel: it takes its nearest predicted pixel.
    single_g = (g_count == 1) & ~single_p
    n_matched += int(single_g.sum())
    sel = single_g[edge_comp]
    if sel.any():
        comp, ep = edge_comp[sel], p[sel]
        order = np.lexsort((dist[sel], comp))
        comp, ep = comp[order], ep[order]
        first = np.r_[True, comp[1:] != comp[:-1]]
        matched.append(pred_ids[ep[first]])

    # The rest: general components, memoised by content.
    general = ~(single_p | single_g)
    sel = general[edge_comp]
    if sel.any():
        comp, ep, eg, ed = edge_comp[sel], p[sel], g[sel], dist[sel]
        order = np.argsort(comp, kind="stable")
        comp, ep, eg, ed = comp[order], ep[order], eg[order], ed[order]
        starts = np.flatnonzero(np.r_[True, comp[1:] != comp[:-1]])
        ends = np.r_[starts[1:], comp.size]
        todo = []
        for s, e in zip(starts, ends, strict=True):
            key = None
            if memo is not None:
                key = hashlib.blake2b(
                    pred_ids[ep[s:e]].tobytes() + b"|" + gt_ids[eg[s:e]].tobytes(),
                    digest_size=16,
                ).digest()
                hit = memo.get(key)
                if hit is not None:
                    matched.append(hit)
                    n_matched += hit.size
                    continue
            todo.append((s, e, key))
        if todo:
            idx = np.concatenate([np.arange(s, e) for s, e, _ in todo])
            rows, cols = _solve(ep[idx], eg[idx], ed[idx])
            got_p = pred_ids[rows]
            n_matched += got_p.size
            matched.append(got_p)
            if memo is not None:
                # Split the solution back per component for the memo.
                got_comp = p_label[rows]
                order = np.argsort(got_comp, kind="stable")
                got_p, got_comp = got_p[order], got_comp[order]
                for s, _, key in todo:
                    lo, hi = np.searchsorted(got_comp, [comp[s], comp[s] + 1])
                    memo[key] = got_p[lo:hi]
    return np.concatenate(matched), n_matched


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
    Ties are broken arbitrarily (the counts of matched pixels per map never depend on
    it; which predicted pixels are matched may).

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
        sel_pred, sel_gt = _solve(pairs.pred, pairs.gt, pairs.dist)
        match_pred[sel_pred] = True
        gy, gx = np.nonzero(gt)
        match_gt[gy[sel_gt], gx[sel_gt]] = True
    return match_pred.reshape(gt.shape), match_gt
