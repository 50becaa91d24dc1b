"""The results layer (bench_common.results): what a run writes and a report reads.

``reports`` must build from the files alone: importing it loads no detector, no scene
generator and nothing of ``benchmarks``. The files carry what it needs, each metric's
direction, unit and bounds included, and a damaged file is an error naming it and the value.
"""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import reports
from bench_common.results import (
    CASE_COLUMNS,
    RESULTS_FORMAT,
    UNIT_BOUNDS,
    metric_bounds,
    metric_record,
    read_metadata,
    read_results,
    read_side_table,
    write_results,
)
from bench_common.results.maps import MAPS_DIR, map_folder, read_map
from bench_common.results.optimizers import OPTIMIZERS_FILE, read_optimizers, write_optimizers
from bench_common.results.sequences import (
    FRAME_COLUMNS,
    LEAD_COLUMNS,
    PART_COLUMNS,
    frame_table,
    lead_typed,
    part_table,
    read_sequences,
)
from bench_common.results.timing import read_timing, write_timing
from benchmarks.metrics import METRICS

#: Top-level packages a report must not load: the science and the writer's side.
FORBIDDEN = ("csm", "baselines", "synthetic", "benchmarks")


def test_import_reports_loads_no_benchmark_code():
    """``import reports`` and every submodule, in a fresh interpreter."""
    names = [m.name for m in pkgutil.walk_packages(reports.__path__, prefix="reports.")]
    assert "reports.build" in names
    code = (
        "import importlib, json, sys\n"
        f"for name in {['reports', *names]!r}:\n"
        "    importlib.import_module(name)\n"
        "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    loaded = set(json.loads(done.stdout))
    assert "reports" in loaded and "bench_common" in loaded  # the probe did import them
    assert loaded.isdisjoint(FORBIDDEN), sorted(loaded & set(FORBIDDEN))


def _table() -> pd.DataFrame:
    rows = []
    for seed in (0, 1):
        for label in ("csm", "canny"):
            rows.append(
                {
                    **dict.fromkeys(CASE_COLUMNS, "none"),
                    "protocol": "default",
                    "group": "shapes",
                    "shape": "circle",
                    "sweep_value": 0.0,
                    "level": 0.0,
                    "seed": seed,
                    "method": label,
                    "label": label,
                    "f1": 0.25 * (seed + 1),
                    "angle_deg": 40.0 + seed,
                    "mean_dist": 1.5,
                    "time_s": 0.01,
                }
            )
    return pd.DataFrame(rows)


def _metadata(names) -> dict:
    return {
        "metrics": {
            name: metric_record(
                higher_is_better=METRICS[name].higher_is_better,
                unit=METRICS[name].unit,
                description=METRICS[name].description,
                bounds=METRICS[name].bounds,
            )
            for name in names
        }
    }


class TestRoundTrip:
    def test_tables_and_metadata_come_back(self, tmp_path):
        table = _table()
        tuning = pd.DataFrame({"label": ["csm"], "setting": [0], "tol_f1": [0.5]})
        written = write_results(
            tmp_path, table, tuning, _metadata(["f1", "angle_deg", "mean_dist"])
        )
        got, got_tuning, metadata = read_results(tmp_path)
        pd.testing.assert_frame_equal(got, table, check_dtype=False)
        pd.testing.assert_frame_equal(got_tuning, tuning)
        assert metadata == written == json.loads((tmp_path / "metadata.json").read_text())
        assert metadata["rows"] == len(table)

    def test_metadata_records_each_metrics_bounds(self, tmp_path):
        write_results(
            tmp_path, _table(), pd.DataFrame(), _metadata(["f1", "angle_deg", "mean_dist"])
        )
        _, _, metadata = read_results(tmp_path)
        records = metadata["metrics"]
        assert records["f1"]["bounds"] == [0.0, 1.0]
        assert records["angle_deg"]["bounds"] == [0.0, 90.0]
        assert records["mean_dist"]["bounds"] is None  # px: unbounded
        assert records["angle_deg"]["higher_is_better"] is False
        assert records["angle_deg"]["unit"] == "degrees"
        assert metric_bounds(metadata) == {"f1": (0.0, 1.0), "angle_deg": (0.0, 90.0)}

    def test_registry_bounds_come_from_the_units(self):
        bounded = {name for name, metric in METRICS.items() if metric.bounds is not None}
        assert {"f1", "tol_f1", "angle_deg", "cosine_excess"} <= bounded
        assert METRICS["hausdorff"].bounds is None
        assert all(METRICS[n].bounds == UNIT_BOUNDS[METRICS[n].unit] for n in bounded)

    def test_a_record_without_bounds_falls_back_to_its_unit(self):
        old = {"metrics": {"f1": {"unit": "fraction"}, "mean_dist": {"unit": "px"}}}
        assert metric_bounds(old) == {"f1": (0.0, 1.0)}
        # A recorded value wins over the unit's.
        new = {"metrics": {"f1": {"unit": "fraction", "bounds": [0.0, 0.5]}}}
        assert metric_bounds(new) == {"f1": (0.0, 0.5)}

    def test_sequences_round_trip_with_their_dtypes(self, tmp_path):
        lead = {
            "method": "csm",
            "obstacle": "stairs",
            "seed": 0,
            "degradation": "none",
            "level": 0.0,
        }
        frames = lead_typed(
            frame_table, [{**lead, **dict.fromkeys(FRAME_COLUMNS, 0.5), "frame": 0}]
        )
        part = {**dict.fromkeys(PART_COLUMNS, np.nan), "part": "nosing_1", "critical": True}
        parts = lead_typed(part_table, [{**lead, **part, "found_frame": 3}])
        write_results(
            tmp_path,
            _table(),
            pd.DataFrame(),
            {},
            sequences={"sequences": frames, "sequence_parts": parts},
        )
        tables = read_sequences(tmp_path)
        assert list(tables["sequences"].columns) == LEAD_COLUMNS + FRAME_COLUMNS
        pd.testing.assert_frame_equal(tables["sequences"], frames)
        pd.testing.assert_frame_equal(tables["sequence_parts"], parts)
        assert str(tables["sequence_parts"]["kept_frame"].dtype) == "Int64"

    def test_no_sequences_recorded_reads_none(self, tmp_path):
        write_results(tmp_path, _table(), pd.DataFrame(), {})
        (tmp_path / "sequences.csv").write_text("another run's\n")
        assert read_sequences(tmp_path) is None
        assert read_side_table(tmp_path, "sequences") is None

    def test_timing_round_trip(self, tmp_path):
        rows = [{"method": "cv2.Canny", "size": "640x480", "time_s": 1e-3, "ratio": float("nan")}]
        write_timing(rows, tmp_path, source={"commit": "abc"})
        assert read_timing(tmp_path / "timing.json") == (
            [{"method": "cv2.Canny", "size": "640x480", "time_s": 1e-3, "ratio": None}],
            {"commit": "abc"},
        )

    def test_read_timing_accepts_the_older_bare_list(self, tmp_path):
        (tmp_path / "timing.json").write_text(json.dumps([{"method": "csm", "time_s": 1.0}]))
        assert read_timing(tmp_path / "timing.json") == ([{"method": "csm", "time_s": 1.0}], None)


class TestBadFiles:
    """Each bad file is a ValueError naming the file and what is wrong with it."""

    def _written(self, tmp_path, **changes) -> dict:
        write_results(
            tmp_path, _table(), pd.DataFrame(), _metadata(["f1", "angle_deg", "mean_dist"])
        )
        path = tmp_path / "metadata.json"
        metadata = json.loads(path.read_text())
        for name, value in changes.items():
            metadata["metrics"]["f1"][name] = value
        path.write_text(json.dumps(metadata))
        return metadata

    @pytest.mark.parametrize("bounds", [[0.0], [1.0, 0.0], ["0", 1], [0.0, True], "0-1"])
    def test_bad_bounds(self, tmp_path, bounds):
        self._written(tmp_path, bounds=bounds)
        with pytest.raises(ValueError) as info:
            read_results(tmp_path)
        message = str(info.value)
        assert str(tmp_path / "metadata.json") in message
        assert "'metrics.f1.bounds'" in message and repr(bounds) in message

    def test_bad_unit(self, tmp_path):
        self._written(tmp_path, unit=3)
        with pytest.raises(
            ValueError, match=r"key 'metrics\.f1\.unit' should be a string\. Got: 3"
        ):
            read_metadata(tmp_path / "metadata.json")

    def test_higher_is_better_must_be_a_bool(self, tmp_path):
        self._written(tmp_path, higher_is_better="yes")
        with pytest.raises(
            ValueError,
            match=r"metadata\.json.*key 'metrics\.f1\.higher_is_better' should be true or "
            r"false\. Got: 'yes'",
        ):
            read_results(tmp_path)

    @pytest.mark.parametrize("drop", ["f1", "metrics"])
    def test_a_metric_without_a_record(self, tmp_path, drop):
        metadata = self._written(tmp_path)
        if drop == "metrics":
            del metadata["metrics"]
            metadata["format"] = RESULTS_FORMAT  # a known format: its metrics are recorded
        else:
            del metadata["metrics"]["f1"]
        (tmp_path / "metadata.json").write_text(json.dumps(metadata))
        with pytest.raises(ValueError, match="no record in 'metrics' of the metric") as info:
            read_results(tmp_path)
        assert str(tmp_path / "metadata.json") in str(info.value)
        assert "'f1'" in str(info.value)

    def test_values_outside_the_recorded_bounds(self, tmp_path):
        self._written(tmp_path, bounds=[0.4, 0.5])  # the table's f1 are 0.25 and 0.5
        with pytest.raises(ValueError) as info:
            read_results(tmp_path)
        message = str(info.value)
        assert str(tmp_path / "results.csv") in message and "metric 'f1'" in message
        assert "0.25 is outside its low bound 0.4" in message

    def test_old_records_without_bounds_fall_back_to_the_unit(self, tmp_path):
        metadata = self._written(tmp_path)
        for record in metadata["metrics"].values():
            del record["bounds"]
        (tmp_path / "metadata.json").write_text(json.dumps(metadata))
        _, _, got = read_results(tmp_path)
        assert metric_bounds(got) == {"f1": (0.0, 1.0), "angle_deg": (0.0, 90.0)}
        (tmp_path / "results.csv").write_text(
            (tmp_path / "results.csv").read_text().replace("40.0", "91.0")
        )
        del metadata["results_sha256"]
        (tmp_path / "metadata.json").write_text(json.dumps(metadata))
        with (
            pytest.warns(UserWarning),
            pytest.raises(
                ValueError, match=r"metric 'angle_deg': 91\.0 is outside its high bound 90"
            ),
        ):
            read_results(tmp_path)

    @pytest.mark.parametrize(
        "edit, where",
        [
            (lambda cells: cells[:2], "row 1 (line 3), column 'shape': missing"),
            (
                lambda cells: [*cells[:-2], "abc", cells[-1]],
                "row 1 (line 3), column 'mean_dist': not a number: 'abc'",
            ),
            (
                lambda cells: ["", *cells[1:]],
                "row 1 (line 3), column 'protocol': empty",
            ),
        ],
    )
    def test_malformed_rows_without_a_recorded_hash(self, tmp_path, edit, where):
        metadata = self._written(tmp_path)
        del metadata["results_sha256"]  # a hand-edited file of an older run
        (tmp_path / "metadata.json").write_text(json.dumps(metadata))
        path = tmp_path / "results.csv"
        lines = path.read_text().splitlines()
        lines[2] = ",".join(edit(lines[2].split(",")))
        path.write_text("\n".join(lines) + "\n")
        with pytest.warns(UserWarning), pytest.raises(ValueError) as info:
            read_results(tmp_path)
        assert str(path) in str(info.value) and where in str(info.value)

    def test_not_a_results_directory(self, tmp_path):
        with pytest.raises(ValueError, match="Not a results directory .*no metadata.json"):
            read_results(tmp_path)

    def test_recorded_side_table_missing(self, tmp_path):
        frames = frame_table([])
        write_results(tmp_path, _table(), pd.DataFrame(), {}, sequences={"sequences": frames})
        (tmp_path / "sequences.csv").unlink()
        with pytest.raises(ValueError, match=r"Missing sequences\.csv .*metadata\.json records it"):
            read_side_table(tmp_path, "sequences")

    def test_edited_side_table(self, tmp_path):
        frames = frame_table([{**dict.fromkeys(FRAME_COLUMNS, 0.5), "frame": 0}])
        write_results(tmp_path, _table(), pd.DataFrame(), {}, sequences={"sequences": frames})
        path = tmp_path / "sequences.csv"
        path.write_text(path.read_text().replace("0.5", "0.6"))
        with pytest.raises(ValueError, match="its SHA-256 differs") as info:
            read_side_table(tmp_path, "sequences")
        assert str(path) in str(info.value)

    def test_timing_not_json(self, tmp_path):
        (tmp_path / "timing.json").write_text("{")
        with pytest.raises(ValueError, match="Invalid timing file .*timing.json"):
            read_timing(tmp_path / "timing.json")
        (tmp_path / "timing.json").write_text(json.dumps({"rows": 3}))
        with pytest.raises(ValueError, match="Invalid timing file .*Got: dict"):
            read_timing(tmp_path / "timing.json")

    @pytest.mark.parametrize(
        "content, message",
        [
            ("[1, 2, 3]", "row 0 should be an object. Got: 1"),
            ('[{"method": "x"}]', "row 0 lacks the field 'time_s'"),
            ('{"rows": [{"method": "x", "time_s": null}]}', "field 'time_s' should be a finite"),
            ('[{"method": "x", "time_s": 1, "size": 640}]', "field 'size' should be a string"),
            ('{"rows": [], "source": 3}', "'source' should be an object or null"),
        ],
    )
    def test_timing_bad_rows(self, tmp_path, content, message):
        (tmp_path / "timing.json").write_text(content)
        with pytest.raises(ValueError, match="Invalid timing file .*timing.json") as info:
            read_timing(tmp_path / "timing.json")
        assert message in str(info.value)


class TestOptimizers:
    RECORD = {"optimizer": "ga", "fitness": "paper", "evaluations": 50, "best": 0.3}

    def test_round_trip(self, tmp_path):
        data = {"records": [self.RECORD], "final": {"paper": {"ga": {"best": 0.3}}}, "settings": {}}
        path = write_optimizers(data, tmp_path)
        assert path == tmp_path / OPTIMIZERS_FILE == tmp_path / "optimizers.json"
        assert read_optimizers(path) == data

    @pytest.mark.parametrize(
        "content, message",
        [
            ("{bad", "not valid JSON"),
            ("[1]", "the top level should be an object. Got: [1]"),
            ('{"records": 5}', "key 'records' should be an array. Got: 5"),
            ('{"records": [3]}', "key 'records[0]' should be an object. Got: 3"),
            (
                '{"records": [{"optimizer": "ga", "fitness": "paper", "evaluations": "5"}]}',
                "key 'records[0].evaluations' should be an integer. Got: '5'",
            ),
            ('{"final": {"paper": {"ga": 1}}}', "key 'final.paper.ga' should be an object"),
            ('{"settings": []}', "key 'settings' should be an object. Got: []"),
            (
                '{"final": {"paper": {"ga": {"scores": 5}}}}',
                "key 'final.paper.ga.scores' should be an object of objects",
            ),
            (
                '{"final": {"paper": {"ga": {"elapsed_s": "1 s"}}}}',
                "key 'final.paper.ga.elapsed_s' should be a number or null. Got: '1 s'",
            ),
        ],
    )
    def test_bad_files_name_the_file_key_and_value(self, tmp_path, content, message):
        path = tmp_path / OPTIMIZERS_FILE
        path.write_text(content)
        with pytest.raises(ValueError) as info:
            read_optimizers(path)
        assert f"Invalid optimizers.json {str(path)!r}" in str(info.value)
        assert message in str(info.value)


class TestMaps:
    def test_map_folder_layout(self, tmp_path):
        assert MAPS_DIR == "maps"
        folder = map_folder(
            tmp_path / MAPS_DIR,
            group="shapes",
            shape="circle",
            sweep="none",
            sweep_value=0.0,
            degradation="gaussian_noise",
            level=0.05,
        )
        assert folder == tmp_path / "maps" / "shapes" / "circle_none0_gaussian_noise0.05"

    def test_missing_map_is_none(self, tmp_path):
        assert read_map(tmp_path / "csm.png") is None

    def test_gray_and_colour_maps_read_as_gray(self, tmp_path):
        import cv2

        gray = np.arange(12, dtype=np.uint8).reshape(3, 4) * 20
        cv2.imwrite(str(tmp_path / "gray.png"), gray)
        np.testing.assert_array_equal(read_map(tmp_path / "gray.png"), gray)
        rgb = np.dstack([gray, gray // 2, gray // 3])
        cv2.imwrite(str(tmp_path / "rgb.png"), rgb[:, :, ::-1])  # OpenCV writes BGR
        np.testing.assert_array_equal(
            read_map(tmp_path / "rgb.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        )

    def test_damaged_map_names_the_file(self, tmp_path):
        path = tmp_path / "csm.png"
        path.write_bytes(b"\x89PNG\r\n\x1a\n truncated")
        with pytest.raises(ValueError, match="Cannot read .*csm.png.* as a map") as info:
            read_map(path)
        assert "csm-bench run" in str(info.value)
