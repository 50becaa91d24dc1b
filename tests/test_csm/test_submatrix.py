"""Tests of the submatrix method (SM) and the combined submatrix method (CSM)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import csm
from csm import (
    Config,
    PairDifferences,
    combined_edges,
    combined_strength,
    submatrix_edges,
    submatrix_strength,
)

# Shared with tests/test_csm/test_kernel.py, which runs them on both backends of combined_edges.
UINT8_IMAGES = arrays(np.uint8, st.tuples(st.integers(1, 14), st.integers(1, 14)))
BLOCK_LISTS = st.lists(st.tuples(st.integers(1, 16), st.integers(1, 16)), min_size=1, max_size=4)
THRESHOLDS = st.one_of(st.floats(0, 600), st.integers(0, 600).map(float))
MODES = st.sampled_from(["raw", "rms"])


def brute_force_strength(f, m, n, mode="raw", seams=False):
    """The paper's rule with explicit loops over tiles and pairs, from the paper's text."""
    f = np.asarray(f, dtype=np.float64)
    height, width = f.shape
    out = np.zeros((height, width))
    for r0 in range(0, height, m):
        r1 = min(r0 + m, height)
        for c0 in range(0, width, n):
            c1 = min(c0 + n, width)
            last_row = r1 if (seams and r1 < height) else r1 - 1
            for i in range(r0, last_row):
                d = math.sqrt(sum((f[i + 1, j] - f[i, j]) ** 2 for j in range(c0, c1)))
                if mode == "rms":
                    d /= math.sqrt(c1 - c0)
                for j in range(c0, c1):
                    out[i, j] = max(out[i, j], d)
            last_col = c1 if (seams and c1 < width) else c1 - 1
            for j in range(c0, last_col):
                d = math.sqrt(sum((f[i, j + 1] - f[i, j]) ** 2 for i in range(r0, r1)))
                if mode == "rms":
                    d /= math.sqrt(r1 - r0)
                for i in range(r0, r1):
                    out[i, j] = max(out[i, j], d)
    return out


class TestKnownValues:
    def test_step_inside_a_tile_draws_one_row(self):
        img = np.zeros((8, 8), dtype=np.uint8)
        img[2:] = 10  # step between rows 1 and 2, inside the tile rows [0, 4)
        strength = submatrix_strength(img, block=(4, 4))
        expected = np.zeros((8, 8), np.float32)
        expected[1, :] = 20.0  # sqrt(4 * 10**2) in both tile columns
        np.testing.assert_array_equal(strength, expected)
        edges = submatrix_edges(img, block=(4, 4), threshold=15)
        np.testing.assert_array_equal(edges, expected > 0)

    def test_threshold_is_strict(self):
        img = np.zeros((8, 8), dtype=np.uint8)
        img[2:] = 10
        assert not submatrix_edges(img, block=(4, 4), threshold=20).any()
        assert submatrix_edges(img, block=(4, 4), threshold=19.999).sum() == 8

    def test_vertical_step_draws_one_column_across_the_tile_rows(self):
        img = np.zeros((6, 6), dtype=np.uint8)
        img[:, 4:] = 30  # step between columns 3 and 4, inside tile columns [3, 6)
        strength = submatrix_strength(img, block=(3, 3))
        expected = np.zeros((6, 6), np.float32)
        expected[:, 3] = np.float32(math.sqrt(3 * 30**2))
        np.testing.assert_array_equal(strength, expected)

    def test_step_on_tile_border_missed_without_seams_found_with_seams(self):
        img = np.zeros((8, 8), dtype=np.uint8)
        img[4:] = 10  # pair (3, 4) straddles the tiles [0, 4) and [4, 8)
        assert not submatrix_edges(img, block=(4, 4), threshold=1).any()
        edges = submatrix_edges(img, block=(4, 4), threshold=1, seams=True)
        expected = np.zeros((8, 8), bool)
        expected[3, :] = True  # drawn on the upper row, in the upper tile's span
        np.testing.assert_array_equal(edges, expected)

    def test_line_spans_only_its_tile(self):
        img = np.zeros((4, 8), dtype=np.uint8)
        img[2:, 0] = 100  # change only in column 0: only the first tile column sees it
        strength = submatrix_strength(img, block=(4, 4))
        assert np.all(strength[1, 1:4] == 100) and np.all(strength[:, 4:] == 0)
        # column pair (0, 1) over the tile's rows: sqrt(2 * 100**2), drawn on column 0
        np.testing.assert_allclose(strength[:, 0], [math.sqrt(2e4)] * 4, rtol=1e-6)

    def test_partial_tiles(self):
        img = np.zeros((5, 5), dtype=np.uint8)
        img[4, :] = 6  # the last tile row holds row 4 only: no pair inside it
        assert not submatrix_strength(img, block=(2, 2)).any()
        # with seams the pair (3, 4) is examined; tile columns are [0,2), [2,4), [4,5)
        s = submatrix_strength(img, block=(2, 2), seams=True)
        np.testing.assert_allclose(s[3], [math.sqrt(72)] * 4 + [6.0], rtol=1e-6)

    def test_rms_mode_divides_by_sqrt_of_vector_length(self):
        img = np.zeros((4, 6), dtype=np.uint8)
        img[2:] = 10
        raw = submatrix_strength(img, block=(4, 4))
        rms = submatrix_strength(img, block=(4, 4), threshold_mode="rms")
        np.testing.assert_allclose(
            raw[1], [20, 20, 20, 20, math.sqrt(200), math.sqrt(200)], rtol=1e-6
        )
        np.testing.assert_allclose(rms[1], [10.0] * 6, rtol=1e-6)

    def test_overlapping_lines_keep_the_maximum(self):
        img = np.zeros((4, 4), dtype=np.uint8)
        img[1:, 1:] = 8
        s = submatrix_strength(img, block=(4, 4))
        # row pair (0, 1): sqrt(3 * 64); column pair (0, 1): sqrt(3 * 64); pixel (0, 0) has both
        assert s[0, 0] == np.float32(math.sqrt(192))

    def test_flat_image_gives_no_lines(self):
        assert not submatrix_strength(np.full((9, 7), 77, np.uint8), block=(3, 2)).any()

    def test_one_pixel_image(self):
        s = submatrix_strength(np.zeros((1, 1), np.uint8), block=(4, 4))
        assert s.shape == (1, 1) and s.dtype == np.float32 and s[0, 0] == 0


class TestAgainstBruteForce:
    @settings(max_examples=150, deadline=None)
    @given(
        img=arrays(np.uint8, st.tuples(st.integers(1, 13), st.integers(1, 13))),
        m=st.integers(1, 15),
        n=st.integers(1, 15),
        mode=st.sampled_from(["raw", "rms"]),
        seams=st.booleans(),
    )
    def test_matches_loops(self, img, m, n, mode, seams):
        got = submatrix_strength(img, block=(m, n), threshold_mode=mode, seams=seams)
        want = brute_force_strength(img, m, n, mode, seams)
        np.testing.assert_allclose(got, want.astype(np.float32), rtol=1e-6, atol=1e-5)

    @settings(max_examples=60, deadline=None)
    @given(
        img=arrays(
            np.float64, st.tuples(st.integers(1, 10), st.integers(1, 10)), elements=st.floats(0, 1)
        ),
        m=st.integers(1, 6),
        n=st.integers(1, 6),
        threshold=st.floats(0, 400),
    )
    def test_edges_equal_strength_above_threshold(self, img, m, n, threshold):
        edges = submatrix_edges(img, block=(m, n), threshold=threshold)
        assert edges.dtype == bool and edges.shape == img.shape
        np.testing.assert_array_equal(edges, submatrix_strength(img, block=(m, n)) > threshold)

    @pytest.mark.parametrize("backend", ["numba", "numpy"])
    @settings(max_examples=150, deadline=None)
    @given(
        img=UINT8_IMAGES, blocks=BLOCK_LISTS, threshold=THRESHOLDS, mode=MODES, seams=st.booleans()
    )
    def test_uint8_combined_edges_equal_strength_above_threshold(
        self, img, blocks, threshold, mode, seams, backend
    ):
        # The uint8 path compares squared sums and reuses sums of dividing tiles: its
        # decisions must be those of the strength maps, threshold exactly on a distance
        # included (integer thresholds hit sqrt of integer sums, e.g. 5 = sqrt(25)).
        configs = [Config(m, n, threshold) for m, n in blocks]
        want = np.zeros(img.shape, bool)
        for m, n in blocks:
            strength = submatrix_strength(img, block=(m, n), threshold_mode=mode, seams=seams)
            want |= strength > threshold
        got = combined_edges(img, configs, threshold_mode=mode, seams=seams, backend=backend)
        np.testing.assert_array_equal(got, want)

    @settings(max_examples=60, deadline=None)
    @given(
        img=arrays(np.uint8, st.tuples(st.integers(2, 12), st.integers(2, 12))),
        m=st.integers(1, 13),
        n=st.integers(1, 13),
        mode=st.sampled_from(["raw", "rms"]),
        seams=st.booleans(),
    )
    def test_prefix_sums_give_the_same_distances(self, img, m, n, mode, seams):
        plain = PairDifferences(img).tile_distances((m, n), threshold_mode=mode, seams=seams)
        prefix = PairDifferences(img, prefix_sums=True).tile_distances(
            (m, n), threshold_mode=mode, seams=seams
        )
        for a, b in zip(plain, prefix):
            np.testing.assert_array_equal(a, b)


class TestSaturatedSums:
    """uint8 images and thresholds below 256 sum squares in uint16 with saturation."""

    @pytest.mark.parametrize("seams", [False, True])
    def test_large_image_matches_strength_at_every_threshold(self, seams):
        img = np.random.default_rng(5).integers(0, 256, (101, 94), dtype=np.uint8)
        img[40:60, 30:] = 0  # flat areas next to noise: sums from 0 to past 2**16
        blocks = [(16, 2), (2, 16), (6, 12), (12, 5), (7, 3), (1, 9), (4, 1)]
        diffs = PairDifferences(img)
        for threshold in [0.0, 1.0, 60.0, 181.5, 255.0, 255.99, 256.0, 300.0]:
            configs = [Config(m, n, threshold) for m, n in blocks]
            want = np.zeros(img.shape, bool)
            for m, n in blocks:
                want |= diffs.strength((m, n), seams=seams) > np.float32(threshold)
            got = combined_edges(img, configs, seams=seams)
            np.testing.assert_array_equal(got, want, err_msg=f"threshold={threshold}")

    def test_sums_past_uint16_still_count(self):
        # Two steps of 255 in one 2-pixel row vector: 2 * 65025 > 65535 saturates, and
        # every threshold below 256 must still draw the line.
        img = np.zeros((4, 2), np.uint8)
        img[2:] = 255
        for threshold in [0.0, 255.0, 255.99]:
            edges = combined_edges(img, [(4, 2, threshold)])
            np.testing.assert_array_equal(edges[1], [True, True])
        # sqrt(2 * 65025) = 360.6: drawn at 360, not at 361 (the float32 path).
        assert combined_edges(img, [(4, 2, 360.0)])[1].all()
        assert not combined_edges(img, [(4, 2, 361.0)]).any()

    def test_squares_are_exact_uint16(self):
        img = np.array([[0, 255, 74], [255, 0, 255]], np.uint8)
        diffs = PairDifferences(img)
        assert diffs.rows.dtype == np.uint16 and diffs.cols.dtype == np.uint16
        np.testing.assert_array_equal(diffs.rows, [[65025, 65025, 181**2]])
        np.testing.assert_array_equal(diffs.cols, [[65025, 181**2], [65025, 65025]])

    def test_no_lines_give_an_empty_map(self):
        edges = PairDifferences(np.zeros((5, 7), np.uint8)).lines_to_edges([])
        assert edges.shape == (5, 7) and edges.dtype == bool and not edges.any()

    def test_mixed_sizes_share_lines_of_dividing_tiles(self):
        # (8, 2) lines are merged into the (2, ...) tiles they contain before spreading:
        # the union must equal the per-config maps ORed, with partial last tiles.
        img = np.random.default_rng(6).integers(0, 256, (37, 29), dtype=np.uint8)
        configs = [(8, 2, 90.0), (2, 8, 90.0), (4, 4, 150.0), (2, 2, 200.0)]
        want = np.zeros(img.shape, bool)
        for m, n, t in configs:
            want |= submatrix_edges(img, block=(m, n), threshold=t)
        np.testing.assert_array_equal(combined_edges(img, configs), want)


class TestLineSpreading:
    """lines_to_edges: tile lines of any sizes spread over their tiles and ORed."""

    @staticmethod
    def loop_edges(shape, lines):
        height, width = shape
        want = np.zeros(shape, bool)
        for m, n, horizontal, vertical in lines:
            for k, i in zip(*np.nonzero(horizontal)):  # row pair (i, i + 1), tile column k
                want[i, k * n : (k + 1) * n] = True
            for k, j in zip(*np.nonzero(vertical)):  # column pair (j, j + 1), tile row k
                want[k * m : (k + 1) * m, j] = True
        return want

    @staticmethod
    def random_lines(shape, blocks, seed):
        height, width = shape
        rng = np.random.default_rng(seed)
        return [
            (
                m,
                n,
                rng.random((-(-width // n), height - 1)) < 0.1,
                rng.random((-(-height // m), width - 1)) < 0.1,
            )
            for m, n in blocks
        ]

    @pytest.mark.parametrize("shape", [(37, 29), (32, 48), (9, 17), (2, 2)])
    @pytest.mark.parametrize("size", [1, 2, 3, 4, 5, 6, 7, 8, 9, 16])
    def test_one_size_matches_loops(self, shape, size):
        # Sizes 2, 4 and 8 take the byte-replicating spread, 1 a plain transpose, the
        # others a repeat; partial last tiles where the size does not divide the shape.
        lines = self.random_lines(shape, [(size, size)], seed=size)
        got = PairDifferences(np.zeros(shape, np.uint8)).lines_to_edges(lines)
        np.testing.assert_array_equal(got, self.loop_edges(shape, lines))

    @pytest.mark.parametrize("shape", [(37, 29), (32, 48), (9, 17)])
    @pytest.mark.parametrize(
        "blocks",
        [
            [(16, 2), (2, 16)],  # the bench's pair: 16 merged into 2 both ways
            [(8, 4), (4, 8), (2, 2), (16, 16)],  # chains of divisors
            [(3, 6), (6, 3), (9, 9), (5, 7)],  # merged and left-over sizes together
            [(1, 2), (2, 1), (4, 4)],  # everything merged into size 1
        ],
    )
    def test_mixed_sizes_match_loops(self, shape, blocks):
        lines = self.random_lines(shape, blocks, seed=len(blocks) * shape[0])
        got = PairDifferences(np.zeros(shape, np.uint8)).lines_to_edges(lines)
        np.testing.assert_array_equal(got, self.loop_edges(shape, lines))

    def test_leaves_the_tile_arrays_alone(self):
        rng = np.random.default_rng(7)
        lines = [
            (m, n, rng.random((-(-20 // n), 14)) < 0.3, rng.random((-(-15 // m), 19)) < 0.3)
            for m, n in [(8, 2), (4, 4), (2, 8), (2, 2)]
        ]
        before = [(h.copy(), v.copy()) for _, _, h, v in lines]
        PairDifferences(np.zeros((15, 20), np.uint8)).lines_to_edges(lines)
        for (_, _, h, v), (h0, v0) in zip(lines, before):
            np.testing.assert_array_equal(h, h0)
            np.testing.assert_array_equal(v, v0)

    def test_writes_into_out(self):
        img = np.random.default_rng(8).integers(0, 256, (24, 18), dtype=np.uint8)
        diffs = PairDifferences(img)
        lines = [(4, 2, *(d > 40 for d in diffs.tile_distances((4, 2))))]
        for out in (np.ones((24, 18), bool), np.ones((24, 36), bool)[:, ::2]):
            assert diffs.lines_to_edges(lines, out=out) is out  # contiguous or not
            np.testing.assert_array_equal(out, self.loop_edges((24, 18), lines))


class TestOneShotDifferences:
    """combined_edges without ``differences`` computes and frees one direction at a time."""

    def test_equals_kept_differences(self):
        img = np.random.default_rng(9).integers(0, 256, (53, 61), dtype=np.uint8)
        kept = PairDifferences(img)
        rows, cols = kept.rows.copy(), kept.cols.copy()
        for threshold in [30.0, 255.5, 400.0]:  # saturated and float32 sums
            for mode in ["raw", "rms"]:
                configs = [(16, 2, threshold), (2, 16, threshold), (8, 4, threshold), (5, 3, 9.0)]
                one_shot = combined_edges(img, configs, threshold_mode=mode)
                shared = combined_edges(img, configs, threshold_mode=mode, differences=kept)
                np.testing.assert_array_equal(one_shot, shared)
        # A PairDifferences the caller holds keeps its squares through every call.
        np.testing.assert_array_equal(kept.rows, rows)
        np.testing.assert_array_equal(kept.cols, cols)


class TestSquaredCutoff:
    def test_matches_square_roots_of_every_integer(self):
        from csm.sums import squared_cutoff

        sums = np.arange(0, 300_000, dtype=np.float64)
        roots = np.sqrt(sums).astype(np.float32)
        rng = np.random.default_rng(0)
        thresholds = [0.0, 1.0, 5.0, 20.0, math.sqrt(2), 1e-30, 547.7]
        thresholds += list(rng.uniform(0, 547, 500))
        for t in thresholds:
            t32 = np.float32(t)
            np.testing.assert_array_equal(sums > squared_cutoff(t32), roots > t32, err_msg=str(t))

    def test_huge_threshold(self):
        from csm.configs import float32_threshold
        from csm.sums import squared_cutoff

        assert squared_cutoff(float32_threshold(1e300)) > 2**62


class TestInputs:
    def test_uint16_is_scaled_to_255(self):
        img8 = np.zeros((4, 4), np.uint8)
        img8[2:] = 255
        img16 = img8.astype(np.uint16) * 257
        np.testing.assert_allclose(
            submatrix_strength(img16, block=(4, 4)),
            submatrix_strength(img8, block=(4, 4)),
            rtol=1e-6,
        )

    def test_float_is_scaled_from_unit_range(self):
        img = np.zeros((4, 4))
        img[2:] = 0.5
        assert submatrix_strength(img, block=(4, 4))[1, 0] == pytest.approx(math.sqrt(4 * 127.5**2))

    def test_rgb_uses_bt601_weights(self):
        rgb = np.zeros((4, 4, 3), np.uint8)
        rgb[2:] = (100, 50, 200)
        gray = 0.299 * 100 + 0.587 * 50 + 0.114 * 200
        assert submatrix_strength(rgb, block=(4, 1))[1, 0] == pytest.approx(gray, rel=1e-6)

    def test_rgba_drops_alpha(self):
        rgb = np.random.default_rng(0).integers(0, 256, (6, 6, 3), dtype=np.uint8)
        rgba = np.dstack([rgb, np.full((6, 6), 7, np.uint8)])
        np.testing.assert_array_equal(
            submatrix_strength(rgba, block=(3, 3)), submatrix_strength(rgb, block=(3, 3))
        )

    @pytest.mark.parametrize(
        "image, match",
        [
            (np.zeros((0, 4)), "empty"),
            (np.zeros(5), "1-D"),
            (np.zeros((2, 2, 3, 1)), "4-D"),
            (np.array([[0.0, np.nan]]), "NaN or inf"),
            (np.array([[0.0, np.inf]]), "NaN or inf"),
            (np.zeros((3, 3, 2)), "channels"),
            (np.zeros((3, 3), np.int32), "dtype"),
        ],
    )
    def test_bad_images(self, image, match):
        with pytest.raises(ValueError, match=match):
            submatrix_strength(image, block=(2, 2))

    @pytest.mark.parametrize(
        "block", [(0, 2), (2, -1), (2.0, 2), (2, 1.5), (True, 2), 3, (1, 2, 3), "ab"]
    )
    def test_bad_blocks(self, block):
        with pytest.raises(ValueError, match="Invalid block"):
            submatrix_strength(np.zeros((4, 4), np.uint8), block=block)

    def test_bad_block_message_carries_value(self):
        with pytest.raises(ValueError, match=r"Got: 0"):
            submatrix_edges(np.zeros((4, 4), np.uint8), block=(0, 2), threshold=1)

    @pytest.mark.parametrize("threshold", [-1, -0.01, float("nan"), "5", None, True])
    def test_bad_thresholds(self, threshold):
        with pytest.raises(ValueError, match="Invalid threshold"):
            submatrix_edges(np.zeros((4, 4), np.uint8), block=(2, 2), threshold=threshold)

    def test_unknown_mode(self):
        with pytest.raises(ValueError, match="threshold_mode.*'mean'"):
            submatrix_strength(np.zeros((4, 4), np.uint8), block=(2, 2), threshold_mode="mean")

    def test_numpy_integer_block_accepted(self):
        s = submatrix_strength(np.zeros((4, 4), np.uint8), block=(np.int64(2), np.int32(2)))
        assert s.shape == (4, 4)


class TestCombined:
    def test_union_of_configs(self):
        rng = np.random.default_rng(1)
        img = rng.integers(0, 256, (20, 17), dtype=np.uint8)
        configs = [(5, 2, 150.0), (2, 5, 120.0), (3, 3, 200.0)]
        want = np.zeros(img.shape, bool)
        for m, n, t in configs:
            want |= submatrix_edges(img, block=(m, n), threshold=t)
        np.testing.assert_array_equal(combined_edges(img, configs), want)
        np.testing.assert_array_equal(combined_edges(img, [Config(*c) for c in configs]), want)

    def test_known_union(self):
        img = np.zeros((6, 6), dtype=np.uint8)
        img[3:, 3:] = 200
        edges = combined_edges(img, [(6, 2, 100), (2, 6, 100)])
        want = np.zeros((6, 6), bool)
        want[:, 2] = True  # (6, 2): column pair (2, 3) over all rows
        want[2, :] = True  # (2, 6): row pair (2, 3) across all columns
        want[2, 0:2] = True
        np.testing.assert_array_equal(edges, want)

    def test_combined_strength_matches_edges(self):
        rng = np.random.default_rng(2)
        img = rng.integers(0, 256, (16, 16), dtype=np.uint8)
        configs = [(4, 2, 90.0), (2, 4, 110.0)]
        np.testing.assert_array_equal(
            combined_strength(img, configs) > 1, combined_edges(img, configs)
        )

    def test_shared_differences_give_same_result(self):
        img = np.random.default_rng(3).random((12, 9))
        diffs = PairDifferences(img)
        configs = [(3, 2, 20.0)]
        np.testing.assert_array_equal(
            combined_edges(img, configs, differences=diffs), combined_edges(img, configs)
        )

    def test_config_accepts_mappings_and_rejects_bad(self):
        assert Config.coerce({"m": 2, "n": 3, "threshold": 4}) == Config(2, 3, 4.0)
        with pytest.raises(ValueError, match="unknown keys"):
            Config.coerce({"m": 2, "n": 3, "threshold": 4, "x": 1})
        with pytest.raises(ValueError, match="Invalid config"):
            Config.coerce((2, 3))
        with pytest.raises(ValueError, match="at least one"):
            combined_edges(np.zeros((4, 4), np.uint8), [])

    @pytest.mark.parametrize(
        "good, bad",
        [
            ((1, 2, 60), (True, 2, 60)),
            ((2, 1, 5.0), (2, np.True_, 5.0)),
            ((2, 3, 0), (2, 3, False)),
        ],
    )
    def test_triples_are_checked_by_type_not_only_value(self, good, bad):
        # Triples are cached (Config.coerce): True == 1 must not pass as a cached 1.
        assert Config.coerce(good) == Config(*good)
        with pytest.raises(ValueError, match="Got: (np\\.)?(True|False)"):
            Config.coerce(bad)
        with pytest.raises(ValueError, match="Invalid block m"):
            Config.coerce(([1], 2, 3))  # unhashable: checked without the cache

    def test_coerced_triples_are_equal_frozen_configs(self):
        first, again = Config.coerce((4, 2, 30)), Config.coerce((4, 2, 30))
        assert first == again == Config(4, 2, 30.0)
        with pytest.raises(AttributeError):
            first.m = 8  # shared between callers, so it must stay immutable

    def test_single_triple_is_one_config(self):
        img = np.zeros((4, 4), np.uint8)
        img[2:] = 50
        np.testing.assert_array_equal(
            combined_edges(img, (4, 4, 10)), submatrix_edges(img, block=(4, 4), threshold=10)
        )

    def test_public_names(self):
        for name in ("submatrix_edges", "submatrix_strength", "combined_edges", "Config"):
            assert hasattr(csm, name)


class TestHostileInputs:
    """Inputs a hostile user tried, each a ValueError naming what was wrong."""

    def test_differences_of_another_shape_are_refused(self):
        small, large = np.zeros((32, 32), np.uint8), np.zeros((64, 64), np.uint8)
        for fn in (combined_edges, combined_strength):
            with pytest.raises(ValueError) as err:
                fn(small, [(4, 4, 10.0)], differences=PairDifferences(large))
            assert str(err.value) == (
                "Invalid differences. Should be the PairDifferences of image (shape (32, 32), "
                "dtype uint8). Got: differences of an image of shape (64, 64), dtype uint8"
            )

    def test_differences_of_another_dtype_are_refused(self):
        img = np.random.default_rng(0).integers(0, 256, (12, 9), dtype=np.uint8)
        with pytest.raises(ValueError, match=r"dtype float64\)\. Got: .*dtype uint8$"):
            combined_edges(img / 255.0, [(3, 3, 10.0)], differences=PairDifferences(img))
        rgb = np.repeat(img[:, :, None], 3, axis=2)
        with pytest.raises(ValueError, match=r"shape \(12, 9\).*shape \(12, 9, 3\)"):
            combined_edges(img, [(3, 3, 10.0)], differences=PairDifferences(rgb))

    @pytest.mark.parametrize("value", [np.zeros((8, 8), np.uint8), "diffs", 3, [1, 2]])
    def test_differences_must_be_pair_differences(self, value):
        img = np.zeros((8, 8), np.uint8)
        for fn in (combined_edges, combined_strength):
            with pytest.raises(ValueError) as err:
                fn(img, [(4, 4, 10.0)], differences=value)
            assert str(err.value) == (
                "Invalid differences. Should be a csm.PairDifferences of image, or None. "
                f"Got: {type(value).__name__}"
            )

    def test_differences_of_the_same_image_pass(self):
        rng = np.random.default_rng(1)
        img = rng.integers(0, 256, (20, 17), dtype=np.uint8)
        diffs = PairDifferences(img)
        want = combined_edges(img, [(4, 2, 90.0)])
        np.testing.assert_array_equal(combined_edges(img, [(4, 2, 90.0)], differences=diffs), want)
        # Another array of the same shape and dtype is trusted (pixels are not compared).
        copy = img.copy()
        np.testing.assert_array_equal(combined_edges(copy, [(4, 2, 90.0)], differences=diffs), want)
        # A list has no weak reference: shape and dtype are checked.
        unit = img / 255.0
        listed = PairDifferences(unit.tolist())
        np.testing.assert_array_equal(
            combined_edges(unit, [(4, 2, 90.0)], differences=listed),
            combined_edges(unit, [(4, 2, 90.0)]),
        )
        with pytest.raises(ValueError, match="Invalid differences"):
            combined_edges(unit[1:], [(4, 2, 90.0)], differences=listed)

    def test_differences_do_not_keep_the_image_alive(self):
        import gc
        import weakref

        img = np.zeros((16, 16), np.uint8)
        ref = weakref.ref(img)
        diffs = PairDifferences(img)
        del img
        gc.collect()
        assert ref() is None and diffs.shape == (16, 16)

    def test_overflow_sized_block(self):
        with pytest.raises(ValueError) as err:
            submatrix_edges(np.zeros((4, 4), np.uint8), block=(2**63, 2), threshold=1)
        assert str(err.value) == (
            "Invalid block m. Should be an integer in [1, 2147483647]. "
            "Got: 9223372036854775808 in block=(9223372036854775808, 2)"
        )
        with pytest.raises(ValueError, match=r"Invalid block n\..*Got: 2147483648 in"):
            combined_edges(np.zeros((4, 4), np.uint8), [(2, 2**31, 1.0)])
        with pytest.raises(ValueError, match=r"Invalid block m\..*Got: -9223372036854775809"):
            Config(-(2**63) - 1, 2, 1.0)

    @pytest.mark.parametrize("dtype", [np.uint8, np.float64])
    def test_largest_block_is_one_tile_over_the_image(self, dtype):
        # A coarse size dividing by a fine one used to be repeated size // fine times:
        # GBs for 2**30 rows. Tiles longer than the image cover it, as one of H rows does.
        rng = np.random.default_rng(2)
        img = rng.integers(0, 256, (20, 17), dtype=np.uint8).astype(dtype)
        img = img / 255 if dtype == np.float64 else img
        big = csm.configs.MAX_BLOCK
        for pair in ([(2**30, 2, 40.0), (2, 2, 40.0)], [(big, big, 40.0), (1, 1, 90.0)]):
            same = [(min(m, 20), min(n, 17), t) for m, n, t in pair]
            diffs = PairDifferences(img)
            np.testing.assert_array_equal(diffs.edges(pair), diffs.edges(same))
            np.testing.assert_array_equal(combined_edges(img, pair), combined_edges(img, same))
            np.testing.assert_array_equal(
                combined_strength(img, pair), combined_strength(img, same)
            )

    @pytest.mark.parametrize("seams", ["yes", 1, None, np.array([True])])
    def test_seams_must_be_a_bool(self, seams):
        img = np.zeros((8, 8), np.uint8)
        calls = [
            lambda: submatrix_edges(img, block=(2, 2), threshold=1, seams=seams),
            lambda: combined_edges(img, [(2, 2, 1.0)], seams=seams),
            lambda: combined_strength(img, [(2, 2, 1.0)], seams=seams),
            lambda: PairDifferences(img).edges([(2, 2, 1.0)], seams=seams),
        ]
        for call in calls:
            with pytest.raises(ValueError, match=r"^Invalid seams\. Should be True or False\."):
                call()

    @pytest.mark.parametrize("mode", [np.array(["raw"]), ["raw"], None, b"raw"])
    def test_threshold_mode_of_another_type(self, mode):
        with pytest.raises(ValueError, match=r"^Invalid threshold_mode\. .*Got: "):
            combined_edges(np.zeros((8, 8), np.uint8), [(2, 2, 1.0)], threshold_mode=mode)

    def test_prefix_sums_must_be_a_bool(self):
        with pytest.raises(ValueError, match=r"^Invalid prefix_sums\. .*Got: 'no'"):
            PairDifferences(np.zeros((8, 8), np.uint8), prefix_sums="no")

    def test_pair_differences_edges_take_triples(self):
        img = np.random.default_rng(4).integers(0, 256, (12, 10), dtype=np.uint8)
        np.testing.assert_array_equal(
            PairDifferences(img).edges([(3, 2, 50.0)]), combined_edges(img, [(3, 2, 50.0)])
        )

    @pytest.mark.parametrize(
        "view",
        [
            lambda a: a.T,
            lambda a: a[::2, ::3],
            lambda a: a[::-1, ::-1],
            np.asfortranarray,
            lambda a: np.repeat(a[:, :, None], 3, axis=2)[:, ::2],
            lambda a: (a.astype(np.uint16) * 257).astype(">u2"),
            lambda a: (a / 255.0).astype(">f8"),
        ],
    )
    def test_strided_and_big_endian_images(self, view):
        img = np.random.default_rng(5).integers(0, 256, (24, 30), dtype=np.uint8)
        odd = view(img)
        plain = np.ascontiguousarray(odd).astype(odd.dtype.newbyteorder("="))
        configs = [(3, 4, 40.0), (4, 3, 60.0), (6, 2, 20.0)]
        np.testing.assert_array_equal(combined_edges(odd, configs), combined_edges(plain, configs))
        np.testing.assert_array_equal(
            submatrix_strength(odd, block=(3, 4)), submatrix_strength(plain, block=(3, 4))
        )

    @pytest.mark.parametrize("threshold", [1e-40, 1e-45, 0.0])
    def test_tiny_thresholds_saturate_without_warnings(self, threshold):
        import warnings

        img = np.random.default_rng(6).random((12, 10))
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an overflow to inf used to warn
            ratio = combined_strength(img, [(3, 3, threshold)])
        assert np.isfinite(ratio).all() and ratio.max() == np.finfo(np.float32).max

    @pytest.mark.parametrize("threshold", [9.5e7, 155973577, 2.0**31, 1e12, 2**62])
    def test_huge_thresholds_draw_no_line(self, threshold):
        # Squared cutoffs past 2**53 lost integers in float64 and drew every line.
        img = np.random.default_rng(7).integers(0, 256, (9, 11), dtype=np.uint8)
        for block in [(9, 11), (3, 2), (2**31 - 1, 2**31 - 1)]:
            assert not submatrix_edges(img, block=block, threshold=threshold).any()
            assert not PairDifferences(img).edges([(*block, threshold)]).any()
            assert not PairDifferences(img, prefix_sums=True).edges([(*block, threshold)]).any()
            assert not combined_edges(img, [(*block, threshold)]).any()
