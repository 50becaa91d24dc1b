"""Wearable conditions: obstacle-level scores in the runner, the rolling-shutter degradation
of a profile, the report's "Wearable conditions" section and its claims row."""

from __future__ import annotations

import json
import math
import textwrap

import numpy as np
import pandas as pd
import pytest

import baselines
import synthetic
from bench_common.results import read_results, write_results
from bench_common.results.sequences import part_table
from bench_common.results.timing import write_timing
from benchmarks.checks.regression import baseline_from_table, compare, load_baseline, save_baseline
from benchmarks.metrics import METRICS
from benchmarks.metrics.parts import obstacle_scores, part_orientation
from benchmarks.running import engine, runner, tasks
from benchmarks.running.cases import SCENE_DEGRADATIONS, Case, render_case
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import run_profile
from reports.build import build_report
from reports.claims import CLAIMS, evaluate_claims
from reports.claims.checks import wearable_hv
from reports.sections.wearable import _distance_blocks, _overall_table, _recall_table
from reports.sections.wearable_tables import (
    first_step_distances,
    part_recall_summary,
    real_time_methods,
    wearable_rows,
)

SIZE = (48, 64)
OBSTACLE_COLUMNS = [
    "part_recall",
    "part_recall_horizontal",
    "part_recall_vertical",
    "first_nosing_found",
    "ground_false_rate",
]


def _write(tmp_path, text: str, name: str = "p.toml") -> str:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


STREET = """
    name = "street"
    size = [48, 64]
    seeds = [0]
    [[methods]]
    name = "canny"
    [[scenes]]
    group = "flat"
    shapes = ["rectangle"]
    [[scenes]]
    group = "street"
    shapes = ["stairs_up", "curb", "pole"]
    degradations = {{ {degradations} }}
"""
DEGRADATIONS = "none = [0], rolling_shutter = [30], low_light = [8]"


class Oracle(baselines.Detector):
    """Returns the true contour of the image it is given (looked up by its bytes)."""

    truths: dict = {}

    def detect(self, image):
        return self.truths[np.ascontiguousarray(image).tobytes()].copy()

    def strength(self, image):
        return self.detect(image).astype(np.float32)


@pytest.fixture
def oracle(monkeypatch):
    """The runner in this process, every method the oracle, every scene's truth recorded."""
    detector = Oracle()
    real = tasks.render_case

    def render(case):
        scene, image = real(case)
        Oracle.truths[image.tobytes()] = np.asarray(scene.contour)
        return scene, image

    monkeypatch.setattr(tasks, "render_case", render)
    for module in (runner, tasks):  # the parent's detectors and the worker's
        monkeypatch.setattr(module, "detector_for", lambda method, params, **_: detector)
    monkeypatch.setattr(engine, "_WARMED", set())
    monkeypatch.setattr(tasks, "_SCENES", {})
    return detector


class TestObstacleScores:
    def test_registered_with_direction_and_unit(self):
        for name in OBSTACLE_COLUMNS:
            assert METRICS[name].family == "obstacle" and METRICS[name].unit == "fraction"
        assert not METRICS["ground_false_rate"].higher_is_better
        assert METRICS["part_recall"].higher_is_better

    def test_not_applicable_is_nan(self):
        gt = np.zeros((8, 8), bool)
        gt[2, 1:6] = True
        scores = obstacle_scores(gt, gt)
        assert all(math.isnan(scores[name]) for name in OBSTACLE_COLUMNS)

    def test_orientation_of_the_parts_of_each_obstacle(self):
        orientations = {
            shape: {
                k: part_orientation(v)
                for k, v in synthetic.make_scene(shape, size=(120, 160)).parts.items()
            }
            for shape in ("stairs_up", "pole", "wall_door")
        }
        assert set(orientations["stairs_up"].values()) == {"horizontal"}
        assert orientations["pole"]["left_side"] == orientations["pole"]["right_side"] == "vertical"
        assert orientations["wall_door"]["leaf_top"] == "horizontal"
        assert orientations["wall_door"]["leaf_left"] == "vertical"


