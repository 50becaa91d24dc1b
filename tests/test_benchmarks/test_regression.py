"""Tests of the metrics regression check, ``csm-bench bench`` and the timing table."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re

import numpy as np
import pandas as pd
import pytest

import baselines
from baselines.hed import HED_MEAN_BGR, hed_model_path
from baselines.onnx_model import OPTIMIZATION_VARIABLE, OnnxEdgeModel
from baselines.registry import detector_class
from bench_common.results.timing import read_timing
from benchmarks.checks import regression, timing
from benchmarks.checks.regression import (
    EXACT_TOLERANCE,
    MODEL_FLOOR,
    SAFETY_FACTOR,
    SPREAD_VARIANTS,
    Variant,
    baseline_from_table,
    case_key,
    compare,
    format_differences,
    load_baseline,
    save_baseline,
    summarize_update,
    uncovered,
)
from benchmarks.cli import main
from benchmarks.metrics import METRICS
from benchmarks.running.cases import build_cases, render_case
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import SceneGroup, load_profile
from benchmarks.running.runner import run_profile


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


def _hed_table() -> pd.DataFrame:
    return _table(_row(), _row(label="hed", method="hed"))


def _record(model="m1", **variants) -> dict:
    """A spread record as measure_spread writes it."""
    return {
        "model": model,
        "cpu": "x86-avx2",
        "date": "2026-12-16",
        "cases": 1,
        "variants": variants,
    }


KEY = "default/shapes/circle/gaussian_noise=10/seed=0"
XEON = {
    "name": "Intel(R) Xeon(R) Platinum 8375C CPU @ 2.90GHz",
    "machine": "x86_64",
    "flags": ["avx", "avx2", "avx512_vnni", "avx512bw", "avx512f", "fma"],
    "class": "x86-avx512vnni",
}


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
        assert base["format"] == regression.BASELINE_FORMAT == 2
        assert set(base["values"]) == {"canny", "csm"}
        assert set(base["values"]["canny"]) == {KEY, KEY.replace("seed=0", "seed=1")}
        assert base["values"]["canny"][KEY] == {"f1": 0.5, "hausdorff": 3.0}
        assert base["methods"] == {
            "canny": {"method": "canny", "exact": True},
            "csm": {"method": "csm", "exact": True},
        }

    def test_time_excluded_and_directions(self):
        base = baseline_from_table(_table())
        assert set(base["metrics"]) == {"f1", "hausdorff"}
        assert base["metrics"]["f1"] == {"higher_is_better": True, "unit": "fraction"}
        assert base["metrics"]["hausdorff"]["higher_is_better"] is False

    def test_exact_methods_get_1e9(self):
        base = baseline_from_table(_table(), spread={"csm": _record(a={"f1": 0.5})})
        assert base["tolerances"] == {
            label: {"f1": EXACT_TOLERANCE, "hausdorff": EXACT_TOLERANCE}
            for label in ("canny", "csm")
        }
        assert EXACT_TOLERANCE == 1e-9
        assert base["spread"] == {}  # a spread of an exact method is never used

    def test_onnx_method_gets_the_floor_without_a_spread(self):
        base = baseline_from_table(_hed_table())
        assert base["methods"]["hed"] == {"method": "hed", "exact": False}
        assert base["tolerances"]["hed"] == {"f1": MODEL_FLOOR, "hausdorff": MODEL_FLOOR}
        assert base["tolerances"]["canny"]["f1"] == EXACT_TOLERANCE

    def test_onnx_method_gets_factor_times_the_largest_spread(self):
        record = _record(a={"f1": 0.01, "hausdorff": 0.0}, b={"f1": 0.03, "hausdorff": 1e-8})
        base = baseline_from_table(_hed_table(), spread={"hed": record})
        assert base["tolerances"]["hed"] == {
            "f1": pytest.approx(SAFETY_FACTOR * 0.03),
            "hausdorff": MODEL_FLOOR,  # 2 x 1e-8 is below the floor
        }
        assert base["spread"] == {"hed": record}
        rule = base["tolerance_rule"]
        assert (rule["exact_tolerance"], rule["floor"]) == (EXACT_TOLERANCE, MODEL_FLOOR)
        assert rule["safety_factor"] == SAFETY_FACTOR
        assert set(rule["variants"]) == set(SPREAD_VARIANTS)

    def test_spread_kept_for_the_same_model_only(self):
        spread = {"hed": _record("m1", a={"f1": 0.01})}
        previous = baseline_from_table(_hed_table(), spread=spread)
        same = {"provenance": {"models": {"hed": "m1"}}}
        kept = baseline_from_table(_hed_table(), metadata=same, previous=previous)
        assert kept["tolerances"]["hed"]["f1"] == pytest.approx(0.02)
        assert kept["spread"] == spread
        other = {"provenance": {"models": {"hed": "m2"}}}  # the model file changed
        dropped = baseline_from_table(_hed_table(), metadata=other, previous=previous)
        assert dropped["tolerances"]["hed"]["f1"] == MODEL_FLOOR
        assert dropped["spread"] == {}

    def test_exactness_comes_from_the_detector_class(self):
        for name in baselines.available():
            cls = detector_class(name)
            assert regression.is_exact(name) is cls.deterministic_across_cpus
        assert all(regression.is_exact(n) for n in ("csm", "sobel", "canny"))
        assert not any(regression.is_exact(n) for n in ("hed", "hed-int8", "onnx"))

    def test_records_this_cpu(self):
        cpu = baseline_from_table(_table())["cpu"]
        assert cpu == regression.this_cpu()
        assert set(cpu) == {"name", "machine", "flags", "class"}
        assert cpu["name"] and cpu["class"]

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


def _format_1(table: pd.DataFrame, f1_tolerance: float) -> dict:
    """A baseline as format 1 wrote it: one tolerance per metric."""
    base = baseline_from_table(table)
    metrics = {m: {**spec, "tolerance": 1e-9} for m, spec in base["metrics"].items()}
    metrics["f1"]["tolerance"] = f1_tolerance
    return {"format": 1, "profile": None, "metrics": metrics, "values": base["values"]}


class TestSaveLoad:
    def test_round_trip_is_exact(self, tmp_path):
        values = np.random.default_rng(0).random(3)
        table = _table(*(_row(seed=i, f1=float(v)) for i, v in enumerate(values)))
        table = pd.concat([table, _table(_row(label="hed", method="hed"))], ignore_index=True)
        base = baseline_from_table(table, spread={"hed": _record(a={"f1": 0.25})})
        path = save_baseline(tmp_path / "b.json", base)
        assert load_baseline(path) == base
        assert compare(table, load_baseline(path)).empty

    def test_one_line_per_case(self, tmp_path):
        path = save_baseline(tmp_path / "b.json", baseline_from_table(_table()))
        lines = path.read_text().splitlines()
        rows = [line for line in lines if KEY in line]
        assert len(rows) == 2  # one line per (method, case), every metric on it
        assert all('"f1": 0.5' in r and '"hausdorff": 3.0' in r for r in rows)
        assert sum('"canny": {"f1": 1e-09' in line for line in lines) == 1  # its tolerances
        assert not list(tmp_path.glob(".*"))  # no temporary left behind

    def test_format_1_is_read_with_its_tolerance_for_every_method(self, tmp_path):
        (tmp_path / "b.json").write_text(json.dumps(_format_1(_table(), 0.2)))
        base = load_baseline(tmp_path / "b.json")
        assert (base["format"], base["upgraded_from"], base["cpu"]) == (2, 1, None)
        assert base["tolerances"] == {
            label: {"f1": 0.2, "hausdorff": 1e-9} for label in ("canny", "csm")
        }
        assert "tolerance" not in base["metrics"]["f1"]
        table = _table()
        table["f1"] -= 0.1
        assert compare(table, base).empty  # its f1 tolerance, 0.2, holds
        table["hausdorff"] += 0.1
        assert set(compare(table, base)["metric"]) == {"hausdorff"}
        assert "not recorded" in regression.format_cpus(base)

    def test_update_from_format_1_applies_the_rule(self, tmp_path):
        (tmp_path / "b.json").write_text(json.dumps(_format_1(_table(), 0.2)))
        new = baseline_from_table(_table(), previous=load_baseline(tmp_path / "b.json"))
        save_baseline(tmp_path / "b.json", new)
        again = load_baseline(tmp_path / "b.json")
        assert "upgraded_from" not in again and again["format"] == 2
        assert again["tolerances"]["canny"]["f1"] == EXACT_TOLERANCE

    def test_missing_file(self, tmp_path):
        with pytest.raises(ValueError, match="No baseline at .*--update-baseline"):
            load_baseline(tmp_path / "none.json")

    def test_directory(self, tmp_path):
        with pytest.raises(ValueError, match="a directory. Should be a baseline JSON file"):
            load_baseline(tmp_path)

    def test_not_json(self, tmp_path):
        (tmp_path / "b.json").write_text("{")
        with pytest.raises(ValueError, match="not valid JSON"):
            load_baseline(tmp_path / "b.json")

    def test_wrong_format(self, tmp_path):
        (tmp_path / "b.json").write_text(json.dumps({"format": 99}))
        with pytest.raises(ValueError, match="Should have format 1 or 2. Got: 99"):
            load_baseline(tmp_path / "b.json")

    def test_missing_tolerance(self, tmp_path):
        base = baseline_from_table(_table())
        del base["tolerances"]["csm"]["f1"]
        save_baseline(tmp_path / "b.json", base)
        with pytest.raises(ValueError, match="no tolerance of every metric for 'csm'"):
            load_baseline(tmp_path / "b.json")

    @pytest.mark.parametrize(
        "path, value, message",
        [
            (("values", "csm", KEY), 5, f"'values.csm.{KEY}' should be an object. Got: 5"),
            (("values", "csm"), [1], "'values.csm' should be an object. Got: [1]"),
            (("values", "csm", KEY, "f1"), None, "should be a finite number. Got: None"),
            (("values", "csm", KEY, "f1"), "x", "should be a finite number. Got: 'x'"),
            (("tolerances", "csm", "f1"), None, "'tolerances.csm.f1' should be a finite number"),
            (("tolerances", "csm", "f1"), -1, "should be a finite number >= 0. Got: -1"),
            (("metrics", "f1"), 5, "'metrics.f1' should be an object. Got: 5"),
            (("methods", "csm"), 5, "'methods.csm' should be an object. Got: 5"),
            (("methods", "csm", "exact"), "yes", "'methods.csm.exact' should be true or false"),
            (("spread", "hed"), 5, "'spread.hed' should be an object. Got: 5"),
            (("cpu",), 5, "'cpu' should be an object. Got: 5"),
        ],
    )
    def test_malformed_entry_names_its_key(self, path, value, message, tmp_path):
        # Hand-edited baselines used to fail after the run, with a traceback
        # (TypeError, AttributeError) or a float() error naming no file.
        base = json.loads(json.dumps(baseline_from_table(_table())))
        base["spread"]["hed"] = {}
        *parents, last = path
        target = base
        for key in parents:
            target = target[key]
        target[last] = value
        (tmp_path / "b.json").write_text(json.dumps(base))
        with pytest.raises(ValueError, match="Invalid baseline .*b.json") as info:
            load_baseline(tmp_path / "b.json")
        assert message in str(info.value)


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
        table["f1"] += EXACT_TOLERANCE / 2
        assert compare(table, base).empty

    def test_beyond_tolerance_fails(self, base):
        table = _table()
        table.loc[0, "f1"] += 3 * EXACT_TOLERANCE
        diffs = compare(table, base)
        assert len(diffs) == 1
        row = diffs.iloc[0]
        assert (row.method, row.case, row.metric) == ("canny", KEY, "f1")
        assert row.delta == pytest.approx(3 * EXACT_TOLERANCE)
        assert (row.tolerance, row.change) == (EXACT_TOLERANCE, "improvement")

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

    def test_tolerance_is_per_method_and_metric(self, base):
        base["tolerances"]["canny"]["f1"] = 0.2
        table = _table()
        table["f1"] -= 0.1
        table["hausdorff"] += 1e-3
        diffs = compare(table, base)
        assert sorted(zip(diffs["method"], diffs["metric"], strict=True)) == [
            ("canny", "hausdorff"),
            ("canny", "hausdorff"),
            ("csm", "f1"),
            ("csm", "hausdorff"),
        ]

    def test_onnx_floor_absorbs_float_noise_only(self):
        base = baseline_from_table(_hed_table())
        table = _hed_table()
        table["f1"] += 5e-7
        assert set(compare(table, base)["method"]) == {"canny"}  # 1e-9 for canny
        table["f1"] += 1e-6
        assert set(compare(table, base)["method"]) == {"canny", "hed"}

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
        assert header.split() == [
            "method", "case", "metric", "baseline", "now", "delta", "tolerance", "change"
        ]  # fmt: skip
        assert set(rule) <= {"-", " "}
        assert line.split() == ["canny", KEY, "f1", "0.5", "0.25", "-0.25", "1e-09", "regression"]

    def test_empty(self):
        assert format_differences(pd.DataFrame(columns=regression.DIFF_COLUMNS)) == (
            "no differences"
        )

    def test_limit(self):
        table = _table()
        table["f1"] = 0.0
        text = format_differences(compare(table, baseline_from_table(_table())), limit=1)
        assert text.splitlines()[-1] == "... and 2 more"

    def test_cpus(self):
        base = baseline_from_table(_hed_table())
        here = regression.format_cpu(regression.this_cpu())
        assert regression.format_cpus(base).splitlines() == [
            f"baseline made on: {here}",
            f"this CPU:         {here}",
        ]
        base["cpu"] = XEON
        lines = regression.format_cpus(base).splitlines()
        assert lines[0] == (
            "baseline made on: Intel(R) Xeon(R) Platinum 8375C CPU @ 2.90GHz (x86_64, "
            "x86-avx512vnni: avx avx2 avx512_vnni avx512bw avx512f fma)"
        )
        if regression.this_cpu()["class"] != XEON["class"]:
            assert lines[2].startswith("note: another instruction-set class; hed are not")

    def test_spread_table(self):
        base = baseline_from_table(_hed_table(), spread={"hed": _record(a={"f1": 0.25})})
        text = regression.format_spread(base["spread"], base)
        assert text.splitlines()[1].split() == ["method", "metric", "a", "tolerance"]
        assert text.splitlines()[3].split() == ["hed", "f1", "0.25", "0.5"]
        assert regression.format_spread({}) == "no method that is not exact across CPUs"

    def test_describe_tolerances(self):
        base = baseline_from_table(_hed_table())
        assert regression.describe_tolerances(base).splitlines() == [
            "tolerances: 1e-09 for canny (exact across CPUs)",
            "tolerances of hed: 1e-06 (the floor: no spread measured for this model; "
            "add --measure-spread)",
        ]
        base = baseline_from_table(_hed_table(), spread={"hed": _record(a={"f1": 0.25})})
        assert regression.describe_tolerances(base).splitlines()[1] == (
            "tolerances of hed: 1e-06 to 0.5 (max(1e-06, 2 x spread), spread measured on "
            "x86-avx2 over 1 cases on 2026-12-16)"
        )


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


class TestBaselinePath:
    def test_shipped_profile(self):
        path = regression.baseline_path("quick")
        assert path.parts[-3:] == ("benchmarks", "baseline", "quick.json")

    def test_shipped_profile_by_its_file(self):
        folder = regression.baseline_path("quick").parent.parent / "profiles"
        assert regression.baseline_path(folder / "quick.toml") == regression.baseline_path("quick")

    def test_profile_file_beside_it(self, tmp_path):
        path = _profile_file(tmp_path, "mine", 1.0)
        assert regression.baseline_path(path) == tmp_path / "mine.baseline.json"
        assert regression.baseline_path(str(path)) == tmp_path / "mine.baseline.json"

    def test_unknown_name(self):
        with pytest.raises(ValueError, match="Unknown profile '../x'"):
            regression.baseline_path("../x")


def _profile_file(tmp_path, name: str, scale: float, *, profile_name: str = "tiny"):
    path = tmp_path / f"{name}.toml"
    path.write_text(
        f"""
