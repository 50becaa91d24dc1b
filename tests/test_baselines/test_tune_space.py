"""The tuning space of every detector: exactly ``budget`` distinct, valid settings, its own first."""

from __future__ import annotations

import json

import numpy as np
import pytest

import baselines
import synthetic
from baselines import Detector
from baselines.base import MAX_TUNE_BUDGET, hammersley, spread_settings
from csm.options import DEFAULT_BOUNDS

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

    def test_the_largest_budget_is_the_spaces_size(self, name, options):
        detector = baselines.get(name, **options)
        limit = detector.max_tune_budget()
        assert 900 <= limit <= MAX_TUNE_BUDGET
        settings = detector.tune_space(limit)
        assert len({_key(s) for s in settings}) == limit
        with pytest.raises(ValueError) as info:
            detector.tune_space(limit + 1)
        assert str(info.value) == (
            f"Invalid budget. Should be at most {limit}, the distinct settings of the tuning "
            f"space of method {name!r} with these parameters. Got: {limit + 1}"
        )

    def test_sweep_equals_one_detector_per_setting(self, name, options, image):
        detector = baselines.get(name, **options)
        settings = detector.tune_space(6)
        for setting, edges in zip(settings, detector.detect_sweep(image, settings), strict=True):
            single = baselines.get(name, **{**detector.params, **setting})
            np.testing.assert_array_equal(edges, single.detect(image), err_msg=str(setting))


@pytest.mark.parametrize("mode", ["raw", "rms"])
@pytest.mark.parametrize("budget", [12, 24, 300])
def test_csm_samples_sizes_and_threshold_jointly(mode, budget):
    detector = baselines.get("csm", configs=PAIR, threshold_mode=mode, seams=True)
    settings = detector.tune_space(budget)
    assert len(settings) == budget and len({_key(s) for s in settings}) == budget
    assert settings[0] == {"configs": detector.params["configs"], "threshold_scale": 1.0}
    assert detector.tune_space(budget) == settings
    bounds = DEFAULT_BOUNDS[mode]
    low, high = baselines.detector_class("csm").TUNE_CONTRAST
    sides, contrasts = [], []
    for setting in settings[1:]:
        assert setting["threshold_scale"] == 1.0
        (first, *rest) = setting["configs"]
        m, n, t = first["m"], first["n"], first["threshold"]
        # A symmetric pair sharing one threshold (one configuration for a square block).
        assert rest == ([] if m == n else [{"m": n, "n": m, "threshold": t}])
        assert bounds["m"][0] <= m <= bounds["m"][1] and bounds["n"][0] <= n <= bounds["n"][1]
        contrast = t / (1.0 if mode == "rms" else np.sqrt(max(m, n)))
        assert low - 1e-3 <= contrast <= high + 1e-3
        sides.append((m, n))
        contrasts.append(contrast)
        # seams and threshold_mode are the detector's own
        assert detector.with_params(setting).params["seams"] is True
    # Joint, not a grid of one family: the sample spreads over both sides and the contrast.
    ms, ns = zip(*sides, strict=True)
    assert len(set(sides)) >= 0.9 * (budget - 1)
    assert min(ms) <= bounds["m"][0] + 3 and max(ms) >= bounds["m"][1] - 3
    assert min(ns) <= bounds["n"][0] + 3 and max(ns) >= bounds["n"][1] - 3
    assert min(contrasts) < low * 1.5 and max(contrasts) > high / 1.5
    # Low discrepancy: every third of the log-contrast range holds about a third.
    thirds = np.histogram(np.log(contrasts), bins=3, range=(np.log(low), np.log(high)))[0]
    assert thirds.min() >= (budget - 1) // 3 - 1


def test_canny_tunes_both_thresholds():
    settings = baselines.get("canny").tune_space(24)
    assert settings[0] == {"percent_not_edges": 0.7, "threshold_ratio": 0.4}
    assert len({s["percent_not_edges"] for s in settings}) == 24
    assert len({s["threshold_ratio"] for s in settings}) >= 8
    assert all(0.5 <= s["percent_not_edges"] < 1 for s in settings)
    fixed = baselines.get("canny", thresholds=(20.0, 60.0)).tune_space(10)
    assert all(0 <= s["thresholds"][0] <= s["thresholds"][1] for s in fixed)


@pytest.mark.parametrize(
    ("name", "options", "limit"),
    [
        # sigma on the 0.001 grid of [0.05, 1]: 951 values; one more when its own is off it.
        ("canny", {"thresholds": "median"}, 951),
        ("canny", {"thresholds": "median", "sigma": 0.3333}, 952),
        # thresholds on the 0.001 grid of [0.05, 0.95]: 901 values.
        ("hed", {}, 901),
        ("csm", {}, MAX_TUNE_BUDGET),
        ("sobel", {}, MAX_TUNE_BUDGET),
    ],
)
def test_the_largest_budget_of_a_small_space(name, options, limit):
    assert baselines.get(name, **options).max_tune_budget() == limit


@pytest.mark.parametrize("budget", [MAX_TUNE_BUDGET + 1, 10**6, 10**12])
def test_a_budget_beyond_the_maximum_is_refused_at_once(budget):
    # Before any grid of that size is built (10**6 used not to return at all).
    for name in ("csm", "sobel", "canny", "sm"):
        with pytest.raises(
            ValueError, match=rf"^Invalid budget\. Should be at most 1000, .* Got: {budget}$"
        ):
            baselines.get(name).tune_space(budget)
    with pytest.raises(
        ValueError, match=rf"^Invalid budget\. Should be at most 1000\. Got: {budget}$"
    ):
        spread_settings({"x": 0.5}, lambda n: [{"x": float(v)} for v in range(n)], budget)


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        (
            [{"thresh": 5}],
            "Invalid setting. Should be a dict of parameters of method 'sobel' (threshold, "
            "fraction, thinning); unknown: 'thresh'. Got: {'thresh': 5}",
        ),
        (
            {"threshold": 5.0},
            "Invalid settings. Should be a list of dicts of parameters. Got: {'threshold': 5.0}",
        ),
        (None, "Invalid settings. Should be a list of dicts of parameters. Got: None"),
        (
            [{"threshold": 5.0}, None],
            "Invalid setting. Should be a dict of parameters of method 'sobel' (threshold, "
            "fraction, thinning). Got: None",
        ),
        ([{"threshold": -1.0}], "Invalid threshold. Should be a number >= 0"),
    ],
)
def test_bad_settings_are_a_value_error_naming_them(image, settings, message):
    with pytest.raises(ValueError) as info:
        baselines.get("sobel").detect_sweep(image, settings)
    assert str(info.value).startswith(message)


@pytest.mark.parametrize("name", ["csm", "sm", "canny", "hed"])
def test_every_sweep_checks_its_settings(image, name):
    detector = baselines.get(name)
    for settings in ([{"thresh": 5}], {"threshold": 0.5}, None, [[("threshold", 0.5)]]):
        with pytest.raises(ValueError, match=r"^Invalid settings?\. Should be a"):
            detector.detect_sweep(image, settings)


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
    cube = hammersley(9, dims=3)
    np.testing.assert_allclose(cube[:, :2], hammersley(9))
    np.testing.assert_allclose(sorted(cube[:, 2]), np.arange(9) / 9)  # base 3: a permutation
    np.testing.assert_allclose(cube[:4, 2], [0, 1 / 3, 2 / 3, 1 / 9])
    with pytest.raises(
        ValueError, match=r"^Invalid dims\. Should be an integer in \[1, 7\]\. Got: 0$"
    ):
        hammersley(4, dims=0)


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