class TestRunner:
    def test_truth_finds_every_part(self, tmp_path, oracle):
        profile = load_profile(_write(tmp_path, STREET.format(degradations=DEGRADATIONS)))
        result = run_profile(
            profile, tmp_path / "out", executor=LocalExecutor(workers=1), progress=False
        )
        table = result.table
        assert list(table.columns[-6:]) == [*OBSTACLE_COLUMNS, "time_s"]
        flat = table[table["group"] == "flat"]
        assert flat[OBSTACLE_COLUMNS].isna().all().all()
        street = table[table["group"] == "street"]
        assert len(street) == 3 * 3
        assert (street["part_recall"] == 1.0).all()
        assert (street["ground_false_rate"] == 0.0).all()
        stairs = street[street["shape"] == "stairs_up"]
        assert (stairs["first_nosing_found"] == 1.0).all()
        assert (stairs["part_recall_horizontal"] == 1.0).all()
        assert stairs["part_recall_vertical"].isna().all()  # no vertical part
        others = street[street["shape"] != "stairs_up"]
        assert others["first_nosing_found"].isna().all()
        pole = street[street["shape"] == "pole"]
        assert (pole["part_recall_vertical"] == 1.0).all()
        # No parts.csv: the obstacle columns are the per-map part scores.
        assert not (result.out / "parts.csv").exists()
        meta = result.metadata
        assert meta["parts"]["found_fraction"] == 0.5 and "parts_sha256" not in meta
        assert meta["metrics"]["ground_false_rate"]["higher_is_better"] is False
        spec = meta["degradations"]["rolling_shutter"]
        assert spec["range"] == [0, SCENE_DEGRADATIONS["rolling_shutter"].maximum]
        assert spec["moves_geometry"] and "pixels" in spec["unit"]
        assert meta["degradations"]["low_light"]["range"] == [0, 24]
        # The table reads back with its NaN columns, and the regression check takes them.
        again, _, _ = read_results(result.out)
        assert (
            again[OBSTACLE_COLUMNS].isna().sum().to_dict()
            == table[OBSTACLE_COLUMNS].isna().sum().to_dict()
        )
        base = baseline_from_table(again, metadata=meta)
        save_baseline(tmp_path / "b.json", base)
        assert compare(again, load_baseline(tmp_path / "b.json")).empty
        changed = again.copy()
        changed.loc[changed["group"] == "flat", "part_recall"] = 0.5
        assert set(compare(changed, base)["change"]) == {"changed"}

    def test_rolling_shutter_moves_the_truth(self):
        clean = Case(group="g", shape="pole", seed=0, size=SIZE)
        skewed = Case(group="g", shape="pole", seed=0, size=SIZE, degradation="rolling_shutter",
                      level=40.0)  # fmt: skip
        (scene0, image0), (scene1, image1) = render_case(clean), render_case(skewed)
        assert not np.array_equal(scene0.contour, scene1.contour)
        assert not np.array_equal(image0, image1)
        direct = synthetic.make_scene("pole", size=SIZE, seed=0, rolling_shutter=40.0)
        np.testing.assert_array_equal(scene1.contour, direct.contour)
        np.testing.assert_array_equal(image1, direct.image)
        np.testing.assert_array_equal(scene1.parts["left_side"], direct.parts["left_side"])


