"""Timing of the CSM optimiser: one GA generation and the full paper budget.

Run with ``python -m pytest benchmarks/bench_optimize.py --benchmark-only``. The
target: population 50 x 50 generations x 3 configurations on a 512 x 512 image in
under 5 s of wall time on a 2-core machine, "paper" fitness. Each benchmark stores the
evaluations per second in ``extra_info``.
"""

from __future__ import annotations

import numpy as np
import pytest

import synthetic
from csm import optimize
from csm._fitness import ImageObjective, canny_reference
from csm.optimize import _decode

SIZE = (512, 512)


@pytest.fixture(scope="module")
def image():
    scene = synthetic.make_scene("rectangle", size=SIZE, seed=2000)
    return synthetic.degrade(scene.image, "gaussian_noise", 10, seed=2000)


@pytest.fixture(scope="module")
def truth():
    return synthetic.make_scene("rectangle", size=SIZE, seed=2000).contour


def _record(benchmark, result):
    benchmark.extra_info["evaluations"] = result.evaluations
    benchmark.extra_info["evaluations_per_s"] = result.evaluations / result.elapsed_s
    benchmark.extra_info["fitness"] = result.fitness


def test_one_generation_paper(benchmark, image):
    """Fitness of 50 fresh individuals (3 configurations each), cold block cache."""
    reference = canny_reference(image)
    rng = np.random.default_rng(0)
    genes = np.column_stack(
        [rng.integers(2, 33, (50, 2)).astype(float), rng.uniform(1, 500, (50, 1))] * 3
    )

    def generation():
        objective = ImageObjective(
            image, kind="paper", target=reference, threshold_mode="raw", seams=False
        )
        return [objective(_decode(row, False)) for row in genes]

    scores = benchmark(generation)
    assert len(scores) == 50


@pytest.mark.parametrize("optimizer", ["ga", "random", "de"])
def test_full_run_paper(benchmark, image, optimizer):
    """50 x 50 x 3 with the paper's fitness (reference = Canny, computed inside)."""
    result = benchmark.pedantic(
        optimize,
        args=(image,),
        kwargs=dict(configs=3, population=50, generations=50, seed=0, optimizer=optimizer),
        rounds=3,
        iterations=1,
    )
    assert result.evaluations == 2500
    _record(benchmark, result)


def test_full_run_truth(benchmark, image, truth):
    """50 x 50 x 3 with the tolerance-F1 fitness against the scene's true contour."""
    result = benchmark.pedantic(
        optimize,
        args=(image,),
        kwargs=dict(truth=truth, fitness="truth", configs=3, population=50, generations=50),
        rounds=1,
        iterations=1,
    )
    assert result.evaluations == 2500
    _record(benchmark, result)
