"""Timing: every registered detector, raw ``cv2.Canny`` and CSM with 1, 2, 4 configurations.

Run by ``csm-bench bench`` (pytest-benchmark; not part of the test suite). Everything
is single-threaded: OpenCV here, onnxruntime by HED's ``threads=1``, BLAS by the
``*_NUM_THREADS=1`` variables the bench sets. Every method sees the same frame
(:func:`benchmarks.timing.bench_frame`) at each size.
"""

from __future__ import annotations

import cv2
import pytest

import baselines
import csm
from benchmarks.profiles import load_profile
from benchmarks.timing import REFERENCE, SIZES, bench_frame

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


@pytest.mark.parametrize("size", list(SIZES))
def test_cv2_canny(benchmark, size):
    image = bench_frame(size)
    benchmark.extra_info.update(method=REFERENCE, size=size)
    edges = benchmark(cv2.Canny, image, 100, 200)
    benchmark.extra_info["edge_pixels"] = int((edges > 0).sum())


@pytest.mark.parametrize("size", list(SIZES))
@pytest.mark.parametrize("name", METHODS)
def test_detect(benchmark, name, size):
    image = bench_frame(size)
    detector = baselines.get(name, **PARAMS.get(name, {}))
    detector.detect(image)  # warm up: ONNX session, lazy tables
    benchmark.extra_info.update(method=name, size=size, params=detector.params)
    edges = benchmark(detector.detect, image)
    benchmark.extra_info["edge_pixels"] = int(edges.sum())


@pytest.mark.parametrize("size", list(SIZES))
@pytest.mark.parametrize("count", list(CSM_CONFIGS))
def test_csm_configs(benchmark, count, size):
    image = bench_frame(size)
    configs = CSM_CONFIGS[count]
    plural = "config" if count == 1 else "configs"
    benchmark.extra_info.update(
        method=f"csm.combined_edges, {count} {plural}", size=size, configs=configs
    )
    edges = benchmark(csm.combined_edges, image, configs)
    benchmark.extra_info["edge_pixels"] = int(edges.sum())
