"""Tests of csm.optimize: genetic operators, fitness kernels, optimisers and the CLI."""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import benchmarks.cli as cli
from benchmarks.metrics import boundary_scores, cosine_similarity, pixel_scores
from csm import (
    Config,
    OptimizeResult,
    combined_edges,
    convergence_records,
    load_configs,
    optimize,
    submatrix_edges,
)
from csm import genes as ops
from csm.fitness import ImageObjective, canny_reference, tolerance_f1, tolerance_matches

# ------------------------------------------------------------------------ fixtures


def _blobs(shape=(64, 64), seed=0, levels=(40, 140)) -> np.ndarray:
    """Random rectangles and discs of two gray levels: few distinct line distances."""
    rng = np.random.default_rng(seed)
    img = np.full(shape, levels[0], np.uint8)
    for _ in range(6):
        y, x = rng.integers(0, shape[0]), rng.integers(0, shape[1])
        if rng.random() < 0.5:
            cv2.circle(img, (int(x), int(y)), int(rng.integers(5, 15)), levels[1], -1)
        else:
            h, w = rng.integers(6, 20, size=2)
            img[y : y + h, x : x + w] = levels[1]
    return img


@pytest.fixture(scope="module")
def scene():
    img = _blobs((64, 80), seed=3)
    noise = np.random.default_rng(1).normal(0, 6, img.shape)
    return np.clip(img + noise, 0, 255).astype(np.uint8)


def _space(n_configs=2, size=(2, 16), threshold=(0.0, 300.0)):
    low = np.array([size[0], size[0], threshold[0]] * n_configs, float)
    high = np.array([size[1], size[1], threshold[1]] * n_configs, float)
    return low, high, np.array([True, True, False] * n_configs)


# ------------------------------------------------------------------------ operators


class TestTwoPointCrossover:
    def test_swaps_exactly_the_segment(self):
        a, b = np.arange(9.0), 100 + np.arange(9.0)
        ca, cb = ops.two_point_crossover(a, b, 2, 5)
        np.testing.assert_array_equal(ca, [0, 1, 102, 103, 104, 5, 6, 7, 8])
        np.testing.assert_array_equal(cb, [100, 101, 2, 3, 4, 105, 106, 107, 108])
        np.testing.assert_array_equal(a, np.arange(9.0))  # parents untouched

    @given(st.integers(0, 9), st.integers(0, 9))
    def test_any_cut_points(self, i, j):
        start, stop = min(i, j), max(i, j)
        a, b = np.arange(9.0), -1 - np.arange(9.0)
        ca, cb = ops.two_point_crossover(a, b, start, stop)
        inside = np.zeros(9, bool)
        inside[start:stop] = True
        np.testing.assert_array_equal(ca, np.where(inside, b, a))
        np.testing.assert_array_equal(cb, np.where(inside, a, b))


class _FixedRng:
    """Stands in for a Generator whose ``integers`` returns chosen contestants."""

    def __init__(self, contestants):
        self.contestants = np.asarray(contestants)

    def integers(self, low, high, size):
        assert self.contestants.shape == tuple(size)
        return self.contestants


class TestTournament:
    def test_picks_the_fitter_contestant(self):
        fitness = np.array([0.1, 0.9, 0.5, 0.3])
        rng = _FixedRng([[0, 2], [3, 1], [2, 3], [0, 0]])
        np.testing.assert_array_equal(ops.tournament(rng, fitness, 4, 2), [2, 1, 2, 0])

    def test_ties_go_to_the_first_drawn(self):
        rng = _FixedRng([[2, 1], [1, 2]])
        np.testing.assert_array_equal(ops.tournament(rng, np.array([0.0, 1.0, 1.0]), 2, 2), [2, 1])

    def test_winners_beat_random_contestants(self):
        fitness = np.random.default_rng(0).random(20)
        winners = ops.tournament(np.random.default_rng(1), fitness, 500, 3)
        assert winners.shape == (500,) and winners.dtype.kind == "i"
        assert fitness[winners].mean() > fitness.mean() + 0.1


