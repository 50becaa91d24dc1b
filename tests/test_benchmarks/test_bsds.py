"""Tests of the BSDS500 boundary benchmark: matching, counts, summary, loader, CLI.

They run on data sets they write (``bsds_fixture``); the tests on the real val split are
in ``tests_shared/``.
"""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
from bsds_fixture import BSDS_SHAPE, BSDS_THRESHOLDS

from benchmarks.bsds import (
    ImageCounts,
    average_precision,
    best_f_interpolated,
    correspond_pixels,
    evaluate_image,
    evaluate_split,
    list_bsds,
    load_bsds,
    match_radius,
    normalise_strength,
    recall_at_50,
    summarize,
    thresholds,
)
from benchmarks.bsds.correspond import CandidatePairs
from benchmarks.bsds.fixture import write_bsds
from benchmarks.cli import main


def line_map(shape, row, cols):
    m = np.zeros(shape, dtype=bool)
    m[row, cols[0] : cols[1]] = True
    return m


# 200 x 200: diagonal 282.8, radius 0.0075 * 282.8 = 2.12 pixels.
SHAPE = (200, 200)


class TestMatchRadius:
    def test_bsds_size(self):
        assert match_radius((321, 481)) == pytest.approx(0.0075 * np.hypot(321, 481))

    def test_invalid(self):
        with pytest.raises(ValueError, match="Invalid max_dist"):
            match_radius((10, 10), max_dist=0)


class TestCorrespondPixels:
    def test_identical_maps_match_fully(self):
        gt = line_map(SHAPE, 100, (20, 180))
        mp, mg = correspond_pixels(gt, gt)
        assert mp.dtype == bool and mp.shape == SHAPE
        assert mp.sum() == 160 and mg.sum() == 160

    def test_shift_inside_radius(self):
        gt = line_map(SHAPE, 100, (20, 180))
        pred = np.roll(gt, 2, axis=0)  # 2 <= 2.12
        mp, mg = correspond_pixels(pred, gt)
        assert mp.sum() == 160 and mg.sum() == 160

    def test_shift_outside_radius(self):
        gt = line_map(SHAPE, 100, (20, 180))
        pred = np.roll(gt, 3, axis=0)  # 3 > 2.12
        mp, mg = correspond_pixels(pred, gt)
        assert mp.sum() == 0 and mg.sum() == 0

    def test_diagonal_shift_boundary(self):
        # (1, 2) offset: distance sqrt(5) = 2.236 > 2.12 -> no match; (1, 1): 1.41 -> match.
        gt = np.zeros(SHAPE, bool)
        gt[50, 50] = True
        far = np.zeros(SHAPE, bool)
        far[51, 52] = True
        near = np.zeros(SHAPE, bool)
        near[51, 51] = True
        assert correspond_pixels(far, gt)[0].sum() == 0
        assert correspond_pixels(near, gt)[0].sum() == 1

    def test_empty_maps(self):
        empty = np.zeros(SHAPE, bool)
        gt = line_map(SHAPE, 100, (20, 180))
        for a, b in [(empty, gt), (gt, empty), (empty, empty)]:
            mp, mg = correspond_pixels(a, b)
            assert mp.sum() == 0 and mg.sum() == 0

    def test_one_to_one(self):
        # Two predicted pixels near one annotator pixel: only one can be matched.
        gt = np.zeros(SHAPE, bool)
        gt[50, 50] = True
        pred = np.zeros(SHAPE, bool)
        pred[50, 49] = pred[50, 51] = True
        mp, mg = correspond_pixels(pred, gt)
        assert mp.sum() == 1 and mg.sum() == 1

    def test_maximum_cardinality_beats_nearest(self):
        # p1 sits on g1, but g2 is only reachable from p1; p2 reaches only g1.
        # Greedy nearest pairing gives 1 match; the benchmark's assignment gives 2.
        gt = np.zeros(SHAPE, bool)
        pred = np.zeros(SHAPE, bool)
        gt[50, 50] = True  # g1
        gt[50, 52] = True  # g2, 2 from p1, 4 from p2
        pred[50, 50] = True  # p1
        pred[50, 48] = True  # p2, 2 from g1
        mp, mg = correspond_pixels(pred, gt)
        assert mp.sum() == 2 and mg.sum() == 2

    def test_minimum_cost_choice(self):
        # One annotator pixel, predicted pixels at distances 1 and 2 (both allowed,
        # each with no other partner): the nearer one must be matched.
        gt = np.zeros(SHAPE, bool)
        gt[50, 50] = True
        pred = np.zeros(SHAPE, bool)
        pred[50, 51] = True
        pred[50, 48] = True
        mp, _ = correspond_pixels(pred, gt)
        assert mp[50, 51] and not mp[50, 48]

    def test_minimum_total_cost_among_maximum_matchings(self):
        # Two annotator pixels g1=(50,50), g2=(50,53); predictions a=(50,51), b=(50,52).
        # Both maximum matchings have 2 pairs: a-g1,b-g2 costs 2; a-g2,b-g1 costs 4.
        # Only the first is minimum-cost; check via CandidatePairs on a memo-free call.
        gt = np.zeros(SHAPE, bool)
        gt[50, 50] = gt[50, 53] = True
        pred = np.zeros(SHAPE, bool)
        pred[50, 51] = pred[50, 52] = True
        from benchmarks.bsds.correspond import _solve

        pairs = CandidatePairs(gt, radius=match_radius(SHAPE), support=pred)
        rows, cols = _solve(pairs.pred, pairs.gt, pairs.dist)
        got = {(int(r), int(c)) for r, c in zip(rows, cols)}
        a, b = 50 * 200 + 51, 50 * 200 + 52
        assert got == {(a, 0), (b, 1)}

    @pytest.mark.parametrize("seed", range(12))
    def test_matches_dense_assignment(self, seed):
        # Random sparse maps: cardinality and total distance equal those of a dense
        # Hungarian solve (scipy.optimize.linear_sum_assignment) with outlier columns.
        from scipy.optimize import linear_sum_assignment

        from benchmarks.bsds.correspond import IncrementalMatching, _solve

        rng = np.random.default_rng(seed)
        shape = (30, 30)
        radius = 2.5
        gt = rng.random(shape) < 0.08
        pred = rng.random(shape) < 0.08
        pairs = CandidatePairs(gt, radius=radius, support=pred)
        rows, cols = _solve(pairs.pred, pairs.gt, pairs.dist)
        assert len(set(rows.tolist())) == rows.size and len(set(cols.tolist())) == cols.size
        pp = np.flatnonzero(pred.ravel())
        gy, gx = np.nonzero(gt)
        py, px = np.divmod(pp, shape[1])
        d = np.hypot(py[:, None] - gy[None], px[:, None] - gx[None])
        big = 1e6
        cost = np.where(d <= radius, d, big)
        n_p, n_g = cost.shape
        dense = np.full((n_p, n_g + n_p), big)
        dense[:, :n_g] = cost
        dense[np.arange(n_p), n_g + np.arange(n_p)] = 1e3  # outlier
        r, c = linear_sum_assignment(dense)
        real = c < n_g
        assert real.sum() == rows.size
        lookup = {(int(a), int(b)): float(x) for a, b, x in zip(pairs.pred, pairs.gt, pairs.dist)}
        ours = sum(lookup[(int(a), int(b))] for a, b in zip(rows, cols))
        assert ours == pytest.approx(dense[r[real], c[real]].sum(), abs=1e-9)
        # The threshold-sweep path (incremental, compiled) agrees, map after map.
        matching = IncrementalMatching(pairs)
        for _ in range(2):
            got, _ = matching.update(pred.ravel())
            assert np.unique(got).size == got.size == rows.size

    def test_shape_mismatch(self):
        with pytest.raises(ValueError, match="Invalid pred"):
            correspond_pixels(np.zeros((5, 5), bool), np.zeros((6, 6), bool))


