"""Profile values that used to pass the loader and fail later, after creating --out."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baselines import Detector, registry
from benchmarks.cli import main
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import run_profile

PROFILE = """
name = "tiny"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "{method}"
tune = {tune}

[[scenes]]
group = "shapes"
shapes = ["circle"]
"""


def _profile(tmp_path, *, method="sobel", tune="false", top="") -> str:
    path = tmp_path / "p.toml"
    path.write_text(top + PROFILE.format(method=method, tune=tune))
    return str(path)


class Flat(Detector):
    """A detector with nothing to tune (the base class's tune_space)."""

    name = "flat"

    def detect(self, image):
        return np.zeros(image.shape[:2], bool)

    def strength(self, image):
        return np.zeros(image.shape[:2], np.float32)


class TestMaxDist:
    @pytest.mark.parametrize(
        "text, shown",
        [("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"), ("0", "0"), ("true", "True")],
    )
    def test_not_a_finite_positive_number(self, tmp_path, capsys, text, shown):
        path = _profile(tmp_path, top=f"max_dist = {text}\n")
        out = tmp_path / "out"
        assert main(["run", "--profile", path, "--out", str(out), "--no-report"]) == 2
        assert capsys.readouterr().err == (
            f"csm-bench run: error: Invalid profile {path}: 'max_dist' should be a finite "
            f"number > 0. Got: {shown}\n"
        )
        assert not out.exists()  # nothing is created before the profile is valid

    def test_an_integer_is_taken_as_a_float(self, tmp_path):
        assert load_profile(_profile(tmp_path, top="max_dist = 2\n")).max_dist == 2.0


class TestShapes:
    @pytest.mark.parametrize(
        "shape, shown", [('["circle"]', "['circle']"), ("{a = 1}", "{'a': 1}")]
    )
    def test_not_a_string(self, tmp_path, shown, shape):
        # A list or a table as a shape used to end in "TypeError: unhashable type".
        path = tmp_path / "p.toml"
        path.write_text(PROFILE.format(method="sobel", tune="false").replace('"circle"', shape))
        with pytest.raises(ValueError) as info:
            load_profile(path)
        assert str(info.value).startswith(
            f"Invalid profile {path}: scenes[0]: Unknown shape {shown}."
        )


class TestTune:
    def test_tune_with_nothing_to_tune(self, tmp_path, monkeypatch):
        monkeypatch.setitem(registry._REGISTRY, "flat", Flat)
        path = _profile(tmp_path, method="flat", tune="true")
        with pytest.raises(ValueError) as info:
            load_profile(path)
        assert str(info.value) == (
            f"Invalid profile {path}: methods[0]: 'tune' is true, but method 'flat' has "
            "nothing to tune"
        )
        assert load_profile(_profile(tmp_path, method="flat")).methods[0].tune is False

    def test_run_profile_checks_before_creating_out(self, tmp_path, monkeypatch):
        # A Profile built in code skips the loader: run_profile refuses it, creating nothing.
        monkeypatch.setitem(registry._REGISTRY, "flat", Flat)
        profile = load_profile(_profile(tmp_path, method="flat"))
        tuned = dataclasses.replace(profile.methods[0], tune=True)
        profile = dataclasses.replace(profile, methods=(tuned,))
        out = tmp_path / "out"
        with pytest.raises(ValueError, match="^Method 'flat' has tune = true but nothing to tune"):
            run_profile(profile, out, progress=False)
        assert not out.exists()


def _refuse_building(monkeypatch):
    """Every detector constructor and every scene, walk and degradation maker raises."""
    import importlib

    import baselines
    import synthetic

    def built(*args, **kwargs):
        raise AssertionError("load_profile built a detector or rendered a scene")

    for name in registry.BUILTIN:
        monkeypatch.setattr(baselines.detector_class(name), "__init__", built)
    for module, names in [
        (synthetic, ("make_scene", "degrade", "apply_degradations")),
        ("synthetic.scene", ("make_scene", "build_shape", "render")),
        ("synthetic.street", ("make_street",)),
        ("synthetic.walk", ("make_sequence", "make_street")),
        ("synthetic.degrade", ("degrade",)),
    ]:
        if isinstance(module, str):
            module = importlib.import_module(module)
        for attribute in names:
            monkeypatch.setattr(module, attribute, built)


CHECKED = """
name = "checked"
size = [48, 64]
seeds = [0]
tuning_seeds = [100]
tune_budget = 12

[[methods]]
name = "canny"
params = {{ thresholds = "median" }}
tune = true

[[methods]]
name = "csm"
params = {{ configs = [[4, 2, 30.0], [2, 4, 30.0]] }}
tune = true

[[methods]]
name = "hed"
params = {{ threshold = 0.4 }}

[[scenes]]
group = "shapes"
shapes = ["circle", "rectangle"]
params = {{ {scene} }}
sweep = {{ {sweep} }}
degradations = {{ {degradations} }}
tune = true

[[scenes]]
group = "street"
shapes = ["stairs_up"]
params = {{ {street} }}

[[sequences]]
obstacle = "pole"
frames = {frames}
params = {{ {walk} }}
"""
VALID = {
    "scene": "foreground = 180",
    "sweep": "background = [20, 90]",
    "degradations": "gaussian_noise = [0, 10], blur = [1]",
    "street": "steps = 4, texture = 0.5",
    "frames": "3",
    "walk": "texture = 0.5",
}


class TestCheckedWithoutBuilding:
    """load_profile checks against the declared parameters: it builds no detector and
    renders no scene, walk or degradation, and still names the key and the value."""

    def _load(self, tmp_path, **changes):
        path = tmp_path / "checked.toml"
        path.write_text(CHECKED.format(**{**VALID, **changes}))
        return load_profile(path), path

    def test_valid_profiles_load_with_every_maker_refusing(self, tmp_path, monkeypatch):
        _refuse_building(monkeypatch)
        profile, _ = self._load(tmp_path)
        assert [m.name for m in profile.methods] == ["canny", "csm", "hed"]
        assert profile.sequences[0].obstacle == "pole"
        for name in ("quick", "full", "wearable"):
            assert load_profile(name).name == name

    @pytest.mark.parametrize(
        ("change", "message"),
        [
            (
                {"scene": "radius = -3"},
                "scenes[0].sweep.background = 20 (shape 'circle'): Invalid radius for shape "
                "'circle'. "
                "Should be a finite number > 0 and <= 1000000. Got: -3",
            ),
            (
                {"scene": "foreground = 90"},
                "scenes[0].sweep.background = 90 (shape 'circle'): Invalid intensities for shape "
                "'circle': foreground and background must differ (adjacent regions). "
                "Got: foreground=90, background=90",
            ),
            (
                {"scene": "cx = 64"},
                "scenes[0].sweep.background = 20 (shape 'circle'): Invalid cx for shape 'circle'. "
                "Should be a "
                "finite number >= 0 and <= 63 (the shape's centre lies in the image). Got: 64",
            ),
            (
                {"sweep": "background = [20, 300]"},
                "scenes[0].sweep.background = 300 (shape 'circle'): Invalid background for "
                "shape 'circle'. Should be a finite number >= 0 and <= 255. Got: 300",
            ),
            (
                {"scene": "radius = 3"},
                "scenes[0].sweep.background = 20 (shape 'rectangle'): Unknown parameter 'radius' "
                "for shape "
                "'rectangle'.",
            ),
            (
                {"degradations": "blur = [1, 1000]"},
                "'scenes[0].degradations.blur': Invalid level for blur. Should be a finite "
                "number >= 0 and <= ",
            ),
            (
                {"street": "steps = 50"},
                "scenes[1].params (shape 'stairs_up'): Invalid steps for shape 'stairs_up'. "
                "Should be an integer in [2, 20]. Got: 50",
            ),
            (
                {"street": "texture = 5"},
                "scenes[1].params (shape 'stairs_up'): Invalid texture. Should be a number in "
                "[0.0, 2.0]. Got: 5",
            ),
            (
                {"frames": "300"},
                "sequences[0].frames: Invalid frames for shape 'pole': 300 frames at 30.0 fps end ",
            ),
            (
                {"walk": "sun = [1, 0]"},
                "sequences[0]: Invalid sun elevation. Should be a number in [5.0, 90.0]. Got: 1",
            ),
        ],
    )
    def test_a_bad_scene_value_is_refused_naming_the_key(
        self, tmp_path, monkeypatch, change, message
    ):
        _refuse_building(monkeypatch)
        with pytest.raises(ValueError) as info:
            self._load(tmp_path, **change)
        assert str(info.value).startswith(f"Invalid profile {tmp_path / 'checked.toml'}: ")
        assert message in str(info.value)

    @pytest.mark.parametrize(
        ("old", "new", "message"),
        [
            (
                "threshold = 0.4 }",
                "threshold = 1.5 }",
                "methods[2].params: Invalid threshold. Should be in [0, 1]. Got: 1.5",
            ),
            (
                'thresholds = "median" }',
                'thresholds = "median", gaussian_sigma = 2.0 }',
                "methods[0].params: Invalid gaussian_sigma. It applies only to "
                "thresholds=matlab; thresholds is 'median'. Got: 2.0",
            ),
            (
                "configs = [[4, 2, 30.0], [2, 4, 30.0]]",
                "configs = [[4, 0, 30.0]]",
                "methods[1].params: Invalid configs [[4, 0, 30.0]]: Invalid block",
            ),
            (
                "configs = [[4, 2, 30.0], [2, 4, 30.0]]",
                'preset = "papr-ga"',
                "methods[1].params: Unknown CSM preset 'papr-ga'. Did you mean 'paper-ga'?",
            ),
            (
                "tune_budget = 12",
                "tune_budget = 952",
                "'tune_budget' should be at most 951 for methods[0] (method 'canny', params "
                "{'thresholds': 'median'}), whose tuning space has 951 distinct settings. "
                "Got: 952",
            ),
        ],
    )
    def test_a_bad_method_value_is_refused_naming_the_key(
        self, tmp_path, monkeypatch, old, new, message
    ):
        _refuse_building(monkeypatch)
        path = tmp_path / "checked.toml"
        path.write_text(CHECKED.format(**VALID).replace(old, new))
        with pytest.raises(ValueError) as info:
            load_profile(path)
        assert str(info.value).startswith(f"Invalid profile {path}: {message}")
