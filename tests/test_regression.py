"""Tests of the metrics regression check, ``csm-bench bench`` and the timing table."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pandas as pd
import pytest

from benchmarks import regression, timing
from benchmarks.cli import main
from benchmarks.executor import LocalExecutor
from benchmarks.metrics import METRICS
from benchmarks.profiles import load_profile
from benchmarks.regression import (
    DEFAULT_TOLERANCE,
    baseline_from_table,
    case_key,
    compare,
    format_differences,
    load_baseline,
    save_baseline,
    summarize_update,
)
from benchmarks.runner import run_profile


def _row(**changes) -> dict:
    row = {
        "protocol": "default",
        "group": "shapes",
        "shape": "circle",
        "sweep": "none",
        "sweep_value": 0.0,
        "degradation": "gaussian_noise",
        "level": 10.0,
        "seed": 0,
        "method": "canny",
        "label": "canny",
        "f1": 0.5,
        "hausdorff": 3.0,
        "time_s": 0.01,
    }
    row.update(changes)
    return row


def _table(*rows) -> pd.DataFrame:
    return pd.DataFrame(list(rows) or [_row(), _row(seed=1), _row(label="csm", method="csm")])


KEY = "default/shapes/circle/gaussian_noise=10/seed=0"


class TestCaseKey:
    def test_without_sweep(self):
        assert case_key(_row()) == KEY

    def test_with_sweep_and_fractional_level(self):
        row = _row(sweep="rotation", sweep_value=15.0, degradation="salt_pepper", level=0.02)
        assert case_key(row) == "default/shapes/circle/rotation=15/salt_pepper=0.02/seed=0"

    def test_distinguishes_every_case_column(self):
        base = _row()
        changed = [
            {"protocol": "tuned"},
            {"group": "nav"},
            {"shape": "door"},
            {"sweep": "rotation", "sweep_value": 0.0},
            {"degradation": "blur"},
            {"level": 10.5},
            {"seed": 3},
        ]
        keys = {case_key(base)} | {case_key({**base, **c}) for c in changed}
        assert len(keys) == len(changed) + 1

    def test_missing_column(self):
        row = _row()
        del row["seed"]
        with pytest.raises(ValueError, match=r"missing \['seed'\]"):
            case_key(row)


class TestBaselineFromTable:
    def test_structure(self):
        base = baseline_from_table(_table())
        assert base["format"] == regression.BASELINE_FORMAT
        assert set(base["values"]) == {"canny", "csm"}
        assert set(base["values"]["canny"]) == {KEY, KEY.replace("seed=0", "seed=1")}
        assert base["values"]["canny"][KEY] == {"f1": 0.5, "hausdorff": 3.0}

    def test_time_excluded_and_directions(self):
        base = baseline_from_table(_table())
        assert set(base["metrics"]) == {"f1", "hausdorff"}
        assert base["metrics"]["f1"] == {
            "higher_is_better": True,
            "unit": "fraction",
            "tolerance": DEFAULT_TOLERANCE,
        }
        assert base["metrics"]["hausdorff"]["higher_is_better"] is False

    def test_keeps_previous_tolerance(self):
        previous = baseline_from_table(_table())
        previous["metrics"]["f1"]["tolerance"] = 1e-3
        base = baseline_from_table(_table(), previous=previous)
        assert base["metrics"]["f1"]["tolerance"] == 1e-3
        assert base["metrics"]["hausdorff"]["tolerance"] == DEFAULT_TOLERANCE

    def test_records_profile(self):
        meta = {"profile": {"name": "quick"}, "profile_sha256": "abc"}
        base = baseline_from_table(_table(), metadata=meta)
        assert (base["profile"], base["profile_sha256"]) == ("quick", "abc")

    def test_duplicate_case(self):
        with pytest.raises(ValueError, match="appears twice"):
            baseline_from_table(_table(_row(), _row()))

    def test_unknown_metric_column(self):
        with pytest.raises(ValueError, match="Unknown metric 'bogus'"):
            baseline_from_table(_table(_row(bogus=1.0)))


class TestSaveLoad:
    def test_round_trip_is_exact(self, tmp_path):
        values = np.random.default_rng(0).random(3)
        table = _table(*(_row(seed=i, f1=float(v)) for i, v in enumerate(values)))
        base = baseline_from_table(table)
        path = save_baseline(tmp_path / "b.json", base)
        assert load_baseline(path) == base
        assert compare(table, load_baseline(path)).empty

    def test_one_line_per_case(self, tmp_path):
        path = save_baseline(tmp_path / "b.json", baseline_from_table(_table()))
        lines = path.read_text().splitlines()
        rows = [line for line in lines if KEY in line]
        assert len(rows) == 2  # one line per (method, case), every metric on it
        assert all('"f1": 0.5' in r and '"hausdorff": 3.0' in r for r in rows)
        assert not list(tmp_path.glob(".*"))  # no temporary left behind

    def test_missing_file(self, tmp_path):
        with pytest.raises(ValueError, match="No baseline at .*--update-baseline"):
            load_baseline(tmp_path / "none.json")

    def test_not_json(self, tmp_path):
        (tmp_path / "b.json").write_text("{")
        with pytest.raises(ValueError, match="not valid JSON"):
            load_baseline(tmp_path / "b.json")

    def test_wrong_format(self, tmp_path):
        (tmp_path / "b.json").write_text(json.dumps({"format": 99}))
        with pytest.raises(ValueError, match="Should have format 1. Got: 99"):
            load_baseline(tmp_path / "b.json")


class TestCompare:
    @pytest.fixture
    def base(self):
        return baseline_from_table(_table())

    def test_identical_passes(self, base):
        diffs = compare(_table(), base)
        assert diffs.empty
        assert list(diffs.columns) == regression.DIFF_COLUMNS

    def test_time_is_ignored(self, base):
        table = _table()
        table["time_s"] *= 100
        assert compare(table, base).empty

    def test_within_tolerance_passes(self, base):
        table = _table()
        table["f1"] += DEFAULT_TOLERANCE / 2
        assert compare(table, base).empty

    def test_beyond_tolerance_fails(self, base):
        table = _table()
        table.loc[0, "f1"] += 3 * DEFAULT_TOLERANCE
        diffs = compare(table, base)
        assert len(diffs) == 1
        row = diffs.iloc[0]
        assert (row.method, row.case, row.metric) == ("canny", KEY, "f1")
        assert row.delta == pytest.approx(3 * DEFAULT_TOLERANCE)
        assert row.change == "improvement"

    @pytest.mark.parametrize(
        ("metric", "delta", "change"),
        [
            ("f1", 0.1, "improvement"),
            ("f1", -0.1, "regression"),
            ("hausdorff", 1.0, "regression"),
            ("hausdorff", -1.0, "improvement"),
        ],
    )
    def test_direction_labels(self, base, metric, delta, change):
        table = _table()
        table.loc[0, metric] += delta
        diffs = compare(table, base)
        assert diffs[["metric", "change"]].values.tolist() == [[metric, change]]
        assert diffs.iloc[0].now - diffs.iloc[0].baseline == pytest.approx(delta)

    def test_tolerance_from_baseline(self, base):
        base["metrics"]["f1"]["tolerance"] = 0.2
        table = _table()
        table["f1"] -= 0.1
        assert compare(table, base).empty

    def test_missing_and_extra_case(self, base):
        table = _table(_row(), _row(seed=2), _row(label="csm", method="csm"))
        diffs = compare(table, base)
        got = set(zip(diffs["case"], diffs["metric"], diffs["change"], strict=True))
        assert got == {
            (KEY.replace("seed=0", "seed=1"), "*", "missing"),
            (KEY.replace("seed=0", "seed=2"), "*", "extra"),
        }

    def test_missing_and_extra_method(self, base):
        table = _table(_row(), _row(seed=1), _row(label="sobel", method="sobel"))
        diffs = compare(table, base)
        got = set(zip(diffs["method"], diffs["case"], diffs["change"], strict=True))
        assert got == {("csm", "*", "missing"), ("sobel", "*", "extra")}

    def test_missing_and_extra_metric(self, base):
        table = _table().drop(columns="hausdorff")
        table["iou"] = 0.3
        diffs = compare(table, base)
        got = set(zip(diffs["metric"], diffs["change"], strict=True))
        assert got == {("hausdorff", "missing"), ("iou", "extra")}

    def test_nan_is_a_change(self, base):
        table = _table()
        table.loc[0, "f1"] = math.nan
        diffs = compare(table, base)
        assert diffs["change"].tolist() == ["changed"]


class TestFormat:
    def test_names_everything(self):
        table = _table()
        table.loc[0, "f1"] = 0.25
        text = format_differences(compare(table, baseline_from_table(_table())))
        header, rule, line = text.splitlines()
        assert header.split() == ["method", "case", "metric", "baseline", "now", "delta", "change"]
        assert set(rule) <= {"-", " "}
        assert line.split() == ["canny", KEY, "f1", "0.5", "0.25", "-0.25", "regression"]

    def test_empty(self):
        assert format_differences(pd.DataFrame(columns=regression.DIFF_COLUMNS)) == (
            "no differences"
        )

    def test_limit(self):
        table = _table()
        table["f1"] = 0.0
        text = format_differences(compare(table, baseline_from_table(_table())), limit=1)
        assert text.splitlines()[-1] == "... and 2 more"


class TestSummarizeUpdate:
    def test_created(self):
        text = summarize_update(None, baseline_from_table(_table()))
        assert text == "baseline created: 6 values of 3 (method, case) pairs, 2 methods."

    def test_unchanged(self):
        base = baseline_from_table(_table())
        assert summarize_update(base, base).startswith("baseline unchanged within tolerance")

    def test_counts_and_largest_first(self):
        old = baseline_from_table(_table())
        table = _table(_row(f1=0.6), _row(seed=1, f1=0.1), _row(seed=2))
        text = summarize_update(old, baseline_from_table(table))
        assert "1 improvement" in text and "1 regression" in text
        assert "1 missing" in text and "1 extra" in text
        lines = text.splitlines()
        big = next(i for i, s in enumerate(lines) if "-0.4" in s)
        small = next(i for i, s in enumerate(lines) if "+0.1" in s)
        assert big < small


def _profile_file(tmp_path, name: str, scale: float):
    path = tmp_path / f"{name}.toml"
    path.write_text(
        f"""