class TestProfileLevels:
    @pytest.mark.parametrize(
        "degradations, message",
        [
            (
                "rolling_shutter = [20, 300]",
                r"'scenes\[1\]\.degradations\.rolling_shutter': Invalid level for "
                r"rolling_shutter\. Should be a number in \[0, 200\] .*Got: 300",
            ),
            ("low_light = [30]", r"'scenes\[1\]\.degradations\.low_light'.*<= 24.*Got: 30"),
            (
                "defocus = [-1]",
                r"'scenes\[1\]\.degradations\.defocus' should hold finite numbers >= 0",
            ),
            ("rolling = [1]", r"Unknown degradation 'rolling'. Did you mean 'rolling_shutter'"),
        ],
    )
    def test_out_of_range(self, tmp_path, degradations, message):
        with pytest.raises(ValueError, match=message):
            load_profile(_write(tmp_path, STREET.format(degradations=degradations)))

    def test_a_flat_shape_does_not_take_rolling_shutter(self, tmp_path):
        text = STREET.format(degradations=DEGRADATIONS).replace(
            '["stairs_up", "curb", "pole"]', '["stairs_up", "rectangle"]'
        )
        with pytest.raises(
            ValueError,
            match=r"'scenes\[1\]\.degradations\.rolling_shutter': shape 'rectangle' does not "
            r"take rolling_shutter = 30",
        ):
            load_profile(_write(tmp_path, text))

    def test_not_both_a_param_and_a_degradation(self, tmp_path):
        text = STREET.format(degradations=DEGRADATIONS).replace(
            'group = "street"', 'group = "street"\n    params = { rolling_shutter = 5 }'
        )
        with pytest.raises(ValueError, match=r"'rolling_shutter' is in the group's params too"):
            load_profile(_write(tmp_path, text))

    def test_not_in_a_walk(self, tmp_path):
        text = STREET.format(degradations=DEGRADATIONS) + textwrap.dedent(
            """
            [[sequences]]
            obstacle = "pole"
            frames = 2
            degradations = { rolling_shutter = [10] }
            """
        )
        with pytest.raises(
            ValueError,
            match=r"'sequences\[0\]\.degradations\.rolling_shutter': rolling_shutter is a "
            r"scene degradation, for \[\[scenes\]\] groups only",
        ):
            load_profile(_write(tmp_path, text))

    def test_the_wearable_profile(self):
        profile = load_profile("wearable")
        methods = {m.label for m in load_profile("full").methods}
        assert {m.label for m in profile.methods} == methods
        street = {g.group: g for g in profile.scenes}["street"]
        assert set(street.shapes) == set(synthetic.obstacles.OBSTACLES)
        kinds = dict(street.degradations)
        body = {"motion_blur_vertical", "motion_blur_horizontal", "defocus", "low_light",
                "over_exposure", "vignetting", "rolling_shutter"}  # fmt: skip
        assert body <= set(kinds) and all(len(kinds[k]) >= 2 for k in body)
        assert profile.sequences


# ---------------------------------------------------------------- the report section

REPORT = """
    name = "wear-report"
    size = [48, 64]
    seeds = [0, 1]
    [[methods]]
    name = "csm"
    [[methods]]
    name = "canny"
    params = {{ thresholds = "matlab" }}
    [[scenes]]
    group = "street"
    shapes = ["stairs_up", "pole"]
    degradations = {{ none = [0], defocus = [2], rolling_shutter = [20] }}
    {sequences}
"""

SEQUENCES = """
    [[sequences]]
    obstacle = "stairs_up"
    frames = 3
    params = { distance = 3.0 }
"""


@pytest.fixture(scope="module")
def wear_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("wear")
    text = textwrap.dedent(REPORT.format(sequences=textwrap.dedent(SEQUENCES)))
    (folder / "p.toml").write_text(text)
    out = folder / "out"
    run_profile(
        load_profile(folder / "p.toml"), out, executor=LocalExecutor(workers=1), progress=False
    )
    rows = [
        {"method": "csm", "size": "640x480", "frame": f, "time_s": 0.0002}
        for f in ("clean", "photo")
    ] + [{"method": "canny", "size": "640x480", "frame": "clean", "time_s": 0.05}]
    write_timing(rows, out)
    return out