class TestThresholds:
    def test_standard(self):
        t = thresholds(99)
        assert t.shape == (99,)
        assert t[0] == pytest.approx(0.01) and t[-1] == pytest.approx(0.99)
        assert np.allclose(np.diff(t), 0.01)

    def test_single(self):
        assert thresholds(1).tolist() == [0.5]

    @pytest.mark.parametrize("bad", [0, -1, 2.5, True, "9"])
    def test_invalid(self, bad):
        with pytest.raises(ValueError, match="Invalid n"):
            thresholds(bad)


class TestNormaliseStrength:
    def test_by_max(self):
        out = normalise_strength(np.array([[0.0, 2.0], [1.0, 4.0]]))
        assert out.dtype == np.float64
        assert out.tolist() == [[0.0, 0.5], [0.25, 1.0]]

    def test_by_range(self):
        out = normalise_strength(np.array([[-1.0, 0.0], [1.0, 3.0]]), strength_range=(-1, 1))
        assert out.tolist() == [[0.0, 0.5], [1.0, 1.0]]

    def test_zero_map(self):
        assert normalise_strength(np.zeros((3, 3))).sum() == 0

    def test_invalid(self):
        with pytest.raises(ValueError, match="Invalid strength"):
            normalise_strength(np.full((2, 2), np.nan))
        with pytest.raises(ValueError, match="Invalid strength_range"):
            normalise_strength(np.zeros((2, 2)), strength_range=(1, 1))


