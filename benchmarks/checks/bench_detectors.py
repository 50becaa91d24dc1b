"""Timing: every registered detector, raw ``cv2.Canny``, ``cv2.Sobel`` dx+dy and CSM
with 1, 2, 4 configurations, and 2 and 4 configurations side by side with Sobel dx+dy.

Run by ``csm-bench bench`` (pytest-benchmark; not part of the test suite). Everything
is single-threaded: OpenCV here, numba's kernel (no parallel loops), onnxruntime by
HED's ``threads=1``, BLAS by the ``*_NUM_THREADS=1`` variables the bench sets. Every
method sees the same three frames (:func:`benchmarks.checks.timing.bench_frame`) at each size.
"""

from __future__ import annotations

import itertools
import time
from functools import partial

import cv2
import numpy as np
import pytest

import baselines
import csm
from benchmarks.checks.timing import (
    FRAMES,
    PAIRED,
    REFERENCE,
    SIZES,
    SOBEL,
    bench_frame,
    paired_extra_config,
)
from benchmarks.running.profiles import load_profile

cv2.setNumThreads(1)

# "onnx" wraps any ONNX model named by a TOML file; HED is the ONNX model timed here.
METHODS = [name for name in baselines.available() if name != "onnx"]

# Each method with the parameters the quick profile gives it (the defaults otherwise).
PARAMS = {spec.name: dict(spec.params) for spec in reversed(load_profile("quick").methods)}

# The paper's pairing: an m x n block with its n x m transpose, one pair per two configs.
CSM_CONFIGS = {
    1: [(16, 2, 60.0)],
    2: [(16, 2, 60.0), (2, 16, 60.0)],
    4: [(16, 2, 60.0), (2, 16, 60.0), (8, 4, 60.0), (4, 8, 60.0)],
}


def _sobel_dx_dy(image):
    return cv2.Sobel(image, cv2.CV_16S, 1, 0), cv2.Sobel(image, cv2.CV_16S, 0, 1)


@pytest.fixture(params=[(size, frame) for size in SIZES for frame in FRAMES], ids="-".join)
def frame(request, benchmark):
    """(image, size, frame): each size and frame, recorded in the benchmark's extra_info."""
    size, kind = request.param
    benchmark.extra_info.update(size=size, frame=kind)
    return bench_frame(size, kind)


def test_cv2_canny(benchmark, frame):
    benchmark.extra_info["method"] = REFERENCE
    edges = benchmark(cv2.Canny, frame, 100, 200)
    benchmark.extra_info["edge_pixels"] = int((edges > 0).sum())


def test_cv2_sobel(benchmark, frame):
    benchmark.extra_info["method"] = SOBEL
    benchmark(_sobel_dx_dy, frame)


@pytest.mark.parametrize("name", METHODS)
def test_detect(benchmark, name, frame):
    detector = baselines.get(name, **PARAMS.get(name, {}))
    detector.detect(frame)  # warm up: ONNX session, the kernel's cache, lazy tables
    benchmark.extra_info.update(method=name, params=detector.params)
    edges = benchmark(detector.detect, frame)
    benchmark.extra_info["edge_pixels"] = int(edges.sum())


@pytest.mark.parametrize("count", list(CSM_CONFIGS))
def test_csm_configs(benchmark, count, frame):
    configs = CSM_CONFIGS[count]
    plural = "config" if count == 1 else "configs"
    benchmark.extra_info.update(method=f"csm.combined_edges, {count} {plural}", configs=configs)
    csm.combined_edges(frame, configs)  # warm up: the kernel's cache
    edges = benchmark(csm.combined_edges, frame, configs)
    benchmark.extra_info["edge_pixels"] = int(edges.sum())


def test_csm_extra_configs(benchmark, frame):
    """What each configuration beyond two costs, in rounds of three paired calls
    (:func:`benchmarks.checks.timing.paired_extra_config` describes the method)."""
    calls = [
        partial(csm.combined_edges, frame, CSM_CONFIGS[2]),
        partial(csm.combined_edges, frame, CSM_CONFIGS[4]),
        partial(_sobel_dx_dy, frame),
    ]
    for call in calls:
        call()  # warm up: the kernel's cache
    orders = list(itertools.permutations(range(len(calls))))
    rounds = []

    def one_round():
        seconds = [0.0] * len(calls)
        for k in orders[len(rounds) % len(orders)]:
            calls[k]()  # untimed: the timed call then runs warm, as in its own row
            start = time.perf_counter()
            calls[k]()
            seconds[k] = time.perf_counter() - start
        rounds.append(seconds)

    benchmark.extra_info.update(method=PAIRED, configs=CSM_CONFIGS[4])
    benchmark(one_round)
    two, four, sobel = np.array(rounds).T
    benchmark.extra_info["extra_config_to_sobel_pass"] = paired_extra_config(two, four, sobel)
    benchmark.extra_info["median_s"] = {
        "2 configs": float(np.median(two)),
        "4 configs": float(np.median(four)),
        SOBEL: float(np.median(sobel)),
    }