class TestReportSection:
    def test_present_with_its_tables_and_figures(self, wear_dir, tmp_path):
        paths = build_report(wear_dir, out=tmp_path)
        md = paths["markdown"].read_text()
        section = md.split("## Wearable conditions", 1)[1].split("\n## ", 1)[0]
        assert "at least 0.5 of its contour pixels are matched, one to one, within 1 px" in section
        assert "| clean |" in section and "| rolling_shutter 20 |" in section
        assert "`defocus`: pixels (disk radius)" in section
        names = {p.name for p in paths["figures"]}
        assert {
            "wearable_part_recall.png",
            "wearable_scenes.png",
            "wearable_degradations.png",
        } <= names
        tables = {p.name for p in paths["tables"]}
        assert {"wearable_part_recall.csv", "wearable_first_step.csv", "wearable_flicker.csv",
                "wearable_speed.csv"} <= tables  # fmt: skip
        # The numbers of the main table are the results table's means.
        table, _, _ = read_results(wear_dir)
        summary = pd.read_csv(tmp_path / "tables" / "wearable_part_recall.csv")
        clean = table[(table["level"] == 0) & (table["label"] == "csm")]
        row = summary[(summary["degradation"] == "none") & (summary["label"] == "csm")]
        assert row["part_recall"].iloc[0] == pytest.approx(clean["part_recall"].mean())
        # The Scenes section states the street scenes' camera, surfaces and distances.
        scenes = md.split("## Scenes", 1)[1].split("\n## ", 1)[0]
        assert "gray levels fixed ()" not in scenes
        assert (
            "pitched 15\u00b0 down" in scenes and "a focal length of 55 px at 64 px wide" in scenes
        )
        assert "asphalt 0.12" in scenes and "`stairs_up`: A flight of concrete steps" in scenes
        default = synthetic.obstacles.OBSTACLES["stairs_up"].params["distance"][0]
        assert f"distance {default!r} (distance from the camera to the obstacle's front" in scenes
        assert "Reaching 30 fps: csm." in section
        assert (
            "the accuracy above is at the profile's 64x48 (width x height, as 640x480)" in section
        )
        assert "| canny | MATLAB-parity Canny: cv2.Sobel gradients" in section
        first_step = pd.read_csv(tmp_path / "tables" / "wearable_first_step.csv")
        assert set(first_step["part"]) == {"nosing_1"} and set(first_step["method"]) == {
            "csm",
            "canny",
        }

    def test_absent_without_obstacle_scenes(self, tmp_path):
        text = """
            name = "flat"
            size = [32, 32]
            seeds = [0]
            [[methods]]
            name = "canny"
            [[scenes]]
            group = "shapes"
            shapes = ["rectangle"]
        """
        out = tmp_path / "out"
        run_profile(load_profile(_write(tmp_path, text)), out, executor=LocalExecutor(workers=1),
                    progress=False)  # fmt: skip
        md = build_report(out, out=tmp_path / "report")["markdown"].read_text()
        assert "Wearable conditions" not in md
        assert not (out / "parts.csv").exists()
        assert "parts_sha256" not in json.loads((out / "metadata.json").read_text())

    def test_speed_rows(self):
        rows = [
            {"method": "csm", "size": "640x480", "frame": "clean", "time_s": 0.01},
            {"method": "csm", "size": "640x480", "frame": "photo", "time_s": 0.04},
            {"method": "csm", "size": "256x256", "frame": "clean", "time_s": 0.001},
        ]
        rows.append({"method": "cv2.Canny", "size": "640x480", "frame": "clean", "time_s": 0.001})
        methods = {
            "csm": {"method": "csm"},
            "sobel": {"method": "sobel", "params": {"threshold": "matlab", "thinning": True}},
            "sobel-nothinning": {"method": "sobel", "params": {"thinning": False}},
        }
        speed = real_time_methods(rows, methods)
        # Every profile label is listed (a label shares its method's time), then OpenCV's.
        assert speed["label"].tolist() == ["csm", "sobel", "sobel-nothinning", "cv2.Canny"]
        csm = speed.iloc[0]
        assert csm["frames"] == "clean, photo" and csm["slowest_ms"] == 40.0
        assert csm["fps"] == 25.0 and not csm["real_time"]  # the slowest frame decides
        assert "numpy thinning" in speed.iloc[1]["implementation"]
        assert "no thinning" in speed.iloc[2]["implementation"]
        assert np.isnan(speed.iloc[1]["fps"]) and not speed.iloc[1]["real_time"]  # not timed
        assert speed.iloc[3]["fps"] == 1000.0 and "OpenCV" in speed.iloc[3]["implementation"]

    def test_the_flood_rule_is_per_map(self):
        # Two stairs maps per condition: in low light one floods the ground (0.3) and finds
        # every part, the other does not (0.02) and finds half. The mean rate, 0.16, is
        # under the rule's 0.2: only the rule per map counts the flooded map's parts as 0.
        rows = [
            _row("csm", "none", 0.0, seed=s, shape="stairs_up", part_recall=0.5,
                 part_recall_horizontal=0.5, first_nosing_found=1.0, ground_false_rate=0.02)
            for s in (0, 1)
        ] + [
            _row("csm", "low_light", 4.0, seed=s, shape="stairs_up", part_recall=r,
                 part_recall_horizontal=r, first_nosing_found=1.0, ground_false_rate=g)
            for s, r, g in ((0, 1.0, 0.3), (1, 0.5, 0.02))
        ]  # fmt: skip
        summary = part_recall_summary(pd.DataFrame(rows)).set_index("degradation")
        dark = summary.loc["low_light"]
        assert dark["part_recall"] == 0.75 and dark["ground_false_rate"] == pytest.approx(0.16)
        assert dark["part_recall_unflooded"] == 0.25
        assert dark["part_recall_horizontal_unflooded"] == 0.25
        assert dark["first_nosing_found_unflooded"] == 0.5 and dark["flooded"] == 0.5
        assert summary.loc["none", "part_recall_unflooded"] == 0.5
        # The tables show the per-map numbers, the raw ones beside where maps flooded.
        ctx = _Tables(pd.DataFrame(rows))
        recall = ctx.display(_recall_table(ctx, part_recall_summary(ctx.table)))
        assert recall["csm"].tolist() == ["0.500", "0.250\u2020 (raw 0.750, 50% flooded)"]
        assert recall["best"].tolist() == ["csm", "csm"]
        overall = ctx.display(_overall_table(ctx, wearable_rows(ctx.table)))
        assert overall["horizontal parts"].tolist() == ["0.375"]  # (0.5 + 0.25) / 2
        assert overall["first nosing found"].tolist() == ["0.750"]
        assert overall["part recall, raw (flooded maps count)"].tolist() == ["0.625"]

    def test_first_step_under_the_flood_rule(self, tmp_path):
        # A walk whose frames 0-1 flood: raw, the nosing is found on frame 0; under the
        # rule on frame 2. Found on frame 0 is marked "at least the start".
        keys = {"obstacle": "stairs_up", "seed": 0, "degradation": "none", "level": 0.0}
        distances = [10.0, 9.8, 9.6, 9.4]
        frames = pd.DataFrame(
            [
                {"method": m, **keys, "frame": k, "time_s": k / 8, "distance_m": d,
                 "ground_false_rate": 0.5 if (m == "csm" and k < 2) else 0.01,
                 "flicker": np.nan if k == 0 else 0.1, "tol_f1": 0.5}
                for m in ("csm", "canny") for k, d in enumerate(distances)
            ]
        )  # fmt: skip
        parts = part_table(
            [
                {"method": "csm", **keys, "part": "nosing_1", "critical": True,
                 "found_frame": 0, "kept_frame": 0, "found_distance_m": 10.0,
                 "kept_distance_m": 10.0, "found_frame_unflooded": 2, "kept_frame_unflooded": 2,
                 "found_distance_m_unflooded": 9.6, "kept_distance_m_unflooded": 9.6},
                {"method": "canny", **keys, "part": "nosing_1", "critical": True,
                 "found_frame": 0, "kept_frame": 1, "found_distance_m": 10.0,
                 "kept_distance_m": 9.8, "found_frame_unflooded": 0, "kept_frame_unflooded": 1,
                 "found_distance_m_unflooded": 10.0, "kept_distance_m_unflooded": 9.8},
            ]
        )  # fmt: skip
        table = first_step_distances(parts, frames).set_index("method")
        assert table.loc["csm", "found_distance_m"] == 9.6
        assert table.loc["csm", "raw_found_distance_m"] == 10.0
        assert table.loc["csm", "flooded_frames"] == 2 and table.loc["canny", "flooded_frames"] == 0
        assert table.loc["csm", "start_m"] == 10.0
        # Through the report: the walk's tables as a run writes them.
        out = tmp_path / "out"
        out.mkdir()
        write_results(out, pd.DataFrame(), pd.DataFrame(), {},
                      sequences={"sequences": frames, "sequence_parts": parts})  # fmt: skip
        ctx = _Tables(pd.DataFrame(), results_dir=out, labels=["csm", "canny"])
        blocks = _distance_blocks(ctx)
        shown = ctx.display(blocks[1]).set_index("method")
        assert shown.loc["csm", "found at"] == "9.60 m"
        assert shown.loc["csm", "flooded frames"] == "2 of 4"
        assert shown.loc["csm", "raw found / kept"] == "10.00 m / 10.00 m"
        assert shown.loc["canny", "found at"] == "\u2265 10.00 m (first frame)"
        assert shown.loc["canny", "kept from"] == "9.80 m"
        assert shown.loc["canny", "raw found / kept"] == ""
        assert "8 fps" in blocks[0].text

    def test_summary_keeps_one_clean_case(self):
        rows = []
        for degradation, level in (("none", 0.0), ("defocus", 0.0), ("defocus", 2.0)):
            rows.append(_row("csm", degradation, level, part_recall=1.0 if level == 0 else 0.5))
        summary = part_recall_summary(pd.DataFrame(rows))
        assert summary[["degradation", "level", "cases"]].values.tolist() == [
            ["none", 0.0, 1],
            ["defocus", 2.0, 1],
        ]