class TestEvaluateImage:
    def test_prediction_equal_to_one_annotator(self):
        gt = line_map(SHAPE, 100, (20, 180))
        c = evaluate_image(gt.astype(float), [gt], n_thresholds=5)
        assert isinstance(c, ImageCounts)
        assert c.cnt_r.tolist() == [160] * 5 and c.sum_r.tolist() == [160] * 5
        assert c.cnt_p.tolist() == [160] * 5 and c.sum_p.tolist() == [160] * 5

    def test_recall_accumulates_over_annotators(self):
        # Annotator A = the prediction; annotator B draws a far-away line.
        a = line_map(SHAPE, 100, (20, 180))
        b = line_map(SHAPE, 40, (20, 120))
        c = evaluate_image(a.astype(float), [a, b], n_thresholds=3)
        assert c.cnt_r.tolist() == [160] * 3  # all of A, none of B
        assert c.sum_r.tolist() == [260] * 3  # 160 + 100
        assert c.cnt_p.tolist() == [160] * 3 and c.sum_p.tolist() == [160] * 3

    def test_precision_counts_a_match_in_any_annotator(self):
        # The prediction is the union of two annotators' lines: each predicted pixel
        # matches exactly one of them, so precision is 1 while each recall is 1 too.
        a = line_map(SHAPE, 100, (20, 100))
        b = line_map(SHAPE, 40, (100, 180))
        pred = (a | b).astype(float)
        c = evaluate_image(pred, [a, b], n_thresholds=1)
        assert c.cnt_p.tolist() == [160] and c.sum_p.tolist() == [160]
        assert c.cnt_r.tolist() == [160] and c.sum_r.tolist() == [160]

    def test_threshold_is_inclusive_and_soft_levels(self):
        # Strong segment 0.8 (cols 20-99), weak segment 0.3 (cols 100-179), on one row.
        gt = line_map(SHAPE, 100, (20, 180))
        pb = np.zeros(SHAPE)
        pb[100, 20:100] = 0.8
        pb[100, 100:180] = 0.3
        c = evaluate_image(pb, [gt], n_thresholds=9)  # 0.1 ... 0.9
        # t = 0.1, 0.2, 0.3 keep both (pb >= t includes 0.3); 0.4..0.8 keep the strong
        # part; 0.9 keeps nothing.
        assert c.sum_p.tolist() == [160, 160, 160, 80, 80, 80, 80, 80, 0]
        assert c.cnt_r.tolist() == [160, 160, 160, 80, 80, 80, 80, 80, 0]
        assert c.cnt_p.tolist() == c.sum_p.tolist()

    def test_pb_exactly_at_threshold(self):
        gt = line_map(SHAPE, 100, (20, 180))
        c = evaluate_image(gt * 0.5, [gt], n_thresholds=1)  # threshold 0.5
        assert c.sum_p.tolist() == [160]

    def test_thinning(self):
        gt = line_map(SHAPE, 100, (20, 180))
        thick = np.zeros(SHAPE)
        thick[99:102, 20:180] = 1.0
        thin_c = evaluate_image(thick, [gt], n_thresholds=1)
        raw_c = evaluate_image(thick, [gt], n_thresholds=1, thin=False)
        assert raw_c.sum_p[0] == 480
        assert thin_c.sum_p[0] < 200
        assert thin_c.cnt_r[0] > 150

    def test_empty_prediction_and_empty_annotator(self):
        gt = line_map(SHAPE, 100, (20, 180))
        c = evaluate_image(np.zeros(SHAPE), [gt, np.zeros(SHAPE, bool)], n_thresholds=3)
        assert c.cnt_r.tolist() == [0] * 3 and c.sum_r.tolist() == [160] * 3
        assert c.sum_p.tolist() == [0] * 3 and c.cnt_p.tolist() == [0] * 3

    def test_invalid(self):
        gt = np.zeros(SHAPE, bool)
        with pytest.raises(ValueError, match="Invalid pb"):
            evaluate_image(np.full(SHAPE, 2.0), [gt])
        with pytest.raises(ValueError, match="Invalid boundaries"):
            evaluate_image(np.zeros(SHAPE), [])
        with pytest.raises(ValueError, match="Invalid boundaries"):
            evaluate_image(np.zeros(SHAPE), [np.zeros((3, 3), bool)])


def counts(ts, cnt_r, sum_r, cnt_p, sum_p):
    return ImageCounts(
        np.asarray(ts, float), *(np.asarray(x) for x in (cnt_r, sum_r, cnt_p, sum_p))
    )


