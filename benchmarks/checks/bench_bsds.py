"""Timing: the BSDS boundary evaluation, seconds per image at 99 thresholds.

Run by ``csm-bench bench`` (pytest-benchmark; not part of the test suite). One round
is one image, read and evaluated as ``csm-bench eval-bsds`` does (ground truth read
from its .mat, soft map, counts at 99 thresholds), so the median is seconds per image:

- ``synthetic``: the split of :func:`benchmarks.bsds.fixture.write_synthetic_bsds`
  (naive Canny soft maps of noisy synthetic scenes, five annotators), written at the
  start: it needs nothing beside the clone.
- ``val``: the first 10 images of the BSDS500 val split in the folder named by
  ``$CSM_BENCH_BSDS_ROOT`` (CI points it at ``../shared/data/bsds500``), with the naive
  Canny soft map (``eval-bsds --method canny``). Without the variable it is not
  collected; with it, a folder that holds no val split fails the run.

The scores of the images timed ride along in ``extra_info``. The timing table holds the
``val`` row to at most 1.11 s per image (:data:`benchmarks.checks.timing.TARGETS`: 10 x the
standard Python port's 11.1 s).
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

from benchmarks.bsds import (
    evaluate_image,
    list_bsds,
    normalise_strength,
    read_boundaries,
    read_image,
    read_prediction,
    summarize,
)
from benchmarks.bsds.fixture import SYNTHETIC_SHAPE, write_synthetic_bsds

N_THRESHOLDS = 99
SYNTHETIC_IMAGES = 6
VAL_IMAGES = 10
#: The environment variable that names a BSDS500 root whose val split is timed too.
BSDS_ROOT_ENV = "CSM_BENCH_BSDS_ROOT"
#: ``extra_info["method"]`` and ``["size"]`` of the rows: the timing table's targets
#: (:data:`benchmarks.checks.timing.TARGETS`) find the rows by them. Both sets have BSDS's image
#: size, 481 x 321 (val also has portrait images, 321 x 481).
SYNTHETIC_METHOD = "BSDS eval per image, synthetic Canny maps"
VAL_METHOD = "BSDS eval per image, val Canny maps"
SIZE = f"{SYNTHETIC_SHAPE[1]}x{SYNTHETIC_SHAPE[0]}"


def _synthetic_image(item, predictions):
    boundaries = read_boundaries(item.gt_path)
    pb = read_prediction(predictions / f"{item.image_id}.png", boundaries[0].shape)
    return evaluate_image(pb, boundaries, n_thresholds=N_THRESHOLDS)


def _val_image(item, detector):
    boundaries = read_boundaries(item.gt_path)
    pb = normalise_strength(detector.strength(read_image(item.image_path)))
    return evaluate_image(pb, boundaries, n_thresholds=N_THRESHOLDS)


def _time_per_image(benchmark, evaluate, items, **info):
    """One round per image (each once); CPU seconds and scores in extra_info.

    The CPU time rides along because the wall time of a round on a shared machine
    counts the other processes' turns too.
    """
    evaluate(items[0])  # compiles the kernels (numba caches them on disk) before timing
    counts, cpu = [], []
    queue = iter(items)

    def one():
        start = time.process_time()
        counts.append(evaluate(next(queue)))
        cpu.append(time.process_time() - start)

    benchmark.extra_info.update(thresholds=N_THRESHOLDS, images=len(items), **info)
    benchmark.pedantic(one, rounds=len(items), iterations=1)
    benchmark.extra_info["cpu_seconds_per_image"] = {
        "median": round(statistics.median(cpu), 4),
        "mean": round(statistics.fmean(cpu), 4),
    }
    scores = summarize(counts).scores()
    benchmark.extra_info["scores"] = {k: round(v, 6) for k, v in scores.items()}


def test_bsds_synthetic(benchmark, tmp_path_factory):
    root, predictions = write_synthetic_bsds(
        tmp_path_factory.mktemp("bsds"), n_images=SYNTHETIC_IMAGES
    )
    items = list_bsds(root, "val")
    _time_per_image(
        benchmark,
        lambda item: _synthetic_image(item, predictions),
        items,
        method=SYNTHETIC_METHOD,
        size=SIZE,
    )


def _bsds_val(benchmark):
    import baselines

    root = Path(os.environ[BSDS_ROOT_ENV])
    if not (root / "images" / "val").is_dir():
        raise FileNotFoundError(f"${BSDS_ROOT_ENV} holds no BSDS500 val split: {root}")
    items = list_bsds(root, "val")[:VAL_IMAGES]
    detector = baselines.get("canny")
    _time_per_image(
        benchmark,
        lambda item: _val_image(item, detector),
        items,
        method=VAL_METHOD,
        size=SIZE,
        data=str(root),
    )


if os.environ.get(BSDS_ROOT_ENV):
    test_bsds_val = _bsds_val
