"""Tests of the Sobel and Canny baselines and their MATLAB-parity building blocks."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy import ndimage as ndi
from skimage.filters import threshold_otsu

import baselines
from baselines import matlab
from baselines.canny import CannyDetector
from baselines.sobel import SobelDetector

BT601 = np.array([0.299, 0.587, 0.114])


# -- fixtures and independent reference computations --------------------------------------


def vertical_step(shape=(12, 16), column=8, low=0, high=255):
    image = np.full(shape, low, dtype=np.uint8)
    image[:, column:] = high
    return image


def smooth_random(shape=(40, 48), seed=0):
    """A seeded uint8 image with structure at several scales (few exact ties)."""
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=shape)
    image = ndi.gaussian_filter(noise, 2.0) * 400 + rng.normal(size=shape) * 8 + 128
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def reference_sobel(image):
    """3x3 Sobel by explicit slicing of an edge-padded int64 image: (gx, gy, b)."""
    f = np.pad(image.astype(np.int64), 1, mode="edge")
    gx = (f[:-2, 2:] + 2 * f[1:-1, 2:] + f[2:, 2:]) - (f[:-2, :-2] + 2 * f[1:-1, :-2] + f[2:, :-2])
    gy = (f[2:, :-2] + 2 * f[2:, 1:-1] + f[2:, 2:]) - (f[:-2, :-2] + 2 * f[:-2, 1:-1] + f[:-2, 2:])
    return gx, gy, gx**2 + gy**2


def reference_thinning(b, gx, gy, cutoff):
    """The MATLAB Sobel thinning rule, one pixel at a time."""
    h, w = b.shape
    out = np.zeros((h, w), dtype=bool)
    for r in range(1, h - 1):
        for c in range(1, w - 1):
            if not b[r, c] > cutoff:
                continue
            ax, ay = abs(gx[r, c]), abs(gy[r, c])
            x_max = ax >= ay and b[r, c - 1] <= b[r, c] > b[r, c + 1]
            y_max = ay >= ax and b[r - 1, c] <= b[r, c] > b[r + 1, c]
            out[r, c] = x_max or y_max
    return out


def reference_matlab_high(magnitude, percent=0.7):
    """High threshold from a 64-bin histogram with nearest-centre binning (argmin)."""
    centres = np.linspace(0.0, 1.0, 64)
    bins = np.argmin(np.abs(magnitude.reshape(-1, 1) - centres), axis=1)
    counts = np.array([(bins == k).sum() for k in range(64)])
    total = 0
    for k, count in enumerate(counts, start=1):
        total += count
        if total > percent * magnitude.size:
            return k / 64
    raise AssertionError("unreachable: the cumulative count reaches every pixel")


def reference_local_maxima(ix, iy, mag):
    """MATLAB's four-sector NMS written with column-major linear indices, as edge.m does."""
    m, n = mag.shape
    ixf, iyf, magf = (a.ravel(order="F") for a in (ix, iy, mag))
    keep = np.zeros(m * n, dtype=bool)
    for direction in (1, 2, 3, 4):
        for idx in range(1, m * n + 1):  # 1-based, like MATLAB
            x, y = ixf[idx - 1], iyf[idx - 1]
            if direction == 1:
                sel = (y <= 0 and x > -y) or (y >= 0 and x < -y)
            elif direction == 2:
                sel = (x > 0 and -y >= x) or (x < 0 and -y <= x)
            elif direction == 3:
                sel = (x <= 0 and x > y) or (x >= 0 and x < y)
            else:
                sel = (y < 0 and x <= y) or (y > 0 and x >= y)
            v = idx % m
            if not sel or v in (0, 1) or idx <= m or idx > (n - 1) * m:
                continue

            def g(i):
                return magf[i - 1]

            if direction == 1:
                d = abs(y / x)
                g1 = g(idx + m) * (1 - d) + g(idx + m - 1) * d
                g2 = g(idx - m) * (1 - d) + g(idx - m + 1) * d
            elif direction == 2:
                d = abs(x / y)
                g1 = g(idx - 1) * (1 - d) + g(idx + m - 1) * d
                g2 = g(idx + 1) * (1 - d) + g(idx - m + 1) * d
            elif direction == 3:
                d = abs(x / y)
                g1 = g(idx - 1) * (1 - d) + g(idx - m - 1) * d
                g2 = g(idx + 1) * (1 - d) + g(idx + m + 1) * d
            else:
                d = abs(y / x)
                g1 = g(idx - m) * (1 - d) + g(idx - m - 1) * d
                g2 = g(idx + m) * (1 - d) + g(idx + m + 1) * d
            if g(idx) >= g1 and g(idx) >= g2:
                keep[idx - 1] = True
    return keep.reshape((m, n), order="F")


