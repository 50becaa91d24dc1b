"""Keys a profile sets in one place only: a scene's size and seed, a walk's frames, fps
and skew are refused in ``params``, naming the key, not a TypeError from the generator."""

from __future__ import annotations

import pytest

from benchmarks.running.profiles import load_profile

HEAD = """
name = "reserved"
size = [64, 64]
seeds = [0]

[[methods]]
name = "sobel"
"""
SCENES = """
[[scenes]]
group = "shapes"
shapes = ["rectangle"]
{extra}
"""
WALK = """
[[sequences]]
obstacle = "pole"
frames = 3
params = {{ {param} }}
"""


def _load(tmp_path, text):
    path = tmp_path / "reserved.toml"
    path.write_text(HEAD + text)
    return load_profile(path)


@pytest.mark.parametrize(
    "extra, needle",
    [
        ("params = { size = [10, 10] }", "scenes[0]: 'size' is not a scene parameter here"),
        ("params = { seed = 3 }", "scenes[0]: 'seed' is not a scene parameter here"),
        ("sweep = { seed = [1, 2] }", "scenes[0]: 'seed' is not a scene parameter here"),
    ],
)
def test_scene_params(tmp_path, extra, needle):
    with pytest.raises(ValueError, match="Invalid profile") as info:
        _load(tmp_path, SCENES.format(extra=extra))
    assert needle in str(info.value)


@pytest.mark.parametrize(
    "param, needle",
    [
        ("frames = 5", "'frames' is not a parameter here; give the sequence's 'frames' key"),
        ("fps = 5", "'fps' is not a parameter here; give the sequence's 'fps' key"),
        ("rolling_shutter = 40", "'rolling_shutter' is not a parameter here"),
    ],
)
def test_walk_params(tmp_path, param, needle):
    with pytest.raises(ValueError, match="Invalid profile") as info:
        _load(tmp_path, SCENES.format(extra="") + WALK.format(param=param))
    assert f"sequences[0].params: {needle}" in str(info.value)


@pytest.mark.parametrize(
    "degradations, needle",
    [
        ("{ gaussian_noise = [nan] }", "should hold finite numbers >= 0. Got: nan"),
        ("{ gaussian_noise = [inf] }", "should hold finite numbers >= 0. Got: inf"),
        ("{ blur = [1.5, 1.5] }", "should hold distinct levels. Got: [1.5, 1.5]"),
        ("{ none = [1] }", "'scenes[0].degradations.none' should be [0]"),
    ],
)
def test_degradation_levels(tmp_path, degradations, needle):
    text = SCENES.format(extra=f"degradations = {degradations}")
    with pytest.raises(ValueError, match="Invalid profile") as info:
        _load(tmp_path, text)
    assert needle in str(info.value)