class TestSummaryWorkedExample:
    """Two images, three thresholds 0.25, 0.5, 0.75, computed by hand.

    Image A: R = 8/10, 6/10, 2/10; P = 4/8, 6/8, 2/2.
    Image B: R = 10/10, 5/10, 0/10; P = 5/10, 5/5, 0/0.
    Summed: R = 18/20, 11/20, 2/20 = .9, .55, .1; P = 9/18, 11/13, 2/2 = .5, .84615, 1.
    F at thresholds: .642857, .666667, .181818.
    """

    A = counts([0.25, 0.5, 0.75], [8, 6, 2], [10, 10, 10], [4, 6, 2], [8, 8, 2])
    B = counts([0.25, 0.5, 0.75], [10, 5, 0], [10, 10, 10], [5, 5, 0], [10, 5, 0])

    def test_ods_interpolates(self):
        s = summarize([self.A, self.B])
        # Maximise F over (1-d)(.9,.5) + d(.55,.846154) by hand/fine grid: the benchmark's
        # 100-step grid lands within 1e-4 of the continuous maximum.
        d = np.linspace(0, 1, 100001)
        r = 0.9 * (1 - d) + 0.55 * d
        p = 0.5 * (1 - d) + (11 / 13) * d
        best = np.max(2 * p * r / (p + r))
        assert s.ods == pytest.approx(best, abs=1e-4)
        assert s.ods > 0.666667  # better than any threshold on its own
        assert 0.25 < s.ods_threshold < 0.5

    def test_ois_per_image_argmax(self):
        s = summarize([self.A, self.B])
        # A: F = .615, .667, .333 -> t2; B: F = .667, .667, 0 -> first max t1.
        # Sums: cnt_r 6+10, sum_r 20, cnt_p 6+5, sum_p 8+10 -> R .8, P 11/18.
        r, p = 0.8, 11 / 18
        assert s.ois_recall == pytest.approx(r)
        assert s.ois_precision == pytest.approx(p)
        assert s.ois == pytest.approx(2 * p * r / (p + r))

    def test_curve(self):
        s = summarize([self.A, self.B])
        assert s.recall.tolist() == pytest.approx([0.9, 0.55, 0.1])
        assert s.precision.tolist() == pytest.approx([0.5, 11 / 13, 1.0])
        assert s.n_images == 2
        assert s.line().startswith("ODS=0.")

    def test_zero_sums_are_zero_not_nan(self):
        z = counts([0.5], [0], [0], [0], [0])
        s = summarize([z])
        assert s.ods == 0 and s.ois == 0 and s.ap == 0 and s.r50 == 0

    def test_invalid(self):
        with pytest.raises(ValueError, match="at least one image"):
            summarize([])
        other = counts([0.5], [0], [0], [0], [0])
        with pytest.raises(ValueError, match="same thresholds"):
            summarize([self.A, other])


class TestBestF:
    def test_first_point_when_flat(self):
        t, r, p, f = best_f_interpolated([0.1, 0.2], [0.0, 0.0], [0.0, 0.0])
        assert (t, f) == (0.1, 0.0)

    def test_exact_grid_point(self):
        # F is maximal at the second threshold itself.
        t, r, p, f = best_f_interpolated([0.1, 0.2, 0.3], [0.9, 0.8, 0.1], [0.1, 0.8, 0.9])
        assert (t, r, p) == pytest.approx((0.2, 0.8, 0.8))
        assert f == pytest.approx(0.8)


class TestAveragePrecision:
    def test_triangle(self):
        # P = 1 - R on [0, 1]: sum over 101 points of (1 - k/100) times 0.01 = 0.505.
        assert average_precision([1.0, 0.5, 0.0], [0.0, 0.5, 1.0]) == pytest.approx(0.505)

    def test_outside_recall_range_is_zero(self):
        # Curve on R in [0.2, 0.6] with P = 1: 41 grid points inside -> 0.41.
        assert average_precision([0.6, 0.2], [1.0, 1.0]) == pytest.approx(0.41)

    def test_duplicate_recall_keeps_first(self):
        # R = 0.5 twice: the first (P = 0.2) is kept; curve (0, 1) -> (0.5, 0.2).
        ap = average_precision([0.5, 0.5, 0.0], [0.2, 0.9, 1.0])
        grid = np.linspace(0, 0.5, 51)
        assert ap == pytest.approx(np.sum(1.0 - 1.6 * grid) * 0.01)

    def test_single_point(self):
        assert average_precision([0.3, 0.3], [0.5, 0.6]) == 0.0


class TestRecallAt50:
    def test_interpolated(self):
        assert recall_at_50([0.2, 0.6, 0.9], [0.9, 0.6, 0.4]) == pytest.approx(0.75)

    def test_all_above_half(self):
        # Lowest precision 0.7 > 0.5: the recall of that point.
        assert recall_at_50([0.2, 0.5], [0.9, 0.7]) == pytest.approx(0.5)

    def test_never_reaches_half(self):
        assert recall_at_50([0.2, 0.5], [0.3, 0.1]) == 0.0


