"""The fast paths of the BSDS evaluation against the plain ones they replace.

- The compiled thinning against ``skimage.morphology.thin``.
- The incremental matching (carried from map to map) against a fresh solve of each map
  (``scipy``'s ``min_weight_full_bipartite_matching``, the path of ``correspond_pixels``).
- ``evaluate_image`` (compiled thinning, incremental matching, skipped thresholds)
  against thinning, matching and counting every threshold from scratch.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from skimage.morphology import thin as skimage_thin

from benchmarks.bsds import correspond_pixels, evaluate_image, match_radius, thresholds
from benchmarks.bsds._kernels import thin
from benchmarks.bsds.correspond import CandidatePairs, IncrementalMatching, _solve


def smooth_field(rng, shape, sigma=2.0):
    """A soft map in [0, 1] with blobs and ridges, as a detector's."""
    field = ndimage.gaussian_filter(rng.random(shape), sigma)
    field -= field.min()
    return field / field.max()


class TestThin:
    @pytest.mark.parametrize("seed", range(6))
    @pytest.mark.parametrize("level", [0.2, 0.5, 0.8])
    def test_equals_skimage(self, seed, level):
        rng = np.random.default_rng(seed)
        image = smooth_field(rng, (37, 53), sigma=1.0 + seed % 3) >= level
        image |= rng.random(image.shape) < 0.05  # isolated pixels and spurs
        np.testing.assert_array_equal(thin(image), skimage_thin(image))

    @pytest.mark.parametrize(
        "image",
        [
            np.ones((9, 11), bool),
            np.zeros((5, 5), bool),
            np.ones((1, 7), bool),
            np.eye(6, dtype=bool),
        ],
        ids=["full", "empty", "row", "diagonal"],
    )
    def test_edge_cases(self, image):
        np.testing.assert_array_equal(thin(image), skimage_thin(image))

    @pytest.mark.parametrize("seed", range(3))
    def test_thick_shapes(self, seed):
        # Discs and bars tens of pixels thick, with holes: many subiterations, each
        # judging only the neighbours of the pixels the two before deleted.
        rng = np.random.default_rng(seed)
        yy, xx = np.mgrid[:90, :120]
        image = np.hypot(yy - 45, xx - 40) < 30 + 3 * seed
        image |= (np.abs(yy - 20 - 10 * seed) < 12) & (xx > 50)
        image &= rng.random(image.shape) > 0.01
        np.testing.assert_array_equal(thin(image), skimage_thin(image))


def fresh(pred, gt, radius):
    """The matching of one map by a fresh solve: (matched pred set, n, total distance)."""
    pairs = CandidatePairs(gt, radius=radius, support=pred)
    if pairs.pred.size == 0:
        return set(), 0, 0.0
    rows, cols = _solve(pairs.pred, pairs.gt, pairs.cost)
    dist = {(int(p), int(g)): d for p, g, d in zip(pairs.pred, pairs.gt, pairs.dist)}
    return set(rows.tolist()), rows.size, sum(dist[(int(p), int(g))] for p, g in zip(rows, cols))


class TestIncrementalMatching:
    @pytest.mark.parametrize("seed", range(8))
    def test_equals_fresh_solve_map_after_map(self, seed):
        # Thinned maps of increasing thresholds (mostly nested, not always), then some
        # random ones: after each update the matched predicted pixels, their number and
        # total distance are those of a fresh solve of that map alone.
        rng = np.random.default_rng(seed)
        shape, radius = (40, 48), 2.5
        gt = rng.random(shape) < 0.06
        gt |= np.roll(thin(smooth_field(rng, shape) >= 0.5), 1, axis=0)
        pb = smooth_field(rng, shape)
        maps = [thin(pb >= t) for t in np.linspace(0.05, 0.95, 10)]
        maps += [rng.random(shape) < p for p in (0.3, 0.05, 0.2)]
        support = np.logical_or.reduce(maps)
        matching = IncrementalMatching(CandidatePairs(gt, radius=radius, support=support))
        for pred in maps:
            got_pred, got_gt = matching.update(pred.ravel())
            want_pred, n, total = fresh(pred, gt, radius)
            assert set(got_pred.tolist()) == want_pred
            assert got_pred.size == got_gt.size == n
            assert np.unique(got_gt).size == n
            gy, gx = np.nonzero(gt)
            py, px = np.divmod(got_pred, shape[1])
            d = np.hypot(py - gy[got_gt], px - gx[got_gt])
            assert (d <= radius).all() and pred.ravel()[got_pred].all()
            assert d.sum() == pytest.approx(total, abs=1e-6)

    def test_history_does_not_matter(self):
        # Coming back to a map gives the matching of the first time.
        rng = np.random.default_rng(3)
        shape = (30, 30)
        gt = rng.random(shape) < 0.1
        a, b = rng.random(shape) < 0.2, rng.random(shape) < 0.2
        matching = IncrementalMatching(CandidatePairs(gt, radius=2.0, support=a | b))
        first = [x.copy() for x in matching.update(a.ravel())]
        matching.update(b.ravel())
        again = matching.update(a.ravel())
        assert set(first[0].tolist()) == set(again[0].tolist())
        assert first[1].size == again[1].size

    def test_empty_annotator(self):
        pairs = CandidatePairs(np.zeros((8, 8), bool), radius=2.0)
        got, partners = IncrementalMatching(pairs).update(np.ones(64, bool))
        assert got.size == partners.size == 0