def all_detectors():
    return [
        SobelDetector(),
        SobelDetector(threshold=100.0),
        SobelDetector(threshold="fraction", fraction=0.5),
        SobelDetector(threshold="otsu"),
        SobelDetector(thinning=False),
        CannyDetector(),
        CannyDetector(thresholds="median"),
        CannyDetector(thresholds=(40, 90), blur_sigma=1.0),
    ]


# -- both detectors -----------------------------------------------------------------------


class TestCommon:
    @pytest.mark.parametrize("detector", all_detectors(), ids=repr)
    def test_shape_and_dtype(self, detector):
        image = smooth_random((23, 31))
        edges = detector.detect(image)
        strength = detector.strength(image)
        assert edges.shape == strength.shape == (23, 31)
        assert edges.dtype == np.bool_
        assert strength.dtype == np.float32
        assert np.isfinite(strength).all()
        assert edges.any()

    @pytest.mark.parametrize("detector", all_detectors(), ids=repr)
    def test_flat_image_has_no_edges_and_zero_strength(self, detector):
        for value in (0, 77, 255):
            image = np.full((20, 24), value, dtype=np.uint8)
            assert not detector.detect(image).any()
            strength = detector.strength(image)
            assert np.isfinite(strength).all()
            assert (strength == 0).all()

    @pytest.mark.parametrize("detector", all_detectors(), ids=repr)
    def test_rgb_equals_bt601_gray(self, detector):
        rng = np.random.default_rng(3)
        rgb = np.stack([smooth_random(seed=s) for s in (1, 2, 4)], axis=2)
        rgb = np.clip(rgb.astype(int) + rng.integers(-3, 4, rgb.shape), 0, 255).astype(np.uint8)
        gray01 = (rgb.astype(np.float64) @ BT601) / 255.0
        np.testing.assert_allclose(
            detector.strength(rgb), detector.strength(gray01), rtol=1e-5, atol=1e-4
        )
        np.testing.assert_array_equal(detector.detect(rgb), detector.detect(gray01))

    @pytest.mark.parametrize("detector", all_detectors(), ids=repr)
    def test_uint16_and_float_inputs_scale_to_uint8(self, detector):
        image = smooth_random(seed=5)
        as16 = image.astype(np.uint16) * 257  # 255 * 257 = 65535
        asfloat = image / 255.0
        expected_edges = detector.detect(image)
        expected_strength = detector.strength(image)
        for other in (as16, asfloat, asfloat.astype(np.float32)):
            np.testing.assert_allclose(
                detector.strength(other), expected_strength, rtol=1e-5, atol=1e-4
            )
            np.testing.assert_array_equal(detector.detect(other), expected_edges)

    @pytest.mark.parametrize("name", ["sobel", "canny"])
    def test_registry_get_and_spec(self, name):
        assert name in baselines.available()
        assert name in baselines.describe() and baselines.describe()[name]
        detector = baselines.get(name)
        assert isinstance(detector, SobelDetector if name == "sobel" else CannyDetector)
        assert detector.name == name
        spec = json.loads(json.dumps(detector.spec()))
        assert spec["method"] == name

    @pytest.mark.parametrize("name", ["sobel", "canny"])
    def test_unknown_parameter_name(self, name):
        with pytest.raises(ValueError, match=rf"Invalid parameters for method '{name}'.*bogus"):
            baselines.get(name, bogus=1)

    def test_unknown_method_suggests(self):
        with pytest.raises(ValueError, match=r"Unknown method 'sobl'\. Did you mean 'sobel'"):
            baselines.get("sobl")

    @pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((0, 4)), np.full((4, 4), np.nan)])
    def test_invalid_image(self, bad):
        for detector in (SobelDetector(), CannyDetector()):
            with pytest.raises(ValueError, match="Invalid image"):
                detector.detect(bad)


# -- Sobel --------------------------------------------------------------------------------


