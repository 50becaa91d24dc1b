"""The Methods table's "defaults chosen" text follows each row's parameters."""

from __future__ import annotations

import pytest

import baselines


@pytest.mark.parametrize("name", ["sobel", "canny", "csm", "sm"])
def test_a_detector_at_its_defaults_says_only_how_they_were_chosen(name):
    detector = baselines.get(name)
    assert detector.defaults_text() == type(detector).defaults_chosen != ""
    # The defaults rebuild the default detector.
    assert baselines.get(name, **type(detector).default_params()).params == detector.params


@pytest.mark.parametrize(
    ("name", "options", "overrides"),
    [
        ("sobel", {"thinning": False}, "thinning=false"),
        ("sobel", {"threshold": 50.0}, "threshold=50.0"),
        ("sobel", {"threshold": "otsu"}, 'threshold="otsu"'),
        ("canny", {"thresholds": (20.0, 60.0)}, "thresholds=[20.0, 60.0]"),
        ("canny", {"thresholds": [50, 150]}, "thresholds=[50.0, 150.0]"),
        ("csm", {"threshold_scale": 0.5}, "threshold_scale=0.5"),
        ("sm", {"threshold": 9.0}, "threshold=9.0"),
    ],
)
def test_parameters_set_in_the_profile_read_as_overrides(name, options, overrides):
    detector = baselines.get(name, **options)
    defaults = type(detector).defaults_chosen
    # Not the documented defaults' story with a suffix: the overrides first, as overrides.
    assert detector.defaults_text() == (
        f"set in the profile: {overrides}, overriding the defaults ({defaults})"
    )
    assert "tuned on ground truth" not in detector.defaults_text()


def test_a_preset_tuned_on_ground_truth_is_labelled_so():
    detector = baselines.get("csm", preset="truth-f1")
    text = detector.defaults_text()
    assert text.startswith(
        "tuned on ground truth: preset truth-f1, fitness 'truth: mean tolerance F1"
    )
    assert "on 36 synthetic scenes (rectangle, triangle, circle)" in text
    assert '; set in the profile: preset="truth-f1", overriding the defaults (' in text
    assert detector.overrides() == {"preset": "truth-f1"}
    # What is set besides the preset is named beside it; the preset's own values are not.
    scaled = baselines.get("csm", preset="truth-f1", threshold_scale=0.5, seams=True)
    assert scaled.overrides() == {"preset": "truth-f1", "threshold_scale": 0.5}
    # The default preset, named or not, is no override and no ground truth.
    for default in (baselines.get("csm", preset="paper-ga"), baselines.get("csm")):
        assert default.overrides() == {} and default.ground_truth_note() == ""
        assert default.defaults_text() == type(default).defaults_chosen


def test_ground_truth_is_read_from_what_the_preset_records(tmp_path):
    import json

    from baselines.csm_detector import load_preset, preset_ground_truth

    configs = [{"m": 2, "n": 3, "threshold": 90.0}]
    # csm-bench optimize's best_configs.json: fitness_name and the image.
    truth = tmp_path / "truth.json"
    truth.write_text(json.dumps({"configs": configs, "fitness_name": "truth", "image": "a.png"}))
    paper = tmp_path / "paper.json"
    paper.write_text(json.dumps({"configs": configs, "fitness_name": "paper"}))
    assert preset_ground_truth(str(truth)) == f"preset {truth}, fitness 'truth' on a.png"
    assert preset_ground_truth(str(paper)) == ""
    assert preset_ground_truth("paper-ga") == ""
    text = baselines.get("csm", preset=str(truth)).defaults_text()
    assert text.startswith(f"tuned on ground truth: preset {truth}, fitness 'truth' on a.png; ")
    assert f'set in the profile: preset="{truth}"' in text
    assert load_preset(str(truth))["configs"][0].threshold == 90.0


def test_sobel_text_never_claims_a_thinning_the_row_does_not_have():
    for thinning in (True, False):
        text = baselines.get("sobel", thinning=thinning).defaults_text()
        assert "thinning on" not in text
        assert ("thinning=false" in text) is (not thinning)


def test_csm_defaults_are_the_presets():
    csm = baselines.get("csm")
    assert type(csm).default_params() == {
        key: csm.params[key] for key in ("configs", "threshold_mode", "seams", "threshold_scale")
    }
    # Other configurations: named, and the seams they fall back to with them as well.
    custom = baselines.get("csm", configs=[[2, 3, 100.0]])
    assert custom.defaults_text().startswith(
        'set in the profile: configs=[{"m": 2, "n": 3, "threshold": 100.0}], '
    )
