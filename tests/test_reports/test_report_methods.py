"""How each method's parameters were chosen, as the report says it: the Methods table, the
caption of Table 1 (a) and the introduction follow the run's profile."""

from __future__ import annotations

import json

import pytest

from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import run_profile
from reports import build_report

SHAPES = """
[[scenes]]
group = "shapes"
shapes = ["rectangle", "triangle", "circle"]
"""
DEFAULTS = (
    """
name = "defaults"
description = "every method at its defaults"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "csm"

[[methods]]
name = "sobel"

[[methods]]
name = "canny"
"""
    + SHAPES
)
# No description; csm on the preset tuned on ground truth, Sobel and Canny set otherwise.
OVERRIDES = (
    """
name = "overrides"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "csm"
params = { preset = "truth-f1" }

[[methods]]
name = "sobel"
params = { threshold = "otsu" }

[[methods]]
name = "canny"
params = { thresholds = [50, 150] }
"""
    + SHAPES
)


def _report(tmp_path_factory, text: str, name: str):
    folder = tmp_path_factory.mktemp(name)
    (folder / "p.toml").write_text(text)
    run_profile(
        load_profile(folder / "p.toml"),
        folder / "run",
        executor=LocalExecutor(workers=1),
        progress=False,
        save_maps=False,
    )
    build_report(folder / "run", out=folder / "run" / "report")
    return folder / "run"


@pytest.fixture(scope="module")
def defaults(tmp_path_factory):
    return _report(tmp_path_factory, DEFAULTS, "defaults")


@pytest.fixture(scope="module")
def overrides(tmp_path_factory):
    return _report(tmp_path_factory, OVERRIDES, "overrides")


def _markdown(run) -> str:
    return (run / "report" / "report.md").read_text(encoding="utf-8")


def _table1a_text(run) -> str:
    (text,) = [line for line in _markdown(run).splitlines() if line.startswith("Pixel-exact")]
    return text


def _methods(run) -> dict:
    return json.loads((run / "metadata.json").read_text())["methods"]


def test_at_the_defaults_none_was_chosen_on_ground_truth(defaults):
    methods = _methods(defaults)
    assert {lab: m["overrides"] for lab, m in methods.items()} == {
        "csm": {},
        "sobel": {},
        "canny": {},
    }
    assert not any(m["tuned_on_ground_truth"] for m in methods.values())
    assert methods["csm"]["defaults_chosen"].startswith("the paper's own procedure")
    text = _table1a_text(defaults)
    assert "each method with its profile parameters, none chosen on ground truth: " in text
    assert "MATLAB-parity thresholds for Sobel and Canny" in text
    assert "tuned on ground truth" not in text


def test_a_preset_tuned_on_ground_truth_is_labelled_so(overrides):
    methods = _methods(overrides)
    csm = methods["csm"]
    assert csm["tuned_on_ground_truth"] is True and csm["overrides"] == {"preset": "truth-f1"}
    assert csm["defaults_chosen"].startswith("tuned on ground truth: preset truth-f1, fitness ")
    # The Methods table's row says it, the caption of Table 1 (a) names it.
    (row,) = [
        line
        for line in _markdown(overrides).splitlines()
        if line.startswith("| csm | csm | {") and "| Combined submatrix method" in line
    ]
    assert "| tuned on ground truth: preset truth-f1" in row
    text = _table1a_text(overrides)
    assert "none chosen on ground truth" not in text
    assert "Chosen on ground truth: `csm` (tuned on ground truth, see its Methods row)" in text


def test_parameters_set_in_the_profile_read_as_overrides(overrides):
    methods = _methods(overrides)
    assert methods["sobel"]["overrides"] == {"threshold": "otsu"}
    assert methods["canny"]["overrides"] == {"thresholds": [50.0, 150.0]}
    assert methods["sobel"]["tuned_on_ground_truth"] is False
    for label, setting in (("sobel", 'threshold="otsu"'), ("canny", "thresholds=[50.0, 150.0]")):
        assert methods[label]["defaults_chosen"].startswith(
            f"set in the profile: {setting}, overriding the defaults (MATLAB edge(I, "
        )
    text = _table1a_text(overrides)
    assert (
        'the profile sets otherwise `csm` preset="truth-f1"; `sobel` threshold="otsu"; '
        "`canny` thresholds=[50.0, 150.0]." in text
    )


def test_the_introduction_follows_the_profile(defaults, overrides, tmp_path):
    intro = _markdown(defaults).splitlines()[2]
    assert intro.startswith("Built from the profile `defaults` (every method at its defaults): ")
    assert "quick" not in intro
    intro = _markdown(overrides).splitlines()[2]
    assert intro.startswith("Built from the profile `overrides`: 32x32 scenes")
    assert "()" not in intro and "quick" not in intro
    # The shipped quick profile's results, and only those, are called a smoke grid.
    metadata = json.loads((defaults / "metadata.json").read_text())
    metadata["profile"]["source"] = "'quick' (shipped)"
    (defaults / "metadata.json").write_text(json.dumps(metadata))
    build_report(defaults, out=tmp_path / "report")
    intro = (tmp_path / "report" / "report.md").read_text().splitlines()[2]
    assert intro.endswith(
        "The `quick` profile is a CI-sized smoke grid; quote the `full` profile's numbers."
    )
