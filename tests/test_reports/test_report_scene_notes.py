"""Report text from the run's data: the tuning spaces' widths and the inner4 recall cap."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from reports.claims import ONE_SIDED_RECALL
from reports.sections import scenes, table1
from reports.sections.context import Context


def _ctx(tuning: pd.DataFrame) -> Context:
    return Context(
        table=pd.DataFrame(),
        tuning=tuning,
        metadata={},
        results_dir=Path("."),
        out=Path("."),
        paper=pd.DataFrame(),
        labels=[],
        colors={},
    )


def test_space_text_gives_each_methods_ranges_over_its_settings():
    settings = {
        "csm": [
            {"configs": [{"m": 29, "n": 32, "threshold": 144.9}], "threshold_scale": 1.0},
            {"configs": [{"m": 3, "n": 2, "threshold": 17.3}, {"m": 2, "n": 3, "threshold": 17.3}]},
        ],
        "canny": [{"percent_not_edges": 0.7, "threshold_ratio": 0.4}, {"percent_not_edges": 0.9}],
        "sobel": [
            {"threshold": "matlab", "thinning": True},
            {"threshold": 8.0},
            {"threshold": 1.0},
        ],
    }
    rows = [
        {"label": label, "setting": i, "params": json.dumps(p), "seed": seed}
        for label, space in settings.items()
        for i, p in enumerate(space)
        for seed in (100, 101)  # a setting scored on several cases is counted once
    ]
    text = table1._space_text(_ctx(pd.DataFrame(rows)))
    assert (
        "csm, 2 settings: configs.m 2 to 29, configs.n 2 to 32, configs.threshold 17.3 to 144.9"
        in text
    )
    assert "threshold_scale 1;" in text
    assert "canny, 2 settings: percent_not_edges 0.7 to 0.9, threshold_ratio 0.4;" in text
    # Words listed, numbers as a range: a True is not the number 1.
    assert 'sobel, 3 settings: threshold "matlab" or 1 to 8, thinning true.' in text
    assert table1._space_text(_ctx(pd.DataFrame())) == ""


def test_inner4_cap_is_stated_for_multi_region_groups_only():
    entry = {"contour": {"name": "inner4"}, "shapes": {"door": {}, "staircase": {}}}
    (paragraph,) = scenes._one_sided_text("navigation", entry)
    cap = ONE_SIDED_RECALL["staircase"]
    assert f"{cap:.2f} on the staircase (F1 about {2 * cap / (1 + cap):.2f})" in paragraph.text
    assert "both sides of every internal boundary are truth pixels" in paragraph.text
    assert (
        scenes._one_sided_text("shapes", {"contour": {"name": "inner4"}, "shapes": {"circle": {}}})
        == []
    )
    # Another definition: the cap is inner4's, so nothing is said.
    assert scenes._one_sided_text("navigation", {**entry, "contour": {"name": "outer"}}) == []
