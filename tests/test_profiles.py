"""Profile values that used to pass the loader and fail later, after creating --out."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baselines import Detector, registry
from benchmarks.cli import main
from benchmarks.profiles import load_profile
from benchmarks.runner import run_profile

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
