"""Timing: the pixel and tolerance metrics on a 640x480 pair with 5,000 edge pixels each.

Run by ``csm-bench bench`` (pytest-benchmark; not part of the test suite). The pair is
a set of true lines and a detection that mostly lies one pixel off them, plus clutter,
so the tolerance matching has real work to do. The scores ride along in ``extra_info``.
"""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks import metrics

SHAPE = (480, 640)
EDGE_PIXELS = 5000


def _pair(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(pred, gt), each with exactly EDGE_PIXELS pixels set."""
    rng = np.random.default_rng(seed)
    gt = np.zeros(SHAPE, bool)
    rows = np.linspace(40, 440, 10).astype(int)
    gt[rows, 70:570] = True  # ten lines of 500 pixels
    r, c = np.nonzero(gt)
    keep = rng.random(r.size) < 0.9  # 90 % found, jittered by up to one pixel
    r = np.clip(r[keep] + rng.integers(-1, 2, keep.sum()), 0, SHAPE[0] - 1)
    pred = np.zeros(SHAPE, bool)
    pred[r, c[keep]] = True
    missing = EDGE_PIXELS - int(pred.sum())
    clutter = rng.permutation(np.flatnonzero(~pred.ravel()))[:missing]
    pred.ravel()[clutter] = True
    assert pred.sum() == gt.sum() == EDGE_PIXELS
    return pred, gt


@pytest.fixture(scope="module")
def pair():
    return _pair()


def test_pixel_scores(benchmark, pair):
    pred, gt = pair
    benchmark.extra_info.update(method="pixel_scores", size="640x480", edge_pixels=EDGE_PIXELS)
    scores = benchmark(metrics.pixel_scores, pred, gt)
    benchmark.extra_info["scores"] = scores


def test_boundary_scores(benchmark, pair):
    pred, gt = pair
    benchmark.extra_info.update(
        method="boundary_scores (tolerance)", size="640x480", edge_pixels=EDGE_PIXELS
    )
    scores = benchmark(metrics.boundary_scores, pred, gt, max_dist=1.0)
    benchmark.extra_info["scores"] = scores


def test_boundary_scores_bsds(benchmark, pair):
    pred, gt = pair
    benchmark.extra_info.update(
        method="boundary_scores (BSDS tolerance, 6 px)", size="640x480", edge_pixels=EDGE_PIXELS
    )
    scores = benchmark(metrics.boundary_scores, pred, gt, max_dist="bsds")
    benchmark.extra_info["scores"] = scores