class TestMutationAndInit:
    @settings(max_examples=60, deadline=None)
    @given(
        seed=st.integers(0, 2**32 - 1),
        rate=st.floats(0, 1),
        lo=st.integers(1, 20),
        span=st.integers(0, 30),
        t_lo=st.floats(0, 100),
        t_span=st.floats(0, 500),
    )
    def test_bounds_and_integrality_hold(self, seed, rate, lo, span, t_lo, t_span):
        rng = np.random.default_rng(seed)
        low, high, integer = _space(3, (lo, lo + span), (t_lo, t_lo + t_span))
        pop = ops.random_population(rng, 12, low, high, integer)
        for p in (pop, ops.mutate(rng, pop, rate, low, high, integer)):
            assert p.shape == (12, 9)
            assert np.all(p >= low) and np.all(p <= high)
            np.testing.assert_array_equal(p[:, integer], np.rint(p[:, integer]))

    def test_rate_zero_changes_nothing_and_one_changes_every_integer_gene(self):
        rng = np.random.default_rng(0)
        low, high, integer = _space(2, (2, 40))
        pop = ops.random_population(rng, 30, low, high, integer)
        np.testing.assert_array_equal(ops.mutate(rng, pop, 0.0, low, high, integer), pop)
        mutated = ops.mutate(rng, pop, 1.0, low, high, integer)
        assert np.all(mutated[:, integer] != pop[:, integer])

    def test_diversity(self):
        low, high, _ = _space(1)
        clones = np.tile([4.0, 5.0, 60.0], (10, 1))
        assert ops.diversity(clones, low, high) == 0.0
        spread = np.array([[2.0, 2.0, 0.0], [16.0, 16.0, 300.0]])
        assert ops.diversity(spread, low, high) == pytest.approx(0.5)


# ------------------------------------------------------------------------ fitness kernels


class TestKernels:
    @pytest.mark.parametrize("mode", ["raw", "rms"])
    @pytest.mark.parametrize("seams", [False, True])
    @pytest.mark.parametrize("shape", [(37, 53), (1, 9), (9, 1), (64, 64)])
    @pytest.mark.parametrize("kind", ["uint8", "float"])
    @pytest.mark.parametrize("backend", ["auto", "numpy"])
    def test_edges_equal_combined_edges(self, mode, seams, shape, kind, backend):
        rng = np.random.default_rng(0)
        img = rng.integers(0, 256, shape).astype(np.uint8)
        if kind == "float":
            img = img / 300.0
        obj = ImageObjective(
            img,
            kind="paper",
            target=np.zeros(shape, bool),
            threshold_mode=mode,
            seams=seams,
            backend=backend,
        )
        for configs in (
            [(1, 1, 10.0)],
            [(2, 3, 30.0), (7, 5, 50.5)],
            [(16, 16, 100.0), (64, 3, 20.0), (100, 100, 5.0)],
            [(40, 1, 0.0)],
        ):
            expected = combined_edges(
                img, configs, threshold_mode=mode, seams=seams, backend="numpy"
            )
            np.testing.assert_array_equal(obj.edges(configs), expected)

    def test_numba_backend_refuses_a_float_image(self, scene):
        with pytest.raises(ValueError, match="backend 'numba'.*float64"):
            ImageObjective(
                scene / 255.0, kind="paper", target=None, threshold_mode="raw", seams=False,
                backend="numba",
            )  # fmt: skip

    def test_masked_sum_is_exact(self):
        # 255 everywhere: the largest sums; any rounding would show.
        from csm.fitness import MaskedSum

        img = np.full((300, 301), 255, np.uint8)
        img[::7] = np.random.default_rng(4).integers(0, 256, (43, 301), dtype=np.uint8)
        mask = np.random.default_rng(5).random(img.shape) < 0.6
        total = MaskedSum(img)(mask)
        assert total == int(img[mask].sum(dtype=np.int64))
        assert MaskedSum(img)(np.zeros_like(mask)) == 0

    @pytest.mark.parametrize("kind", ["uint8", "float", "rgb"])
    def test_paper_fitness_matches_metrics(self, scene, kind):
        img = {"uint8": scene, "float": scene / 255.0, "rgb": np.dstack([scene] * 3)}[kind]
        ref = canny_reference(img)
        obj = ImageObjective(img, kind="paper", target=ref, threshold_mode="raw", seams=False)
        for configs in ([(4, 4, 60.0)], [(8, 3, 200.0), (3, 8, 200.0)], [(2, 2, 1e6)]):
            edges = combined_edges(img, configs)
            expected = 0.7 * cosine_similarity(edges, img) + 0.3 * pixel_scores(edges, ref)["f1"]
            assert obj(configs) == pytest.approx(expected, rel=1e-12, abs=1e-12)

    def test_paper_fitness_on_a_black_image(self):
        black = np.zeros((8, 8), np.uint8)
        obj = ImageObjective(
            black, kind="paper", target=np.zeros((8, 8), bool), threshold_mode="raw", seams=False
        )
        # No edges on a black image: cosine of two zero matrices is 1, F1 of two empty sets 1.
        assert obj([(2, 2, 1.0)]) == pytest.approx(1.0)
        assert cosine_similarity(np.zeros((8, 8), bool), black) == 1.0

    @settings(max_examples=80, deadline=None)
    @given(
        seed=st.integers(0, 2**32 - 1),
        p=st.floats(0.0, 0.5),
        q=st.floats(0.0, 0.5),
        h=st.integers(1, 24),
        w=st.integers(1, 24),
    )
    def test_tolerance_f1_matches_boundary_scores(self, seed, p, q, h, w):
        rng = np.random.default_rng(seed)
        pred, gt = rng.random((h, w)) < p, rng.random((h, w)) < q
        assert tolerance_f1(pred, gt) == boundary_scores(pred, gt, max_dist=1.0)["f1"]

    def test_tolerance_matching_is_a_maximum_matching(self):
        # Matching the coincident pair first would give 1; the maximum is 2:
        # pred (1, 1) -> gt (0, 1) and pred (1, 2) -> gt (1, 1).
        pred = np.zeros((3, 4), bool)
        gt = np.zeros((3, 4), bool)
        pred[1, 1] = pred[1, 2] = True
        gt[1, 1] = gt[0, 1] = True
        assert tolerance_matches(pred, gt) == 2
        assert tolerance_f1(pred, gt) == 1.0
        gt_diag = np.zeros((3, 4), bool)
        gt_diag[0, 0] = True  # sqrt(2) from (1, 1): beyond the 1 px tolerance
        assert tolerance_matches(pred, gt_diag) == 0

    def test_truth_fitness_matches_boundary_scores(self, scene):
        truth = canny_reference(scene)
        obj = ImageObjective(scene, kind="truth", target=truth, threshold_mode="raw", seams=False)
        edges = combined_edges(scene, [(4, 6, 80.0), (6, 4, 80.0)])
        assert obj([(4, 6, 80.0), (6, 4, 80.0)]) == boundary_scores(edges, truth)["f1"]

    def test_canny_reference(self):
        assert not canny_reference(np.full((20, 20), 90, np.uint8)).any()
        step = np.zeros((20, 30), np.uint8)
        step[:, 15:] = 200
        edges = canny_reference(step)
        assert edges.dtype == bool and edges.shape == (20, 30)
        cols = np.unique(np.nonzero(edges)[1])
        assert set(cols) <= {14, 15} and edges[:, 14:16].any(axis=1).all()

    def test_objective_survives_pickling(self, scene):
        import pickle

        ref = canny_reference(scene)
        obj = ImageObjective(scene, kind="paper", target=ref, threshold_mode="raw", seams=False)
        clone = pickle.loads(pickle.dumps(obj))
        assert clone([(5, 5, 70.0)]) == obj([(5, 5, 70.0)])
        numpy_obj = ImageObjective(
            scene, kind="paper", target=ref, threshold_mode="raw", seams=False, backend="numpy"
        )
        assert pickle.loads(pickle.dumps(numpy_obj)).backend == "numpy"


