"""The tuning space of every detector: exactly ``budget`` distinct, valid settings, its own first."""

from __future__ import annotations

import json

import numpy as np
import pytest

import baselines
import synthetic
from baselines import Detector
from baselines.registry import hammersley, spread_settings

PAIR = [[2, 3, 120.0], [3, 2, 120.0]]

# (method, options): the shipped methods in their default mode and in their other modes.
VARIANTS = [
    pytest.param("sobel", {}, id="sobel"),
    pytest.param("sobel", {"threshold": 50.0}, id="sobel-fixed"),
    pytest.param("sobel", {"threshold": "fraction", "fraction": 0.3}, id="sobel-fraction"),
    pytest.param("sobel", {"thinning": False}, id="sobel-nothinning"),
    pytest.param("canny", {}, id="canny"),
    pytest.param("canny", {"thresholds": "median"}, id="canny-median"),
    pytest.param("canny", {"thresholds": (20.0, 60.0)}, id="canny-fixed"),
    pytest.param("csm", {"configs": PAIR}, id="csm"),
    pytest.param("csm", {"configs": PAIR, "threshold_scale": 0.5, "seams": True}, id="csm-scaled"),
    pytest.param("csm", {"configs": [[2, 3, 40.0]], "threshold_mode": "rms"}, id="csm-rms"),
    pytest.param("sm", {}, id="sm"),
    pytest.param("hed", {}, id="hed"),
]
BUDGETS = [1, 2, 5, 12, 24, 37]


def _key(setting: dict) -> str:
    return json.dumps(setting, sort_keys=True)


@pytest.fixture(scope="module")
def image():
    scene = synthetic.make_scene("triangle", size=(40, 48), seed=2)
    return synthetic.degrade(scene.image, "gaussian_noise", 15, seed=5)


@pytest.mark.parametrize(("name", "options"), VARIANTS)
class TestTuneSpace:
    @pytest.mark.parametrize("budget", BUDGETS)
    def test_exactly_budget_distinct_valid_settings_own_first(self, name, options, budget):
        detector = baselines.get(name, **options)
        settings = detector.tune_space(budget)
        assert len(settings) == budget
        assert len({_key(s) for s in settings}) == budget
        own = settings[0]
        assert own == {key: detector.params[key] for key in own}  # the detector's own
        for setting in settings:
            twin = detector.with_params(setting)  # valid: the constructor's checks passed
            got = json.loads(json.dumps(twin.spec()["params"]))
            want = json.loads(json.dumps(setting))
            assert {key: got[key] for key in want} == want
        assert detector.tune_space(budget) == settings  # deterministic

    def test_sweep_equals_one_detector_per_setting(self, name, options, image):
        detector = baselines.get(name, **options)
        settings = detector.tune_space(6)
        for setting, edges in zip(settings, detector.detect_sweep(image, settings), strict=True):
            single = baselines.get(name, **{**detector.params, **setting})
            np.testing.assert_array_equal(edges, single.detect(image), err_msg=str(setting))


def test_csm_spends_its_budget_on_sizes_and_thresholds():
    detector = baselines.get("csm", configs=PAIR)
    settings = detector.tune_space(24)
    families = {}
    for setting in settings[1:]:
        blocks = tuple((c["m"], c["n"]) for c in setting["configs"])
        families.setdefault(blocks, set()).add(
            (setting["threshold_scale"], *(c["threshold"] for c in setting["configs"]))
        )
    # Its own pair under 8 threshold scales, then 2x16 + 16x2 and 4x8 + 8x4 pairs.
    assert {blocks: len(v) for blocks, v in families.items()} == {
        ((2, 3), (3, 2)): 8,
        ((2, 16), (16, 2)): 8,
        ((4, 8), (8, 4)): 7,
    }
    # A pair shares one threshold, in gray levels per pixel of the longer side.
    thresholds = sorted(c[1] for c in families[((2, 16), (16, 2))])
    assert thresholds[0] == pytest.approx(10 * 4) and thresholds[-1] == pytest.approx(160 * 4)


def test_canny_tunes_both_thresholds():
    settings = baselines.get("canny").tune_space(24)
    assert settings[0] == {"percent_not_edges": 0.7, "threshold_ratio": 0.4}
    assert len({s["percent_not_edges"] for s in settings}) == 24
    assert len({s["threshold_ratio"] for s in settings}) >= 8
    assert all(0.5 <= s["percent_not_edges"] < 1 for s in settings)
    fixed = baselines.get("canny", thresholds=(20.0, 60.0)).tune_space(10)
    assert all(0 <= s["thresholds"][0] <= s["thresholds"][1] for s in fixed)


def test_own_setting_on_the_grid_still_gives_the_budget():
    # 0.5 is the middle point of the 23-point grid of [0.05, 0.95].
    grid = [{"threshold": float(t)} for t in np.round(np.linspace(0.05, 0.95, 23), 3)]
    assert {"threshold": 0.5} in grid
    settings = baselines.get("hed").tune_space(24)
    assert len({_key(s) for s in settings}) == 24 and settings[0] == {"threshold": 0.5}


def test_spread_settings_and_hammersley():
    def grid(count):
        return [{"x": float(v)} for v in np.linspace(0, 1, count)]

    assert spread_settings({"x": 2.0}, grid, 3) == [{"x": 2.0}, {"x": 0.0}, {"x": 1.0}]
    # The own point on the grid: a finer grid, cut to the budget.
    assert spread_settings({"x": 0.5}, grid, 4) == [
        {"x": 0.5},
        {"x": 0.0},
        {"x": 1 / 3},
        {"x": 2 / 3},
    ]
    with pytest.raises(ValueError, match=r"^Invalid budget\. Should be an integer >= 1\. Got: 0$"):
        spread_settings({"x": 0.5}, grid, 0)
    points = hammersley(8)
    np.testing.assert_allclose(points[:, 0], (np.arange(8) + 0.5) / 8)
    np.testing.assert_allclose(sorted(points[:, 1]), np.arange(8) / 8)  # a permutation


class Flat(Detector):
    """A detector with nothing to tune."""

    name = "flat"

    def detect(self, image):
        return np.zeros(np.shape(image)[:2], bool)

    def strength(self, image):
        return np.zeros(np.shape(image)[:2], np.float32)


def test_nothing_to_tune():
    assert not Flat().tunable and baselines.get("sobel").tunable
    with pytest.raises(ValueError, match="^Method 'flat' has nothing to tune"):
        Flat().tune_space(4)
    with pytest.raises(
        ValueError, match=r"^Invalid budget\. Should be an integer >= 1\. Got: True$"
    ):
        baselines.get("sobel").tune_space(True)
