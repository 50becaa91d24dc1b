"""The compiled CSM kernel (csm._kernel) against the numpy reference, bit for bit."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from test_submatrix import BLOCK_LISTS, MODES, THRESHOLDS, UINT8_IMAGES

import csm
from csm import Config, PairDifferences, _kernel, _rowpass, combined_edges, combined_strength
from csm.configs import float32_threshold
from csm.fitness import ImageObjective, canny_reference
from csm.sums import squared_cutoff


def assert_same(image, configs, *, mode="raw", seams=False):
    """Both functions on both backends: the same arrays, dtypes and layouts."""
    for function in (combined_edges, combined_strength):
        compiled = function(image, configs, threshold_mode=mode, seams=seams, backend="numba")
        reference = function(image, configs, threshold_mode=mode, seams=seams, backend="numpy")
        assert compiled.dtype == reference.dtype and compiled.shape == reference.shape
        assert compiled.flags.c_contiguous
        np.testing.assert_array_equal(compiled, reference, err_msg=function.__name__)


class TestAgainstReference:
    @settings(max_examples=120, deadline=None)
    @given(
        img=UINT8_IMAGES, blocks=BLOCK_LISTS, threshold=THRESHOLDS, mode=MODES, seams=st.booleans()
    )
    def test_small_frames(self, img, blocks, threshold, mode, seams):
        assert_same(img, [Config(m, n, threshold) for m, n in blocks], mode=mode, seams=seams)

    @settings(max_examples=40, deadline=None)
    @given(
        shape=st.tuples(st.integers(1, 90), st.integers(1, 90)),
        seed=st.integers(0, 2**32 - 1),
        configs=st.lists(
            st.tuples(st.integers(1, 40), st.integers(1, 40), st.floats(0, 2000)),
            min_size=1,
            max_size=6,
        ),
        mode=MODES,
        seams=st.booleans(),
    )
    def test_larger_frames_and_thresholds(self, shape, seed, configs, mode, seams):
        # Flat areas next to full-range noise: tile sums from 0 to past 2**16, so both the
        # saturated uint16 sums (thresholds below 256) and the int32 sums are used.
        rng = np.random.default_rng(seed)
        img = rng.integers(0, 256, shape, dtype=np.uint8)
        img[: shape[0] // 3] = rng.integers(100, 104, dtype=np.uint8)
        assert_same(img, configs, mode=mode, seams=seams)

    @pytest.mark.parametrize("mode", ["raw", "rms"])
    @pytest.mark.parametrize("seams", [False, True])
    @pytest.mark.parametrize(
        "shape", [(1, 1), (1, 9), (9, 1), (2, 2), (1, 300), (300, 1), (37, 29), (64, 128)]
    )
    def test_edge_shapes(self, shape, mode, seams):
        # One row or column, tiles larger than the frame, partial last tiles, exact fits.
        img = np.random.default_rng(sum(shape)).integers(0, 256, shape, dtype=np.uint8)
        configs = [(16, 2, 60.0), (2, 16, 60.0), (500, 3, 90.0), (3, 500, 300.0), (5, 7, 0.0)]
        assert_same(img, configs, mode=mode, seams=seams)

    @pytest.mark.parametrize("mode", ["raw", "rms"])
    def test_thresholds_on_exact_distances(self, mode):
        # Steps of 3 and 4 give sums of 9 and 16 per pixel: thresholds landing exactly on
        # sqrt(S) (raw) or sqrt(S / L) (rms), and the floats either side of them.
        img = np.zeros((12, 12), np.uint8)
        img[:, 6:] = 3
        img[6:, :] += 4
        exact = [0.0, 3.0, 4.0, 5.0, 6.0, 8.0, math.sqrt(18), math.sqrt(32), math.sqrt(50)]
        thresholds = [np.nextafter(np.float32(t), np.float32(d)) for t in exact for d in (0, 99)]
        for threshold in exact + [float(t) for t in thresholds]:
            configs = [(2, 2, threshold), (4, 3, threshold), (3, 4, threshold)]
            assert_same(img, configs, mode=mode, seams=True)

    @pytest.mark.parametrize("threshold", [0.0, 1e-40, 255.0, 255.99, 256.0, 3.4e38, 1e300])
    def test_extreme_thresholds(self, threshold):
        img = np.random.default_rng(3).integers(0, 256, (40, 33), dtype=np.uint8)
        img[:20] = 0  # zero sums: a ratio of 0 / 0 is 0, not NaN
        for mode in ("raw", "rms"):
            assert_same(img, [(4, 4, threshold), (1, 7, threshold)], mode=mode)

    def test_many_configurations(self):
        img = np.random.default_rng(4).integers(0, 256, (61, 83), dtype=np.uint8)
        configs = [(m, n, 40.0 + 25 * m) for m in (1, 2, 3, 5, 8, 13) for n in (1, 4, 9)]
        for mode in ("raw", "rms"):
            assert_same(img, configs, mode=mode, seams=True)

    def test_int64_sums_of_tall_tiles(self):
        # 33026 squares of 255 exceed int32: tiles that tall are summed in int64.
        img = np.zeros((33026, 2), np.uint8)
        img[:, 1] = 255
        configs = [(40000, 2, 46000.0), (40000, 2, 47000.0)]  # sqrt(33026 * 65025) = 46341
        assert _kernel._exact_dtype(33026) == np.int64
        assert_same(img, configs)
        assert combined_edges(img, configs[:1], backend="numba")[:, 0].all()
        assert not combined_edges(img, configs[1:], backend="numba").any()
        assert_same(np.ascontiguousarray(img.T), [(2, 40000, 46000.0)])


POWERS = st.sampled_from([1, 2, 4, 8, 16, 32, 64, 128])


class TestRowPass:
    """The pass over the rows (csm._rowpass): vertical lines of every configuration,
    horizontal lines of power-of-two tile widths (levels of pairs) and of other widths
    up to 15 (sliding windows)."""

    @settings(max_examples=80, deadline=None)
    @given(
        shape=st.tuples(st.integers(1, 70), st.integers(1, 300)),
        seed=st.integers(0, 2**32 - 1),
        configs=st.lists(
            st.tuples(st.integers(1, 40), st.one_of(POWERS, st.integers(1, 40)), st.floats(0, 255)),
            min_size=1,
            max_size=6,
        ),
        mode=MODES,
        seams=st.booleans(),
    )
    def test_power_of_two_widths_and_their_mixes(self, shape, seed, configs, mode, seams):
        # Thresholds below 256 keep every raw cutoff under 65535: the row pass draws these.
        rng = np.random.default_rng(seed)
        img = rng.integers(0, 256, shape, dtype=np.uint8)
        img[:, : shape[1] // 2] //= 16  # low-contrast next to full range: sums either side
        assert_same(img, configs, mode=mode, seams=seams)

    @pytest.mark.parametrize("width", [1, 2, 3, 7, 8, 15, 16, 17, 100, 129, 255, 256, 257])
    def test_widths_around_the_levels(self, width):
        # Odd widths (no pairs of pixels read as words), partial last tiles at every level,
        # a tile exactly as wide as the frame and one wider.
        img = np.random.default_rng(width).integers(0, 256, (23, width), dtype=np.uint8)
        configs = [(2, 2, 50.0), (3, 16, 80.0), (5, 1, 30.0), (1, 64, 120.0), (4, 256, 200.0)]
        configs += [(2, 3, 70.0), (3, 6, 90.0), (1, 63, 150.0), (6, 65, 180.0)]
        for mode in ("raw", "rms"):
            for seams in (False, True):
                assert_same(img, configs, mode=mode, seams=seams)

    def test_configurations_are_routed(self):
        widths = [2, 16, 3, 1, 15]
        configs = tuple(Config(k + 1, n, 60.0) for k, n in enumerate(widths))
        plan = _kernel._row_plan(configs, 48, 70, "raw", squared_cutoff, float32_threshold)
        np.testing.assert_array_equal(plan.powers[0], [1, 4, 0])  # log2 of the powers of two
        np.testing.assert_array_equal(plan.others[0], [3, 15])  # summed along the rows too
        np.testing.assert_array_equal(plan.others[1], [3, 5])
        assert plan.wide_vertical == () and not plan.transposed
        np.testing.assert_array_equal(plan.vertical[4], widths)  # the tile widths (seams)
        # 16 columns and more (not a power of two), or wider than the frame, or needing
        # wide sums, or a third other width: every horizontal line through the
        # transposed frame, as its vertical lines (wide sums there by _edge_lines).
        extras = (Config(2, 17, 60.0), Config(2, 80, 60.0), Config(2, 4, 300.0))
        for extra in (*extras, Config(2, 5, 60.0)):
            plan = _kernel._row_plan(
                (*configs, extra), 48, 70, "raw", squared_cutoff, float32_threshold
            )
            assert plan.transposed
            assert plan.powers[0].size == plan.others[0].size == 0
            arrays, wide = _kernel._column_plan(
                (*configs, extra), 1, 70, "raw", squared_cutoff, float32_threshold
            )
            assert wide == ((extra,) if extra.threshold >= 256 else ())
            np.testing.assert_array_equal(
                arrays[4], [c.m for c in (*configs, extra) if c not in wide]
            )

    def test_band_sums_built_from_divisors(self):
        # Heights 16, 8, 4 from 2 (each from the largest smaller divisor), 6 from 3, an
        # equal height sharing its group; seven configurations: the last loop of four
        # ORs its last configuration again.
        configs = tuple(Config(m, 2, 40.0) for m in [16, 2, 8, 4, 2, 3, 6])
        plan = _kernel._row_plan(configs, 70, 45, "raw", squared_cutoff, float32_threshold)
        heights, sources, groups = plan.vertical[:3]
        np.testing.assert_array_equal(heights, [2, 3, 4, 6, 8, 16])
        np.testing.assert_array_equal(sources, [-1, -1, 0, 1, 2, 4])
        np.testing.assert_array_equal(groups, [5, 0, 4, 2, 0, 1, 3])
        img = np.random.default_rng(9).integers(0, 256, (70, 45), dtype=np.uint8)
        assert_same(img, [(m, 2 ** (k % 3), 40.0 + 9 * k) for k, m in enumerate(heights)])

    @pytest.mark.parametrize("width", [63, 64, 66, 130, 640])
    @pytest.mark.parametrize("height", [1, 33])
    @pytest.mark.parametrize("transposed", [False, True])
    @pytest.mark.parametrize("mode", ["raw", "rms"])
    def test_every_row_pass_path(self, width, height, transposed, mode):
        # Without a 1-column tile, even widths read pairs of pixels as words; a config
        # through the transposed frame makes the row pass OR into its lines (merge).
        # rms thresholds are scaled so that every cutoff stays below 65535 (t**2 * L).
        rng = np.random.default_rng(width * 100 + height)
        img = rng.integers(0, 256, (height, width), dtype=np.uint8)
        img[:, ::7] //= 8
        for widths in ([2, 16, 4, 8, 32, 3, 12], [1, 2, 16, 5]):
            configs = [(1 + k % 5, n, 40.0 + 17 * k) for k, n in enumerate(widths)]
            if transposed:
                configs.append((3, 100, 90.0))
            if mode == "rms":
                configs = [
                    (m, n, t / math.sqrt(max(m, n, 100 if transposed else 1)))
                    for m, n, t in configs
                ]
            plan = _kernel._row_plan(
                tuple(map(Config.coerce, configs)),
                height,
                width,
                mode,
                squared_cutoff,
                float32_threshold,
            )
            assert not plan.wide_vertical
            assert plan.transposed == transposed
            for seams in (False, True):
                assert_same(img, configs, mode=mode, seams=seams)

    def test_the_benchmarks_configurations_on_the_bench_frame(self):
        from benchmarks.checks.timing import bench_frame

        frame = bench_frame("640x480", "noise10")
        for configs in ([(16, 2, 60.0), (2, 16, 60.0)], [(2, 3, 187.8), (3, 2, 187.8)]):
            plan = _kernel._row_plan(
                tuple(map(Config.coerce, configs)),
                480,
                640,
                "raw",
                squared_cutoff,
                float32_threshold,
            )
            assert not (plan.wide_vertical or plan.transposed)
            for seams in (False, True):
                assert_same(frame, configs, seams=seams)

    def test_the_default_preset_on_the_bench_frames(self):
        # 29 x 32 + 32 x 29: 29 columns take the transposed frame, where two band
        # heights of roots share a loop (both directions), as do the frame's.
        from baselines.csm_detector import load_preset
        from benchmarks.checks.timing import FRAMES, bench_frame

        preset = load_preset("paper-ga")
        configs = tuple(preset["configs"])
        plan = _kernel._row_plan(configs, 480, 640, "raw", squared_cutoff, float32_threshold)
        assert plan.transposed and not plan.wide_vertical
        np.testing.assert_array_equal(plan.vertical[1], [-1, -1])  # both from the rows
        for frame in FRAMES:
            image = bench_frame("640x480", frame)
            for seams in (False, True):
                assert_same(image, configs, mode=preset["threshold_mode"], seams=seams)

    @pytest.mark.parametrize(
        "extra, vertical, horizontal",
        [
            ((16, 1, 100.0), True, False),  # rms: 100**2 * 16 rows needs wide sums, * 1 not
            ((1, 65, 20.0), False, True),  # 65 columns, not a power of two
            ((4, 4, 256.0), True, True),  # then every configuration goes transposed
        ],
    )
    def test_the_transposed_pass_takes_what_the_row_pass_cannot(self, extra, vertical, horizontal):
        img = np.random.default_rng(11).integers(0, 256, (40, 70), dtype=np.uint8)
        configs = [(16, 2, 30.0), (2, 16, 30.0), extra]
        plan = _kernel._row_plan(
            tuple(map(Config.coerce, configs)), 40, 70, "rms", squared_cutoff, float32_threshold
        )
        assert plan.wide_vertical == ((Config.coerce(extra),) if vertical else ())
        assert plan.transposed == horizontal
        for seams in (False, True):
            assert_same(img, configs, mode="rms", seams=seams)


class TestRmsCutoff:
    @pytest.mark.parametrize("length", [1, 2, 3, 7, 16, 100])
    def test_decides_as_the_float_distance(self, length):
        sums = np.arange(0, 255**2 * length + 1, max(1, length // 3))
        distances = (np.sqrt(sums.astype(np.float64)) / np.sqrt(length)).astype(np.float32)
        for threshold in map(np.float32, [0.0, 1.0, 3.5, 60.0, 254.9, 255.0]):
            cutoff = _kernel._rms_cutoff(threshold, length)
            np.testing.assert_array_equal(sums > cutoff, distances > threshold)


class TestBackends:
    def test_auto_takes_the_kernel_for_uint8_only(self, monkeypatch):
        img = np.random.default_rng(5).integers(0, 256, (20, 30), dtype=np.uint8)
        calls = []
        monkeypatch.setattr(_kernel, "combined_edges", lambda *a, **k: calls.append(1))
        combined_edges(img, [(4, 4, 50.0)])
        combined_edges(img[:, :, None], [(4, 4, 50.0)])
        assert len(calls) == 2
        combined_edges(np.dstack([img] * 3), [(4, 4, 50.0)])  # RGB: float gray, numpy
        combined_edges(img / 255.0, [(4, 4, 50.0)])
        combined_edges(img, [(4, 4, 50.0)], differences=PairDifferences(img))
        combined_edges(img, [(4, 4, 50.0)], backend="numpy")
        assert len(calls) == 2

    @pytest.mark.parametrize(
        ("kind", "backend", "compiled", "kernel"),
        [
            ("uint8", "auto", True, True),
            ("uint8", "numba", True, True),
            ("uint8", "numpy", True, False),
            ("uint8", "auto", False, False),  # NUMBA_DISABLE_JIT=1
            ("float", "auto", True, False),
            ("rgb", "auto", True, False),  # its gray levels are floats
        ],
    )
    def test_the_fitness_takes_the_kernel_for_uint8_maps(
        self, monkeypatch, kind, backend, compiled, kernel
    ):
        # csm.fitness.ImageObjective computes contour maps where combined_edges would.
        scene = np.random.default_rng(7).integers(0, 256, (64, 80), dtype=np.uint8)
        img = {"uint8": scene, "float": scene / 255.0, "rgb": np.dstack([scene] * 3)}[kind]
        calls = []
        real = _kernel.combined_edges

        def spy(*args, **kwargs):
            calls.append(args[0].shape)
            return real(*args, **kwargs)

        monkeypatch.setattr(_kernel, "combined_edges", spy)
        monkeypatch.setattr(_kernel, "COMPILED", compiled)
        ref = canny_reference(img)
        obj = ImageObjective(
            img, kind="paper", target=ref, threshold_mode="raw", seams=True, backend=backend
        )
        configs = [(3, 5, 90.0), (5, 3, 90.0)]
        expected = combined_edges(img, configs, seams=True, backend="numpy")
        np.testing.assert_array_equal(obj.edges(configs), expected)
        assert calls == ([scene.shape] if kernel else [])

    def test_rgb_and_float_agree_across_backends(self):
        rgb = np.random.default_rng(6).integers(0, 256, (16, 18, 3), dtype=np.uint8)
        for image in (rgb, rgb / 255.0):
            np.testing.assert_array_equal(
                combined_edges(image, [(4, 2, 30.0)]),
                combined_edges(image, [(4, 2, 30.0)], backend="numpy"),
            )

    @pytest.mark.parametrize("backend", ["cython", None, "NUMBA"])
    def test_unknown_backend(self, backend):
        with pytest.raises(ValueError, match=r"Invalid backend\. .*Got: "):
            combined_edges(np.zeros((4, 4), np.uint8), [(2, 2, 1.0)], backend=backend)

    def test_numba_refuses_what_it_cannot_compute(self):
        img = np.zeros((4, 4), np.uint8)
        with pytest.raises(ValueError, match="backend 'numba'.*float64"):
            combined_strength(img / 255.0, [(2, 2, 1.0)], backend="numba")
        with pytest.raises(ValueError, match="backend 'numba'.*differences=given"):
            combined_edges(img, [(2, 2, 1.0)], backend="numba", differences=PairDifferences(img))

    def test_inputs_are_checked_on_the_compiled_path(self):
        img = np.zeros((4, 4), np.uint8)
        with pytest.raises(ValueError, match="threshold_mode"):
            combined_edges(img, [(2, 2, 1.0)], threshold_mode="mean", backend="numba")
        with pytest.raises(ValueError, match="at least one"):
            combined_strength(img, [], backend="numba")
        with pytest.raises(ValueError, match="empty"):
            combined_edges(np.zeros((0, 4), np.uint8), [(2, 2, 1.0)], backend="numba")

    def test_numpy_path_when_numba_does_not_compile(self, monkeypatch):
        img = np.random.default_rng(7).integers(0, 256, (12, 14), dtype=np.uint8)
        expected = combined_edges(img, [(4, 2, 30.0)], backend="numpy")
        monkeypatch.setattr(_kernel, "COMPILED", False)
        monkeypatch.setattr(_kernel, "combined_edges", lambda *a, **k: pytest.fail("kernel"))
        np.testing.assert_array_equal(combined_edges(img, [(4, 2, 30.0)]), expected)
        with pytest.raises(ValueError, match=r"backend 'numba'.*NUMBA_DISABLE_JIT=1"):
            combined_edges(img, [(4, 2, 30.0)], backend="numba")

    def test_numba_disable_jit(self):
        # numba's debugging switch used to end every uint8 call in "NotImplementedError:
        # <intrinsic add_saturated> is not usable in pure-python".
        code = (
            "import numpy as np, csm; from csm import _kernel; assert not _kernel.COMPILED; "
            "img = np.arange(64, dtype=np.uint8).reshape(8, 8) * 3; "
            "print(int(csm.combined_edges(img, [(2, 2, 5.0)]).sum()))"
        )
        env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
        done = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
        )
        assert done.returncode == 0, done.stderr
        img = np.arange(64, dtype=np.uint8).reshape(8, 8) * 3
        assert int(done.stdout) == int(combined_edges(img, [(2, 2, 5.0)], backend="numpy").sum())

    def test_kernel_is_cached_on_disk(self):
        # cache=True: a fresh process loads the machine code instead of compiling it.
        import numba

        from csm import _jit

        dispatchers = [
            f
            for module in (_jit, _kernel, _rowpass)
            for f in vars(module).values()
            if isinstance(f, numba.core.registry.CPUDispatcher)
        ]
        assert len(dispatchers) >= 12
        for function in dispatchers:
            assert type(function._cache).__name__ == "FunctionCache", function

    def test_public_names(self):
        assert csm.BACKENDS == ("auto", "numba", "numpy")


@settings(max_examples=30, deadline=None)
@given(img=arrays(np.uint8, st.tuples(st.integers(2, 30), st.integers(2, 30))))
def test_strength_above_one_is_edges(img):
    configs = [(3, 2, 40.0), (2, 3, 40.0)]
    np.testing.assert_array_equal(combined_strength(img, configs) > 1, combined_edges(img, configs))
