"""describe_scenes states what make_scene actually does: levels, ranges, ground truth."""

from __future__ import annotations

import json

import numpy as np
import pytest

import synthetic

SIZE = (60, 80)
SEEDS = range(40)


@pytest.fixture(scope="module")
def described():
    return synthetic.describe_scenes(size=SIZE, contour="perim8")


def test_json_serialisable(described):
    assert json.loads(json.dumps(described)) == described
    assert set(described["shapes"]) == set(synthetic.SHAPES)
    assert described["contour"] == {"name": "perim8", "definition": synthetic.CONTOURS["perim8"]}
    assert described["size"] == list(SIZE)


@pytest.mark.parametrize("shape", list(synthetic.SHAPES))
def test_gray_levels_are_the_image_values(described, shape):
    levels = described["shapes"][shape]["gray_levels"]
    for seed in range(3):
        scene = synthetic.make_scene(shape, size=SIZE, seed=seed)
        assert set(np.unique(scene.image).tolist()) == set(levels.values())
        assert {k: scene.params[k] for k in levels} == levels


@pytest.mark.parametrize("shape", list(synthetic.SHAPES))
def test_drawn_values_fall_in_the_ranges(described, shape):
    entry = described["shapes"][shape]
    position = entry["position"]
    seen = {name: [] for name, d in entry["drawn"].items() if "range" in d}
    for seed in SEEDS:
        params = synthetic.make_scene(shape, size=SIZE, seed=seed).params
        for name in seen:
            low, high = entry["drawn"][name]["range"]
            assert low <= params[name] < high, (name, params[name])
            seen[name].append(params[name])
        assert position["x"][0] <= params["cx"] <= position["x"][1]
        assert position["y"][0] <= params["cy"] <= position["y"][1]
        for name, value in entry["fixed"].items():
            assert params[name] == value
        if shape == "staircase":
            low, high = entry["steps"]["range"]
            assert 1 <= params["steps"] <= high
    for name, values in seen.items():  # the draws spread over the range, not one corner
        low, high = entry["drawn"][name]["range"]
        assert max(values) - min(values) > 0.5 * (high - low), name


def test_drawn_shapes_lie_inside_the_margins():
    margin = synthetic.describe_scenes(["rectangle"], size=SIZE)["margin"]
    for seed in SEEDS:
        scene = synthetic.make_scene("triangle", size=SIZE, seed=seed)
        xy = np.asarray(scene.geometry["vertices"])
        assert xy.min() >= margin - 1e-9
        assert (xy.max(axis=0) <= np.array([SIZE[1], SIZE[0]]) - 1 - margin + 1e-9).all()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"shapes": ["circel"]}, r"Unknown shape 'circel'\. Did you mean 'circle'"),
        ({"contour": "band"}, r"Unknown contour 'band'\. Did you mean 'band2'"),
        ({"size": (4, 4)}, r"Invalid size"),
    ],
)
def test_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        synthetic.describe_scenes(**kwargs)
