"""The one-sided contour, and the recall cap the report states for multi-region scenes."""

from __future__ import annotations

import numpy as np
import pytest

import synthetic
from benchmarks.metrics import boundary_scores
from reports.claims import ONE_SIDED_RECALL
from synthetic.raster import contour_map, one_sided_contour_map


def test_one_sided_marks_each_internal_boundary_once():
    labels = np.zeros((6, 8), int)
    labels[1:5, 1:4] = 1
    labels[1:5, 4:7] = 2  # region 2 painted after region 1, sharing the edge 3|4
    one = one_sided_contour_map(labels)
    both = contour_map(labels)
    assert (one <= both).all()
    # Only the later region's side of the shared edge; the ground side is inner4's.
    assert both[2:4, 3].all() and not one[2:4, 3].any()
    assert one[2:4, 4].all()
    np.testing.assert_array_equal(one & (labels == 2), both & (labels == 2))
    # One region alone: the same as inner4.
    single = (labels > 0).astype(int)
    np.testing.assert_array_equal(one_sided_contour_map(single), contour_map(single))


@pytest.mark.parametrize("shape", ["rectangle", "circle"])
def test_one_region_scenes_are_not_capped(shape):
    scene = synthetic.make_scene(shape, size=(64, 64), seed=3)
    np.testing.assert_array_equal(
        synthetic.one_sided_contour(shape, size=(64, 64), seed=3), scene.contour
    )


@pytest.mark.parametrize("shape", sorted(ONE_SIDED_RECALL))
def test_the_reports_recall_cap_is_measured(shape):
    recalls = []
    for seed in (0, 1, 2):
        truth = synthetic.make_scene(shape, size=(256, 256), seed=seed).contour
        one = synthetic.one_sided_contour(shape, size=(256, 256), seed=seed)
        assert (one <= truth).all() and one.sum() < truth.sum()
        scores = boundary_scores(one, truth, max_dist=1.0)
        assert scores["precision"] == 1.0
        recalls.append(scores["recall"])
    assert round(float(np.mean(recalls)), 2) == ONE_SIDED_RECALL[shape]


def test_unknown_shape():
    with pytest.raises(ValueError, match="Unknown shape 'stairs'"):
        synthetic.one_sided_contour("stairs")