class TestLoader:
    def test_release_layout(self, bsds):
        items = list_bsds(bsds.root, "val")
        assert [i.image_id for i in items] == ["1", "2", "3"]
        assert items[0].image_path == bsds.root / "images" / "val" / "1.jpg"
        assert items[0].gt_path == bsds.root / "groundTruth" / "val" / "1.mat"
        loaded = list(load_bsds(bsds.root, "val"))
        assert [image_id for image_id, _, _ in loaded] == ["1", "2", "3"]
        for _, image, boundaries in loaded:
            assert image.dtype == np.uint8 and image.shape == (*BSDS_SHAPE, 3)
            assert len(boundaries) == 2
            assert all(b.dtype == bool and b.shape == BSDS_SHAPE for b in boundaries)
            assert all(b.sum() == 100 for b in boundaries)
        # Image 3's annotators disagree: one draws row 30, the other row 90.
        _, image, (first, second) = loaded[2]
        assert np.flatnonzero(first.any(axis=1)).tolist() == [30]
        assert np.flatnonzero(second.any(axis=1)).tolist() == [90]
        # The image is its soft prediction: grey 230 (strength 0.9) on row 30.
        assert abs(int(image[30, 50, 0]) - 230) <= 2 and image[60, 50, 0] <= 2

    def test_missing_root(self, tmp_path):
        with pytest.raises(ValueError, match="Invalid root"):
            list_bsds(tmp_path / "nope", "val")

    def test_missing_split(self, tmp_path):
        (tmp_path / "images" / "val").mkdir(parents=True)
        (tmp_path / "groundTruth" / "val").mkdir(parents=True)
        with pytest.raises(ValueError, match="Invalid split 'test'.*splits present: val"):
            list_bsds(tmp_path, "test")

    def test_mismatched_files(self, tmp_path):
        root = fake_bsds(tmp_path, ["1", "2"])
        (root / "groundTruth" / "val" / "2.mat").unlink()
        with pytest.raises(ValueError, match="images without groundTruth: 2"):
            list_bsds(root, "val")

    def test_bad_mat(self, tmp_path):
        root = fake_bsds(tmp_path, ["1"])
        (root / "groundTruth" / "val" / "1.mat").write_bytes(b"not a mat file")
        with pytest.raises(ValueError, match="Invalid ground-truth file"):
            list(load_bsds(root, "val"))


def fake_bsds(tmp_path, ids, shape=(60, 80)):
    """A tiny BSDS layout: a bright square per image, annotated by two annotators."""
    items = {}
    for k, image_id in enumerate(ids):
        image = np.zeros((*shape, 3), np.uint8)
        image[15 + k : 45, 20:60] = 200
        b = np.zeros(shape, bool)
        b[15 + k, 20:60] = b[44, 20:60] = True
        b[15 + k : 45, 20] = b[15 + k : 45, 59] = True
        items[image_id] = (image, [b, b])
    return write_bsds(tmp_path / "bsds", items)


class TestKnownScores:
    """The scores of ``bsds_fixture.BsdsFixture``, derived by hand.

    Thresholds 0.2, 0.4, 0.6, 0.8; lines of 100 pixels; match radius 1.5 pixels. Per
    image and threshold, (cnt_r, sum_r, cnt_p, sum_p):

    - image 1, the annotated line at 0.9, two annotators: (200, 200, 100, 100) at every
      threshold (each annotator's 100 pixels matched; R = P = 1).
    - image 2, the line shifted by 1 pixel (matched, 1 <= 1.5) at 0.9 and by 2 pixels
      (unmatched, 2 > 1.5) at 0.5: (200, 200, 100, 200) at 0.2 and 0.4 (R = 1,
      P = 0.5), (200, 200, 100, 100) at 0.6 and 0.8 (R = P = 1).
    - image 3, annotators on the top and the bottom line, top at 0.9 and bottom at 0.3:
      (200, 200, 200, 200) at 0.2 (each line matches its annotator), (100, 200, 100,
      100) above (the second annotator's line is missed: R = 0.5, P = 1).

    Summed over images: R = 1, 5/6, 5/6, 5/6 and P = 400/500, 300/400, 1, 1.

    - ODS: F = 2PR / (P + R) is 8/9, 15/19, 10/11, 10/11; linear interpolation between
      thresholds never beats 10/11 (F grows along P from 0.4 to 0.6 at R = 5/6 and is
      flat above), so ODS = 10/11 at R = 5/6, P = 1, at a threshold in [0.6, 0.8].
    - OIS: each image's first best threshold has F = 1 (image 1 at 0.2, image 2 at 0.6,
      image 3 at 0.2): OIS = 1.
    - AP: one point per distinct recall, (5/6, 0.75) and (1, 0.8); precision
      0.75 + 0.3 (r - 5/6) at the 17 recall points 0.84, ..., 1.00 of the benchmark's
      grid, 0 elsewhere: 0.01 (17 x 0.75 + 0.3 (17 x 0.92 - 17 x 5/6)) = 0.13192.
    - R50: precision never falls below 0.75, so R50 is the recall there: 5/6.
    """

    COUNTS = {
        "1": ([200] * 4, [200] * 4, [100] * 4, [100] * 4),
        "2": ([200] * 4, [200] * 4, [100] * 4, [200, 200, 100, 100]),
        "3": ([200, 100, 100, 100], [200] * 4, [200, 100, 100, 100], [200, 100, 100, 100]),
    }
    LINE = "ODS=0.909 OIS=1.000 AP=0.132 R50=0.833"

    def check(self, run):
        for row in run.per_image:
            c = row["counts"]
            got = (c.cnt_r.tolist(), c.sum_r.tolist(), c.cnt_p.tolist(), c.sum_p.tolist())
            assert got == self.COUNTS[row["image_id"]], row["image_id"]
        s = run.summary
        assert s.n_images == 3
        assert s.ods == pytest.approx(10 / 11)
        assert (s.ods_recall, s.ods_precision) == pytest.approx((5 / 6, 1.0))
        assert 0.6 <= s.ods_threshold <= 0.8
        assert (s.ois, s.ois_recall, s.ois_precision) == pytest.approx((1.0, 1.0, 1.0))
        assert s.ap == pytest.approx(0.13192)
        assert s.r50 == pytest.approx(5 / 6)
        assert s.line() == self.LINE

    def test_predictions(self, bsds):
        self.check(
            evaluate_split(
                bsds.root,
                "val",
                predictions=bsds.predictions,
                n_thresholds=BSDS_THRESHOLDS,
                progress=False,
            )
        )

    def test_method(self, bsds):
        # The fixture's ONNX model reads each JPEG's grey level back as its strength.
        self.check(
            evaluate_split(
                bsds.root,
                "val",
                method="onnx",
                params={"model": str(bsds.model)},
                n_thresholds=BSDS_THRESHOLDS,
                progress=False,
            )
        )


