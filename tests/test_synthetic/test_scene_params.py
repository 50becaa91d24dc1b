"""synthetic.check_scene_params, check_level and check_sequence_params refuse what the
makers refuse, with the same message, without rendering; what they accept renders, but
for the relations to drawn values that only the maker can check."""

from __future__ import annotations

import math

import numpy as np
import pytest

import synthetic
from synthetic.obstacles import OBSTACLES
from synthetic.walk import check_sequence_params, make_sequence

ODD = [-1, 0, 0.5, 3, 40, 255, 300, math.nan, math.inf, True, "x", [1, 2], 10**7]
SIZE = (24, 32)
# Refusals that depend on the values the seed draws: make_scene's own.
DRAWN = ("Invalid geometry", "Invalid steps", "Invalid frame_width")


def _outcome(call, *args, **kwargs):
    try:
        call(*args, **kwargs)
    except ValueError as exc:
        return str(exc)
    return None


@pytest.mark.parametrize("shape", sorted(synthetic.SHAPES))
def test_flat_shapes(shape):
    names = [*synthetic.SHAPES[shape].params, "antialias", "bogus"]
    for name in names:
        for value in ODD:
            checked = _outcome(synthetic.check_scene_params, shape, size=SIZE, **{name: value})
            made = _outcome(synthetic.make_scene, shape, size=SIZE, **{name: value})
            if checked is not None and name == "steps":
                # Refused both ways; the maker's bound is also one step per pixel of height.
                assert made is not None and made.startswith("Invalid steps"), (value, made)
            elif checked is not None:
                assert made == checked, (name, value)
            elif made is not None:
                assert made.startswith(DRAWN), (name, value, made)


@pytest.mark.parametrize("shape", sorted(OBSTACLES))
def test_obstacles(shape):
    options = {"texture": ODD, "sun": [(1, 0), (45, 30), "x"], "shadows": [True, 1]}
    trials = [(name, value) for name in OBSTACLES[shape].params for value in (-1, 2, 1e9)]
    trials += [(name, value) for name, values in options.items() for value in values]
    trials += [("bogus", 1), ("rolling_shutter", 500), ("antialias", 9)]
    for name, value in trials:
        kwargs = {name: value, "size": (16, 16), "antialias": 1}
        if name == "antialias":
            kwargs["antialias"] = value
        checked = _outcome(synthetic.check_scene_params, shape, **kwargs)
        made = _outcome(synthetic.make_scene, shape, **kwargs)
        assert made == checked, (name, value)


def test_degradation_levels():
    probe = np.zeros((8, 8), np.uint8)
    for kind in [*synthetic.DEGRADATIONS, "bogus"]:
        for level in ODD:
            checked = _outcome(synthetic.check_level, kind, level)
            assert checked == _outcome(synthetic.degrade, probe, kind, level), (kind, level)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"frames": 3},
        {"frames": 300},
        {"frames": 0},
        {"frames": 3, "fps": 0.5},
        {"frames": 3, "texture": 5},
        {"frames": 3, "camera": {}},
        {"frames": 3, "distance": 0.5},
    ],
)
def test_sequences(kwargs):
    checked = _outcome(check_sequence_params, "pole", size=(8, 8), antialias=1, **kwargs)
    assert checked == _outcome(make_sequence, "pole", size=(8, 8), antialias=1, **kwargs)


@pytest.mark.parametrize(
    ("shape", "params"),
    [("rectangle", {"width": 1000, "height": 1000}), ("circle", {"radius": 44})],
)
def test_a_shape_over_the_whole_image_for_every_seed_is_refused_unbuilt(shape, params):
    # The centre lies in the 32x32 image: no pixel centre is farther than 43.8 px from it.
    with pytest.raises(ValueError, match="covers the whole 32x32 image") as checked:
        synthetic.check_scene_params(shape, size=(32, 32), **params)
    for seed in range(3):
        with pytest.raises(ValueError) as made:
            synthetic.make_scene(shape, size=(32, 32), seed=seed, **params)
        assert str(made.value) == str(checked.value)
    synthetic.check_scene_params("circle", size=(32, 32), radius=43)  # may leave an edge
