"""One interface for every detector: what the runner relies on, checked for each method."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import ndimage

import baselines
import synthetic
from baselines.csm_detector import DEFAULT_PRESET, load_preset, preset_names

# "onnx" needs a user's model description; it has its own tests (test_onnx_model.py).
METHODS = [name for name in baselines.available() if name != "onnx"]


@pytest.fixture(scope="module")
def noisy_scene():
    scene = synthetic.make_scene("rectangle", size=(64, 80), seed=3)
    return scene, synthetic.degrade(scene.image, "gaussian_noise", 10, seed=4)


def test_expected_methods_are_registered():
    assert {"csm", "sm", "sobel", "canny", "hed", "onnx"} <= set(baselines.available())
    assert set(baselines.describe()) == set(baselines.available())


# csm runs every contract test on both of its paths: the compiled kernel (its default)
# and the numpy reference.
CASES = [pytest.param(name, {}, id=name) for name in METHODS]
CASES.append(pytest.param("csm", {"backend": "numpy"}, id="csm-numpy"))


@pytest.mark.parametrize(("name", "options"), CASES)
class TestEveryDetector:
    def test_maps_have_the_image_shape_and_dtypes(self, name, options, noisy_scene):
        _, image = noisy_scene
        detector = baselines.get(name, **options)
        edges = detector.detect(image)
        strength = detector.strength(image)
        assert edges.shape == image.shape and edges.dtype == bool
        assert strength.shape == image.shape and strength.dtype == np.float32
        assert np.isfinite(strength).all()
        if detector.strength_range is not None:
            low, high = detector.strength_range
            assert strength.min() >= low and strength.max() <= high

    def test_finds_part_of_the_contour(self, name, options, noisy_scene):
        scene, image = noisy_scene
        edges = baselines.get(name, **options).detect(image)
        # Every method sees a clear rectangle: at least half of the true contour pixels
        # have a detected pixel within 1 px (themselves or a 4-neighbour).
        near = ndimage.binary_dilation(edges, structure=ndimage.generate_binary_structure(2, 1))
        found = np.count_nonzero(near & scene.contour)
        assert found >= 0.5 * np.count_nonzero(scene.contour), (found, scene.contour.sum())

    def test_rgb_and_gray_agree(self, name, options):
        gray = synthetic.make_scene("circle", size=(48, 48), seed=1).image
        rgb = np.repeat(gray[:, :, None], 3, axis=2)
        detector = baselines.get(name, **options)
        np.testing.assert_array_equal(detector.detect(gray), detector.detect(rgb))

    def test_spec_is_json_and_rebuilds_the_detector(self, name, options, noisy_scene):
        _, image = noisy_scene
        detector = baselines.get(name, **options)
        spec = json.loads(json.dumps(detector.spec()))
        assert spec["method"] == name
        again = baselines.get(spec["method"], **spec["params"])
        np.testing.assert_array_equal(again.detect(image), detector.detect(image))

    def test_sweep_equals_one_detector_per_setting(self, name, options, noisy_scene):
        _, image = noisy_scene
        detector = baselines.get(name, **options)
        if not detector.tunable:
            pytest.fail(f"{name} has nothing to tune: the tuned protocol needs a tune_space")
        settings = detector.tune_space(7)
        swept = detector.detect_sweep(image, settings)
        assert len(swept) == len(settings)
        for setting, edges in zip(settings, swept):
            single = baselines.get(name, **options, **{**detector.params, **setting})
            np.testing.assert_array_equal(
                edges, single.detect(image), err_msg=f"{name} at {setting}"
            )

    def test_unknown_parameter_is_a_clear_error(self, name, options):
        with pytest.raises(ValueError, match=f"method '{name}'.*bogus"):
            baselines.get(name, bogus=1, **options)

    def test_bad_image_is_a_clear_error(self, name, options):
        with pytest.raises(ValueError, match="image"):
            baselines.get(name, **options).detect(np.array([[np.nan, 0.0]]))


class TestRegistry:
    def test_unknown_name_suggests(self):
        with pytest.raises(ValueError, match=r"Unknown method 'cany'\. Did you mean 'canny'\?"):
            baselines.get("cany")

    def test_unknown_name_lists_available(self):
        with pytest.raises(ValueError, match="Available: .*sobel"):
            baselines.get("zzz")

    def test_duplicate_registration_is_refused(self):
        with pytest.raises(ValueError, match="already registered"):

            @baselines.register("canny")
            class Other(baselines.Detector):  # pragma: no cover - never instantiated
                def detect(self, image):
                    return image

                def strength(self, image):
                    return image


class TestCsmDetector:
    def test_threshold_scale_scales_every_threshold(self, noisy_scene):
        import csm

        _, image = noisy_scene
        preset = load_preset(DEFAULT_PRESET)
        scaled = [csm.Config(c.m, c.n, c.threshold * 1.7) for c in preset["configs"]]
        want = csm.combined_edges(
            image, scaled, threshold_mode=preset["threshold_mode"], seams=preset["seams"]
        )
        got = baselines.get("csm", threshold_scale=1.7).detect(image)
        np.testing.assert_array_equal(got, want)

    def test_explicit_configs(self):
        import csm

        image = synthetic.make_scene("triangle", size=(40, 40), seed=0).image
        got = baselines.get("csm", configs=[(4, 2, 30.0)], seams=False).detect(image)
        np.testing.assert_array_equal(got, csm.combined_edges(image, [(4, 2, 30.0)]))

    def test_strength_above_one_is_detect(self, noisy_scene):
        _, image = noisy_scene
        detector = baselines.get("csm")
        np.testing.assert_array_equal(detector.strength(image) > 1, detector.detect(image))

    def test_presets(self, tmp_path):
        assert DEFAULT_PRESET in preset_names()
        path = tmp_path / "p.json"
        path.write_text(json.dumps({"configs": [{"m": 3, "n": 5, "threshold": 9}]}))
        assert baselines.get("csm", preset=str(path)).params["configs"] == [
            {"m": 3, "n": 5, "threshold": 9.0}
        ]
        with pytest.raises(ValueError, match="Unknown CSM preset 'papr-ga'.*'paper-ga'"):
            baselines.get("csm", preset="papr-ga")
        with pytest.raises(ValueError, match="no such file"):
            baselines.get("csm", preset=str(tmp_path / "missing.json"))
        path.write_text("{not json")
        with pytest.raises(ValueError, match="Invalid preset"):
            baselines.get("csm", preset=str(path))

    @pytest.mark.parametrize(
        "params, match",
        [
            ({"threshold_scale": 0}, "threshold_scale"),
            ({"threshold_mode": "mean"}, "threshold_mode"),
            ({"seams": "yes"}, "seams"),
            ({"configs": []}, "configs"),
            ({"configs": [(0, 2, 1.0)]}, "block"),
            ({"backend": "cython"}, "backend"),
        ],
    )
    def test_bad_parameters(self, params, match):
        with pytest.raises(ValueError, match=match):
            baselines.get("csm", **params)

    def test_sm_is_one_block(self):
        import csm

        image = synthetic.make_scene("circle", size=(32, 32), seed=2).image
        got = baselines.get("sm", block=(4, 8), threshold=40.0, seams=False).detect(image)
        np.testing.assert_array_equal(got, csm.submatrix_edges(image, block=(4, 8), threshold=40.0))
        with pytest.raises(ValueError, match="block"):
            baselines.get("sm", block=(0, 1))

    def test_sm_defaults_come_from_the_csm_search(self):
        # SM's defaults are the best one-configuration candidate of the search that chose
        # the csm preset: same images, GA, fitness and budget, no ground truth.
        import json
        from importlib import resources

        from baselines.csm_detector import DEFAULT_PRESET

        text = (resources.files("baselines") / "presets" / f"{DEFAULT_PRESET}.json").read_text()
        singles = [c for c in json.loads(text)["candidates"] if len(c["configs"]) == 1]
        best = max(singles, key=lambda c: c["fitness"])
        params = baselines.get("sm").params
        assert params["block"] == [best["configs"][0]["m"], best["configs"][0]["n"]]
        assert params["threshold"] == best["configs"][0]["threshold"]
        assert params["seams"] is best["seams"]
        assert all(best["fitness"] >= c["fitness"] for c in singles)