class TestEvaluateSplit:
    def test_predictions_folder_and_cache(self, tmp_path):
        root = fake_bsds(tmp_path, ["1", "2"])
        preds = tmp_path / "preds"
        preds.mkdir()
        for image_id, item in zip(["1", "2"], list_bsds(root, "val")):
            from benchmarks.bsds import read_boundaries

            b = read_boundaries(item.gt_path)[0]
            cv2.imwrite(str(preds / f"{image_id}.png"), (b * 255).astype(np.uint8))
        run = evaluate_split(
            root, "val", predictions=preds, cache_dir=tmp_path / "cache", progress=False
        )
        assert run.summary.ods > 0.97
        # A binary map is one point on the PR curve: the benchmark's AP is then 0.
        assert run.summary.ap == 0.0
        assert run.summary.ods_precision == 1.0
        assert [r["cached"] for r in run.per_image] == [False, False]
        again = evaluate_split(
            root, "val", predictions=preds, cache_dir=tmp_path / "cache", progress=False
        )
        assert [r["cached"] for r in again.per_image] == [True, True]
        assert again.summary.ods == run.summary.ods
        forced = evaluate_split(
            root,
            "val",
            predictions=preds,
            cache_dir=tmp_path / "cache",
            force=True,
            progress=False,
        )
        assert [r["cached"] for r in forced.per_image] == [False, False]

    def test_changed_prediction_misses_cache(self, tmp_path):
        root = fake_bsds(tmp_path, ["1"])
        preds = tmp_path / "preds"
        preds.mkdir()
        cv2.imwrite(str(preds / "1.png"), np.zeros((60, 80), np.uint8))
        first = evaluate_split(
            root, "val", predictions=preds, cache_dir=tmp_path / "c", progress=False
        )
        assert first.summary.ods == 0
        img = np.zeros((60, 80), np.uint8)
        img[44, 20:60] = 255
        cv2.imwrite(str(preds / "1.png"), img)
        second = evaluate_split(
            root, "val", predictions=preds, cache_dir=tmp_path / "c", progress=False
        )
        assert second.per_image[0]["cached"] is False
        assert second.summary.ods > 0

    def test_missing_prediction(self, tmp_path):
        root = fake_bsds(tmp_path, ["1"])
        (tmp_path / "preds").mkdir()
        with pytest.raises(ValueError, match="Missing predictions"):
            evaluate_split(root, "val", predictions=tmp_path / "preds", progress=False)

    def test_needs_one_source(self, tmp_path):
        with pytest.raises(ValueError, match="exactly one"):
            evaluate_split(tmp_path, "val", progress=False)