def counts_from_scratch(pb, boundaries, n_thresholds, max_dist=0.0075):
    """cnt_r, cnt_p, sum_p per threshold: skimage thinning, a fresh match per map."""
    out = []
    for t in thresholds(n_thresholds):
        bmap = skimage_thin(pb >= t)
        matched_any = np.zeros(pb.shape, bool)
        cnt_r = 0
        for b in boundaries:
            mp, mg = correspond_pixels(bmap, b, max_dist=max_dist)
            matched_any |= mp
            cnt_r += int(mg.sum())
        out.append((cnt_r, int(matched_any.sum()), int(bmap.sum())))
    return np.array(out).T


class TestEvaluateImage:
    @pytest.mark.parametrize("seed", range(3))
    @pytest.mark.parametrize("levels", [None, 4])
    def test_equals_counts_from_scratch(self, seed, levels):
        # levels=4: a map of four grey levels, so most thresholds repeat the previous
        # one's set and are skipped.
        rng = np.random.default_rng(seed)
        shape = (48, 64)
        pb = smooth_field(rng, shape)
        if levels:
            pb = np.floor(pb * levels) / levels
        truth = thin(smooth_field(rng, shape, sigma=3.0) >= 0.5)
        boundaries = [np.roll(truth, k, axis=k % 2) | (rng.random(shape) < 0.02) for k in range(3)]
        counts = evaluate_image(pb, boundaries, n_thresholds=19, max_dist=0.03)
        cnt_r, cnt_p, sum_p = counts_from_scratch(pb, boundaries, 19, max_dist=0.03)
        np.testing.assert_array_equal(counts.cnt_r, cnt_r)
        np.testing.assert_array_equal(counts.cnt_p, cnt_p)
        np.testing.assert_array_equal(counts.sum_p, sum_p)
        assert match_radius(shape, max_dist=0.03) > 2  # the matching has choices to make

    def test_counts_do_not_depend_on_the_other_thresholds(self):
        # The counts at 0.25, 0.5, 0.75 are the same in a sweep of 3 and of 99 thresholds.
        rng = np.random.default_rng(7)
        shape = (40, 40)
        pb = smooth_field(rng, shape)
        boundaries = [rng.random(shape) < 0.05 for _ in range(2)]
        few = evaluate_image(pb, boundaries, n_thresholds=3, max_dist=0.04)
        many = evaluate_image(pb, boundaries, n_thresholds=99, max_dist=0.04)
        at = [24, 49, 74]
        for key in ("cnt_r", "cnt_p", "sum_p", "sum_r"):
            np.testing.assert_array_equal(getattr(few, key), getattr(many, key)[at])


class TestTieBreak:
    def test_identical_annotators_count_as_one_for_precision(self):
        # An annotator's line between two predicted lines 1 pixel away: every annotator
        # pixel has two partners at distance 1, so the optimal matchings are tied 2**100
        # ways and cnt_p depends on the tie-break alone. Ties are broken by one priority
        # per pixel, the same for every annotator: copies of an annotator match the same
        # predicted pixels, whatever the maps before (at 0.25 the map also holds a blob
        # that takes some of the line's partners; at 0.5 and 0.75 only the two lines are
        # left). A tie-break that differed between annotators, or depended on the path
        # the matching took, would give a larger cnt_p to the copies.
        shape = (60, 160)
        gt = np.zeros(shape, bool)
        gt[30, 30:130] = True
        pb = np.zeros(shape)
        pb[29, 30:130] = pb[31, 30:130] = 0.9
        pb[26:36, 60:90] = np.where(pb[26:36, 60:90] > 0, 0.9, 0.3)
        one = evaluate_image(pb, [gt], n_thresholds=3)
        assert one.sum_p[1:].tolist() == [200, 200] and one.cnt_r[1:].tolist() == [100, 100]
        assert one.cnt_p[1:].tolist() == [100, 100]
        for k in (2, 3):
            copies = evaluate_image(pb, [gt] * k, n_thresholds=3)
            np.testing.assert_array_equal(copies.cnt_p, one.cnt_p)
            np.testing.assert_array_equal(copies.cnt_r, k * one.cnt_r)
