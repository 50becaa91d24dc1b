"""Tests of the cosine's reference of the same edge density: chance_cosine, cosine_excess."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.metrics import (
    METRICS,
    chance_cosine,
    cosine_excess,
    cosine_similarity,
    score_all,
)


def _image(seed=0, shape=(24, 32)):
    return np.random.default_rng(seed).integers(0, 256, size=shape, dtype=np.uint8)


def _random_map(rng, shape, k):
    flat = np.zeros(math.prod(shape), bool)
    flat[rng.choice(flat.size, size=k, replace=False)] = True
    return flat.reshape(shape)


class TestKnownValues:
    def test_one_pixel_of_four(self):
        image = np.array([[200, 0], [0, 0]], np.uint8)
        # sqrt(k) mean(I) / |I| = 1 * 50 / 200
        assert chance_cosine(np.array([[0, 0], [0, 1]]), image) == pytest.approx(0.25)
        assert cosine_excess(np.array([[1, 0], [0, 0]]), image) == pytest.approx(0.75)
        assert cosine_excess(np.array([[0, 0], [0, 1]]), image) == pytest.approx(-0.25)

    def test_binary_map_formula(self):
        image = _image()
        edges = _random_map(np.random.default_rng(1), image.shape, 37)
        b = image.astype(float)
        expected = math.sqrt(37) * b.mean() / np.linalg.norm(b)
        assert chance_cosine(edges, image) == pytest.approx(expected, rel=1e-12)

    def test_uniform_image_has_no_excess(self):
        # every pixel as bright as the next: no placement beats chance
        image = np.full((5, 6), 90, np.uint8)
        edges = np.zeros((5, 6), bool)
        edges[2, 1:5] = True
        assert cosine_excess(edges, image) == pytest.approx(0.0, abs=1e-12)

    def test_scale_invariant(self):
        image, edges = _image(), _random_map(np.random.default_rng(2), (24, 32), 20)
        assert chance_cosine(edges * 255.0, image) == pytest.approx(chance_cosine(edges, image))


class TestMonteCarlo:
    @pytest.mark.parametrize("k", [1, 40])
    def test_expectation_of_random_maps(self, k):
        rng = np.random.default_rng(20261216)
        image = _image(seed=3)
        draws = np.array(
            [cosine_similarity(_random_map(rng, image.shape, k), image) for _ in range(1500)]
        )
        stderr = draws.std(ddof=1) / math.sqrt(draws.size)
        reference = chance_cosine(_random_map(rng, image.shape, k), image)
        assert abs(draws.mean() - reference) < 4 * stderr + 1e-12

    def test_expectation_of_permuted_soft_map(self):
        rng = np.random.default_rng(7)
        image = _image(seed=4, shape=(10, 12))
        soft = rng.random((10, 12)) ** 3
        draws = np.array(
            [cosine_similarity(rng.permutation(soft.ravel()).reshape(10, 12), image)
             for _ in range(1500)]
        )  # fmt: skip
        stderr = draws.std(ddof=1) / math.sqrt(draws.size)
        assert abs(draws.mean() - chance_cosine(soft, image)) < 4 * stderr

    def test_density_raises_the_cosine_not_the_excess(self):
        rng = np.random.default_rng(11)
        image = _image(seed=5)
        sparse = [_random_map(rng, image.shape, 20) for _ in range(200)]
        dense = [_random_map(rng, image.shape, 400) for _ in range(200)]
        cos_sparse = np.mean([cosine_similarity(m, image) for m in sparse])
        cos_dense = np.mean([cosine_similarity(m, image) for m in dense])
        assert cos_dense > 3 * cos_sparse  # sqrt(400 / 20) = 4.5 times on average
        excess = [cosine_excess(m, image) for m in sparse + dense]
        assert abs(np.mean(excess)) < 0.01


class TestEdgeCases:
    def test_empty_map(self):
        image = _image()
        empty = np.zeros(image.shape, bool)
        assert chance_cosine(empty, image) == 0.0 == cosine_similarity(empty, image)
        assert cosine_excess(empty, image) == 0.0

    def test_full_map_is_its_own_chance(self):
        image = _image()
        full = np.ones(image.shape, bool)
        assert chance_cosine(full, image) == pytest.approx(cosine_similarity(full, image))
        assert cosine_excess(full, image) == pytest.approx(0.0, abs=1e-12)

    def test_black_image(self):
        black = np.zeros((4, 4), np.uint8)
        edges = np.eye(4, dtype=bool)
        assert chance_cosine(edges, black) == 0.0 and cosine_excess(edges, black) == 0.0
        assert chance_cosine(np.zeros((4, 4)), black) == 1.0  # as cosine_similarity: identical
        assert cosine_excess(np.zeros((4, 4)), black) == 0.0

    def test_results_are_floats(self):
        image, edges = _image(), _random_map(np.random.default_rng(0), (24, 32), 5)
        assert type(chance_cosine(edges, image)) is float
        assert type(cosine_excess(edges, image)) is float

    @pytest.mark.parametrize("fn", [chance_cosine, cosine_excess])
    def test_invalid_input(self, fn):
        with pytest.raises(ValueError, match="Invalid image. Should have the same shape"):
            fn(np.zeros((2, 2)), np.zeros((2, 3), np.uint8))
        with pytest.raises(ValueError, match="Invalid contour_map"):
            fn(np.full((2, 2), np.nan), np.zeros((2, 2), np.uint8))


class TestRegistered:
    def test_registry_entry(self):
        metric = METRICS["cosine_excess"]
        assert metric.higher_is_better and metric.family == "similarity"
        assert metric.unit == "cosine"

    def test_score_all_column(self):
        image = _image()
        gt = _random_map(np.random.default_rng(9), image.shape, 30)
        pred = np.roll(gt, 1, axis=0)
        scores = score_all(pred, gt, image=image)
        assert scores["cosine_excess"] == pytest.approx(cosine_excess(pred, image))
        assert scores["cosine"] - scores["cosine_excess"] == pytest.approx(
            chance_cosine(pred, image)
        )
