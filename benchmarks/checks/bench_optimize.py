"""Timing of the CSM optimiser: one GA generation and the full paper budget.

Run with ``python -m pytest benchmarks/checks/bench_optimize.py --benchmark-only``. The
target: population 50 x 50 generations x 3 configurations on a 512 x 512 image in
under 5 s of wall time on a 2-core machine, "paper" fitness. Each benchmark stores the
evaluations per second in ``extra_info``. One generation is timed on both backends of
the fitness's contour maps (the compiled kernel, ``auto``, and cached numpy tile
distances), on the 512 x 512 image and on the 15 scenes the default ``paper-ga`` preset
is chosen on (``benchmarks/studies/tune_defaults.py``).
"""

from __future__ import annotations

import numpy as np
import pytest

import synthetic
from benchmarks.studies.tune_defaults import tuning_scenes
from csm import optimize
from csm.fitness import ImageObjective, canny_reference
from csm.genes import decode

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


def _genes(rng, count, configs):
    """``count`` random gene vectors of ``configs`` configurations (sizes 2-32)."""
    return np.column_stack(
        [rng.integers(2, 33, (count, 2)).astype(float), rng.uniform(1, 500, (count, 1))] * configs
    )


@pytest.mark.parametrize("backend", ["auto", "numpy"])
def test_one_generation_paper(benchmark, image, backend):
    """Fitness of 50 fresh individuals (3 configurations each), cold block cache."""
    reference = canny_reference(image)
    genes = _genes(np.random.default_rng(0), 50, 3)

    def generation():
        objective = ImageObjective(
            image,
            kind="paper",
            target=reference,
            threshold_mode="raw",
            seams=False,
            backend=backend,
        )
        return [objective(decode(row, False)) for row in genes]

    scores = benchmark(generation)
    assert len(scores) == 50


@pytest.mark.parametrize("backend", ["auto", "numpy"])
def test_tuning_generation_paper(benchmark, backend):
    """50 fresh pairs (m x n + n x m, seams) scored on the 60 tuning scenes, as
    ``benchmarks/studies/tune_defaults.py`` does: the paper's fitness, cold block cache."""
    scenes = tuning_scenes()
    references = [canny_reference(s["image"]) for s in scenes]
    genes = _genes(np.random.default_rng(0), 50, 1)

    def generation():
        objectives = [
            ImageObjective(
                s["image"],
                kind="paper",
                target=reference,
                threshold_mode="raw",
                seams=True,
                backend=backend,
            )
            for s, reference in zip(scenes, references, strict=True)
        ]
        return [np.mean([obj(decode(row, True)) for obj in objectives]) for row in genes]

    scores = benchmark.pedantic(generation, rounds=3, iterations=1)
    assert len(scores) == 50
    benchmark.extra_info["evaluations_per_s"] = len(genes) * len(scenes) / benchmark.stats["mean"]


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
