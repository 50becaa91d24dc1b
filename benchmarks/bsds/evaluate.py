"""The BSDS boundary benchmark: per-image counts over thresholds and their summary.

Re-implements, from the published MATLAB code, ``evaluation_bdry_image.m`` (counts of
one image), ``collect_eval_bdry.m`` (ODS, OIS, AP) of the BSDS500 ``boundaryBench``
(Arbelaez et al. 2011) and the R50 of ``edgesEvalDir.m`` (Dollar's Structured Edge
toolbox, "recall at 50% precision"). See :func:`evaluate_image` and :func:`summarize`
for every detail of the protocol.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bench_common.checks import check_int
from benchmarks.bsds._kernels import thin as _thin
from benchmarks.bsds.correspond import CandidatePairs, IncrementalMatching, match_radius

__all__ = [
    "ImageCounts",
    "Summary",
    "average_precision",
    "best_f_interpolated",
    "evaluate_image",
    "f_measure",
    "normalise_strength",
    "recall_at_50",
    "summarize",
    "thresholds",
]

#: Bumped whenever a change could alter any count; part of every cache key. 2: among
#: tied optimal matchings, the matched predicted pixels are fixed by a tie-break
#: (``cnt_p`` may differ from version 1 by a few pixels).
PROTOCOL_VERSION = 2


def thresholds(n: int = 99) -> np.ndarray:
    """The benchmark's thresholds: ``linspace(1/(n+1), 1-1/(n+1), n)``.

    Computed as ``k / (n + 1)`` for ``k = 1..n`` (the correctly rounded values; MATLAB's
    ``linspace`` may differ in the last bit). ``n = 99`` gives 0.01, 0.02, ..., 0.99.

    Examples
    --------
    >>> thresholds(3)
    array([0.25, 0.5 , 0.75])
    """
    check_int(n, name="n")
    return np.arange(1, n + 1, dtype=np.float64) / (n + 1)


def normalise_strength(strength, *, strength_range=None) -> np.ndarray:
    """A detector's soft map scaled to [0, 1] for thresholding.

    Parameters
    ----------
    strength : ndarray, shape (H, W)
        The detector's :meth:`~baselines.base.Detector.strength`.
    strength_range : tuple of float, optional
        The detector's fixed ``(low, high)`` range; the map becomes
        ``(s - low) / (high - low)`` clipped to [0, 1]. If None, the map is divided by
        its own maximum (an all-zero map stays zero).

    Returns
    -------
    ndarray of float64, shape (H, W)
    """
    s = np.asarray(strength, dtype=np.float64)
    if s.ndim != 2:
        raise ValueError(f"Invalid strength. Should be a 2-D map. Got shape: {s.shape!r}")
    if not np.isfinite(s).all():
        raise ValueError("Invalid strength. Should be finite everywhere. Got NaN or inf.")
    if strength_range is not None:
        low, high = (float(v) for v in strength_range)
        if not high > low:
            raise ValueError(
                f"Invalid strength_range. Should be (low, high) with high > low. "
                f"Got: {strength_range!r}"
            )
        return np.clip((s - low) / (high - low), 0.0, 1.0)
    s = np.maximum(s, 0.0)
    peak = s.max(initial=0.0)
    return s / peak if peak > 0 else s


@dataclass
class ImageCounts:
    """Counts of one image at every threshold (the benchmark's ``_ev1.txt`` columns).

    ``cnt_r``: annotator pixels matched, summed over annotators; ``sum_r``: annotator
    pixels, summed over annotators; ``cnt_p``: predicted pixels matched to at least one
    annotator; ``sum_p``: predicted pixels (after thinning).
    """

    thresholds: np.ndarray
    cnt_r: np.ndarray
    sum_r: np.ndarray
    cnt_p: np.ndarray
    sum_p: np.ndarray

    def to_dict(self) -> dict:
        return {k: np.asarray(getattr(self, k)).tolist() for k in _FIELDS}

    @classmethod
    def from_dict(cls, data: dict) -> ImageCounts:
        return cls(
            thresholds=np.asarray(data["thresholds"], dtype=np.float64),
            **{k: np.asarray(data[k], dtype=np.int64) for k in _FIELDS[1:]},
        )


_FIELDS = ("thresholds", "cnt_r", "sum_r", "cnt_p", "sum_p")


def evaluate_image(
    pb, boundaries, *, n_thresholds: int = 99, max_dist: float = 0.0075, thin: bool = True
) -> ImageCounts:
    """Counts of matched pixels of one soft boundary map at every threshold.

    Parameters
    ----------
    pb : ndarray, shape (H, W)
        Soft boundary map with values in [0, 1] (see :func:`normalise_strength`).
    boundaries : list of ndarray of bool, shape (H, W)
        One human boundary map per annotator.
    n_thresholds : int, optional
        Number of thresholds, see :func:`thresholds` (benchmark default 99).
    max_dist : float, optional
        Matching tolerance as a fraction of the image diagonal (default 0.0075).
    thin : bool, optional
        Thin each thresholded map as ``skimage.morphology.thin`` (the benchmark's
        ``bwmorph(bmap, 'thin', inf)``; a compiled equivalent), default True.

    Returns
    -------
    ImageCounts

    Notes
    -----
    As ``evaluation_bdry_image.m``: for each threshold ``t``, ``bmap = pb >= t``,
    thinned; matched one-to-one against each annotator (see
    :mod:`benchmarks.bsds.correspond`) within ``max_dist * diagonal``; ``cnt_r`` and
    ``sum_r`` add up over annotators, ``cnt_p`` counts the predicted pixels matched in
    at least one annotator and ``sum_p`` the predicted pixels. Human maps are used as
    they are (not thinned).

    Work is shared across thresholds: every threshold's map is thinned first, candidate
    pairs are built once per annotator among the pixels some map holds, each
    annotator's matching is carried from one threshold to the next and only
    repaired where the thinned map changed (:class:`~.correspond.IncrementalMatching`),
    and a threshold whose set ``pb >= t`` equals the previous one (the sets are nested,
    so equal sizes mean equal sets) reuses its counts.

    References
    ----------
    .. [1] P. Arbelaez, M. Maire, C. Fowlkes and J. Malik, "Contour Detection and
       Hierarchical Image Segmentation", IEEE TPAMI 33(5):898-916, 2011.

    Examples
    --------
    >>> import numpy as np
    >>> gt = np.zeros((50, 50), bool); gt[25, 5:45] = True
    >>> counts = evaluate_image(gt.astype(float), [gt], n_thresholds=3)
    >>> counts.cnt_r.tolist(), counts.sum_p.tolist()
    ([40, 40, 40], [40, 40, 40])
    """
    pb = np.asarray(pb, dtype=np.float64)
    if pb.ndim != 2:
        raise ValueError(f"Invalid pb. Should be a 2-D map. Got shape: {pb.shape!r}")
    if not np.isfinite(pb).all() or pb.size and (pb.min() < 0 or pb.max() > 1):
        raise ValueError("Invalid pb. Should have finite values in [0, 1].")
    boundaries = [np.asarray(b).astype(bool) for b in boundaries]
    if not boundaries:
        raise ValueError("Invalid boundaries. Should hold at least one annotator. Got: []")
    for b in boundaries:
        if b.shape != pb.shape:
            raise ValueError(
                f"Invalid boundaries. Each map should have the shape of pb {pb.shape!r}. "
                f"Got: {b.shape!r}"
            )
    ts = thresholds(n_thresholds)
    maps = _thinned_maps(pb, ts, thin=thin)
    support = np.zeros(pb.size, dtype=bool)
    for pixels in maps:
        if pixels is not None:
            support[pixels] = True
    radius = match_radius(pb.shape, max_dist=max_dist)
    support = support.reshape(pb.shape)
    matchers = [
        IncrementalMatching(CandidatePairs(b, radius=radius, support=support)) for b in boundaries
    ]
    n = ts.size
    cnt_r = np.zeros(n, dtype=np.int64)
    cnt_p = np.zeros(n, dtype=np.int64)
    sum_p = np.zeros(n, dtype=np.int64)
    sum_r = np.full(n, sum(int(b.sum()) for b in boundaries), dtype=np.int64)
    for i, pixels in enumerate(maps):
        if pixels is None:
            cnt_r[i], cnt_p[i], sum_p[i] = cnt_r[i - 1], cnt_p[i - 1], sum_p[i - 1]
            continue
        bmap = np.zeros(pb.size, dtype=bool)
        bmap[pixels] = True
        matched_any = np.zeros(pb.size, dtype=bool)
        for m in matchers:
            matched, _ = m.update(bmap)
            matched_any[matched] = True
            cnt_r[i] += matched.size
        cnt_p[i] = int(np.count_nonzero(matched_any))
        sum_p[i] = pixels.size
    return ImageCounts(ts, cnt_r, sum_r, cnt_p, sum_p)


def _thinned_maps(pb, ts, *, thin: bool) -> list:
    """Flat pixel indices of each threshold's (thinned) map; None where ``pb >= t`` is
    the previous threshold's set (the sets are nested: equal sizes mean equal sets).

    All maps come first so the candidate pairs can be restricted to the pixels some map
    holds: a large part of ``pb >= ts[0]`` is thinned away at every threshold.
    """
    maps = []
    previous = -1
    for t in ts:
        on = pb >= t
        size = int(np.count_nonzero(on))
        maps.append(None if size == previous else np.flatnonzero(_thin(on) if thin else on))
        previous = size
    return maps


def _ratio(count, total):
    count = np.asarray(count, dtype=np.float64)
    total = np.asarray(total, dtype=np.float64)
    # The benchmark's guard: cnt / (sum + (sum == 0)), so 0/0 is 0.
    return count / (total + (total == 0))


def f_measure(recall, precision):
    """``2PR / (P + R)``, 0 where ``P + R == 0`` (the benchmark's ``fmeasure``)."""
    r = np.asarray(recall, dtype=np.float64)
    p = np.asarray(precision, dtype=np.float64)
    s = p + r
    return 2.0 * p * r / (s + (s == 0))


def best_f_interpolated(thresh, recall, precision):
    """The best F on the PR curve, interpolating linearly between adjacent thresholds.

    As ``maxF`` of ``collect_eval_bdry.m``: between thresholds ``i-1`` and ``i``, 100
    points ``d = linspace(0, 1, 100)`` of ``(1-d) x[i-1] + d x[i]`` for the threshold,
    recall and precision; F is computed at each; the first maximum wins (starting from
    the first threshold's own point).

    Returns
    -------
    (threshold, recall, precision, f) : tuple of float
    """
    t = np.asarray(thresh, dtype=np.float64)
    r = np.asarray(recall, dtype=np.float64)
    p = np.asarray(precision, dtype=np.float64)
    if t.size == 0 or t.shape != r.shape or t.shape != p.shape:
        raise ValueError(
            f"Invalid curve. thresh, recall and precision should be non-empty and of one "
            f"length. Got: {t.shape}, {r.shape}, {p.shape}"
        )
    d = np.linspace(0.0, 1.0, 100)[None, :]

    def along(x):
        seg = x[:-1, None] * (1.0 - d) + x[1:, None] * d
        return np.concatenate([x[:1], seg.ravel()])

    ti, ri, pi = along(t), along(r), along(p)
    k = int(np.argmax(f_measure(ri, pi)))
    return float(ti[k]), float(ri[k]), float(pi[k]), float(f_measure(ri[k], pi[k]))


def average_precision(recall, precision) -> float:
    """Area under the PR curve as the benchmark computes it (``Area_PR``).

    As ``collect_eval_bdry.m``: keep one point per distinct recall (the first
    threshold reaching it, as MATLAB's and numpy's ``unique``), interpolate precision
    linearly at recall ``0:0.01:1`` (101 points), count points outside the curve's
    recall range as 0, and sum times 0.01. Fewer than two distinct recalls give 0.

    Examples
    --------
    >>> round(average_precision([0.0, 1.0], [1.0, 0.0]), 6)  # 101 points, times 0.01
    0.505
    """
    r = np.asarray(recall, dtype=np.float64)
    p = np.asarray(precision, dtype=np.float64)
    r_unique, first = np.unique(r, return_index=True)
    if r_unique.size < 2:
        return 0.0
    grid = np.linspace(0.0, 1.0, 101)
    interp = np.interp(grid, r_unique, p[first], left=0.0, right=0.0)
    return float(interp.sum() * 0.01)


def recall_at_50(recall, precision) -> float:
    """Recall at 50% precision (R50), as ``edgesEvalDir.m`` of the Structured Edge toolbox.

    The curve is first reduced to one point per distinct recall (as for AP), then to
    one per distinct precision (sorted by precision, first occurrence); the recall is
    interpolated linearly at precision ``max(min precision, 0.5)``. So when every
    point has precision above 0.5 it is the recall of the lowest-precision point. When
    no point reaches precision 0.5 the toolbox returns NaN; here it is 0.0 (no
    operating point reaches 50% precision). A curve of one point gives its recall if
    its precision is >= 0.5, else 0.0.

    Examples
    --------
    >>> round(recall_at_50([0.2, 0.6, 0.9], [0.9, 0.6, 0.4]), 6)
    0.75
    """
    r = np.asarray(recall, dtype=np.float64)
    p = np.asarray(precision, dtype=np.float64)
    r_unique, first = np.unique(r, return_index=True)
    p = p[first]
    p_unique, order = np.unique(p, return_index=True)
    r_at = r_unique[order]
    if r_unique.size < 2 or p_unique.size < 2:
        return float(r_at[0]) if p_unique[0] >= 0.5 else 0.0
    target = max(p_unique[0], 0.5)
    if target > p_unique[-1]:
        return 0.0
    return float(np.interp(target, p_unique, r_at))


@dataclass
class Summary:
    """Dataset-level results (``eval_bdry.txt`` plus AP and R50)."""

    ods: float
    ods_threshold: float
    ods_recall: float
    ods_precision: float
    ois: float
    ois_recall: float
    ois_precision: float
    ap: float
    r50: float
    n_images: int
    thresholds: np.ndarray = field(repr=False)
    recall: np.ndarray = field(repr=False)
    precision: np.ndarray = field(repr=False)
    f: np.ndarray = field(repr=False)

    def scores(self) -> dict:
        """The scalar results as a dict."""
        return {
            k: getattr(self, k)
            for k in (
                "ods",
                "ods_threshold",
                "ods_recall",
                "ods_precision",
                "ois",
                "ois_recall",
                "ois_precision",
                "ap",
                "r50",
                "n_images",
            )
        }

    def line(self) -> str:
        """``ODS=0.xxx OIS=0.xxx AP=0.xxx R50=0.xxx``."""
        return f"ODS={self.ods:.3f} OIS={self.ois:.3f} AP={self.ap:.3f} R50={self.r50:.3f}"


def image_best(counts: ImageCounts) -> dict:
    """Per-image best F with interpolation (a row of ``eval_bdry_img.txt``)."""
    r = _ratio(counts.cnt_r, counts.sum_r)
    p = _ratio(counts.cnt_p, counts.sum_p)
    t, br, bp, bf = best_f_interpolated(counts.thresholds, r, p)
    return {"threshold": t, "recall": br, "precision": bp, "f": bf}


def summarize(counts: list[ImageCounts]) -> Summary:
    """ODS, OIS, AP and R50 of a set of images, as ``collect_eval_bdry.m``.

    Parameters
    ----------
    counts : list of ImageCounts
        One per image, all with the same thresholds.

    Returns
    -------
    Summary

    Notes
    -----
    - ODS: counts summed over images per threshold, ``R = cnt_r / sum_r``,
      ``P = cnt_p / sum_p`` (0/0 = 0), best F by :func:`best_f_interpolated`.
    - OIS: for each image the first threshold of maximum F (no interpolation, as the
      benchmark), its four counts summed over images, then R, P, F of the sums.
    - AP: :func:`average_precision` of the dataset curve; R50: :func:`recall_at_50`.
    """
    if not counts:
        raise ValueError("Invalid counts. Should hold at least one image. Got: []")
    ts = counts[0].thresholds
    for c in counts:
        if c.thresholds.shape != ts.shape or not np.allclose(c.thresholds, ts):
            raise ValueError("Invalid counts. Every image should use the same thresholds.")
    total = {k: sum(np.asarray(getattr(c, k), dtype=np.int64) for c in counts) for k in _FIELDS[1:]}
    recall = _ratio(total["cnt_r"], total["sum_r"])
    precision = _ratio(total["cnt_p"], total["sum_p"])
    f = f_measure(recall, precision)
    ods_t, ods_r, ods_p, ods_f = best_f_interpolated(ts, recall, precision)
    best = dict.fromkeys(_FIELDS[1:], 0)
    for c in counts:
        fi = f_measure(_ratio(c.cnt_r, c.sum_r), _ratio(c.cnt_p, c.sum_p))
        k = int(np.argmax(fi))
        for key in best:
            best[key] += int(getattr(c, key)[k])
    ois_r = float(_ratio(best["cnt_r"], best["sum_r"]))
    ois_p = float(_ratio(best["cnt_p"], best["sum_p"]))
    return Summary(
        ods=ods_f,
        ods_threshold=ods_t,
        ods_recall=ods_r,
        ods_precision=ods_p,
        ois=float(f_measure(ois_r, ois_p)),
        ois_recall=ois_r,
        ois_precision=ois_p,
        ap=average_precision(recall, precision),
        r50=recall_at_50(recall, precision),
        n_images=len(counts),
        thresholds=ts,
        recall=recall,
        precision=precision,
        f=f,
    )