class _Tables:
    """The report context the section's tables need: ``add_table`` keeps each display."""

    def __init__(self, table, *, results_dir=None, labels=("csm",)):
        self.table, self.results_dir, self.labels = table, results_dir, list(labels)
        self.metadata, self.profile, self.tables = {}, {}, {}

    def add_table(self, name, data, display, caption):
        self.tables[name] = display
        return name

    def display(self, name):
        return self.tables[name]


# ---------------------------------------------------------------- the claims row


def _row(method, degradation, level, *, shape="pole", seed=0, protocol="default", **scores):
    return {
        "protocol": protocol, "group": "street", "shape": shape, "sweep": "none",
        "sweep_value": 0.0, "degradation": degradation, "level": level, "seed": seed,
        "method": method, "label": method, **scores,
    }  # fmt: skip


def _claim_table(csm_h, csm_v, other_h, other_v, *, csm_ground=(0.01, 0.01)):
    """CSM and Canny on a pole, clean and in low light; ``csm_ground``: CSM's ground false
    rate in each condition."""
    rows = []
    conditions = (("none", 0.0), ("low_light", 8.0))
    for (degradation, level), ground in zip(conditions, csm_ground, strict=True):
        for method, (h, v, g) in {
            "csm": (csm_h, csm_v, ground),
            "canny": (other_h, other_v, 0.01),
        }.items():
            rows.append(
                _row(
                    method,
                    degradation,
                    level,
                    part_recall=(h + v) / 2,
                    part_recall_horizontal=h,
                    part_recall_vertical=v,
                    ground_false_rate=g,
                )  # fmt: skip
            )
    return pd.DataFrame(rows)