name = "tiny"
size = [48, 48]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "csm"
params = {{ threshold_scale = {scale} }}

[[scenes]]
group = "shapes"
shapes = ["rectangle", "circle"]
degradations = {{ gaussian_noise = [0, 20] }}
"""
    )
    return path


def _run(profile_path, out):
    with LocalExecutor(workers=1) as executor:
        return run_profile(
            load_profile(profile_path), out, executor=executor, progress=False, save_maps=False
        )


class TestCheckBites:
    """A perturbed parameter fails the check and names the case; a rerun passes."""

    def test_rerun_is_identical_and_perturbation_is_caught(self, tmp_path):
        first = _run(_profile_file(tmp_path, "a", 1.0), tmp_path / "a")
        base = baseline_from_table(first.table)
        again = _run(_profile_file(tmp_path, "a", 1.0), tmp_path / "a2")
        assert compare(again.table, base).empty
        perturbed = _run(_profile_file(tmp_path, "b", 1.3), tmp_path / "b")
        diffs = compare(perturbed.table, base)
        assert not diffs.empty
        assert set(diffs["method"]) == {"csm"}
        assert set(diffs["change"]) <= {"regression", "improvement"}
        assert diffs["case"].str.startswith("default/shapes/").all()
        text = format_differences(diffs)
        assert diffs.iloc[0]["case"] in text

    def test_cli(self, tmp_path, capsys):
        baseline = tmp_path / "baseline.json"
        common = ["--baseline", str(baseline), "--no-timing", "--no-report", "--no-progress"]
        common += ["--workers", "1"]
        a, b = _profile_file(tmp_path, "a", 1.0), _profile_file(tmp_path, "b", 1.3)

        argv = ["bench", "--profile", str(a), "--out", str(tmp_path / "a"), *common]
        assert main([*argv, "--update-baseline"]) == 0
        assert "baseline created: 56 values of 4" in capsys.readouterr().out
        assert load_baseline(baseline)["profile"] == "tiny"

        assert main(argv) == 0
        assert "every value matches" in capsys.readouterr().out

        argv_b = ["bench", "--profile", str(b), "--out", str(tmp_path / "b"), *common]
        assert main(argv_b) == 1
        out = capsys.readouterr().out
        assert "metrics regression check FAILED" in out
        assert re.search(r"^csm +default/shapes/\w+/gaussian_noise=\d+/seed=0 +\w+ ", out, re.M)
        assert "--update-baseline" in out

        assert main([*argv_b, "--update-baseline"]) == 0
        out = capsys.readouterr().out
        assert "baseline updated" in out and "largest changes" in out
        assert main(argv_b) == 0

    def test_cli_missing_baseline(self, tmp_path, capsys):
        argv = ["bench", "--profile", str(_profile_file(tmp_path, "a", 1.0))]
        argv += ["--out", str(tmp_path / "a"), "--baseline", str(tmp_path / "none.json")]
        assert main([*argv, "--no-timing", "--no-report"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("csm-bench bench: error: No baseline at")
        assert not (tmp_path / "a").exists()  # failed before running anything


class TestCommittedBaseline:
    def test_quick_baseline_is_valid(self):
        base = load_baseline(regression.baseline_path("quick"))
        assert base["profile"] == "quick"
        assert set(base["metrics"]) == set(METRICS)
        for name, spec in base["metrics"].items():
            assert spec["higher_is_better"] == METRICS[name].higher_is_better
        labels = {m.label for m in load_profile("quick").methods}
        assert set(base["values"]) == labels


def _bench(name, median, *, spread=None, **info):
    stats = {"median": median}
    if spread is not None:  # (q1, q3, rounds), as pytest-benchmark writes them
        stats.update(zip(("q1", "q3", "rounds"), spread))
    return {"name": name, "stats": stats, "extra_info": info}


class TestTimingTable:
    @pytest.fixture
    def data(self):
        return {
            "benchmarks": [
                _bench("a", 0.002, method="cv2.Canny", size="640x480"),
                _bench(
                    "b",
                    0.0008,
                    spread=(0.00075, 0.00090, 412),
                    method="csm.combined_edges, 2 configs",
                    size="640x480",
                ),
                _bench("c", 0.004, method="csm.combined_edges, 2 configs", size="256x256"),
                _bench("d", 0.06, method="boundary_scores (tolerance)", size="640x480"),
                _bench("test_ga", 1.5),
            ]
        }

    def test_ratios_and_targets(self, data):
        rows = timing.timing_table(data)
        assert [r["method"] for r in rows][-1] == "ga"
        assert rows[0]["ratio_to_canny"] == 1.0
        assert rows[1]["ratio_to_canny"] == pytest.approx(0.4)
        assert (rows[1]["target"], rows[1]["meets_target"]) == ("<= 0.5 x Canny", True)
        assert rows[2]["ratio_to_canny"] is None  # no Canny at 256x256 in this run
        assert rows[2]["target"] is None
        assert (rows[3]["target"], rows[3]["meets_target"]) == ("< 50 ms", False)
        assert rows[4]["size"] == "" and rows[4]["ratio_to_canny"] is None

    def test_spread_is_kept_when_recorded(self, data):
        rows = timing.timing_table(data)
        assert (rows[1]["q1_s"], rows[1]["q3_s"], rows[1]["rounds"]) == (0.00075, 0.0009, 412)
        assert (rows[0]["q1_s"], rows[0]["q3_s"], rows[0]["rounds"]) == (None, None, None)

    def test_markdown(self, data):
        lines = timing.format_markdown(timing.timing_table(data)).splitlines()
        assert lines[0] == "| method | size | median | IQR | rounds | x cv2.Canny | target |"
        assert lines[3] == (
            "| csm.combined_edges, 2 configs | 640x480 | 800.0 us | 750.0 us - 900.0 us | 412 "
            "| 0.40 | <= 0.5 x Canny: PASS |"
        )
        assert "60.00 ms" in lines[5] and "FAIL" in lines[5]
        assert lines[6] == "| ga |  | 1.50 s |  |  |  |  |"

    def test_file_and_timing_json(self, data, tmp_path, capsys):
        data = {
            **data,
            "datetime": "2026-12-13T11:29:13+00:00",
            "version": "5.3.1",
            "commit_info": {"id": "d1f23f509bb85ffbdfe036834aa225976afeb4f7", "dirty": True},
            "machine_info": {"python_version": "3.11.7", "cpu": {"brand_raw": "Xeon", "count": 2}},
        }
        (tmp_path / "bench.json").write_text(json.dumps(data))
        assert timing.main([str(tmp_path / "bench.json"), "--out", str(tmp_path)]) == 0
        assert "| cv2.Canny | 640x480 |" in capsys.readouterr().out
        rows, source = timing.read_timing(tmp_path / "timing.json")
        assert len(rows) == 5
        assert {"method", "size", "time_s", "ratio_to_canny"} <= set(rows[0])
        assert source == {
            "datetime": "2026-12-13T11:29:13+00:00",
            "commit": "d1f23f509bb85ffbdfe036834aa225976afeb4f7",
            "dirty": True,
            "cpu": "Xeon",
            "cpus": 2,
            "python": "3.11.7",
            "pytest_benchmark": "5.3.1",
        }

    def test_source_unknown_without_metadata(self, data):
        assert set(timing.timing_source(data["benchmarks"]).values()) == {None}
        assert timing.timing_source(data)["commit"] is None

    def test_read_timing_accepts_the_older_bare_list(self, tmp_path):
        (tmp_path / "timing.json").write_text(json.dumps([{"method": "csm", "time_s": 1.0}]))
        assert timing.read_timing(tmp_path / "timing.json") == (
            [{"method": "csm", "time_s": 1.0}],
            None,
        )
        (tmp_path / "timing.json").write_text(json.dumps({"rows": 3}))
        with pytest.raises(ValueError, match="Invalid timing file .*Got: dict"):
            timing.read_timing(tmp_path / "timing.json")
        (tmp_path / "timing.json").write_text("{")
        with pytest.raises(ValueError, match="Invalid timing file"):
            timing.read_timing(tmp_path / "timing.json")

    def test_invalid(self, tmp_path, capsys):
        with pytest.raises(ValueError, match="Should be pytest-benchmark JSON"):
            timing.timing_table([1][0])
        assert timing.main([str(tmp_path / "none.json")]) == 2
        assert capsys.readouterr().err.startswith("benchmarks.timing: error: Invalid")


class TestBenchFrame:
    @pytest.mark.parametrize(("size", "shape"), [("256x256", (256, 256)), ("640x480", (480, 640))])
    def test_shape_dtype_and_shared(self, size, shape):
        image = timing.bench_frame(size)
        assert image.shape == shape and image.dtype == np.uint8
        assert timing.bench_frame(size) is image
        assert not image.flags.writeable
        assert 0 < image.std()  # a real scene with noise, not a blank frame

    def test_invalid_size(self):
        with pytest.raises(ValueError, match=r"Invalid size. .* Got: '1x1'"):
            timing.bench_frame("1x1")