class TestNms:
    def test_crests_of_a_one_sided_ridge_are_kept(self, tmp_path):
        # A soft map brightest on the true boundary and fading over 9 px inwards, in a
        # 200 x 200 image (radius 0.0075 * 282.8 = 2.12 px): thresholded low, its band
        # thins to a line about 4 px inside; the standard NMS (edgesNms, whose [1 2 1]
        # smoothing moves the crest of a one-sided ramp 1 px inwards) keeps the crest.
        root = fake_bsds(tmp_path, ["1"], shape=(200, 200))
        (item,) = list_bsds(root, "val")
        from scipy import ndimage

        from benchmarks.bsds import read_boundaries

        boundary = read_boundaries(item.gt_path)[0]
        square = ndimage.binary_fill_holes(boundary)
        inward = ndimage.distance_transform_cdt(square, metric="taxicab")  # 1 on the boundary
        soft = np.where(square & (inward <= 9), 255 - 25 * (inward - 1), 0).astype(np.uint8)
        preds = tmp_path / "preds"
        preds.mkdir()
        cv2.imwrite(str(preds / "1.png"), soft)
        kwargs = dict(predictions=preds, n_thresholds=9, progress=False)
        raw = evaluate_split(root, "val", **kwargs)
        nms = evaluate_split(root, "val", nms=True, **kwargs)
        assert raw.protocol["nms"] is False and nms.protocol["nms"] is True

        def precision_at_lowest_threshold(run):
            c = run.per_image[0]["counts"]
            return c.cnt_p[0] / c.sum_p[0]

        # At threshold 0.1 the whole band is kept: its skeleton misses the boundary,
        # the crest does not.
        assert precision_at_lowest_threshold(nms) > 0.9
        assert precision_at_lowest_threshold(raw) < 0.5
        assert nms.summary.ods > 0.9


class TestCli:
    def run(self, bsds, out, *source):
        return main(["eval-bsds", "--root", str(bsds.root), *source, "--out", str(out),
                     "--workers", "1", "--thresholds", str(BSDS_THRESHOLDS),
                     "--no-progress"])  # fmt: skip

    def test_method(self, bsds, tmp_path, capsys):
        out = tmp_path / "out"
        method = ("--method", "onnx", "--param", f"model={bsds.model}")
        assert self.run(bsds, out, *method) == 0
        last = capsys.readouterr().out.strip().splitlines()[-1]
        assert last == TestKnownScores.LINE
        for name in ("per_image.csv", "per_image.json", "summary.csv", "summary.json",
                     "thresholds.csv", "pr_curve.png"):  # fmt: skip
            assert (out / name).is_file(), name
        summary = json.loads((out / "summary.json").read_text())
        assert summary["n_images"] == 3
        assert summary["ods"] == pytest.approx(10 / 11)
        assert summary["protocol"]["n_thresholds"] == BSDS_THRESHOLDS
        assert summary["provenance"]["packages"]["numpy"]
        assert summary["provenance"]["git"]["commit"]
        assert summary["provenance"]["images_from_cache"] == 0
        import pandas as pd

        per_image = pd.read_csv(out / "per_image.csv")
        # Every image has a threshold of F = 1 (OIS = 1), image 2's is 0.6.
        assert per_image["image_id"].tolist() == [1, 2, 3]
        assert per_image["f"].tolist() == [1.0, 1.0, 1.0]
        assert per_image["threshold"].tolist() == [0.2, 0.6, 0.2]
        # Rerun: read from the cache, same last line.
        assert self.run(bsds, out, *method) == 0
        assert capsys.readouterr().out.strip().splitlines()[-1] == last
        assert (
            json.loads((out / "summary.json").read_text())["provenance"]["images_from_cache"] == 3
        )

    def test_predictions_pngs(self, bsds, tmp_path, capsys):
        assert self.run(bsds, tmp_path / "o", "--predictions", str(bsds.predictions)) == 0
        assert capsys.readouterr().out.strip().splitlines()[-1] == TestKnownScores.LINE

    def test_out_in_use_is_refused(self, bsds, tmp_path, capsys):
        from bench_common.lock import lock_directory

        out = tmp_path / "o"
        out.mkdir()
        with lock_directory(out):  # another eval-bsds (or run) writing there
            assert self.run(bsds, out, "--predictions", str(bsds.predictions)) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("csm-bench eval-bsds: error: Invalid out: ") and "\n" not in err
        assert "in use by another csm-bench process" in err
        assert sorted(p.name for p in out.iterdir()) == []

    def test_errors_exit_2(self, bsds, tmp_path, capsys):
        code = main(["eval-bsds", "--root", str(tmp_path / "none"), "--method", "canny",
                     "--out", str(tmp_path / "o")])  # fmt: skip
        assert code == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("csm-bench eval-bsds: error: Invalid root") and "\n" not in err
        assert self.run(bsds, tmp_path / "o", "--method", "nosuch") == 2
        assert "Unknown method 'nosuch'" in capsys.readouterr().err
        assert not (tmp_path / "o").exists()