class TestClaim:
    def test_cited_and_listed(self):
        claim = {c.key: c for c in CLAIMS}["wearable_hv"]
        assert claim.views == ("default", "tuned") and claim.kind == "claim"
        assert "sobel: the thinned one" in claim.test  # which label stands for a method
        assert 264 in [line for line, _ in claim.cited]

    def test_csm_ahead_on_both_orientations(self):
        check = wearable_hv(_claim_table(0.9, 0.8, 0.7, 0.6), view="default")
        assert check.passed is True
        assert "horizontal parts: CSM 0.900, best other canny 0.700" in check.numbers
        assert "mean over 2 conditions" in check.numbers
        # Only the default protocol ran on these scenes: the numbers say so.
        assert "part recall at default parameters, the only protocol run here" in check.numbers
        tuned = _claim_table(0.9, 0.8, 0.7, 0.6)
        both = pd.concat([tuned, tuned.assign(protocol="tuned")])
        assert "at default parameters" not in wearable_hv(both, view="default").numbers

    def test_a_flooded_map_finds_nothing(self):
        # In low light CSM marks 90% of the ground: its parts there count as not found.
        check = wearable_hv(
            _claim_table(0.9, 0.8, 0.7, 0.6, csm_ground=(0.01, 0.9)), view="default"
        )
        assert check.passed is False
        assert "horizontal parts: CSM 0.450, best other canny 0.700" in check.numbers
        assert "1 of 4 maps flooded the ground" in check.numbers

    def test_only_the_groups_holding_every_obstacle(self):
        # A group of the stairs alone (every part horizontal) must not weigh in a mean
        # of conditions over the street's obstacles: the claim and the overall table use
        # the full group alone.
        full = pd.concat([
            _claim_table(0.9, 0.8, 0.7, 0.6),
            _claim_table(0.5, 0.4, 0.3, 0.2).assign(shape="stairs"),
        ])  # fmt: skip
        stairs = _claim_table(0.1, 0.1, 0.9, 0.9).assign(shape="stairs", group="stairs-only")
        check = wearable_hv(pd.concat([full, stairs]), view="default")
        alone = wearable_hv(full, view="default")
        assert check.passed is alone.passed is True
        assert check.numbers == alone.numbers
        assert "horizontal parts: CSM 0.700, best other canny 0.500" in check.numbers
        assert "mean over 2 conditions of group `street`, those holding every" in check.numbers
        ctx = _Tables(pd.concat([full, stairs]), labels=["csm", "canny"])
        overall = ctx.display(_overall_table(ctx, wearable_rows(ctx.table)))
        only = _Tables(full, labels=["csm", "canny"])
        assert overall.equals(only.display(_overall_table(only, wearable_rows(only.table))))
        assert overall["horizontal parts"].tolist() == ["0.700", "0.500"]
        # The per-condition table keeps every group.
        recall = ctx.display(_recall_table(ctx, part_recall_summary(ctx.table)))
        assert recall["condition"].tolist() == [
            "`street`: clean", "`street`: low_light 8",
            "`stairs-only`: clean", "`stairs-only`: low_light 8",
        ]  # fmt: skip

    def test_behind_on_one_orientation(self):
        check = wearable_hv(_claim_table(0.9, 0.5, 0.7, 0.6), view="default")
        assert check.passed is False
        assert "vertical parts: CSM 0.500, best other canny 0.600" in check.numbers

    def test_no_street_scenes_is_no_data(self):
        flat = pd.DataFrame([_row("csm", "none", 0.0, f1=0.5), _row("canny", "none", 0.0, f1=0.4)])
        assert wearable_hv(flat, view="default").passed is None
        frame = evaluate_claims(flat)
        assert frame.set_index("key").loc["wearable_hv", "verdict"] == "no data"

    def test_tuned_without_rows_is_no_data(self):
        frame = evaluate_claims(_claim_table(0.9, 0.8, 0.7, 0.6))
        row = frame.set_index("key").loc["wearable_hv"]
        assert row["verdict"] == "reproduced"
        assert row["protocols"] == "default: reproduced; tuned: no data"