class TestSobel:
    def test_smoke_defaults(self):
        detector = baselines.get("sobel")
        assert detector.params == {"threshold": "matlab", "fraction": 0.25, "thinning": True}
        assert detector.detect(smooth_random()).any()

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({"threshold": "mat"}, r"Invalid threshold\. Should be a number >= 0 .* Got: 'mat'"),
            ({"threshold": -1}, r"Invalid threshold\..* Got: -1"),
            ({"threshold": float("nan")}, r"Invalid threshold\..* Got: nan"),
            ({"threshold": float("inf")}, r"Invalid threshold\..* Got: inf"),
            ({"threshold": True}, r"Invalid threshold\..* Got: True"),
            ({"threshold": [3]}, r"Invalid threshold\..* Got: \[3\]"),
            (
                {"threshold": "fraction", "fraction": -0.1},
                r"Invalid fraction\. Should be in \[0, 1\]\. Got: -0\.1",
            ),
            ({"threshold": "fraction", "fraction": 1.5}, r"Invalid fraction\..* Got: 1\.5"),
            ({"threshold": "fraction", "fraction": "x"}, r"Invalid fraction\..* Got: 'x'"),
            ({"fraction": 0.5}, r"Invalid fraction\. It applies only to threshold='fraction'"),
            ({"threshold": 10, "fraction": 0.5}, r"Invalid fraction\. .*threshold is 10"),
            ({"thinning": "yes"}, r"Invalid thinning\. Should be True or False\. Got: 'yes'"),
            ({"thinning": 1}, r"Invalid thinning\..* Got: 1"),
        ],
    )
    def test_bad_parameters(self, kwargs, message):
        with pytest.raises(ValueError, match=message):
            SobelDetector(**kwargs)
        with pytest.raises(ValueError, match=message):
            baselines.get("sobel", **kwargs)

    def test_strength_is_unnormalised_sobel_magnitude(self):
        image = vertical_step()
        strength = SobelDetector().strength(image)
        expected = np.zeros(16, dtype=np.float32)
        expected[[7, 8]] = 4 * 255  # weights 1 + 2 + 1 on each side of the step
        np.testing.assert_array_equal(strength, np.tile(expected, (12, 1)))
        image = smooth_random()
        gx, gy, b = reference_sobel(image)
        np.testing.assert_allclose(SobelDetector().strength(image), np.sqrt(b), rtol=1e-6)

    def test_vertical_step_gives_one_pixel_line_with_matlab_thinning(self):
        edges = SobelDetector().detect(vertical_step((12, 16), column=8))
        expected = np.zeros((12, 16), dtype=bool)
        expected[1:-1, 8] = True  # b ties on columns 7 and 8; "<= then >" keeps column 8
        np.testing.assert_array_equal(edges, expected)

    def test_horizontal_step_gives_one_pixel_line(self):
        edges = SobelDetector().detect(vertical_step((16, 12), column=5).T.copy())
        expected = np.zeros((12, 16), dtype=bool)
        expected[5, 1:-1] = True
        np.testing.assert_array_equal(edges, expected)

    def test_nothinning_keeps_both_columns_and_borders(self):
        edges = SobelDetector(thinning=False).detect(vertical_step((12, 16), column=8))
        expected = np.zeros((12, 16), dtype=bool)
        expected[:, [7, 8]] = True
        np.testing.assert_array_equal(edges, expected)

    def test_matlab_cutoff_is_four_times_mean_b(self):
        image = smooth_random()
        gx, gy, b = reference_sobel(image)
        cutoff = 4 * b.mean()
        detector = SobelDetector(thinning=False)
        assert detector.threshold_for(image) == pytest.approx(math.sqrt(cutoff), rel=1e-12)
        np.testing.assert_array_equal(detector.detect(image), b > cutoff)
        # MATLAB's own scale (single in [0, 1], fspecial('sobel') / 8) gives the same map.
        b_matlab = b / (8.0 * 255.0) ** 2
        np.testing.assert_array_equal(b_matlab > 4 * b_matlab.mean(), b > cutoff)

    def test_matlab_thinning_matches_pixel_loop(self):
        image = smooth_random((30, 34), seed=7)
        gx, gy, b = reference_sobel(image)
        expected = reference_thinning(b, gx, gy, 4 * b.mean())
        edges = SobelDetector().detect(image)
        np.testing.assert_array_equal(edges, expected)
        assert 0 < edges.sum() < (SobelDetector(thinning=False).detect(image)).sum()

    def test_fixed_threshold_extremes(self):
        image = vertical_step()
        assert not SobelDetector(threshold=1020).detect(image).any()  # strict ">"
        assert not SobelDetector(threshold=5000, thinning=False).detect(image).any()
        edges = SobelDetector(threshold=0, thinning=False).detect(image)
        np.testing.assert_array_equal(edges, SobelDetector().strength(image) > 0)
        assert SobelDetector(threshold=1019.5).threshold_for(image) == 1019.5

    def test_fraction_policy(self):
        image = smooth_random()
        strength = SobelDetector().strength(image)
        detector = SobelDetector(threshold="fraction", fraction=0.5, thinning=False)
        assert detector.threshold_for(image) == pytest.approx(0.5 * strength.max(), rel=1e-6)
        np.testing.assert_array_equal(detector.detect(image), strength > 0.5 * strength.max())
        full = SobelDetector(threshold="fraction", fraction=1.0, thinning=False)
        assert not full.detect(image).any()

    def test_otsu_policy(self):
        image = smooth_random()
        strength = SobelDetector().strength(image).astype(np.float64)
        expected = threshold_otsu(strength)
        detector = SobelDetector(threshold="otsu", thinning=False)
        assert detector.threshold_for(image) == pytest.approx(expected, rel=1e-6)
        fraction_above = detector.detect(image).mean()
        assert fraction_above == pytest.approx((strength > expected).mean(), abs=1e-3)

    def test_tiny_images(self):
        for shape in ((1, 1), (2, 5), (3, 3)):
            image = np.arange(np.prod(shape), dtype=np.uint8).reshape(shape) * 40
            edges = SobelDetector().detect(image)
            assert edges.shape == shape and not edges[0].any() and not edges[-1].any()

    @settings(max_examples=40, deadline=None)
    @given(arrays(np.uint8, st.tuples(st.integers(3, 12), st.integers(3, 12))))
    def test_thinned_is_subset_of_unthinned(self, image):
        thin = SobelDetector().detect(image)
        full = SobelDetector(thinning=False).detect(image)
        assert not (thin & ~full).any()
        assert not thin[[0, -1], :].any() and not thin[:, [0, -1]].any()


