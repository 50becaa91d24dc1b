"""Tests of the standard edge NMS (baselines.thinning.edge_nms, Dollar's edgesNms) and
of its use by the BSDS protocol (``nms=True``, ``eval-bsds --nms``)."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from baselines.thinning import _conv_tri, edge_nms, edge_orientation
from benchmarks.bsds import (
    evaluate_image,
    evaluate_split,
    list_bsds,
    normalise_strength,
    read_boundaries,
    read_image,
    read_prediction,
)
from benchmarks.bsds.fixture import write_bsds
from benchmarks.bsds.runner import NMS_PARAMS
from benchmarks.cli import main


def vertical_ridge(rows=13, cols=15, centre=7, var=4.0):
    """exp(-(c - centre)^2 / var), constant down each column."""
    profile = np.exp(-((np.arange(cols) - float(centre)) ** 2) / var)
    return np.repeat(profile[None, :], rows, axis=0)


def diagonal_ridge(n=21, var=2.0):
    """A Gaussian ridge along the main diagonal (r == c)."""
    r, c = np.mgrid[:n, :n]
    return np.exp(-(((c - r) / math.sqrt(2)) ** 2) / var)


class TestConvTri:
    def test_impulse_gives_the_kernel(self):
        image = np.zeros((11, 11))
        image[5, 5] = 1.0
        for radius, kernel in ((1, [1, 2, 1]), (4, [1, 2, 3, 4, 5, 4, 3, 2, 1])):
            f = np.asarray(kernel, float) / (radius + 1) ** 2
            out = _conv_tri(image, radius)
            block = out[5 - radius : 6 + radius, 5 - radius : 6 + radius]
            np.testing.assert_allclose(block, np.outer(f, f))
            assert out.sum() == pytest.approx(1.0)

    def test_symmetric_border(self):
        # The mirror repeats the edge pixel: a corner impulse gets (2/4 + 1/4)^2.
        image = np.zeros((6, 6))
        image[0, 0] = 1.0
        assert _conv_tri(image, 1)[0, 0] == pytest.approx(0.75**2)


class TestEdgeOrientation:
    def test_shape_dtype_range(self):
        o = edge_orientation(np.random.default_rng(0).random((20, 30)))
        assert o.shape == (20, 30) and o.dtype == np.float64
        assert np.all((o >= 0) & (o <= np.pi))

    def test_vertical_ridge_normal_along_x(self):
        np.testing.assert_array_equal(edge_orientation(vertical_ridge()), 0.0)

    def test_horizontal_ridge_normal_along_y(self):
        # Exactly horizontal: Oxy == 0 everywhere, the tie counted as +1 (see Notes).
        o = edge_orientation(vertical_ridge().T)
        assert o[7, 6] == pytest.approx(np.pi / 2, abs=1e-3)
        assert np.all(np.abs(o - np.pi / 2) < 5e-3)

    def test_diagonal_ridges(self):
        o = edge_orientation(diagonal_ridge())
        assert o[10, 10] == pytest.approx(3 * np.pi / 4, abs=1e-3)  # normal (-1, 1)
        anti = edge_orientation(diagonal_ridge()[:, ::-1])
        assert anti[10, 10] == pytest.approx(np.pi / 4, abs=1e-3)  # normal (1, 1)

    def test_smoothing_zero_is_accepted(self):
        assert edge_orientation(vertical_ridge(), smoothing=0)[6, 7] == 0.0

    @pytest.mark.parametrize("smoothing", [-1, 1.5, True, "4"])
    def test_invalid_smoothing(self, smoothing):
        with pytest.raises(ValueError, match=r"Invalid smoothing\. .*Got: "):
            edge_orientation(vertical_ridge(), smoothing=smoothing)


class TestEdgeNms:
    def test_smoke_shape_dtype(self):
        s = np.random.default_rng(1).random((17, 23)).astype(np.float32)
        copy = s.copy()
        out = edge_nms(s)
        assert out.shape == s.shape and out.dtype == np.float64
        np.testing.assert_array_equal(s, copy)  # input untouched

    def test_vertical_ridge_keeps_its_crest_column(self):
        out = edge_nms(vertical_ridge())
        assert set(np.flatnonzero(out.any(axis=0))) == {7}
        # Crest after [1 2 1]/4 across the ridge: (2 + 2 exp(-1/4)) / 4; rows faded
        # by min(r, 12 - r, 5) / 5 (13 rows, border 5), columns 7 px from a border not.
        crest = (1 + math.exp(-0.25)) / 2
        fade = np.minimum(np.minimum(np.arange(13), 12 - np.arange(13)), 5) / 5
        np.testing.assert_allclose(out[:, 7], crest * fade)

    def test_horizontal_ridge_keeps_its_crest_row(self):
        out = edge_nms(vertical_ridge().T)
        assert set(np.flatnonzero(out.any(axis=1))) == {7}

    def test_diagonal_ridge_keeps_the_diagonal(self):
        out = edge_nms(diagonal_ridge())
        r, c = np.nonzero(out)
        assert np.array_equal(r, c)
        assert len(r) == 19  # the two corner pixels are on the border (faded to 0)

    def test_border_fade_of_a_constant_map(self):
        # Nothing is suppressed on a flat map (equal neighbours, m > 1): only the fade.
        out = edge_nms(np.ones((12, 12)))
        np.testing.assert_allclose(out[:, 6], [0, 0.2, 0.4, 0.6, 0.8, 1, 1, 0.8, 0.6, 0.4, 0.2, 0])
        assert out[1, 1] == pytest.approx(0.04)  # corners faded by both sides
        assert out[0].max() == 0 and out[5:7, 5:7].min() == 1

    def test_border_width_capped_at_half_a_side(self):
        out = edge_nms(np.ones((7, 20)))  # s = min(5, 20 // 2, 7 // 2) = 3
        np.testing.assert_allclose(out[:, 10], [0, 1 / 3, 2 / 3, 1, 2 / 3, 1 / 3, 0])

    def test_no_border_fade(self):
        np.testing.assert_array_equal(edge_nms(np.full((8, 9), 0.5), border=0), 0.5)

    def test_multiplier_keeps_near_ties(self):
        # Two equal crest columns (0.875 each after smoothing): kept with m = 1.01,
        # both suppressed with m < 1.
        p = np.zeros(15)
        p[5:9] = [0.5, 1, 1, 0.5]
        m = np.repeat(p[None], 13, axis=0)
        assert list(np.flatnonzero(edge_nms(m)[6])) == [6, 7]
        assert not edge_nms(m, multiplier=0.99).any()

    def test_radius_two_looks_further(self):
        # Smoothed profile ... 0.5 (col 7), 0.25, 1, 2 (col 10): col 7 is a maximum of
        # its 1-neighbourhood, not of its 2-neighbourhood (1 > 1.01 * 0.5).
        p = np.zeros(17)
        p[7], p[10] = 1.0, 4.0
        m = np.repeat(p[None], 13, axis=0)
        assert list(np.flatnonzero(edge_nms(m, radius=1)[6])) == [7, 10]
        assert list(np.flatnonzero(edge_nms(m, radius=2)[6])) == [10]

    def test_zero_map_and_tiny_images(self):
        assert not edge_nms(np.zeros((9, 9))).any()
        assert edge_nms(np.ones((1, 1)))[0, 0] == 1.0
        np.testing.assert_allclose(edge_nms(np.arange(5.0)[None]), [[0, 0, 0, 0, 3.75]])

    @settings(max_examples=40, deadline=None)
    @given(arrays(np.float64, st.tuples(st.integers(1, 12), st.integers(1, 12)),
                  elements=st.floats(0, 1)))  # fmt: skip
    def test_keeps_smoothed_values_or_zero(self, s):
        # Every output pixel is 0 or the smoothed map times the border weights.
        out = edge_nms(s)
        h, w = s.shape
        k = min(5, h // 2, w // 2)
        if k:
            fr = np.minimum(np.minimum(np.arange(h), h - 1 - np.arange(h)), k) / k
            fc = np.minimum(np.minimum(np.arange(w), w - 1 - np.arange(w)), k) / k
            weights = fr[:, None] * fc[None, :]
        else:
            weights = np.ones((h, w))
        expected = _conv_tri(s, 1) * weights
        assert np.all((out == 0) | np.isclose(out, expected))
        assert np.all(out >= 0)

    @pytest.mark.parametrize(
        "strength, message",
        [
            (np.zeros(5), "non-empty 2-D"),
            (np.zeros((0, 4)), "non-empty 2-D"),
            (np.array([[0.0, np.nan]]), "finite real numbers"),
            (np.array([[True, False]]), "finite real numbers"),
            (np.array([["a", "b"]]), "finite real numbers"),
            (np.array([[1j, 0]]), "finite real numbers"),
        ],
    )
    def test_invalid_strength(self, strength, message):
        with pytest.raises(ValueError, match=f"Invalid strength.*{message}"):
            edge_nms(strength)

    @pytest.mark.parametrize(
        "kwargs, name",
        [
            ({"radius": 0}, "radius"),
            ({"radius": 1.5}, "radius"),
            ({"radius": True}, "radius"),
            ({"border": -1}, "border"),
            ({"border": 2.0}, "border"),
            ({"multiplier": 0}, "multiplier"),
            ({"multiplier": float("nan")}, "multiplier"),
            ({"multiplier": "1.01"}, "multiplier"),
        ],
    )
    def test_invalid_options(self, kwargs, name):
        value = next(iter(kwargs.values()))
        with pytest.raises(ValueError, match=rf"Invalid {name}\. .*Got: {value!r}"):
            edge_nms(vertical_ridge(), **kwargs)


def tiny_bsds(tmp_path, shape=(60, 80)):
    """One image (a bright rectangle) and its outline drawn by two annotators."""
    image = np.zeros((*shape, 3), np.uint8)
    image[15:45, 20:60] = 200
    b = np.zeros(shape, bool)
    b[15, 20:60] = b[44, 20:60] = True
    b[15:45, 20] = b[15:45, 59] = True
    return write_bsds(tmp_path / "bsds", {"1": (image, [b, b])})


def soft_outline(shape=(60, 80)):
    """A blurred outline of the rectangle: wide ridges centred on the boundary."""
    b = np.zeros(shape, np.float64)
    b[15, 20:60] = b[44, 20:60] = 1
    b[15:45, 20] = b[15:45, 59] = 1
    soft = cv2.GaussianBlur(b, (0, 0), 2.0)
    return np.round(soft / soft.max() * 255).astype(np.uint8)


class TestBsdsProtocol:
    def test_predictions_with_nms_use_edge_nms(self, tmp_path):
        root = tiny_bsds(tmp_path)
        (item,) = list_bsds(root, "val")
        preds = tmp_path / "preds"
        preds.mkdir()
        cv2.imwrite(str(preds / "1.png"), soft_outline())
        kwargs = dict(predictions=preds, n_thresholds=9, progress=False)
        run = evaluate_split(root, "val", nms=True, **kwargs)
        boundaries = read_boundaries(item.gt_path)
        pb = read_prediction(preds / "1.png", boundaries[0].shape)
        expected = evaluate_image(edge_nms(pb, **NMS_PARAMS), boundaries, n_thresholds=9)
        got = run.per_image[0]["counts"]
        for field in ("cnt_r", "sum_r", "cnt_p", "sum_p"):
            np.testing.assert_array_equal(getattr(got, field), getattr(expected, field))
        assert run.protocol["nms"] is True
        assert run.protocol["nms_method"] == {
            "function": "baselines.thinning.edge_nms",
            "radius": 1,
            "border": 5,
            "multiplier": 1.01,
        }
        # The ridges are suppressed to their crests, on the boundary: at the lowest
        # threshold 120 of the 150 kept pixels match (the rest: spurs at the 4 corners).
        assert got.cnt_p[0] / got.sum_p[0] > 0.75
        crest = edge_nms(pb, **NMS_PARAMS)
        assert list(np.flatnonzero(crest[:, 40])) == [15, 44]
        assert list(np.flatnonzero(crest[30])) == [20, 59]

    def test_method_with_nms_uses_edge_nms(self, tmp_path):
        import baselines

        root = tiny_bsds(tmp_path)
        (item,) = list_bsds(root, "val")
        run = evaluate_split(root, "val", method="sobel", nms=True, n_thresholds=9, progress=False)
        detector = baselines.get("sobel")
        pb = normalise_strength(
            detector.strength(read_image(item.image_path)),
            strength_range=getattr(detector, "strength_range", None),
        )
        boundaries = read_boundaries(item.gt_path)
        expected = evaluate_image(edge_nms(pb, **NMS_PARAMS), boundaries, n_thresholds=9)
        np.testing.assert_array_equal(run.per_image[0]["counts"].sum_p, expected.sum_p)
        np.testing.assert_array_equal(run.per_image[0]["counts"].cnt_p, expected.cnt_p)

    def test_nms_is_part_of_the_cache_key(self, tmp_path):
        root = tiny_bsds(tmp_path)
        preds = tmp_path / "preds"
        preds.mkdir()
        cv2.imwrite(str(preds / "1.png"), soft_outline())
        kwargs = dict(predictions=preds, n_thresholds=9, progress=False, cache_dir=tmp_path / "c")
        evaluate_split(root, "val", **kwargs)
        run = evaluate_split(root, "val", nms=True, **kwargs)
        assert run.per_image[0]["cached"] is False
        assert evaluate_split(root, "val", nms=True, **kwargs).per_image[0]["cached"] is True

    def test_cli_predictions_with_nms(self, tmp_path, capsys):
        root = tiny_bsds(tmp_path)
        preds = tmp_path / "preds"
        preds.mkdir()
        cv2.imwrite(str(preds / "1.png"), soft_outline())
        out = tmp_path / "out"
        code = main(
            ["eval-bsds", "--root", str(root), "--predictions", str(preds), "--nms",
             "--out", str(out), "--thresholds", "9", "--workers", "1", "--no-progress"]
        )  # fmt: skip
        assert code == 0
        assert capsys.readouterr().out.strip().splitlines()[-1].startswith("ODS=")
        summary = json.loads((out / "summary.json").read_text())
        assert summary["protocol"]["nms"] is True
        assert summary["protocol"]["nms_method"]["function"] == "baselines.thinning.edge_nms"

    def test_cli_help_names_the_standard_nms(self, capsys):
        with pytest.raises(SystemExit):
            main(["eval-bsds", "--help"])
        assert "edgesNms" in capsys.readouterr().out