class TestBsdsTable:
    @staticmethod
    def _runs(tmp_path, capsys):
        root = fake_bsds(tmp_path, ["1", "2"])
        runs = {}
        for method, extra in (("canny", []), ("sobel", ["--nms"]), ("sobel", [])):
            out = tmp_path / f"{method}{len(extra)}"
            code = main(["eval-bsds", "--root", str(root), "--method", method, "--out", str(out),
                         "--workers", "1", "--thresholds", "9", "--no-progress", *extra])  # fmt: skip
            assert code == 0
            runs[(method, bool(extra))] = out
        capsys.readouterr()
        return runs

    def test_table_and_figure_repeat_each_run(self, tmp_path, capsys):
        runs = self._runs(tmp_path, capsys)
        out = tmp_path / "table"
        code = main(["bsds-table", *map(str, runs.values()), "--out", str(out)])
        assert code == 0
        printed = capsys.readouterr().out
        assert "sobel + NMS" in printed and printed.strip().endswith(str(out))
        import pandas as pd

        table = pd.read_csv(out / "table.csv")
        assert list(table["method"]) == ["canny", "sobel + NMS", "sobel"]
        for (method, nms), run in runs.items():
            summary = json.loads((run / "summary.json").read_text())
            row = table[table["method"] == method + (" + NMS" if nms else "")].iloc[0]
            assert row["ODS"] == pytest.approx(summary["ods"], abs=1e-12)
            assert row["AP"] == pytest.approx(summary["ap"], abs=1e-12)
            assert row["images"] == 2
            assert summary["provenance"]["git"]["commit"].startswith(row["commit"].split()[0])
        markdown = (out / "table.md").read_text()
        assert markdown.startswith("| method | split | images | ODS |")
        assert len(markdown.strip().splitlines()) == 2 + 3
        assert (out / "pr_curves.png").stat().st_size > 1000

    def test_errors(self, tmp_path, capsys):
        runs = self._runs(tmp_path, capsys)
        canny = str(runs[("canny", False)])
        code = main(["bsds-table", canny, canny, "--out", str(tmp_path / "t")])
        assert code == 2
        assert "Two runs are both named 'canny'" in capsys.readouterr().err
        code = main(["bsds-table", str(tmp_path / "none"), "--out", str(tmp_path / "t")])
        assert code == 2
        err = capsys.readouterr().err
        assert "Invalid run folder" in err and "none" in err
        other = tmp_path / "other"
        code = main(["eval-bsds", "--root", str(tmp_path / "bsds"), "--method", "canny",
                     "--out", str(other), "--workers", "1", "--thresholds", "5",
                     "--no-progress"])  # fmt: skip
        assert code == 0
        code = main(["bsds-table", str(runs[("sobel", False)]), str(other),
                     "--out", str(tmp_path / "t")])  # fmt: skip
        assert code == 2
        assert "cannot share a table" in capsys.readouterr().err
        assert not (tmp_path / "t" / "table.csv").exists()

    @pytest.mark.parametrize(
        "edit, message",
        [
            ({"protocol": 5}, "'protocol' should be an object. Got: 5"),
            ({"label": 5}, "an object with a 'label' string"),
            ({"provenance": {"git": {"commit": 5}}}, "'provenance.git' is malformed"),
        ],
    )
    def test_malformed_summary(self, edit, message, tmp_path, capsys):
        # A hand-edited summary.json used to end in an AttributeError or TypeError traceback.
        run = self._runs(tmp_path, capsys)[("canny", False)]
        summary = json.loads((run / "summary.json").read_text())
        (run / "summary.json").write_text(json.dumps({**summary, **edit}))
        assert main(["bsds-table", str(run), "--out", str(tmp_path / "t")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Invalid run folder" in err and message in err
        assert not (tmp_path / "t").exists()

    def test_empty_curve(self, tmp_path, capsys):
        # A thresholds.csv of its header only printed numpy's warning before the error.
        run = self._runs(tmp_path, capsys)[("canny", False)]
        (run / "thresholds.csv").write_text("threshold,recall,precision,f\n")
        assert main(["bsds-table", str(run), "--out", str(tmp_path / "t")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "thresholds.csv holds no row" in err


class TestSpeedTarget:
    """The timing table marks the BSDS rows of ``benchmarks/checks/bench_bsds.py``."""

    @staticmethod
    def table(val_seconds):
        from benchmarks.checks import timing
        from benchmarks.checks.bench_bsds import SIZE, SYNTHETIC_METHOD, VAL_METHOD

        rows = [(SYNTHETIC_METHOD, 0.5), (VAL_METHOD, val_seconds)]
        return timing.timing_table(
            [
                {
                    "name": "b",
                    "stats": {"median": median},
                    "extra_info": {"method": m, "size": SIZE},
                }
                for m, median in rows
            ]
        )

    @pytest.mark.parametrize("seconds, verdict", [(1.1, True), (1.12, False)])
    def test_val_row_within_ten_times_the_standard_port(self, seconds, verdict):
        synthetic, val = self.table(seconds)
        mark = "PASS" if verdict else "FAIL"
        assert (val["target"], val["meets_target"]) == (f"<= 1.11 s/image: {mark}", verdict)
        # The fixture's maps are not BSDS photographs: timed, not held to the target.
        assert (synthetic["target"], synthetic["meets_target"]) == (None, None)