name = {json.dumps(profile_name)}
size = [48, 48]
seeds = [0]
tuning_seeds = [100]

# Explicit configurations: whether the perturbation moves a map must not hang on a preset.
[[methods]]
name = "csm"
params = {{ configs = [[2, 16, 60.0], [16, 2, 60.0]], threshold_scale = {scale} }}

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


_FAST = ["--no-timing", "--no-report", "--no-progress", "--workers", "1"]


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
        common = ["--baseline", str(baseline), *_FAST]
        a, b = _profile_file(tmp_path, "a", 1.0), _profile_file(tmp_path, "b", 1.3)

        argv = ["bench", "--profile", str(a), "--out", str(tmp_path / "a"), *common]
        assert main([*argv, "--update-baseline"]) == 0
        out = capsys.readouterr().out
        assert "baseline created: 60 values of 4" in out
        assert "tolerances: 1e-09 for csm (exact across CPUs)" in out
        assert load_baseline(baseline)["profile"] == "tiny"

        assert main(argv) == 0
        assert "every value matches" in capsys.readouterr().out

        argv_b = ["bench", "--profile", str(b), "--out", str(tmp_path / "b"), *common]
        assert main(argv_b) == 1
        out = capsys.readouterr().out
        assert "metrics regression check FAILED" in out
        assert re.search(r"^csm +default/shapes/\w+/gaussian_noise=\d+/seed=0 +\w+ ", out, re.M)
        here = regression.format_cpu(regression.this_cpu())
        assert f"baseline made on: {here}\nthis CPU:         {here}\n" in out
        assert f"--baseline {baseline} --update-baseline" in out

        assert main([*argv_b, "--update-baseline"]) == 0
        out = capsys.readouterr().out
        assert "baseline updated" in out and "largest changes" in out
        assert main(argv_b) == 0

    def test_cli_prints_the_baselines_cpu(self, tmp_path, capsys):
        profile = _profile_file(tmp_path, "a", 1.0)
        base = baseline_from_table(_run(profile, tmp_path / "a").table)
        base["cpu"] = XEON
        base["values"]["csm"][next(iter(base["values"]["csm"]))]["f1"] += 0.5
        save_baseline(tmp_path / "a.baseline.json", base)  # the profile file's default
        argv = ["bench", "--profile", str(profile), "--out", str(tmp_path / "a"), *_FAST]
        assert main(argv) == 1
        out = capsys.readouterr().out
        assert f"baseline made on: {regression.format_cpu(XEON)}\n" in out
        assert f"this CPU:         {regression.format_cpu(regression.this_cpu())}\n" in out

    def test_cli_reads_format_1_and_says_how_to_upgrade(self, tmp_path, capsys):
        profile = _profile_file(tmp_path, "a", 1.0)
        first = _run(profile, tmp_path / "a")
        (tmp_path / "a.baseline.json").write_text(json.dumps(_format_1(first.table, 1e-9)))
        argv = ["bench", "--profile", str(profile), "--out", str(tmp_path / "a"), *_FAST]
        assert main(argv) == 0
        captured = capsys.readouterr()
        assert "every value matches" in captured.out
        assert "is a format 1 baseline" in captured.err
        assert "--update-baseline --measure-spread" in captured.err

    def test_cli_missing_baseline(self, tmp_path, capsys):
        missing = tmp_path / "none.json"
        argv = ["bench", "--profile", str(_profile_file(tmp_path, "a", 1.0))]
        argv += ["--out", str(tmp_path / "a"), "--baseline", str(missing)]
        assert main([*argv, "--no-timing", "--no-report"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"csm-bench bench: error: No baseline at {str(missing)!r}")
        assert f"--baseline {missing} --update-baseline`" in err
        assert not (tmp_path / "a").exists()  # failed before running anything

    def test_cli_baseline_is_a_directory(self, tmp_path, capsys):
        argv = ["bench", "--profile", str(_profile_file(tmp_path, "a", 1.0))]
        argv += ["--out", str(tmp_path / "a"), "--baseline", str(tmp_path)]
        for extra in ([], ["--update-baseline"]):
            assert main([*argv, *_FAST, *extra]) == 2
            err = capsys.readouterr().err
            assert f"--baseline is a directory: {str(tmp_path)!r}" in err
            assert f"--baseline {tmp_path / 'a.baseline.json'} --update-baseline`" in err
        assert not (tmp_path / "a").exists()

    def test_cli_update_baseline_below_a_file(self, tmp_path, capsys):
        # Used to run the whole profile, then fail at "[Errno 17] File exists".
        (tmp_path / "file").write_text("x")
        baseline = tmp_path / "file" / "b.json"
        argv = ["bench", "--profile", str(_profile_file(tmp_path, "a", 1.0))]
        argv += ["--out", str(tmp_path / "a"), "--baseline", str(baseline), "--update-baseline"]
        assert main([*argv, *_FAST]) == 2
        assert capsys.readouterr().err == (
            f"csm-bench bench: error: Invalid --baseline. Should be in a directory, and "
            f"{str(tmp_path / 'file')!r} is a file. Got: {str(baseline)!r}\n"
        )
        assert not (tmp_path / "a").exists()  # refused before the run

    def test_cli_custom_profile_writes_beside_its_file(self, tmp_path, capsys):
        # The name inside the profile never makes a path: "../" goes nowhere.
        folder = tmp_path / "deep" / "er"
        folder.mkdir(parents=True)
        profile = _profile_file(folder, "a", 1.0, profile_name="../../escape")
        argv = ["bench", "--profile", str(profile), "--out", str(tmp_path / "out"), *_FAST]
        assert main([*argv, "--update-baseline"]) == 0
        assert f"{folder / 'a.baseline.json'}: baseline created" in capsys.readouterr().out
        assert sorted(p.name for p in tmp_path.iterdir()) == ["deep", "out"]
        assert sorted(p.name for p in folder.iterdir()) == ["a.baseline.json", "a.toml"]
        assert load_baseline(folder / "a.baseline.json")["profile"] == "../../escape"

    def test_timing_flags_are_exclusive(self, capsys):
        with pytest.raises(SystemExit) as exc:
            main(["bench", "--timing", "--no-timing"])
        assert exc.value.code == 2
        assert "not allowed with argument" in capsys.readouterr().err


class TestCommittedBaseline:
    @pytest.fixture
    def base(self):
        return load_baseline(regression.baseline_path("quick"))

    def test_quick_baseline_is_valid(self, base):
        assert base["profile"] == "quick"
        assert set(base["metrics"]) == set(METRICS)
        for name, spec in base["metrics"].items():
            assert spec["higher_is_better"] == METRICS[name].higher_is_better
        labels = {m.label for m in load_profile("quick").methods}
        assert set(base["values"]) == labels

    def test_follows_the_tolerance_rule(self, base):
        assert base["format"] == 2 and "upgraded_from" not in base
        assert base["cpu"]["name"] and base["cpu"]["class"]
        for spec in load_profile("quick").methods:
            tolerances = set(base["tolerances"][spec.label].values())
            assert base["methods"][spec.label]["exact"] is regression.is_exact(spec.name)
            if regression.is_exact(spec.name):
                assert tolerances == {EXACT_TOLERANCE}, spec.label
            else:
                assert min(tolerances) >= MODEL_FLOOR, spec.label
                assert set(base["spread"][spec.label]["variants"]) == set(SPREAD_VARIANTS)


# --------------------------------------------------------------------------------------
# The committed tolerances of the ONNX models against the spread measured here.
# --------------------------------------------------------------------------------------

#: A variant that moves the maps: the coverage check must fail on it.
_CONTROL = Variant("a lower threshold: moves the maps", params={"threshold": 0.3})


def _onnx_cases():
    """The quick profile's ONNX methods on two of its cases (no tuning: it is slow)."""
    quick = load_profile("quick")
    methods = tuple(
        dataclasses.replace(m, tune=False) for m in quick.methods if not regression.is_exact(m.name)
    )
    scenes = (
        SceneGroup("shapes", ("rectangle",), degradations=(("gaussian_noise", (40.0,)),)),
        SceneGroup("navigation", ("door",), degradations=(("gaussian_noise", (20.0,)),)),
    )
    small = dataclasses.replace(quick, seeds=(0,), methods=methods, scenes=scenes)
    keys = {(c.group, c.shape, c.degradation, c.level, c.seed) for c in build_cases(quick)}
    assert {(c.group, c.shape, c.degradation, c.level, c.seed) for c in build_cases(small)} <= keys
    return small


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """The spread of the quick profile's ONNX methods on a few of its cases, and a control."""
    out = tmp_path_factory.mktemp("spread")
    profile = _onnx_cases()
    with LocalExecutor(workers=1) as executor:
        reference = run_profile(
            profile, out / "reference", executor=executor, progress=False, save_maps=False
        )
    variants = {**SPREAD_VARIANTS, "control": _CONTROL}
    spread = regression.measure_spread(
        profile, reference, out / "spread", workers=1, variants=variants
    )
    return out, profile, spread


class TestSpreadCoverage:
    """The committed baseline's tolerances cover the difference that float order makes."""

    def test_committed_tolerances_cover_the_measured_spread(self, measured):
        _, profile, spread = measured
        real = {
            label: {**record, "variants": {v: record["variants"][v] for v in SPREAD_VARIANTS}}
            for label, record in spread.items()
        }
        assert set(real) == {m.label for m in profile.methods} == {"hed", "hed-int8"}
        committed = load_baseline(regression.baseline_path("quick"))
        gaps = uncovered(real, committed)
        assert gaps.empty, f"tolerances that do not cover the spread:\n{gaps}"

    def test_the_coverage_check_fails_when_the_maps_move(self, measured):
        _, _, spread = measured
        committed = load_baseline(regression.baseline_path("quick"))
        gaps = uncovered(spread, committed)
        assert set(gaps["variant"]) == {"control"}
        assert "hed" in set(gaps["method"])
        assert (gaps["spread"] > gaps["tolerance"]).all()

    def test_variant_runs_are_keyed_apart_and_leave_no_trace(self, measured):
        out, _, spread = measured
        meta = json.loads((out / "spread" / "optimization=extended" / "metadata.json").read_text())
        models = meta["provenance"]["models"]
        assert models["hed"] == f"{spread['hed']['model']};ort-optimization=extended"
        assert OPTIMIZATION_VARIABLE not in os.environ
        assert (
            spread["hed"]["cases"] == 2 and spread["hed"]["cpu"] == regression.this_cpu()["class"]
        )

    def test_the_optimization_variant_changes_the_float_sums(self, measured):
        # The probability maps move (by a few float32 ulps), not the thresholded maps.
        _, profile, _ = measured
        _, image = render_case(build_cases(profile)[0])
        kind = {"channel_order": "BGR", "mean": HED_MEAN_BGR}
        normal = OnnxEdgeModel(hed_model_path(), **kind)
        other = OnnxEdgeModel(hed_model_path(), **kind, optimization="extended")
        assert (normal.optimization, other.optimization) == ("all", "extended")
        delta = np.abs(other(image) - normal(image)).max()
        assert 0 < delta < 1e-5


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
                _bench("a", 0.002, method="cv2.Canny", size="640x480", frame="clean"),
                _bench("s", 0.0004, method="cv2.Sobel dx+dy", size="640x480", frame="clean"),
                _bench(
                    "b",
                    0.0008,
                    spread=(0.00075, 0.00090, 412),
                    method="csm.combined_edges, 2 configs",
                    size="640x480",
                    frame="clean",
                ),
                _bench("c", 0.004, method="csm.combined_edges, 2 configs", size="256x256"),
                _bench("d", 0.06, method="boundary_scores (tolerance)", size="640x480"),
                _bench(
                    "e",
                    0.0012,
                    method="csm.combined_edges, 4 configs",
                    size="640x480",
                    frame="clean",
                ),
                _bench("test_ga", 1.5),
                _bench(
                    "p",
                    0.0024,
                    method=timing.PAIRED,
                    size="640x480",
                    frame="clean",
                    extra_config_to_sobel_pass={"median": 0.45, "q1": 0.4, "q3": 0.55, "rounds": 9},
                ),
            ]
        }

    def test_ratios_and_targets(self, data):
        rows = timing.timing_table(data)
        assert [r["method"] for r in rows][-2] == "ga"
        assert rows[0]["ratio_to_canny"] == 1.0 and rows[0]["ratio_to_sobel"] == 5.0
        assert [r["method"] for r in rows][-1] == timing.PAIRED
        assert rows[2]["ratio_to_canny"] == pytest.approx(0.4)
        assert rows[2]["ratio_to_sobel"] == pytest.approx(2.0)
        # Both targets of 2 configurations, each marked; the row meets them only if both hold.
        assert (rows[2]["target"], rows[2]["meets_target"]) == (
            "<= 2 x Sobel: PASS; <= 0.3 x Canny: FAIL",
            False,
        )
        assert rows[3]["ratio_to_canny"] is None  # no Canny at 256x256 in this run
        assert rows[3]["target"] is None
        # A target without a frame holds on every frame (d is timed on none).
        assert (rows[4]["target"], rows[4]["meets_target"]) == ("< 50 ms: FAIL", False)
        # The cost of configurations beyond two comes from the paired row alone, not
        # from the 4- and 2-configuration rows (here 0.4 ms apart: one Sobel pass each).
        assert rows[5]["ratio_to_sobel"] == pytest.approx(3.0)
        assert (rows[5]["extra_config_to_sobel_pass"], rows[5]["target"]) == (None, None)
        assert rows[2]["extra_config_to_sobel_pass"] is None
        paired = rows[7]
        assert (paired["extra_config_to_sobel_pass"], paired["extra_config_q1"]) == (0.45, 0.4)
        assert paired["extra_config_q3"] == 0.55
        assert (paired["target"], paired["meets_target"]) == (
            "+<= 0.5 Sobel pass/config: PASS",
            True,
        )
        # A round times three calls: no ratio of the round to Canny or to Sobel.
        assert (paired["ratio_to_canny"], paired["ratio_to_sobel"]) == (None, None)
        assert rows[6]["size"] == "" and rows[6]["ratio_to_canny"] is None
        assert rows[6]["extra_config_q1"] is None

    def test_spread_is_kept_when_recorded(self, data):
        rows = timing.timing_table(data)
        assert (rows[2]["q1_s"], rows[2]["q3_s"], rows[2]["rounds"]) == (0.00075, 0.0009, 412)
        assert (rows[0]["q1_s"], rows[0]["q3_s"], rows[0]["rounds"]) == (None, None, None)

    def test_markdown(self, data):
        lines = timing.format_markdown(timing.timing_table(data)).splitlines()
        assert lines[0] == (
            "| method | size | frame | median | IQR | rounds | x cv2.Canny | x cv2.Sobel dx+dy "
            "| Sobel passes per config beyond 2 (IQR) | target |"
        )
        assert lines[1].count("|") == lines[0].count("|")
        assert lines[4] == (
            "| csm.combined_edges, 2 configs | 640x480 | clean | 800.0 us | 750.0 us - 900.0 us "
            "| 412 | 0.40 | 2.00 |  | <= 2 x Sobel: PASS; <= 0.3 x Canny: FAIL |"
        )
        assert "60.00 ms" in lines[6] and "FAIL" in lines[6]
        assert lines[8] == "| ga |  |  | 1.50 s |  |  |  |  |  |  |"
        # The paired row's cost per configuration has its own column, not the Sobel ratio's.
        assert lines[9] == (
            f"| {timing.PAIRED} | 640x480 | clean | 2.40 ms |  |  |  |  | +0.45 (0.40 - 0.55) "
            "| +<= 0.5 Sobel pass/config: PASS |"
        )

    def test_file_and_timing_json(self, data, tmp_path, capsys):
        flags = {"machine": "x86_64", "flags": ["avx2", "avx512_vnni"], "class": "x86-avx512vnni"}
        data = {
            **data,
            "datetime": "2026-12-13T11:29:13+00:00",
            "version": "5.3.1",
            "commit_info": {"id": "d1f23f509bb85ffbdfe036834aa225976afeb4f7", "dirty": True},
            "machine_info": {
                "python_version": "3.11.7",
                "cpu": {"brand_raw": "Xeon", "count": 2},
                "cpu_flags": flags,  # what benchmarks/checks/conftest.py adds
            },
        }
        (tmp_path / "bench.json").write_text(json.dumps(data))
        assert main(["timing-table", str(tmp_path / "bench.json"), "--out", str(tmp_path)]) == 0
        assert "| cv2.Canny | 640x480 | clean |" in capsys.readouterr().out
        rows, source = read_timing(tmp_path / "timing.json")
        assert len(rows) == 8
        assert {"method", "size", "frame", "time_s", "ratio_to_canny", "ratio_to_sobel"} <= set(
            rows[0]
        )
        assert source == {
            "datetime": "2026-12-13T11:29:13+00:00",
            "commit": "d1f23f509bb85ffbdfe036834aa225976afeb4f7",
            "dirty": True,
            "cpu": "Xeon",
            "cpus": 2,
            "cpu_flags": flags,
            "python": "3.11.7",
            "pytest_benchmark": "5.3.1",
        }

    def test_source_unknown_without_metadata(self, data):
        assert set(timing.timing_source(data["benchmarks"]).values()) == {None}
        assert timing.timing_source(data)["commit"] is None

    def test_invalid(self, tmp_path, capsys):
        with pytest.raises(ValueError, match="Should be pytest-benchmark JSON"):
            timing.timing_table([1][0])
        assert main(["timing-table", str(tmp_path / "none.json")]) == 2
        err = capsys.readouterr().err
        assert err.startswith("csm-bench timing-table: error: Invalid benchmark JSON"), err
        assert "none.json" in err and "Traceback" not in err

    @pytest.mark.parametrize(
        ("content", "message"),
        [
            ('{"benchmarks": [1, 2]}', "Invalid entry of benchmark #0 in '{f}'. Should be a dict"),
            ('{"benchmarks": [{"name": "x"}]}', "Invalid 'stats' of benchmark #0 'x' in '{f}'"),
            ('[{"stats": {"median": 1}}]', "Invalid 'name' of benchmark #0 in '{f}'"),
            ("[]", "Invalid benchmarks in '{f}'. Should hold at least one benchmark"),
            ('{"benchmarks": []}', "Should hold at least one benchmark. Got: []"),
            ("{}", "(a dict with 'benchmarks'). Got: a dict with keys []"),
            ('{"benchmarks": null}', "Got: 'benchmarks': NoneType"),
            ('[{"name": "x", "stats": {"median": NaN}}]', "stats.median of benchmark #0 'x'"),
            ('[{"name": "x", "stats": {"median": -5}}]', "seconds >= 0. Got: -5"),
            ('[{"name": "x", "stats": {"median": "abc"}}]', "stats.median of benchmark #0 'x'"),
            ('[{"name": "x", "stats": {"median": 1, "q3": -1}}]', "stats.q3"),
            ('[{"name": "x", "stats": {"median": 1, "rounds": 2.7}}]', "integer >= 1. Got: 2.7"),
            ('[{"name": "x", "stats": {"median": 1, "rounds": 0}}]', "stats.rounds"),
            ('[{"name": "x", "stats": {"median": 1}, "extra_info": 3}]', "'extra_info'"),
            (
                '[{"name": "x", "stats": {"median": 1}, '
                '"extra_info": {"extra_config_to_sobel_pass": 0.3}}]',
                "Invalid extra_info.extra_config_to_sobel_pass of benchmark #0 'x'",
            ),
            (
                '[{"name": "x", "stats": {"median": 1}, "extra_info": '
                '{"extra_config_to_sobel_pass": '
                '{"median": 0.3, "q1": NaN, "q3": 1, "rounds": 2}}}]',
                "extra_config_to_sobel_pass.q1 of benchmark #0 'x'",
            ),
            (
                '[{"name": "x", "stats": {"median": 1}, "extra_info": '
                '{"extra_config_to_sobel_pass": {"median": 0.3, "q1": 0, "q3": 1, "rounds": 0}}}]',
                "extra_config_to_sobel_pass.rounds of benchmark #0 'x' in",
            ),
        ],
    )
    def test_invalid_entries_are_one_line_naming_file_entry_and_field(
        self, content, message, tmp_path, capsys
    ):
        path = tmp_path / "bench.json"
        path.write_text(content)
        assert main(["timing-table", str(path), "--out", str(tmp_path / "r")]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and not (tmp_path / "r").exists()
        err = captured.err
        assert err.startswith("csm-bench timing-table: error: Invalid"), err
        assert message.format(f=path) in err and err.count("\n") == 1, err

    def test_out_is_checked_before_the_table_is_printed(self, data, tmp_path, capsys):
        (tmp_path / "bench.json").write_text(json.dumps(data))
        (tmp_path / "file").write_text("")
        assert (
            main(["timing-table", str(tmp_path / "bench.json"), "--out", str(tmp_path / "file")])
            == 2
        )
        captured = capsys.readouterr()
        assert captured.out == "", captured.out
        assert "Invalid --out. Should be a directory. Got a file" in captured.err


class TestPairedExtraConfig:
    def test_median_and_quartiles_of_the_rounds_paired(self):
        # Round by round: (four - two) / 2 over half of sobel, i.e. (four - two) / sobel.
        two = [1.0, 2.0, 1.0, 1.0, 1.0]
        four = [1.5, 2.8, 1.2, 1.1, 2.0]
        sobel = [1.0, 2.0, 1.0, 1.0, 2.0]
        # Per round 0.5, 0.4, 0.2, 0.1, 0.5: unpaired medians would give (1.5 - 1) / 1.
        assert timing.paired_extra_config(two, four, sobel) == pytest.approx(
            {"median": 0.4, "q1": 0.2, "q3": 0.5, "rounds": 5}
        )
        got = timing.paired_extra_config(np.array([1.0]), np.array([0.5]), np.array([2.0]))
        assert got == {"median": -0.25, "q1": -0.25, "q3": -0.25, "rounds": 1}

    @pytest.mark.parametrize(
        ("two", "four", "sobel", "message"),
        [
            ([], [], [], r"Invalid two\. Should be a 1-D array .* Got: \[\]"),
            ([1.0], [[1.0]], [1.0], r"Invalid four\. .* Got: \[\[1\.0\]\]"),
            ([1.0], [1.0], [math.inf], r"Invalid sobel\. Should be a 1-D array of finite"),
            ([1.0, 2.0], [1.0], [1.0], r"Invalid rounds\. .* Got: \{'two': 2, 'four': 1"),
            (
                [1.0],
                [1.0],
                [0.0],
                r"Invalid sobel\. Should be > 0 s in every round\. Got: \[0\.0\]",
            ),
        ],
    )
    def test_invalid(self, two, four, sobel, message):
        with pytest.raises(ValueError, match=message):
            timing.paired_extra_config(two, four, sobel)


class TestBenchFrame:
    @pytest.mark.parametrize("frame", list(timing.FRAMES))
    @pytest.mark.parametrize(("size", "shape"), [("256x256", (256, 256)), ("640x480", (480, 640))])
    def test_shape_dtype_and_shared(self, size, shape, frame):
        image = timing.bench_frame(size, frame)
        assert image.shape == shape and image.dtype == np.uint8
        assert timing.bench_frame(size, frame) is image
        assert not image.flags.writeable
        assert 0 < image.std()  # a real scene, not a blank frame

    def test_frames_differ(self):
        clean, noisy, photo = (timing.bench_frame("256x256", f) for f in timing.FRAMES)
        assert 8 < np.std(noisy.astype(float) - clean) < 12  # sigma 10, clipped at 0 and 255
        assert not np.array_equal(photo, clean)

    def test_invalid_size_and_frame(self):
        with pytest.raises(ValueError, match=r"Invalid size. .* Got: '1x1'"):
            timing.bench_frame("1x1")
        with pytest.raises(ValueError, match=r"Invalid frame. .* Got: 'dark'"):
            timing.bench_frame("256x256", "dark")
