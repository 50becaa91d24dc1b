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
    UNIT_BOUNDS,
    metric_bounds,
    metric_record,
    read_metadata,
    read_results,
    read_side_table,
    write_results,
)
from bench_common.results.maps import read_map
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
        written = write_results(tmp_path, table, tuning, _metadata(["f1", "angle_deg"]))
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
        write_results(tmp_path, _table(), pd.DataFrame(), _metadata(["f1"]))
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


class TestMaps:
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
