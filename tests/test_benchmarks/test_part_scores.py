"""Obstacle-level scores (benchmarks.metrics.parts)."""

import numpy as np
import pytest

from benchmarks.metrics.parts import false_contour_rate, obstacle_scores, part_scores
from synthetic.pinhole import Camera
from synthetic.street import make_street


def _two_lines(shape=(9, 20)):
    gt = np.zeros(shape, bool)
    gt[2, :] = gt[6, :] = True
    rows = np.arange(shape[0])[:, None]
    return gt, {"near": gt & (rows == 6), "far": gt & (rows == 2)}


class TestPartScores:
    def test_known_values(self):
        gt, parts = _two_lines()
        pred = np.zeros_like(gt)
        pred[6, :10] = True  # half of "near", exactly
        scores = part_scores(pred, gt, parts, found_fraction=0.5)
        assert scores["parts"]["near"] == {"pixels": 20, "matched_fraction": 0.5, "found": True}
        assert scores["parts"]["far"]["found"] is False
        assert scores["part_recall"] == 0.5
        # Just above the fraction, the same half is not enough.
        assert part_scores(pred, gt, parts, found_fraction=0.55)["part_recall"] == 0.0

    def test_tolerance(self):
        gt, parts = _two_lines()
        shifted = np.roll(gt, 1, axis=0)  # one row below each line
        assert part_scores(shifted, gt, parts, max_dist=1.0)["part_recall"] == 1.0
        assert part_scores(shifted, gt, parts, max_dist=0.5)["part_recall"] == 0.0

    def test_one_detection_counts_for_one_part(self):
        # Two parts one pixel apart share the detections between them: a single line of
        # detections between two true lines is matched one-to-one, so only one part gets it.
        gt = np.zeros((5, 10), bool)
        gt[1, :] = gt[3, :] = True
        rows = np.arange(5)[:, None]
        parts = {"a": gt & (rows == 1), "b": gt & (rows == 3)}
        pred = np.zeros_like(gt)
        pred[2, :] = True
        scores = part_scores(pred, gt, parts, found_fraction=0.6)
        fractions = [p["matched_fraction"] for p in scores["parts"].values()]
        assert sum(fractions) == pytest.approx(1.0) and scores["part_recall"] <= 0.5

    def test_parts_outside_the_frame(self):
        gt, parts = _two_lines()
        parts = {**parts, "gone": np.zeros_like(gt)}
        scores = part_scores(gt, gt, parts)
        assert scores["parts"]["gone"] == {"pixels": 0, "matched_fraction": 0.0, "found": False}
        assert scores["part_recall"] == 1.0  # the two visible parts are found
        assert part_scores(gt, gt, {})["part_recall"] == 1.0

    def test_on_a_street_scene(self):
        scene = make_street("stairs_up", size=(120, 160), antialias=1)
        perfect = part_scores(scene.contour, scene.contour, scene.parts)
        assert perfect["part_recall"] == 1.0
        nothing = part_scores(np.zeros_like(scene.contour), scene.contour, scene.parts)
        assert nothing["part_recall"] == 0.0
        first = {"nosing_1": scene.parts["nosing_1"]}
        only_first = part_scores(scene.parts["nosing_1"], scene.contour, scene.parts)
        assert only_first["parts"]["nosing_1"]["found"]
        assert only_first["part_recall"] == pytest.approx(1 / len(scene.parts))
        assert part_scores(scene.parts["nosing_1"], scene.contour, first)["part_recall"] == 1.0

    @pytest.mark.parametrize(
        "kwargs, pattern",
        [
            ({"max_dist": 0}, r"Invalid max_dist\..*Got: 0"),
            ({"found_fraction": 1.5}, r"Invalid found_fraction\..*Got: 1\.5"),
            ({"found_fraction": 0}, r"Invalid found_fraction\..*Got: 0"),
        ],
    )
    def test_bad_options(self, kwargs, pattern):
        gt, parts = _two_lines()
        with pytest.raises(ValueError, match=pattern):
            part_scores(gt, gt, parts, **kwargs)

    def test_bad_parts(self):
        gt, parts = _two_lines()
        with pytest.raises(ValueError, match=r"Invalid parts\['x'\]\. Should be a subset of gt"):
            part_scores(gt, gt, {"x": np.ones_like(gt)})
        with pytest.raises(ValueError, match=r"Invalid parts\['x'\]\. Should have the same shape"):
            part_scores(gt, gt, {"x": np.zeros((3, 3), bool)})
        with pytest.raises(ValueError, match=r"Invalid parts\. Should be a mapping"):
            part_scores(gt, gt, [parts["near"]])


class TestFalseContourRate:
    def test_known_values(self):
        gt = np.zeros((4, 6), bool)
        gt[0, :] = True
        pred = np.zeros_like(gt)
        pred[1, :] = True  # within 1 px: not false
        pred[3, :3] = True  # 3 false pixels
        assert false_contour_rate(pred, gt, np.ones_like(gt)) == 3 / 24
        bottom = np.zeros_like(gt)
        bottom[3, :] = True
        assert false_contour_rate(pred, gt, bottom) == 0.5
        assert false_contour_rate(pred, gt, np.zeros_like(gt)) == 0.0

    def test_empty_truth(self):
        pred = np.eye(4, dtype=bool)
        assert false_contour_rate(pred, np.zeros_like(pred), np.ones_like(pred)) == 4 / 16

    def test_on_a_street_scene(self):
        scene = make_street("curb", size=(120, 160), antialias=1)
        road = scene.surfaces == scene.surface_names.index("road")
        assert false_contour_rate(scene.contour, scene.contour, road) == 0.0
        # Flagging the whole road is false everywhere but along the curb's base.
        rate = false_contour_rate(road, scene.contour, road)
        near_curb = (road & np.roll(scene.contour, 1, axis=0)).sum() / road.sum()
        assert 0.9 < rate < 1.0 and rate == pytest.approx(1 - near_curb, abs=0.03)

    def test_bad_region(self):
        gt = np.zeros((4, 4), bool)
        with pytest.raises(ValueError, match=r"Invalid region\. Should have the same shape"):
            false_contour_rate(gt, gt, np.zeros((2, 2), bool))


class TestFirstNosing:
    def test_out_of_frame_is_nan(self):
        gt, parts = _two_lines()
        stairs = {"nosing_1": np.zeros_like(gt), "nosing_2": parts["near"]}
        scores = obstacle_scores(gt, gt, stairs)
        assert np.isnan(scores["first_nosing_found"]) and scores["part_recall"] == 1.0
        found = obstacle_scores(gt, gt, {"nosing_1": parts["near"]})["first_nosing_found"]
        assert found == 1.0
        missed = obstacle_scores(np.zeros_like(gt), gt, {"nosing_1": parts["near"]})
        assert missed["first_nosing_found"] == 0.0

    def test_a_flight_too_close_to_see_its_first_nosing(self):
        # From 1 m the first nosing is below the default view (it shows from about 1.45 m).
        scene = make_street("stairs_up", size=(120, 160), antialias=1, distance=1.0)
        assert not scene.parts["nosing_1"].any() and scene.parts["nosing_2"].any()
        scores = obstacle_scores(scene.contour, scene.contour, scene.parts)
        assert np.isnan(scores["first_nosing_found"]) and scores["part_recall"] == 1.0
        seen = make_street("stairs_up", size=(120, 160), antialias=1, camera=Camera(pitch=40))
        assert obstacle_scores(seen.contour, seen.contour, seen.parts)["first_nosing_found"] == 1.0
