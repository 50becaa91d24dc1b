"""Body-camera degradations (synthetic.sensor), through synthetic.degrade."""

import numpy as np
import pytest

from synthetic import DEGRADATIONS, degrade, make_scene, sensor


def _step(axis: int, size=(64, 64), low=40, high=200) -> np.ndarray:
    """A step edge across ``axis``: rows (axis 0) or columns (axis 1) change at the middle."""
    image = np.full(size, low, np.uint8)
    if axis == 0:
        image[size[0] // 2 :] = high
    else:
        image[:, size[1] // 2 :] = high
    return image


def _linear(image):
    return (image.astype(float) / 255) ** sensor.GAMMA


class TestMotionBlur:
    @pytest.mark.parametrize("kind", ["motion_blur_vertical", "motion_blur_horizontal"])
    @pytest.mark.parametrize("value", [0, 77, 255])
    def test_flat_image_unchanged(self, kind, value):
        flat = np.full((20, 30), value, np.uint8)
        np.testing.assert_array_equal(degrade(flat, kind, 9), flat)

    def test_vertical_blurs_rows_only(self):
        across = _step(axis=0)  # a horizontal edge: rows change
        along = _step(axis=1)  # a vertical edge: columns change
        np.testing.assert_array_equal(degrade(along, "motion_blur_vertical", 9), along)
        out = degrade(across, "motion_blur_vertical", 9)
        # A 9-pixel streak spreads the edge over 8 rows around it, and no further.
        changed = np.flatnonzero((out != across).any(axis=1))
        assert changed.min() >= 32 - 4 and changed.max() <= 32 + 3 and len(changed) == 8
        assert (np.diff(out[:, 0].astype(int)) >= 0).all()  # monotone across the edge

    def test_horizontal_is_the_transpose(self):
        image = make_scene("triangle", size=(48, 40), seed=2).image
        np.testing.assert_array_equal(
            degrade(image, "motion_blur_horizontal", 7.5),
            degrade(np.ascontiguousarray(image.T), "motion_blur_vertical", 7.5).T,
        )

    @pytest.mark.parametrize("length", [0.5, 1, 2.5, 4, 9, 25.25])
    def test_streak_weights(self, length):
        weights = sensor._segment(length, 0)[0]
        assert len(weights) % 2 == 1 and weights.sum() == pytest.approx(1)
        np.testing.assert_allclose(weights, weights[::-1])  # centred
        # The box covers `length` pixels: every full cell weighs 1/length.
        assert weights.max() == pytest.approx(1 / max(length, 1))

    def test_mean_light_kept_in_linear_units(self):
        image = make_scene("circle", size=(64, 64), seed=1).image
        out = degrade(image, "motion_blur_vertical", 15)
        # The streak integrates light: the mean of linear values barely moves (mirrored
        # borders and 8-bit rounding are the only differences).
        assert abs(_linear(out).mean() - _linear(image).mean()) < 2e-3


# Lengths from a fraction of a pixel to MAX_MOTION, whole, half and odd fractions.
LENGTHS = sorted({*np.linspace(0.05, sensor.MAX_MOTION, 37).tolist(), 0.5, 0.999, 1, 1.001,
                  2, 2.5, 3, 4, 7.25, 9, 25.25, 100})  # fmt: skip


def _line(angle: float, size=65, low=40, high=220) -> np.ndarray:
    """A thin bright line through the centre along ``angle`` (the streak's convention), a
    tent of half-width one pixel across it."""
    return (
        (low + (high - low) * np.clip(1 - np.abs(_across(angle, size)), 0, 1))
        .round()
        .astype(np.uint8)
    )


def _across(angle: float, size=65) -> np.ndarray:
    """Signed distance of each pixel centre from the line through the centre at ``angle``."""
    y, x = np.mgrid[0:size, 0:size] - size // 2
    theta = np.deg2rad(angle)
    return y * np.cos(theta) + x * np.sin(theta)


def _width(image, angle, low=40) -> float:
    """Standard deviation across the line at ``angle`` of the light above the background
    ``low``, in the central disk (away from the borders)."""
    size = image.shape[0]
    y, x = np.mgrid[0:size, 0:size] - size // 2
    central = np.hypot(y, x) <= 15
    light = (_linear(image) - _linear(np.full_like(image, low)))[central]
    d = _across(angle, size)[central]
    return float(np.sqrt((light * d**2).sum() / light.sum()))


class TestMotionBlurAngle:
    """``motion_blur``: a streak along any angle (sensor._segment)."""

    def test_smoke(self):
        image = make_scene("circle", size=(40, 48), seed=3).image
        out = degrade(image, "motion_blur", 9, angle=30)
        assert out.shape == image.shape and out.dtype == np.uint8
        assert (out != image).any()

    @pytest.mark.parametrize(
        ("length", "box"),
        [
            (0.5, [1.0]),
            (1, [1.0]),
            (2, [0.25, 0.5, 0.25]),  # half a cell at each end
            (2.5, [0.3, 0.4, 0.3]),  # 0.75, 1, 0.75 over 2.5
            (3, [1 / 3, 1 / 3, 1 / 3]),
            (4, [0.125, 0.25, 0.25, 0.25, 0.125]),
            (7.25, [0.125 / 7.25, *[1 / 7.25] * 7, 0.125 / 7.25]),  # 1/8 of a cell at each end
        ],
    )
    def test_kernel_is_a_box_at_0_and_90(self, length, box):
        # At 0 and 90 degrees the segment is the centred 1-D box of `length` pixels, each
        # end cell weighing the part of it the box covers.
        for angle, expected in ((0, np.array([box])), (90, np.array([box]).T)):
            kernel = sensor._segment(length, angle)
            assert kernel.shape == expected.shape
            np.testing.assert_allclose(kernel, expected, rtol=0, atol=1e-15)

    @pytest.mark.parametrize("length", LENGTHS)
    def test_kernel_at_90_is_the_kernel_at_0_turned(self, length):
        np.testing.assert_array_equal(sensor._segment(length, 90), sensor._segment(length, 0).T)

    @pytest.mark.parametrize(("angle", "kind"), [(0, "horizontal"), (90, "vertical")])
    def test_degrade_at_0_and_90_is_the_axis_kind(self, angle, kind):
        image = make_scene("triangle", size=(48, 40), seed=2).image
        for length in (0.5, 3, 7.5, 25):
            np.testing.assert_array_equal(
                degrade(image, "motion_blur", length, angle=angle),
                degrade(image, f"motion_blur_{kind}", length),
            )
        # The default angle is 0.
        np.testing.assert_array_equal(
            degrade(image, "motion_blur", 7.5), degrade(image, "motion_blur_horizontal", 7.5)
        )

    @pytest.mark.parametrize("angle", [0, 10, 30, 45, 60, 89.9, 90, 120, 135, 179.99])
    @pytest.mark.parametrize("length", [0.3, 1, 2.5, 9, 25.25, sensor.MAX_MOTION])
    def test_kernel_sums_to_one_and_is_point_symmetric(self, angle, length):
        kernel = sensor._segment(length, angle)
        assert kernel.ndim == 2 and all(n % 2 == 1 for n in kernel.shape)
        assert kernel.sum() == pytest.approx(1, abs=1e-12) and kernel.min() >= 0
        np.testing.assert_allclose(kernel, kernel[::-1, ::-1], rtol=0, atol=1e-15)

    @pytest.mark.parametrize("angle", [0, 30, 45, 120])
    def test_below_one_pixel_is_a_point(self, angle):
        np.testing.assert_array_equal(sensor._segment(0.7, angle), [[1.0]])

    def test_known_values_at_45(self):
        # A 5-pixel segment at 45 degrees crosses the three middle cells of the
        # anti-diagonal along their whole diagonal (sqrt 2 each) and the two corner cells
        # for the rest, (5 - 3 sqrt 2) / 2 each; 45 runs from bottom-left to top-right.
        kernel = sensor._segment(5, 45)
        expected = np.zeros((5, 5))
        expected[[1, 2, 3], [3, 2, 1]] = np.sqrt(2) / 5
        expected[[0, 4], [4, 0]] = (5 - 3 * np.sqrt(2)) / 2 / 5
        np.testing.assert_allclose(kernel, expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sensor._segment(5, 135), expected[:, ::-1], atol=1e-12)

    @pytest.mark.parametrize("length", [9, 15, 25, 40])
    def test_45_spreads_over_length_over_sqrt2_rows_and_columns(self, length):
        dot = np.zeros((71, 71), np.uint8)
        dot[35, 35] = 255
        out = degrade(dot, "motion_blur", length, angle=45)
        lit = np.argwhere(out > 0)
        span = length / np.sqrt(2)
        for axis in (0, 1):
            extent = lit[:, axis].max() - lit[:, axis].min() + 1
            assert span <= extent <= span + 2, (axis, extent, span)
        # Along the anti-diagonal only: up-right of the dot and down-left.
        assert ((lit[:, 0] - 35) == -(lit[:, 1] - 35)).all()

    @pytest.mark.parametrize("angle", [0, 30, 45, 72.5, 100, 160])
    @pytest.mark.parametrize("length", [9, 15])
    def test_parallel_line_barely_changes_perpendicular_spreads(self, angle, length):
        parallel, perpendicular = _line(angle), _line(angle + 90)
        before = _width(parallel, angle)
        assert before < 0.4  # a thin line
        # Along the streak the line's profile across it stays thin ...
        assert _width(degrade(parallel, "motion_blur", length, angle=angle), angle) < 0.5
        # ... across it the profile becomes the box of the streak (std length / sqrt 12).
        spread = _width(degrade(perpendicular, "motion_blur", length, angle=angle), angle + 90)
        assert spread == pytest.approx(np.hypot(length / np.sqrt(12), before), rel=0.05)

    def test_mean_light_kept_in_linear_units(self):
        image = make_scene("circle", size=(64, 64), seed=1).image
        out = degrade(image, "motion_blur", 15, angle=30)
        assert abs(_linear(out).mean() - _linear(image).mean()) < 2e-3

    @pytest.mark.parametrize("angle", [0, 33, 90, 150])
    @pytest.mark.parametrize("value", [0, 77, 255])
    def test_flat_image_unchanged(self, angle, value):
        flat = np.full((20, 30), value, np.uint8)
        np.testing.assert_array_equal(degrade(flat, "motion_blur", 9, angle=angle), flat)


class TestDefocus:
    @pytest.mark.parametrize("radius", [0.3, 1, 2.5, 8])
    def test_disk_weights(self, radius):
        disk = sensor._disk(radius)
        assert disk.shape[0] == disk.shape[1] and disk.shape[0] % 2 == 1
        assert disk.sum() == pytest.approx(1)
        np.testing.assert_allclose(disk, disk.T)
        np.testing.assert_allclose(disk, disk[::-1, ::-1])
        # Area-weighted: the covered area is pi r^2 (within the supersampling error).
        if radius >= 1:
            area = disk / disk.max()
            assert area.sum() == pytest.approx(np.pi * radius**2, rel=0.03)

    def test_point_spreads_into_a_disk(self):
        image = np.zeros((41, 41), np.uint8)
        image[20, 20] = 255
        out = degrade(image, "defocus", 5)
        lit = np.argwhere(out > 0)
        radius = np.hypot(*(lit - 20).T).max()
        assert 4.5 <= radius <= 6.0
        assert out[20, 20] < 255

    def test_isotropic(self):
        image = make_scene("rectangle", size=(48, 48), seed=0).image
        np.testing.assert_array_equal(
            degrade(image, "defocus", 3).T, degrade(np.ascontiguousarray(image.T), "defocus", 3)
        )


class TestLowLight:
    def test_noise_follows_poisson_gaussian_model(self):
        flat = np.full((256, 256), 128, np.uint8)
        stops = 8
        out = degrade(flat, "low_light", stops, seed=0)
        lin = _linear(flat)[0, 0]
        scale = sensor.FULL_WELL * 2.0**-stops
        expected_std = np.sqrt(lin * scale + sensor.READ_NOISE**2) / scale  # linear units
        measured = _linear(out)
        assert abs(measured.mean() - lin) < 0.1 * expected_std + 2e-3
        # 8-bit quantisation adds a little; the shot and read noise dominate at 8 EV.
        assert measured.std() == pytest.approx(expected_std, rel=0.1)

    def test_more_stops_more_noise(self):
        image = make_scene("circle", size=(64, 64), seed=0).image
        spread = [
            np.abs(degrade(image, "low_light", s, seed=1).astype(int) - image).mean()
            for s in (2, 6, 10)
        ]
        assert spread[0] < spread[1] < spread[2]

    def test_seeded(self):
        image = make_scene("circle", size=(32, 32), seed=0).image
        a = degrade(image, "low_light", 8, seed=5)
        np.testing.assert_array_equal(a, degrade(image, "low_light", 8, seed=5))
        assert (a != degrade(image, "low_light", 8, seed=6)).any()


class TestOverExposure:
    def test_clips_highlights_exactly(self):
        ramp = np.tile(np.arange(256, dtype=np.uint8), (2, 1))
        out = degrade(ramp, "over_exposure", 1)
        # Pixels whose linear value doubled reaches white are clipped; the rest brighten.
        white = _linear(ramp) * 2 >= 1
        assert (out[white] == 255).all()
        assert (out >= ramp).all()
        # Every gray level past the darkest few (which round back to themselves) brightens.
        lit = ~white & (ramp >= 8)
        assert (out[lit] > ramp[lit]).all()
        assert (np.diff(out[0].astype(int)) >= 0).all()

    def test_known_value(self):
        # Gray 128 is linear 0.2195; twice that is 0.4390, encoded as 255 * 0.439^(1/2.2).
        out = degrade(np.full((2, 2), 128, np.uint8), "over_exposure", 1)
        assert out[0, 0] == round(255 * (2 * (128 / 255) ** 2.2) ** (1 / 2.2))


class TestVignetting:
    @pytest.mark.parametrize("loss", [0.2, 0.5, 0.8])
    def test_corners_lose_the_stated_fraction(self, loss):
        white = np.full((31, 41), 255, np.uint8)
        out = degrade(white, "vignetting", loss)
        corners = out[[0, 0, -1, -1], [0, -1, 0, -1]]
        expected = round(255 * (1 - loss) ** (1 / sensor.GAMMA))
        assert (corners == expected).all()
        assert out[15, 20] == 255  # the centre keeps all its light
        # Light falls off monotonically from the centre along a row.
        assert (np.diff(out[15, 20:].astype(int)) <= 0).all()

    def test_the_street_cameras_own_falloff(self):
        # The docstring's reference: a bare lens at the default camera's 60 degrees, 4:3,
        # loses 0.57 at the corners by cos^4 alone, and at that level the degradation is
        # that lens's cos^4 at every pixel (its focal length is the camera's).
        from synthetic.pinhole import Camera

        size = (480, 640)
        camera = Camera()
        y, x = np.mgrid[0 : size[0], 0 : size[1]].astype(float)
        rays = camera.rays(x, y, size)
        cos = (rays @ camera.basis()[2]) / np.linalg.norm(rays, axis=-1)
        natural = 1 - cos[0, 0] ** 4
        assert natural == pytest.approx(0.57, abs=0.005)
        linear = np.full(size, 0.9)
        white = np.rint(255 * linear ** (1 / sensor.GAMMA)).astype(np.uint8)
        out = sensor.vignetting(white.astype(float), natural, None)
        np.testing.assert_allclose(_linear(out), _linear(white) * cos**4, rtol=1e-9)

    def test_single_pixel(self):
        one = np.full((1, 1), 200, np.uint8)
        np.testing.assert_array_equal(degrade(one, "vignetting", 0.5), one)


class TestLevels:
    @pytest.mark.parametrize(
        "kind",
        [
            "motion_blur_vertical",
            "motion_blur_horizontal",
            "motion_blur",
            "defocus",
            "low_light",
            "over_exposure",
            "vignetting",
        ],
    )
    def test_above_maximum_is_refused(self, kind):
        spec = DEGRADATIONS[kind]
        with pytest.raises(ValueError, match=rf"Invalid level for {kind}\..*Got: "):
            degrade(np.zeros((4, 4), np.uint8), kind, spec.maximum * 1.5 + 1)

    def test_vignetting_of_one_is_refused(self):
        with pytest.raises(ValueError, match=r"Invalid level for vignetting.*Got: 1"):
            degrade(np.zeros((4, 4), np.uint8), "vignetting", 1)