# ------------------------------------------------------------------------ optimisers


class TestOptimize:
    def test_smoke(self, scene):
        res = optimize(scene, configs=3, population=12, generations=6, seed=1)
        assert isinstance(res, OptimizeResult)
        assert len(res.configs) == 3 and all(isinstance(c, Config) for c in res.configs)
        for c in res.configs:
            assert 2 <= c.m <= 32 and 2 <= c.n <= 32 and 1.0 <= c.threshold <= 500.0
            assert isinstance(c.m, int) and isinstance(c.n, int)
        assert res.evaluations == 12 * 6
        assert len(res.history) == 6
        assert [h["generation"] for h in res.history] == list(range(6))
        bests = [h["best"] for h in res.history]
        assert bests == sorted(bests) and bests[-1] == res.fitness
        assert all(h["mean"] <= h["best"] + 1e-12 for h in res.history)
        assert all(0.02 <= h["mutation"] <= 0.5 for h in res.history)
        assert res.local_maxima[0]["fitness"] == res.fitness
        assert res.elapsed_s > 0

    def test_initial_is_where_the_search_started(self, scene):
        res = optimize(scene, configs=2, population=10, generations=4, seed=0)
        # The best of the initial population: generation 0's best, scored as the optimum is.
        assert res.initial["fitness"] == res.history[0]["best"] <= res.fitness
        start = [Config.coerce(c) for c in res.initial["configs"]]
        edges = combined_edges(scene, start)
        ref = canny_reference(scene)
        expected = 0.7 * cosine_similarity(edges, scene) + 0.3 * pixel_scores(edges, ref)["f1"]
        assert res.initial["fitness"] == pytest.approx(expected, rel=1e-12)

    def test_fitness_is_the_papers_at_the_optimum(self, scene):
        res = optimize(scene, configs=2, population=10, generations=4, seed=0)
        edges = combined_edges(scene, res.configs)
        ref = canny_reference(scene)
        expected = 0.7 * cosine_similarity(edges, scene) + 0.3 * pixel_scores(edges, ref)["f1"]
        assert res.fitness == pytest.approx(expected, rel=1e-12)

    def test_finds_the_constructed_optimum(self):
        # The truth is what one configuration draws on an image of two gray levels, so
        # its lines have distances 100 * sqrt(k): any threshold in [141.4, 173.2) gives
        # the same map, and only block 5 x 7 reproduces it.
        img = _blobs((64, 64), seed=7, levels=(0, 100))
        truth = submatrix_edges(img, block=(5, 7), threshold=150.0)
        res = optimize(
            img,
            truth=truth,
            fitness="truth",
            configs=1,
            bounds={"size": (2, 12), "threshold": (0.0, 400.0)},
            population=30,
            generations=30,
            seed=0,
        )
        assert res.fitness == 1.0
        assert res.configs[0].block == (5, 7)
        assert 100 * np.sqrt(2) <= res.configs[0].threshold < 100 * np.sqrt(3)
        np.testing.assert_array_equal(combined_edges(img, res.configs), truth)

    def test_deterministic_across_worker_counts(self, scene):
        kwargs = dict(configs=2, population=10, generations=5, seed=42)
        serial = optimize(scene, workers=1, **kwargs)
        with ProcessPoolExecutor(max_workers=2) as pool:
            parallel = optimize(scene, executor=pool, workers=2, **kwargs)
        assert serial.configs == parallel.configs
        assert serial.fitness == parallel.fitness
        assert serial.history == parallel.history
        assert serial.local_maxima == parallel.local_maxima
        again = optimize(scene, workers=2, **kwargs)  # its own process pool
        assert again.history == serial.history
        numpy_parallel = optimize(scene, workers=2, backend="numpy", **kwargs)
        assert numpy_parallel.history == serial.history
        assert numpy_parallel.configs == serial.configs

    @pytest.mark.parametrize(
        "kwargs",
        [
            {"optimizer": "ga"},
            {"optimizer": "de", "threshold_mode": "rms", "seams": True},
            {"fitness": "truth", "symmetric": True, "seams": True},
        ],
    )
    def test_backends_give_the_same_search(self, scene, kwargs):
        # The compiled kernel's maps are numpy's bit for bit: so are the fitness values,
        # hence every decision of the search.
        if kwargs.get("fitness") == "truth":
            kwargs = {**kwargs, "truth": canny_reference(scene)}
        runs = [
            optimize(scene, configs=2, population=12, generations=6, seed=5, backend=b, **kwargs)
            for b in ("auto", "numpy")
        ]
        compiled, reference = runs
        assert compiled.configs == reference.configs
        assert compiled.fitness == reference.fitness
        assert compiled.history == reference.history
        assert compiled.local_maxima == reference.local_maxima

    def test_seed_changes_the_search(self, scene):
        a = optimize(scene, configs=2, population=8, generations=3, seed=0)
        b = optimize(scene, configs=2, population=8, generations=3, seed=1)
        assert a.history != b.history

    def test_symmetric_pairs_configurations(self, scene):
        res = optimize(scene, configs=2, symmetric=True, population=8, generations=3)
        assert len(res.configs) == 4
        for first, second in zip(res.configs[0::2], res.configs[1::2], strict=True):
            assert (second.m, second.n, second.threshold) == (first.n, first.m, first.threshold)

    @pytest.mark.parametrize("optimizer", ["random", "de"])
    def test_other_optimizers_same_budget(self, scene, optimizer):
        res = optimize(
            scene,
            optimizer=optimizer,
            configs=2,
            population=10,
            generations=5,
            bounds={"size": (3, 9), "threshold": (10.0, 200.0)},
        )
        assert res.optimizer == optimizer
        assert res.evaluations == 50 and res.history[-1]["evaluations"] == 50
        assert len(res.history) == 5
        for c in res.configs:
            assert 3 <= c.m <= 9 and 3 <= c.n <= 9 and 10.0 <= c.threshold <= 200.0
        bests = [h["best"] for h in res.history]
        assert bests == sorted(bests) and bests[-1] == res.fitness
        again = optimize(
            scene,
            optimizer=optimizer,
            configs=2,
            population=10,
            generations=5,
            bounds={"size": (3, 9), "threshold": (10.0, 200.0)},
        )
        assert again.history == res.history

    def test_convergence_records(self, scene):
        results = [
            optimize(scene, optimizer=o, configs=1, population=6, generations=3)
            for o in ("ga", "random")
        ]
        records = convergence_records(*results)
        assert len(records) == 6
        assert records[0] == {
            "optimizer": "ga",
            "evaluations": 6,
            "best": results[0].history[0]["best"],
        }
        assert {r["optimizer"] for r in records} == {"ga", "random"}

    def test_callable_fitness_and_several_images(self, scene):
        def sparse(edges):
            return -float(abs(edges.mean() - 0.1))

        res = optimize([scene, scene[::-1]], fitness=sparse, configs=1, population=8, generations=4)
        expected = np.mean([sparse(combined_edges(im, res.configs)) for im in (scene, scene[::-1])])
        assert res.fitness == pytest.approx(expected)
        assert res.fitness_name == "sparse"

    @pytest.mark.parametrize("optimizer", ["ga", "random", "de"])
    def test_constraint_rejects_candidates(self, scene, optimizer):
        seen = []

        def square(configs):
            seen.append(configs)
            return configs[0].m == configs[0].n

        res = optimize(
            scene,
            optimizer=optimizer,
            configs=1,
            constraint=square,
            bounds={"size": (2, 6)},
            population=10,
            generations=4,
        )
        assert res.configs[0].m == res.configs[0].n
        assert seen and all(isinstance(c, Config) for cfgs in seen for c in cfgs)
        assert all(h["mean"] is None or np.isfinite(h["mean"]) for h in res.history)
        with pytest.raises(ValueError, match="rejected every candidate"):
            optimize(
                scene,
                optimizer=optimizer,
                configs=1,
                constraint=lambda c: False,
                population=6,
                generations=2,
            )

    def test_callback_sees_each_generation(self, scene):
        seen = []
        optimize(scene, configs=1, population=6, generations=4, callback=seen.append)
        assert [row["generation"] for row in seen] == [0, 1, 2, 3]

    def test_json_round_trip(self, scene, tmp_path):
        res = optimize(scene, configs=2, population=6, generations=2, seams=True)
        path = tmp_path / "best.json"
        path.write_text(res.to_json())
        loaded = load_configs(path)
        assert loaded == {"configs": res.configs, "threshold_mode": "raw", "seams": True}
        assert load_configs(res.to_dict()) == loaded
        np.testing.assert_array_equal(
            combined_edges(scene, **loaded), combined_edges(scene, res.configs, seams=True)
        )
        assert json.loads(path.read_text())["history"] == res.history