# -- Canny --------------------------------------------------------------------------------


class TestCanny:
    def test_smoke_defaults(self):
        detector = baselines.get("canny")
        assert detector.params["thresholds"] == "matlab"
        assert detector.params["gaussian_sigma"] == pytest.approx(math.sqrt(2))
        assert detector.params["percent_not_edges"] == 0.7
        assert detector.params["threshold_ratio"] == 0.4
        assert detector.detect(smooth_random()).any()

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({"thresholds": "otsu"}, r"Invalid thresholds\. Should be 'matlab', 'median'.*'otsu'"),
            ({"thresholds": 5}, r"Invalid thresholds\..* Got: 5"),
            ({"thresholds": (10,)}, r"Invalid thresholds\..* Got: \(10,\)"),
            ({"thresholds": (1, 2, 3)}, r"Invalid thresholds\..* Got: \(1, 2, 3\)"),
            ({"thresholds": ("a", 9)}, r"Invalid thresholds\..* Got: \('a', 9\)"),
            ({"thresholds": (float("nan"), 9)}, r"Invalid thresholds\..* Got: \(nan, 9\)"),
            ({"thresholds": (True, 9)}, r"Invalid thresholds\..* Got: \(True, 9\)"),
            (
                {"thresholds": (100, 50)},
                r"Invalid thresholds\. Should satisfy 0 <= low <= high\. Got: \(100, 50\)",
            ),
            ({"thresholds": (-1, 50)}, r"0 <= low <= high\. Got: \(-1, 50\)"),
            (
                {"thresholds": "median", "sigma": -0.1},
                r"Invalid sigma\. Should be in \[0, 1\]\. Got: -0\.1",
            ),
            ({"thresholds": "median", "sigma": 1.5}, r"Invalid sigma\..* Got: 1\.5"),
            (
                {"thresholds": "median", "blur_sigma": -1},
                r"Invalid blur_sigma\. Should be in \[0, inf\)\. Got: -1",
            ),
            ({"gaussian_sigma": 0}, r"Invalid gaussian_sigma\. Should be in \(0, inf\)\. Got: 0"),
            ({"gaussian_sigma": "2"}, r"Invalid gaussian_sigma\..* Got: '2'"),
            ({"percent_not_edges": 1}, r"Invalid percent_not_edges\. Should be in \(0, 1\)"),
            ({"percent_not_edges": 0}, r"Invalid percent_not_edges\..* Got: 0"),
            ({"threshold_ratio": 1.0}, r"Invalid threshold_ratio\. Should be in \(0, 1\)"),
            ({"blur_sigma": 1.0}, r"Invalid blur_sigma\. It applies only to thresholds=median"),
            ({"thresholds": (1, 2), "sigma": 0.5}, r"Invalid sigma\. It applies only to"),
            (
                {"thresholds": "median", "gaussian_sigma": 2.0},
                r"Invalid gaussian_sigma\. It applies only to thresholds=matlab",
            ),
            ({"thresholds": "median", "threshold_ratio": 0.5}, r"Invalid threshold_ratio\."),
        ],
    )
    def test_bad_parameters(self, kwargs, message):
        with pytest.raises(ValueError, match=message):
            CannyDetector(**kwargs)
        with pytest.raises(ValueError, match=message):
            baselines.get("canny", **kwargs)

    def test_explicit_defaults_are_accepted_for_any_mode(self):
        detector = CannyDetector(thresholds=[10, 20], gaussian_sigma=math.sqrt(2), sigma=0.33)
        assert detector.params["thresholds"] == (10.0, 20.0)

    @pytest.mark.parametrize("thresholds", ["matlab", "median", (50, 100)])
    def test_vertical_step_gives_one_pixel_line(self, thresholds):
        detector = CannyDetector(thresholds=thresholds)
        edges = detector.detect(vertical_step((16, 20), column=10))
        assert np.flatnonzero(edges.any(axis=0)).tolist() == [9]
        rows = edges[:, 9]
        if thresholds == "matlab":
            assert rows.tolist() == [False] + [True] * 14 + [False]  # border excluded
        else:
            assert rows.all()

    def test_matlab_diagonal_step_is_two_pixels_wide(self):
        rows, cols = np.indices((20, 20))
        image = np.where(rows + cols >= 20, 255, 0).astype(np.uint8)
        edges = CannyDetector().detect(image)
        interior = (rows > 0) & (rows < 19) & (cols > 0) & (cols < 19)
        # Gradients sit at (r + 0.5, c + 0.5): sums 18 and 19 are equally close to 19.5.
        np.testing.assert_array_equal(edges, interior & np.isin(rows + cols, (18, 19)))

    def test_fixed_threshold_extremes(self):
        image = smooth_random()
        strength = CannyDetector(thresholds=(0, 0)).strength(image)
        above_max = float(strength.max()) + 0.01
        assert not CannyDetector(thresholds=(0, above_max)).detect(image).any()
        assert not CannyDetector(thresholds=(100, 5000)).detect(image).any()
        everything = CannyDetector(thresholds=(0, 0)).detect(image)
        assert everything.sum() > CannyDetector(thresholds=(50, 150)).detect(image).sum() > 0

    def test_cv_high_threshold_is_strict_on_the_exact_magnitude(self):
        image = smooth_random()
        _, _, b = reference_sobel(image)
        peak = math.sqrt(int(b.max()))  # exact float64 magnitude of the strongest pixel
        assert not CannyDetector(thresholds=(0, peak)).detect(image).any()
        # 1e-3 below, not 1e-6: with cv2.setNumThreads(1) OpenCV squares the threshold
        # in float32, which rounds (peak - 1e-6)**2 up to peak**2.
        assert CannyDetector(thresholds=(0, peak - 1e-3)).detect(image).any()

    def test_cv_strength_is_sobel_l2_magnitude(self):
        image = smooth_random()
        _, _, b = reference_sobel(image)
        strength = CannyDetector(thresholds=(10, 20)).strength(image)
        np.testing.assert_allclose(strength, np.sqrt(b), rtol=1e-6)

    def test_cv_edges_respect_thresholds(self):
        image = smooth_random(seed=11)
        for thresholds in [(30.0, 80.0), (60.0, 200.0)]:
            detector = CannyDetector(thresholds=thresholds)
            edges, strength = detector.detect(image), detector.strength(image)
            assert edges.any()
            assert (strength[edges] >= thresholds[0]).all()
            labels, count = ndi.label(edges, structure=np.ones((3, 3)))
            peak = ndi.maximum(strength, labels, np.arange(1, count + 1))
            assert (peak > thresholds[1]).all()

    def test_blur_reduces_edges_on_noise(self):
        rng = np.random.default_rng(0)
        noise = np.clip(128 + rng.normal(0, 30, (48, 48)), 0, 255).astype(np.uint8)
        sharp = CannyDetector(thresholds=(40, 100)).detect(noise).sum()
        blurred = CannyDetector(thresholds=(40, 100), blur_sigma=2.0).detect(noise).sum()
        assert blurred < sharp

    def test_median_rule(self):
        image = smooth_random(seed=2)
        median = float(np.median(image))
        low, high = CannyDetector(thresholds="median").thresholds_for(image)
        assert low == pytest.approx(0.67 * median) and high == pytest.approx(1.33 * median)
        low, high = CannyDetector(thresholds="median", sigma=0.5).thresholds_for(image)
        assert (low, high) == pytest.approx((0.5 * median, 1.5 * median))
        bright = np.full((10, 10), 230, dtype=np.uint8)
        assert CannyDetector(thresholds="median").thresholds_for(bright) == pytest.approx(
            (0.67 * 230, 255.0)
        )
        fixed = CannyDetector(thresholds=(0.67 * median, 1.33 * median)).detect(image)
        np.testing.assert_array_equal(CannyDetector(thresholds="median").detect(image), fixed)

    def test_matlab_high_threshold_from_independent_histogram(self):
        for seed in (0, 1, 2):
            image = smooth_random(seed=seed)
            detector = CannyDetector()
            low, high = detector.thresholds_for(image)
            magnitude = detector.strength(image).astype(np.float64)
            assert magnitude.max() == pytest.approx(1.0)
            assert high == reference_matlab_high(magnitude)
            assert low == pytest.approx(0.4 * high)
        custom = CannyDetector(percent_not_edges=0.9, threshold_ratio=0.25)
        low, high = custom.thresholds_for(image)
        assert high == reference_matlab_high(custom.strength(image).astype(np.float64), 0.9)
        assert low == pytest.approx(0.25 * high)

    def test_matlab_flat_image_thresholds(self):
        flat = np.full((9, 9), 100, dtype=np.uint8)
        assert CannyDetector().thresholds_for(flat) == pytest.approx((0.4 / 64, 1 / 64))

    def test_matlab_gradient_is_centred_half_a_pixel_right(self):
        image = vertical_step((20, 30), column=15, high=1).astype(np.float64)
        gx, gy = matlab.smooth_gradient(image, math.sqrt(2))
        row = gx[10]
        assert row[14] == pytest.approx(1.0)  # all positive taps on the bright side
        np.testing.assert_allclose(row[14 - 6 : 14], row[15 : 15 + 6][::-1], atol=1e-12)
        assert np.argmax(row) == 14
        np.testing.assert_allclose(gy, 0, atol=1e-12)

    def test_kernels(self):
        gauss, deriv = matlab.derivative_of_gaussian_kernels(math.sqrt(2))
        assert gauss.shape == deriv.shape == (16,)
        assert gauss.sum() == pytest.approx(1.0)
        np.testing.assert_allclose(gauss, gauss[::-1])
        np.testing.assert_allclose(deriv, -deriv[::-1])
        assert deriv[deriv > 0].sum() == pytest.approx(1.0)
        assert deriv[:8].min() > 0 > deriv[8:].max()
        assert matlab.derivative_of_gaussian_kernels(1.0)[0].shape == (8,)
        assert matlab.derivative_of_gaussian_kernels(2.5)[0].shape == (24,)

    def test_imfilter_even_kernel_centre(self):
        signal = np.zeros((1, 9))
        signal[0, 4] = 1.0
        out = matlab.imfilter_1d(signal, np.array([1.0, 2.0, 3.0, 4.0]), axis=1)
        # As conv2(f, h, 'same'): the full convolution h(1..4) at 4..7 (0-based), cropped
        # from index floor(4 / 2) = 2 on, so the impulse response starts 2 samples early.
        np.testing.assert_array_equal(out[0], [0, 0, 1, 2, 3, 4, 0, 0, 0])
        odd = matlab.imfilter_1d(signal.T, np.array([1.0, 0.0, -1.0]), axis=0)
        np.testing.assert_array_equal(odd[:, 0], [0, 0, 0, 1, 0, -1, 0, 0, 0])

    def test_imhist_counts(self):
        values = np.array([0.0, 0.007, 0.0081, 0.5, 1.0, 0.999])
        counts = matlab.imhist_counts(values, 64)
        assert counts.sum() == 6 and counts[0] == 2 and counts[1] == 1
        assert counts[32] == 1 and counts[63] == 2  # 0.5 * 63 = 31.5 rounds up

    def test_canny_thresholds_need_strictly_more_than_the_percentage(self):
        magnitude = np.array([0.0] * 7 + [1.0] * 3).reshape(2, 5)
        # 7 of 10 pixels in bin 1 is not "more than 70%": the first bin that is, is 64.
        assert matlab.canny_thresholds(magnitude) == pytest.approx((0.4, 1.0))
        magnitude.flat[7] = 0.0
        assert matlab.canny_thresholds(magnitude) == pytest.approx((0.4 / 64, 1 / 64))

    def test_local_maxima_keep_ties(self):
        mag = np.zeros((5, 6))
        mag[:, 2:4] = 1.0  # a two-pixel-wide ridge across x
        ix, iy = np.ones_like(mag), np.zeros_like(mag)
        expected = np.zeros_like(mag, dtype=bool)
        expected[1:-1, 2:4] = True  # ">=" on both sides: both plateau pixels survive
        np.testing.assert_array_equal(matlab.canny_local_maxima(ix, iy, mag), expected)

    def test_local_maxima_match_column_major_reference(self):
        rng = np.random.default_rng(4)
        for shape in ((9, 11), (12, 7)):
            ix, iy = rng.normal(size=shape), rng.normal(size=shape)
            ix[2, 3] = 0.0
            iy[4, 4] = 0.0
            mag = np.hypot(ix, iy) + rng.uniform(0, 0.5, size=shape)
            np.testing.assert_array_equal(
                matlab.canny_local_maxima(ix, iy, mag), reference_local_maxima(ix, iy, mag)
            )
        image = smooth_random((20, 22), seed=9) / 255.0
        gx, gy = matlab.smooth_gradient(image, math.sqrt(2))
        mag = np.hypot(gx, gy)
        np.testing.assert_array_equal(
            matlab.canny_local_maxima(gx, gy, mag), reference_local_maxima(gx, gy, mag)
        )

    def test_hysteresis_is_eight_connected(self):
        weak = np.zeros((6, 8), dtype=bool)
        weak[1, 1] = weak[2, 2] = weak[3, 3] = True  # a diagonal chain
        weak[1, 6] = weak[2, 6] = True  # a separate chain without a strong pixel
        strong = np.zeros_like(weak)
        strong[1, 1] = True
        strong[5, 0] = True  # strong but not weak: ignored
        expected = np.zeros_like(weak)
        expected[1, 1] = expected[2, 2] = expected[3, 3] = True
        np.testing.assert_array_equal(matlab.hysteresis(weak, strong), expected)
        assert not matlab.hysteresis(np.zeros_like(weak), strong).any()

    def test_matlab_detect_composes_the_steps(self):
        image = smooth_random(seed=6)
        detector = CannyDetector()
        edges = detector.detect(image)
        strength = detector.strength(image).astype(np.float64)
        low, high = detector.thresholds_for(image)
        assert edges.any() and (strength[edges] > low - 1e-7).all()
        labels, count = ndi.label(edges, structure=np.ones((3, 3)))
        assert (ndi.maximum(strength, labels, np.arange(1, count + 1)) > high - 1e-7).all()
        # Lowering the high threshold (more seeds) can only add edges.
        assert not (edges & ~CannyDetector(percent_not_edges=0.5).detect(image)).any()

    @settings(max_examples=25, deadline=None)
    @given(arrays(np.uint8, st.tuples(st.integers(1, 14), st.integers(1, 14))))
    def test_matlab_properties(self, image):
        detector = CannyDetector()
        edges = detector.detect(image)
        strength = detector.strength(image)
        assert edges.shape == strength.shape == image.shape
        assert np.isfinite(strength).all() and strength.min() >= 0 and strength.max() <= 1
        low, high = detector.thresholds_for(image)
        assert 0 < low < high <= 1
        if edges.any():
            assert not edges[[0, -1], :].any() and not edges[:, [0, -1]].any()
