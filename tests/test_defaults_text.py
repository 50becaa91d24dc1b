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
    ("name", "options", "suffix"),
    [
        ("sobel", {"thinning": False}, "; set otherwise: thinning=false"),
        ("sobel", {"threshold": 50.0}, "; set otherwise: threshold=50.0"),
        ("canny", {"thresholds": (20.0, 60.0)}, "; set otherwise: thresholds=[20.0, 60.0]"),
        ("csm", {"threshold_scale": 0.5}, "; set otherwise: threshold_scale=0.5"),
        ("sm", {"threshold": 9.0}, "; set otherwise: threshold=9.0"),
    ],
)
def test_parameters_set_otherwise_are_named(name, options, suffix):
    detector = baselines.get(name, **options)
    assert detector.defaults_text() == type(detector).defaults_chosen + suffix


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
    assert (
        '; set otherwise: configs=[{"m": 2, "n": 3, "threshold": 100.0}]' in custom.defaults_text()
    )