class TestErrors:
    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({"bounds": {"size": (10, 2)}}, r"bounds\['size'\].*min <= max.*\(10, 2\)"),
            ({"bounds": {"m": (0, 5)}}, r"bounds\['m'\].*integers in \[1, 2147483647\].*\(0, 5\)"),
            ({"bounds": {"n": (2.5, 5)}}, r"bounds\['n'\].*integers in \[1, "),
            ({"bounds": {"threshold": (-1, 5)}}, r"bounds\['threshold'\].*\[0, .*\(-1, 5\)"),
            ({"bounds": {"threshold": 5}}, r"bounds\['threshold'\].*pair.*5"),
            ({"bounds": {"sizes": (2, 5)}}, r"unknown keys \['sizes'\]"),
            ({"bounds": {"size": (2, 5), "m": (2, 3)}}, r"'size' or 'm'/'n'"),
            ({"bounds": [2, 5]}, r"Invalid bounds.*mapping"),
            ({"population": 1}, r"population.*in \[2, 100000\].*1"),
            ({"generations": 0}, r"generations.*in \[1, 1000000\].*0"),
            ({"configs": 0}, r"configs.*in \[1, 100\].*0"),
            ({"elite": 8, "population": 8}, r"elite.*< population \(8\).*8"),
            ({"crossover": 1.5}, r"crossover.*\[0, 1\].*1.5"),
            ({"mutation": "fast"}, r"mutation.*'fast'"),
            ({"mutation": (0.5, 0.1, 0.2)}, r"min <= initial <= max"),
            ({"fitness": "cosine"}, r"fitness.*'cosine'"),
            ({"fitness": "truth"}, r"truth.*needs a ground-truth"),
            ({"optimizer": "pso"}, r"optimizer.*'pso'"),
            ({"workers": 0}, r"workers.*in \[1, 1024\].*0"),
            ({"executor": object()}, r"executor.*map"),
            ({"constraint": 3}, r"constraint.*callable.*3"),
            ({"reference": np.zeros((3, 3), bool)}, r"reference.*\(64, 80\).*\(3, 3\)"),
            ({"threshold_mode": "db"}, r"threshold_mode"),
            ({"seed": 1.5}, r"seed.*1.5"),
            ({"optimizer": "de", "population": 4}, r"population.*>= 5 for 'de'.*4"),
            ({"backend": "cython"}, r"backend.*'cython'"),
            ({"backend": ["numpy"]}, r"backend.*\['numpy'\]"),
        ],
    )
    def test_bad_arguments(self, scene, kwargs, message):
        with pytest.raises(ValueError, match=message):
            optimize(scene, **{"population": 8, "generations": 2, **kwargs})

    def test_bad_image(self):
        with pytest.raises(ValueError, match="image"):
            optimize(np.zeros((0, 5)))

    @pytest.mark.parametrize("name", ["reference", "truth"])
    @pytest.mark.parametrize("value", [np.nan, 255, 2, -1, 0.5])
    def test_contour_maps_hold_only_0_and_1(self, scene, name, value):
        # astype(bool) used to read 255 and NaN as edges, where the metrics refuse them.
        bad = np.zeros(scene.shape, float if isinstance(value, float) else np.int64)
        bad[2, 3] = value
        maps = {"reference": None, "truth": np.zeros(scene.shape, bool), name: bad}
        with pytest.raises(ValueError) as err:
            optimize(scene, fitness="truth", population=4, generations=1, **maps)
        assert str(err.value) == (
            f"Invalid {name}. Should hold only 0 and 1 (or be bool). "
            f"Got: {value!r} at row 2, column 3"
        )

    @pytest.mark.parametrize(
        ("value", "message"),
        [
            (np.zeros((64, 80), complex), r"Invalid reference dtype\. .*Got: complex128"),
            (np.zeros((64, 80), object), r"Invalid reference dtype\. .*Got: object"),
            (np.zeros((64, 80, 1), bool), r"Invalid reference\. .*\(64, 80\).*\(64, 80, 1\)"),
            (np.full((64, 80), "1"), r"Invalid reference dtype\. .*Got: <U1"),
        ],
    )
    def test_contour_maps_of_other_types(self, scene, value, message):
        with pytest.raises(ValueError, match=message):
            optimize(scene, reference=value, population=4, generations=1)

    def test_numeric_0_1_maps_equal_bool_maps(self, scene):
        truth = submatrix_edges(scene, block=(4, 4), threshold=60.0)
        runs = [
            optimize(scene, fitness="truth", truth=t, configs=1, population=6, generations=2)
            for t in (truth, truth.astype(np.uint8), truth.astype(np.float32))
        ]
        assert runs[0].fitness > 0
        assert all(r.configs == runs[0].configs and r.fitness == runs[0].fitness for r in runs)

    def test_truth_is_checked_with_the_paper_fitness_too(self, scene):
        truth = np.full(scene.shape, 255, np.uint8)
        with pytest.raises(ValueError, match=r"^Invalid truth\. .*Got: 255"):
            optimize(scene, truth=truth, population=4, generations=1)

    @pytest.mark.parametrize("seed", [-1, -(2**70)])
    def test_negative_seed(self, scene, seed):
        with pytest.raises(ValueError) as err:
            optimize(scene, seed=seed, population=4, generations=1)
        assert str(err.value) == f"Invalid seed. Should be an integer >= 0. Got: {seed}"

    def test_huge_seed_is_a_seed(self, scene):
        a = optimize(scene, seed=2**200, configs=1, population=4, generations=2)
        b = optimize(scene, seed=2**200, configs=1, population=4, generations=2)
        assert a.configs == b.configs and a.seed == 2**200

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({"population": 2**63}, "Invalid population. Should be an integer in [2, 100000]."),
            ({"generations": 2**63}, "Invalid generations. Should be an integer in [1, 1000000]."),
            ({"configs": 2**63}, "Invalid configs. Should be an integer in [1, 100]."),
            ({"tournament": 2**63}, "Invalid tournament. Should be an integer in [1, 1000]."),
            ({"workers": 2**63}, "Invalid workers. Should be an integer in [1, 1024]."),
            ({"elite": 2**63}, "Invalid elite. Should be < population (4)."),
            (
                {"bounds": {"size": (2, 2**63)}},
                "Invalid bounds['size']. Should be integers in [1, 2147483647].",
            ),
            (
                {"bounds": {"threshold": (0, 1e300)}},
                "Invalid bounds['threshold']. Should be numbers in [0, 3.402823e+38].",
            ),
        ],
    )
    def test_overflow_sized_integers(self, scene, kwargs, message):
        # numpy's own errors (a cast, "Maximum allowed dimension exceeded") named nothing,
        # generations ran for ever and workers overflowed multiprocessing's C int.
        with pytest.raises(ValueError) as err:
            optimize(scene, **{"population": 4, "generations": 1, **kwargs})
        value = next(iter(kwargs.values()))
        if isinstance(value, dict):
            value = next(iter(value.values()))
        assert str(err.value) == f"{message} Got: {value!r}"

    def test_largest_block_sizes_are_searched(self, scene):
        # Tiles of 2**31 - 1 rows cover the image: the search runs, and the result holds.
        top = 2**31 - 1
        res = optimize(scene, bounds={"size": (top - 1, top)}, configs=2, population=6, seed=1)
        assert all(top - 1 <= v <= top for c in res.configs for v in (c.m, c.n))
        want = combined_edges(
            scene, [(scene.shape[0], scene.shape[1], c.threshold) for c in res.configs]
        )
        np.testing.assert_array_equal(combined_edges(scene, res.configs), want)

    @pytest.mark.parametrize("value", [float("nan"), "0.5", None, True, np.array([0.5])])
    def test_callable_fitness_must_return_a_number(self, scene, value):
        with pytest.raises(ValueError, match=r"^Invalid fitness\. The callable should return"):
            optimize(scene, fitness=lambda edges: value, population=4, generations=1)

    def test_load_configs_errors(self, tmp_path):
        bad = tmp_path / "bad.json"
        bad.write_text("{not json")
        with pytest.raises(ValueError, match="not JSON"):
            load_configs(bad)
        with pytest.raises(ValueError, match="'configs' list"):
            load_configs({"m": 3})
        with pytest.raises(ValueError, match="at least one"):
            load_configs({"configs": []})
        with pytest.raises(ValueError, match="threshold_mode"):
            load_configs({"configs": [[2, 3, 4.0]], "threshold_mode": "x"})
        with pytest.raises(FileNotFoundError):
            load_configs(tmp_path / "missing.json")


