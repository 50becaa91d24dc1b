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
from benchmarks import runner
from benchmarks.cases import SCENE_DEGRADATIONS, Case, render_case
from benchmarks.executor import LocalExecutor
from benchmarks.metrics import METRICS
from benchmarks.metrics.parts import obstacle_scores, part_orientation
from benchmarks.profiles import load_profile
from benchmarks.regression import baseline_from_table, compare, load_baseline, save_baseline
from benchmarks.runner import PART_COLUMNS, read_results, read_side_table, run_profile
from benchmarks.timing import write_timing
from reports.build import build_report
from reports.claims import CLAIMS, evaluate_claims, wearable_hv
from reports.wearable import part_recall_summary, real_time_methods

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
    real = runner.render_case

    def render(case):
        scene, image = real(case)
        Oracle.truths[image.tobytes()] = np.asarray(scene.contour)
        return scene, image

    monkeypatch.setattr(runner, "render_case", render)
    monkeypatch.setattr(runner, "_detector", lambda method, params, **_: detector)
    monkeypatch.setattr(runner, "_WARMED", set())
    monkeypatch.setattr(runner, "_SCENES", {})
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
        # parts.csv: one row per part of each street case, every visible one found.
        parts = read_side_table(result.out, "parts")
        assert list(parts.columns) == [*runner.CASE_COLUMNS, *PART_COLUMNS]
        visible = parts[parts["pixels"] > 0]
        assert visible["found"].all() and (visible["matched_fraction"] == 1.0).all()
        n_parts = {"stairs_up": 5, "curb": 2, "pole": 3}
        assert parts.groupby("shape").size().to_dict() == {k: 3 * v for k, v in n_parts.items()}
        meta = result.metadata
        assert meta["parts"]["found_fraction"] == 0.5 and "parts_sha256" in meta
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

    def test_a_damaged_parts_table_is_refused(self, tmp_path, oracle):
        profile = load_profile(
            _write(tmp_path, STREET.format(degradations="none = [0], defocus = [2]"))
        )
        out = run_profile(
            profile, tmp_path / "out", executor=LocalExecutor(workers=1), progress=False
        ).out
        path = out / "parts.csv"
        path.write_text(path.read_text().replace("True", "False", 1))
        with pytest.raises(ValueError, match=r"Invalid parts.csv .*SHA-256"):
            read_side_table(out, "parts")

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
            ("defocus = [-1]", r"'scenes\[1\]\.degradations\.defocus' should hold numbers >= 0"),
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
        assert "Reaching 30 fps: csm; below: canny (20 fps)." in section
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
        speed = real_time_methods(rows, {"csm": {"method": "csm"}, "hed": {"method": "hed"}})
        assert speed.to_dict("records") == [
            {"method": "csm", "frames": "clean, photo", "slowest_ms": 40.0, "fps": 25.0,
             "real_time": False}  # the slowest frame decides
        ]  # fmt: skip

    def test_summary_keeps_one_clean_case(self):
        rows = []
        for degradation, level in (("none", 0.0), ("defocus", 0.0), ("defocus", 2.0)):
            rows.append(_row("csm", degradation, level, part_recall=1.0 if level == 0 else 0.5))
        summary = part_recall_summary(pd.DataFrame(rows))
        assert summary[["degradation", "level", "cases"]].values.tolist() == [
            ["none", 0.0, 1],
            ["defocus", 2.0, 1],
        ]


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
        assert 264 in [line for line, _ in claim.cited]

    def test_csm_ahead_on_both_orientations(self):
        check = wearable_hv(_claim_table(0.9, 0.8, 0.7, 0.6), view="default")
        assert check.passed is True
        assert "horizontal parts: CSM 0.900, best other canny 0.700" in check.numbers
        assert "mean over 2 conditions" in check.numbers

    def test_a_flooded_map_finds_nothing(self):
        # In low light CSM marks 90% of the ground: its parts there count as not found.
        check = wearable_hv(
            _claim_table(0.9, 0.8, 0.7, 0.6, csm_ground=(0.01, 0.9)), view="default"
        )
        assert check.passed is False
        assert "horizontal parts: CSM 0.450, best other canny 0.700" in check.numbers
        assert "1 of 4 maps flooded the ground" in check.numbers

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
