"""Tests of benchmarks.metrics: hand-computed values, empty-set conventions, properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import linear_sum_assignment

from benchmarks.metrics import (
    METRICS,
    Metric,
    angle_degrees,
    angle_from_cosine,
    boundary_scores,
    bsds_max_dist,
    contour_distances,
    cosine_similarity,
    distance_scores,
    get_metric,
    hausdorff_distance,
    jaccard,
    match_edges,
    mean_distance,
    pixel_scores,
    pratt_fom,
    score_all,
)

PRF = ("precision", "recall", "f1")


def edge_map(shape, *pixels):
    """A bool map of ``shape`` with the given (row, col) pixels set."""
    out = np.zeros(shape, dtype=bool)
    for r, c in pixels:
        out[r, c] = True
    return out


EMPTY = np.zeros((3, 3), dtype=bool)
CENTRE = edge_map((3, 3), (1, 1))

small_maps = st.integers(2, 7).flatmap(
    lambda h: st.integers(2, 7).flatmap(
        lambda w: st.tuples(
            # fill=nothing draws every element, else hypothesis fills most with one value.
            arrays(np.bool_, (h, w), elements=st.booleans(), fill=st.nothing()),
            arrays(np.bool_, (h, w), elements=st.booleans(), fill=st.nothing()),
            st.sampled_from([1.0, 1.5, 2.0]),
        )
    )
)


def brute_force_matching(pred, gt, max_dist):
    """Maximum matching cardinality by an assignment on the dense 0/1 adjacency matrix."""
    p, g = np.argwhere(pred), np.argwhere(gt)
    if len(p) == 0 or len(g) == 0:
        return 0
    diff = p[:, None, :] - g[None, :, :]
    adjacent = np.hypot(diff[..., 0], diff[..., 1]) <= max_dist
    rows, cols = linear_sum_assignment(adjacent.astype(float), maximize=True)
    return int(adjacent[rows, cols].sum())


class TestInputValidation:
    @pytest.mark.parametrize(
        "func", [pixel_scores, boundary_scores, jaccard, pratt_fom], ids=lambda f: f.__name__
    )
    def test_shape_mismatch_names_both_shapes(self, func):
        with pytest.raises(ValueError, match=r"same shape as pred \(3, 3\)\. Got: \(3, 4\)"):
            func(EMPTY, np.zeros((3, 4), dtype=bool))

    def test_not_2d(self):
        with pytest.raises(ValueError, match=r"Invalid pred\. Should be a 2-D array\. Got: 1-D"):
            pixel_scores(np.zeros(4, dtype=bool), np.zeros(4, dtype=bool))

    def test_empty_array(self):
        with pytest.raises(ValueError, match=r"Invalid gt\. Should be a non-empty array"):
            pixel_scores(EMPTY, np.zeros((0, 3), bool))

    def test_values_not_zero_one(self):
        with pytest.raises(ValueError, match=r"Invalid gt\. Should hold only 0 and 1"):
            pixel_scores(EMPTY, np.full((3, 3), 2))

    def test_nan_rejected(self):
        with pytest.raises(ValueError, match=r"Invalid pred\. Should hold only 0 and 1"):
            pixel_scores(np.full((3, 3), np.nan), EMPTY)

    def test_bad_dtype(self):
        with pytest.raises(ValueError, match=r"Invalid pred dtype\. .* Got: <U1"):
            pixel_scores(np.full((3, 3), "a"), EMPTY)

    def test_numeric_zero_one_accepted(self):
        as_float = CENTRE.astype(np.float32)
        assert pixel_scores(as_float, CENTRE.astype(np.uint8)) == pixel_scores(CENTRE, CENTRE)


class TestPixelScores:
    def test_keys_and_types(self):
        scores = pixel_scores(CENTRE, CENTRE)
        assert list(scores) == ["precision", "recall", "f1", "iou", "accuracy"]
        assert all(type(v) is float for v in scores.values())

    def test_known_values(self):
        # pred = {(0,0), (0,1), (0,2)}, gt = {(0,1), (1,1)} on 2 x 3: TP = 1, FP = 2,
        # FN = 1, TN = 2. P = 1/3, R = 1/2, F1 = 2/5, IoU = 1/4, accuracy = 3/6.
        pred = edge_map((2, 3), (0, 0), (0, 1), (0, 2))
        gt = edge_map((2, 3), (0, 1), (1, 1))
        scores = pixel_scores(pred, gt)
        assert scores == pytest.approx(
            {"precision": 1 / 3, "recall": 0.5, "f1": 0.4, "iou": 0.25, "accuracy": 0.5}
        )

    def test_one_pixel_shift_scores_zero(self):
        gt = edge_map((3, 3), (1, 0), (1, 1), (1, 2))
        scores = pixel_scores(np.roll(gt, 1, axis=0), gt)
        assert scores["f1"] == 0.0
        assert scores["accuracy"] == pytest.approx(3 / 9)

    def test_both_empty(self):
        assert pixel_scores(EMPTY, EMPTY) == dict.fromkeys(
            ("precision", "recall", "f1", "iou", "accuracy"), 1.0
        )

    def test_empty_pred(self):
        scores = pixel_scores(EMPTY, CENTRE)
        assert [scores[k] for k in (*PRF, "iou")] == [0.0] * 4
        assert scores["accuracy"] == pytest.approx(8 / 9)

    def test_empty_gt(self):
        scores = pixel_scores(CENTRE, EMPTY)
        assert [scores[k] for k in (*PRF, "iou")] == [0.0] * 4
        assert scores["accuracy"] == pytest.approx(8 / 9)


class TestBoundaryScores:
    def test_keys_and_types(self):
        scores = boundary_scores(CENTRE, CENTRE)
        assert list(scores) == list(PRF)
        assert all(type(v) is float for v in scores.values())
        assert scores == dict.fromkeys(PRF, 1.0)

    def test_no_double_counting(self):
        # Two detections at distance 1 of a single true pixel: one match, not two.
        pred = edge_map((3, 3), (1, 0), (1, 2))
        scores = boundary_scores(pred, CENTRE)
        assert scores == pytest.approx({"precision": 0.5, "recall": 1.0, "f1": 2 / 3})

    def test_maximum_not_greedy(self):
        # p0 (0,1) is next to g0 (0,0) and g1 (0,2); p1 (0,3) only next to g1 (0,2).
        # Greedy p0 -> g1 would leave p1 unmatched; the maximum matches both.
        pred = edge_map((1, 4), (0, 1), (0, 3))
        gt = edge_map((1, 4), (0, 0), (0, 2))
        assert boundary_scores(pred, gt)["f1"] == 1.0

    def test_scan_order_greedy_would_fail(self):
        # Row-major greedy gives p (0,1) the first free neighbour g (0,0), which is the
        # only neighbour of p (1,0); the maximum pairs (0,1)-(0,2) and (1,0)-(0,0).
        pred = edge_map((2, 3), (0, 1), (1, 0))
        gt = edge_map((2, 3), (0, 0), (0, 2))
        assert boundary_scores(pred, gt) == dict.fromkeys(PRF, 1.0)

    def test_dense_random_maps_against_brute_force(self):
        rng = np.random.default_rng(11)
        for density in (0.2, 0.4, 0.6):
            pred, gt = rng.random((2, 12, 12)) < density
            for max_dist in (1.0, 1.5, 2.5):
                expected = brute_force_matching(pred, gt, max_dist)
                assert len(match_edges(pred, gt, max_dist=max_dist)[0]) == expected

    def test_exact_match_first_would_not_be_maximum(self):
        # p0 sits on g0 and also touches g1; p1 touches only g0. Pairing p0 with g0 at
        # distance 0 first would leave p1 alone; the maximum is p0-g1, p1-g0.
        pred = edge_map((1, 3), (0, 1), (0, 0))
        gt = edge_map((1, 3), (0, 1), (0, 2))
        pred_rc, gt_rc = match_edges(pred, gt)
        assert len(pred_rc) == 2
        assert boundary_scores(pred, gt)["f1"] == 1.0

    def test_shift_inside_and_outside_tolerance(self):
        gt = np.zeros((6, 6), dtype=bool)
        gt[2, :] = True
        shifted = np.roll(gt, 1, axis=0)
        assert boundary_scores(shifted, gt, max_dist=1.0) == dict.fromkeys(PRF, 1.0)
        assert boundary_scores(shifted, gt, max_dist=0.99) == dict.fromkeys(PRF, 0.0)
        two_off = np.roll(gt, 2, axis=0)
        assert boundary_scores(two_off, gt, max_dist=1.0) == dict.fromkeys(PRF, 0.0)

    def test_diagonal_neighbour(self):
        pred = edge_map((3, 3), (0, 0))
        assert boundary_scores(pred, CENTRE, max_dist=1.0)["f1"] == 0.0
        assert boundary_scores(pred, CENTRE, max_dist=1.5)["f1"] == 1.0
        assert boundary_scores(pred, CENTRE, max_dist=math.sqrt(2))["f1"] == 1.0

    def test_bsds_rule(self):
        assert bsds_max_dist((480, 640)) == pytest.approx(6.0)
        gt = np.zeros((480, 640), dtype=bool)
        gt[100, 10:20] = True
        pred = np.roll(gt, 6, axis=0)
        assert boundary_scores(pred, gt, max_dist="bsds")["f1"] == 1.0
        assert boundary_scores(np.roll(gt, 7, axis=0), gt, max_dist="bsds")["f1"] == 0.0

    def test_matching_is_one_to_one_within_distance(self):
        rng = np.random.default_rng(3)
        pred, gt = rng.random((2, 30, 30)) < 0.2
        pred_rc, gt_rc = match_edges(pred, gt, max_dist=1.5)
        assert len(np.unique(pred_rc, axis=0)) == len(pred_rc)
        assert len(np.unique(gt_rc, axis=0)) == len(gt_rc)
        assert pred[tuple(pred_rc.T)].all() and gt[tuple(gt_rc.T)].all()
        assert np.hypot(*(pred_rc - gt_rc).T).max() <= 1.5

    def test_both_empty(self):
        assert boundary_scores(EMPTY, EMPTY) == dict.fromkeys(PRF, 1.0)

    def test_empty_pred(self):
        assert boundary_scores(EMPTY, CENTRE) == dict.fromkeys(PRF, 0.0)

    def test_empty_gt(self):
        assert boundary_scores(CENTRE, EMPTY) == dict.fromkeys(PRF, 0.0)

    @pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), True, "bsd", None])
    def test_bad_max_dist(self, bad):
        with pytest.raises(ValueError, match=r"Invalid max_dist\. .* Got: "):
            boundary_scores(CENTRE, CENTRE, max_dist=bad)

    @pytest.mark.parametrize("shape", [(0, 5), (5,), (2.5, 3)])
    def test_bad_bsds_shape(self, shape):
        with pytest.raises(ValueError, match=r"Invalid shape"):
            bsds_max_dist(shape)

    @settings(max_examples=150, deadline=None)
    @given(small_maps)
    def test_cardinality_matches_brute_force(self, case):
        pred, gt, max_dist = case
        expected = brute_force_matching(pred, gt, max_dist)
        assert len(match_edges(pred, gt, max_dist=max_dist)[0]) == expected
        scores = boundary_scores(pred, gt, max_dist=max_dist)
        if pred.any():
            assert scores["precision"] == pytest.approx(expected / pred.sum())
        if gt.any():
            assert scores["recall"] == pytest.approx(expected / gt.sum())

    @settings(max_examples=80, deadline=None)
    @given(small_maps)
    def test_swap_swaps_precision_and_recall(self, case):
        pred, gt, max_dist = case
        forward = boundary_scores(pred, gt, max_dist=max_dist)
        backward = boundary_scores(gt, pred, max_dist=max_dist)
        assert forward["precision"] == backward["recall"]
        assert forward["recall"] == backward["precision"]
        assert forward["f1"] == pytest.approx(backward["f1"])
        px_forward, px_backward = pixel_scores(pred, gt), pixel_scores(gt, pred)
        assert px_forward["precision"] == px_backward["recall"]

    @settings(max_examples=60, deadline=None)
    @given(small_maps)
    def test_tolerance_never_below_pixel_exact(self, case):
        pred, gt, max_dist = case
        assert boundary_scores(pred, gt, max_dist=max_dist)["f1"] >= pixel_scores(pred, gt)["f1"]


class TestCosineAndAngle:
    def test_types(self):
        assert type(cosine_similarity(CENTRE, CENTRE.astype(np.uint8))) is float
        assert type(angle_degrees(CENTRE, CENTRE.astype(np.uint8))) is float

    def test_known_values(self):
        # a = (1, 0, 1, 0), b = (1, 1, 1, 1) / 255 scaling irrelevant: cos = 2 / (sqrt2 * 2).
        contour = np.array([[1, 0], [1, 0]], dtype=bool)
        image = np.full((2, 2), 200, dtype=np.uint8)
        assert cosine_similarity(contour, image) == pytest.approx(1 / math.sqrt(2))
        assert angle_degrees(contour, image) == pytest.approx(45.0)

    def test_orthogonal(self):
        contour = np.array([[1, 0]], dtype=bool)
        image = np.array([[0, 9]], dtype=np.uint8)
        assert cosine_similarity(contour, image) == 0.0
        assert angle_degrees(contour, image) == pytest.approx(90.0)

    def test_scale_invariant_and_soft_maps(self):
        soft = np.array([[0.5, 2.0], [0.0, 1.0]])
        image = np.array([[10, 40], [0, 20]], dtype=np.uint8)
        assert cosine_similarity(soft, image) == pytest.approx(1.0)
        assert cosine_similarity(soft * 255, image) == pytest.approx(1.0)

    def test_rgb_image_goes_to_gray(self):
        rgb = np.zeros((2, 2, 3), dtype=np.uint8)
        rgb[0, 0] = 255
        assert cosine_similarity(edge_map((2, 2), (0, 0)), rgb) == pytest.approx(1.0)

    def test_zero_cases(self):
        zeros = np.zeros((2, 2), dtype=np.uint8)
        ones = np.ones((2, 2), dtype=np.uint8)
        assert cosine_similarity(np.zeros((2, 2)), zeros) == 1.0
        assert angle_degrees(np.zeros((2, 2)), zeros) == 0.0
        assert cosine_similarity(np.zeros((2, 2)), ones) == 0.0
        assert cosine_similarity(np.ones((2, 2)), zeros) == 0.0
        assert angle_degrees(np.ones((2, 2)), zeros) == 90.0

    def test_angle_from_cosine(self):
        assert angle_from_cosine(0.5) == pytest.approx(60.0)
        assert angle_from_cosine(1.0 + 1e-15) == 0.0
        assert angle_from_cosine(-1.0) == pytest.approx(180.0)

    def test_errors(self):
        with pytest.raises(ValueError, match=r"Invalid image\. .*same shape as contour_map"):
            cosine_similarity(np.zeros((2, 2)), np.zeros((2, 3), dtype=np.uint8))
        with pytest.raises(ValueError, match=r"Invalid contour_map: it contains NaN"):
            cosine_similarity(np.full((2, 2), np.nan), np.zeros((2, 2), dtype=np.uint8))
        with pytest.raises(ValueError, match=r"Invalid contour_map\. Should be a non-empty 2-D"):
            cosine_similarity(np.zeros(4), np.zeros(4, dtype=np.uint8))


class TestJaccard:
    def test_known_value(self):
        pred = edge_map((2, 2), (0, 0), (0, 1))
        reference = edge_map((2, 2), (0, 1), (1, 1), (1, 0))
        assert jaccard(pred, reference) == pytest.approx(1 / 4)

    def test_type_and_identity(self):
        assert jaccard(CENTRE, CENTRE) == 1.0
        assert type(jaccard(CENTRE, CENTRE)) is float

    def test_empty_cases(self):
        assert jaccard(EMPTY, EMPTY) == 1.0
        assert jaccard(EMPTY, CENTRE) == 0.0
        assert jaccard(CENTRE, EMPTY) == 0.0

    def test_error_names_reference(self):
        with pytest.raises(ValueError, match=r"Invalid reference\. Should have the same shape"):
            jaccard(EMPTY, np.zeros((2, 2), bool))


class TestPrattFom:
    def test_perfect(self):
        assert pratt_fom(CENTRE, CENTRE) == 1.0

    def test_known_value(self):
        # gt = {(0,0)}; pred = {(0,0), (0,2)}: d = 0 and 2, N = max(2, 1) = 2.
        # FOM = (1 + 1 / (1 + 4/9)) / 2 = (1 + 9/13) / 2 = 11/13.
        gt = edge_map((1, 3), (0, 0))
        pred = edge_map((1, 3), (0, 0), (0, 2))
        assert pratt_fom(pred, gt) == pytest.approx(11 / 13)
        assert pratt_fom(pred, gt, alpha=1.0) == pytest.approx((1 + 1 / 5) / 2)

    def test_missed_pixels_lower_the_score(self):
        # One detection on one of four true pixels: 1 / max(1, 4).
        gt = edge_map((1, 4), (0, 0), (0, 1), (0, 2), (0, 3))
        assert pratt_fom(edge_map((1, 4), (0, 0)), gt) == pytest.approx(0.25)

    def test_empty_cases(self):
        assert pratt_fom(EMPTY, EMPTY) == 1.0
        assert pratt_fom(EMPTY, CENTRE) == 0.0
        assert pratt_fom(CENTRE, EMPTY) == 0.0

    @pytest.mark.parametrize("bad", [0, -0.1, float("nan"), True, "1/9"])
    def test_bad_alpha(self, bad):
        with pytest.raises(ValueError, match=r"Invalid alpha\. Should be a finite number > 0"):
            pratt_fom(CENTRE, CENTRE, alpha=bad)


SQUARE = {"kind": "polygon", "vertices": [(1, 1), (5, 1), (5, 5), (1, 5)]}
CIRCLE = {"kind": "circle", "center": (4.0, 3.0), "radius": 2.5}
TRIANGLE = {"kind": "polygon", "vertices": [(0.5, 0.2), (7.3, 1.1), (3.2, 6.8)]}
TWO = {"kind": "polygons", "polygons": [SQUARE["vertices"], [(6, 6), (8, 6), (7, 8)]]}


def dense_contour_distances(pred, geometry, samples=20000):
    """Brute force: distances to a fine sampling of the analytic contour."""
    t = np.linspace(0.0, 1.0, samples, endpoint=False)
    if geometry["kind"] == "circle":
        (cx, cy), r = geometry["center"], geometry["radius"]
        pts = np.stack([cx + r * np.cos(2 * np.pi * t), cy + r * np.sin(2 * np.pi * t)], 1)
    else:
        polygons = geometry.get("polygons", [geometry.get("vertices")])
        chunks = []
        for vertices in polygons:
            v = np.asarray(vertices, dtype=float)
            for a, b in zip(v, np.roll(v, -1, axis=0), strict=True):
                chunks.append(a + t[:, None] * (b - a))
        pts = np.concatenate(chunks)
    xy = np.argwhere(pred)[:, ::-1].astype(float)
    return np.hypot(*(xy[:, None, :] - pts[None, :, :]).transpose(2, 0, 1)).min(axis=1)


class TestContourDistances:
    def test_known_values_square(self):
        # Pixel (row 3, col 3) is the point (3, 3): 2 from every side of the square.
        # (row 1, col 2) lies on the top side; (row 0, col 0) is sqrt(2) from the corner.
        pred = edge_map((7, 7), (0, 0), (1, 2), (3, 3))
        np.testing.assert_allclose(contour_distances(pred, SQUARE), [math.sqrt(2), 0.0, 2.0])
        assert mean_distance(pred, SQUARE) == pytest.approx((math.sqrt(2) + 2) / 3)
        assert hausdorff_distance(pred, SQUARE) == pytest.approx(2.0)

    def test_known_values_circle(self):
        pred = edge_map((7, 9), (3, 4), (3, 7))  # the centre, and 3 px right of it
        np.testing.assert_allclose(contour_distances(pred, CIRCLE), [2.5, 0.5])

    def test_x_is_column(self):
        # A horizontal segment-like rectangle: row offsets matter, column ones do not.
        flat = {"kind": "polygon", "vertices": [(0, 2), (8, 2), (8, 2), (0, 2)]}
        pred = edge_map((5, 9), (0, 4), (2, 7))
        np.testing.assert_allclose(contour_distances(pred, flat), [2.0, 0.0])

    @pytest.mark.parametrize(
        "geometry", [SQUARE, CIRCLE, TRIANGLE, TWO], ids=["square", "circle", "triangle", "two"]
    )
    def test_against_dense_sampling(self, geometry):
        rng = np.random.default_rng(7)
        pred = rng.random((10, 10)) < 0.3
        exact = contour_distances(pred, geometry)
        # The sampling spacing is below 1e-3 px, so the brute force is that close.
        np.testing.assert_allclose(exact, dense_contour_distances(pred, geometry), atol=1e-3)
        assert mean_distance(pred, geometry) == pytest.approx(exact.mean())
        assert hausdorff_distance(pred, geometry) == pytest.approx(exact.max())

    def test_union_of_polygons_takes_the_nearest(self):
        pred = edge_map((10, 10), (7, 7))  # inside the small triangle, far from the square
        d_two = contour_distances(pred, TWO)[0]
        d_triangle = contour_distances(pred, {"kind": "polygon", "vertices": TWO["polygons"][1]})
        assert d_two == pytest.approx(d_triangle[0])

    def test_contour_map_uses_distance_transform(self):
        gt = edge_map((5, 5), (0, 0))
        pred = edge_map((5, 5), (0, 0), (3, 4))
        np.testing.assert_allclose(contour_distances(pred, gt), [0.0, 5.0])
        assert mean_distance(pred, gt) == pytest.approx(2.5)
        assert hausdorff_distance(pred, gt) == pytest.approx(5.0)

    def test_types(self):
        assert type(mean_distance(CENTRE, SQUARE)) is float
        assert type(hausdorff_distance(CENTRE, CIRCLE)) is float
        assert contour_distances(CENTRE, SQUARE).dtype == np.float64

    def test_empty_pred_is_the_diagonal(self):
        diagonal = math.hypot(3, 3)
        assert mean_distance(EMPTY, SQUARE) == pytest.approx(diagonal)
        assert hausdorff_distance(EMPTY, CIRCLE) == pytest.approx(diagonal)
        assert mean_distance(EMPTY, CENTRE) == pytest.approx(diagonal)
        assert contour_distances(EMPTY, SQUARE).shape == (0,)

    def test_empty_contour_map(self):
        assert mean_distance(EMPTY, EMPTY) == 0.0
        assert hausdorff_distance(EMPTY, EMPTY) == 0.0
        assert hausdorff_distance(CENTRE, EMPTY) == pytest.approx(math.hypot(3, 3))
        assert np.isinf(contour_distances(CENTRE, EMPTY)).all()

    @pytest.mark.parametrize(
        ("geometry", "message"),
        [
            ({"kind": "ellipse"}, r"Unknown geometry kind 'ellipse'\..* Available: circle"),
            ({"kind": "polgon", "vertices": []}, r"Did you mean 'polygon'"),
            ({"vertices": [(0, 0)]}, r"Invalid geometry\. Should be a dict with a 'kind'"),
            ({"kind": "polygon", "vertices": [(0, 0), (1, 1)]}, r"at least 3 finite"),
            ({"kind": "polygon", "vertices": "abc"}, r"Invalid geometry\['vertices'\]"),
            ({"kind": "polygons", "polygons": []}, r"non-empty list of polygons"),
            ({"kind": "polygons", "polygons": [[(0, 0)]]}, r"geometry\['polygons'\]\[0\]"),
            ({"kind": "circle", "center": (1, 1), "radius": 0}, r"geometry\['radius'\]"),
            ({"kind": "circle", "center": (1,), "radius": 1}, r"geometry\['center'\]"),
            ({"kind": "circle", "center": (np.nan, 1), "radius": 1}, r"Should be finite"),
            (None, r"Invalid geometry\. Should be a dict"),
            (np.zeros((2, 2), bool), r"Invalid geometry\. Should have the same shape as pred"),
        ],
    )
    def test_bad_geometry(self, geometry, message):
        with pytest.raises(ValueError, match=message):
            mean_distance(CENTRE, geometry)


class TestDistanceScores:
    @pytest.mark.parametrize("geometry", [None, SQUARE, CIRCLE], ids=["map", "square", "circle"])
    @pytest.mark.parametrize("seed", [0, 1])
    def test_equals_the_single_functions(self, geometry, seed):
        rng = np.random.default_rng(seed)
        pred, gt = rng.random((2, 8, 8)) < 0.25
        contour = gt if geometry is None else geometry
        assert distance_scores(pred, gt, geometry=geometry, alpha=0.5) == {
            "pratt_fom": pratt_fom(pred, gt, alpha=0.5),
            "mean_dist": mean_distance(pred, contour),
            "hausdorff": hausdorff_distance(pred, contour),
        }

    @pytest.mark.parametrize(("pred", "gt"), [(EMPTY, EMPTY), (EMPTY, CENTRE), (CENTRE, EMPTY)])
    def test_empty_cases_as_single_functions(self, pred, gt):
        assert distance_scores(pred, gt) == {
            "pratt_fom": pratt_fom(pred, gt),
            "mean_dist": mean_distance(pred, gt),
            "hausdorff": hausdorff_distance(pred, gt),
        }

    def test_bad_alpha(self):
        with pytest.raises(ValueError, match=r"Invalid alpha"):
            distance_scores(CENTRE, CENTRE, alpha=-1)


class TestRegistry:
    NAMES = [
        "precision", "recall", "f1", "iou", "accuracy", "tol_precision", "tol_recall",
        "tol_f1", "cosine", "angle_deg", "cosine_excess", "jaccard", "pratt_fom", "mean_dist",
        "hausdorff", "part_recall", "part_recall_horizontal", "part_recall_vertical",
        "first_nosing_found", "ground_false_rate",
    ]  # fmt: skip

    def test_names_in_order(self):
        assert list(METRICS) == self.NAMES

    def test_metric_fields(self):
        for name, metric in METRICS.items():
            assert isinstance(metric, Metric) and metric.name == name
            assert metric.family in {"pixel", "boundary", "similarity", "distance", "obstacle"}
            assert metric.unit and metric.description
        lower = {name for name, metric in METRICS.items() if not metric.higher_is_better}
        assert lower == {"angle_deg", "mean_dist", "hausdorff", "ground_false_rate"}
        assert METRICS["mean_dist"].unit == "px" and METRICS["angle_deg"].unit == "degrees"

    def test_frozen(self):
        with pytest.raises(AttributeError):
            METRICS["f1"].higher_is_better = False

    def test_bad_family(self):
        with pytest.raises(ValueError, match=r"Unknown metric family 'pixels'"):
            Metric("x", True, "px", "x", "pixels")

    def test_get_metric(self):
        assert get_metric("tol_f1") is METRICS["tol_f1"]
        with pytest.raises(ValueError, match=r"Unknown metric 'tol_f2'\. Did you mean 'tol_f1'"):
            get_metric("tol_f2")
        with pytest.raises(ValueError, match=r"Available: accuracy, angle_deg, cosine"):
            get_metric("zzz")


class TestScoreAll:
    def scene(self):
        gt = np.zeros((7, 7), dtype=bool)
        gt[1, 1:6] = gt[5, 1:6] = gt[1:6, 1] = gt[1:6, 5] = True  # the square's outline
        image = np.where(np.pad(np.ones((5, 5), bool), 1), 200, 20).astype(np.uint8)
        return gt, image

    def test_all_metrics_plain_floats(self):
        gt, image = self.scene()
        scores = score_all(gt, gt, image=image, geometry=SQUARE)
        assert list(scores) == list(METRICS)
        assert all(type(v) is float for v in scores.values())
        assert scores["f1"] == scores["tol_f1"] == scores["jaccard"] == scores["pratt_fom"] == 1.0
        assert scores["mean_dist"] == scores["hausdorff"] == 0.0
        assert scores["cosine"] == pytest.approx(cosine_similarity(gt, image))

    def test_each_entry_is_its_function(self):
        gt, image = self.scene()
        pred = np.roll(gt, 1, axis=1)
        reference = np.zeros_like(gt)
        reference[1, :] = True
        scores = score_all(pred, gt, image=image, reference=reference, max_dist=1.5)
        tol = boundary_scores(pred, gt, max_dist=1.5)
        assert scores["tol_precision"] == tol["precision"] and scores["tol_f1"] == tol["f1"]
        assert scores["jaccard"] == jaccard(pred, reference)
        assert scores["angle_deg"] == angle_degrees(pred, image)
        # Without geometry, distances are to the gt pixels.
        assert scores["mean_dist"] == mean_distance(pred, gt)
        assert scores["hausdorff"] == 1.0

    def test_with_geometry_uses_the_analytic_contour(self):
        gt, image = self.scene()
        pred = np.roll(gt, 1, axis=1)
        scores = score_all(pred, gt, image=image, geometry=CIRCLE)
        assert scores["mean_dist"] == mean_distance(pred, CIRCLE)
        assert scores["hausdorff"] == hausdorff_distance(pred, CIRCLE)
        assert scores["pratt_fom"] == pratt_fom(pred, gt)

    def test_empty_prediction_is_never_nan(self):
        gt, image = self.scene()
        scores = score_all(np.zeros_like(gt), gt, image=image, geometry=SQUARE)
        # The obstacle family does not apply to a scene without critical parts: NaN.
        obstacle = {k for k, m in METRICS.items() if m.family == "obstacle"}
        assert not any(math.isnan(v) for k, v in scores.items() if k not in obstacle)
        assert all(math.isnan(scores[k]) for k in obstacle)
        assert scores["hausdorff"] == pytest.approx(math.hypot(7, 7))
        assert scores["angle_deg"] == 90.0

    def test_errors(self):
        gt, image = self.scene()
        with pytest.raises(ValueError, match=r"Invalid reference\. Should have the same shape"):
            score_all(gt, gt, image=image, reference=np.zeros((2, 2), bool))
        with pytest.raises(ValueError, match=r"Invalid image"):
            score_all(gt, gt, image=image[:3])
        with pytest.raises(ValueError, match=r"Invalid max_dist"):
            score_all(gt, gt, image=image, max_dist=-1)