# ------------------------------------------------------------------------ CLI


def _main(argv, monkeypatch):
    # Only this subcommand's module is needed; the others may still be in progress.
    monkeypatch.setattr(cli, "COMMANDS", ["optimize"])
    return cli.main(argv)


@pytest.fixture
def files(tmp_path):
    img = _blobs((48, 64), seed=5)
    cv2.imwrite(str(tmp_path / "img.png"), img)
    truth = submatrix_edges(img, block=(4, 6), threshold=120.0)
    cv2.imwrite(str(tmp_path / "truth.png"), truth.astype(np.uint8) * 255)
    return tmp_path, img, truth


class TestCli:
    def test_workers_run_on_the_suites_executor(self, files, monkeypatch, capsys):
        # --workers 2 evaluates on benchmarks.running.executor.LocalExecutor (workers that die
        # with the parent), and finds what one process finds.
        from benchmarks.running import executor

        started = []
        real = executor.LocalExecutor.__init__

        def spy(self, *, workers=None):
            started.append(workers)
            real(self, workers=workers)

        monkeypatch.setattr(executor.LocalExecutor, "__init__", spy)
        tmp, _, _ = files
        best = {}
        for workers in ("1", "2"):
            out = tmp / f"out{workers}"
            argv = ["optimize", str(tmp / "img.png"), "--out", str(out), "--truth",
                    str(tmp / "truth.png"), "--population", "6", "--generations", "2",
                    "--workers", workers]  # fmt: skip
            assert _main(argv, monkeypatch) == 0
            best[workers] = json.loads((out / "best_configs.json").read_text())
        assert started == [1, 2]
        assert best["1"]["configs"] == best["2"]["configs"]
        assert best["1"]["fitness"] == best["2"]["fitness"]

    def test_end_to_end(self, files, monkeypatch, capsys):
        from baselines.csm_detector import load_preset

        tmp, img, truth = files
        out = tmp / "out"
        code = _main(
            [
                "optimize",
                str(tmp / "img.png"),
                "--out",
                str(out),
                "--truth",
                str(tmp / "truth.png"),
                "--configs",
                "2",
                "--population",
                "8",
                "--generations",
                "3",
                "--compare",
            ],
            monkeypatch,
        )
        assert code == 0
        for name in (
            "best_configs.json",
            "history.json",
            "convergence.png",
            "contours.png",
            "scores.json",
            "scores.png",
            "optimizers.json",
            "optimizers.png",
        ):
            assert (out / name).stat().st_size > 0, name
        best = json.loads((out / "best_configs.json").read_text())
        assert best["fitness_name"] == "truth" and best["evaluations"] == 24
        loaded = load_configs(out / "best_configs.json")
        assert len(loaded["configs"]) == 2
        assert load_preset(str(out / "best_configs.json")) == loaded
        scores = json.loads((out / "scores.json").read_text())
        edges = combined_edges(img, **loaded)
        assert scores["truth"] == pixel_scores(edges, truth)
        assert scores["reference"] == pixel_scores(edges, canny_reference(img))
        records = json.loads((out / "optimizers.json").read_text())["records"]
        assert {r["optimizer"] for r in records} == {"ga", "random", "de"}
        assert "best truth fitness" in capsys.readouterr().out

    def test_reference_path_and_paper_fitness(self, files, monkeypatch):
        tmp, img, truth = files
        out = tmp / "out2"
        code = _main(
            [
                "optimize",
                str(tmp / "img.png"),
                "--out",
                str(out),
                "--reference",
                str(tmp / "truth.png"),
                "--population",
                "6",
                "--generations",
                "2",
            ],
            monkeypatch,
        )
        assert code == 0
        best = json.loads((out / "best_configs.json").read_text())
        assert best["fitness_name"] == "paper" and len(best["configs"]) == 3
        scores = json.loads((out / "scores.json").read_text())
        edges = combined_edges(img, **load_configs(out / "best_configs.json"))
        assert scores["reference"] == pixel_scores(edges, truth)

    @pytest.mark.parametrize(
        ("extra", "message"),
        [
            (["--fitness", "truth"], "--fitness truth needs --truth"),
            (["--size-bounds", "9", "2"], "bounds['size']"),
            (["--population", "1"], "Invalid population"),
            (["--reference", "nope.png"], "no such file"),
        ],
    )
    def test_errors_are_one_line(self, files, monkeypatch, capsys, extra, message):
        tmp, _, _ = files
        code = _main(
            ["optimize", str(tmp / "img.png"), "--out", str(tmp / "o"), *extra], monkeypatch
        )
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2
        assert err[-1].startswith("csm-bench optimize: error:") and message in err[-1]
        assert "Traceback" not in "\n".join(err)

    def test_negative_seed_is_one_line(self, files, monkeypatch, capsys):
        tmp, _, _ = files
        argv = ["optimize", str(tmp / "img.png"), "--out", str(tmp / "o"), "--seed", "-1"]
        assert _main(argv, monkeypatch) == 2
        assert capsys.readouterr().err.splitlines() == [
            "csm-bench optimize: error: Invalid seed. Should be an integer >= 0. Got: -1"
        ]
        assert not (tmp / "o").exists()

    def test_every_seed_option_refuses_a_negative_seed(self, files, capsys):
        import argparse

        tmp, _, _ = files
        out = tmp / "never"
        required = {
            "optimize": ["optimize", str(tmp / "img.png")],
            "generate": ["generate", "--size", "16"],
        }
        parser = cli.build_parser()
        commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        with_seed = {n for n, p in commands.choices.items() if "--seed" in p._option_string_actions}
        assert with_seed == set(required)  # a new --seed option belongs in this test
        for name, argv in required.items():
            assert cli.main([*argv, "--out", str(out), "--seed", "-1"]) == 2
            err = capsys.readouterr().err.splitlines()
            assert len(err) == 1 and err[0].startswith(f"csm-bench {name}: error: Invalid ")
            assert "seed. Should be an integer >= 0. Got: " in err[0] and "-1" in err[0]
            assert not out.exists()

    def test_unreadable_image(self, tmp_path, monkeypatch, capsys):
        (tmp_path / "x.png").write_bytes(b"not an image")
        code = _main(
            ["optimize", str(tmp_path / "x.png"), "--out", str(tmp_path / "o")], monkeypatch
        )
        assert code == 2
        assert "Cannot read" in capsys.readouterr().err
        assert not (tmp_path / "o").exists()
