"""bench_common.atomic: whole files or nothing."""

import os

import numpy as np
import pandas as pd
import pytest

from bench_common.atomic import atomic_path, atomic_write_csv, atomic_write_json


class TestAtomicWriteCsv:
    def test_rows_and_frames_give_the_same_file(self, tmp_path):
        rows = [{"method": "csm", "f1": 0.5, "n": 3}, {"method": "canny", "f1": 0.25, "n": None}]
        a = atomic_write_csv(tmp_path / "a.csv", rows)
        b = atomic_write_csv(tmp_path / "b.csv", pd.DataFrame(rows))
        assert a.read_text() == b.read_text() == "method,f1,n\ncsm,0.5,3.0\ncanny,0.25,\n"
        back = pd.read_csv(a)
        assert list(back["method"]) == ["csm", "canny"]
        np.testing.assert_array_equal(back["f1"], [0.5, 0.25])

    def test_replaces_an_existing_file_whole(self, tmp_path):
        path = tmp_path / "t.csv"
        atomic_write_csv(path, [{"x": 1}])
        atomic_write_csv(path, [{"y": 2}, {"y": 3}])
        assert path.read_text() == "y\n2\n3\n"
        assert os.listdir(tmp_path) == ["t.csv"]  # no temporary left beside it


class TestAtomicPath:
    def test_failure_leaves_the_old_file_and_no_temporary(self, tmp_path):
        path = tmp_path / "summary.json"
        atomic_write_json(path, {"ods": 0.5})
        with pytest.raises(RuntimeError, match="disk"):
            with atomic_path(path) as tmp:
                tmp.write_text("{half")
                raise RuntimeError("disk full")
        assert path.read_text() == '{\n  "ods": 0.5\n}\n'
        assert os.listdir(tmp_path) == ["summary.json"]

    def test_non_finite_json_is_refused_before_writing(self, tmp_path):
        with pytest.raises(ValueError):
            atomic_write_json(tmp_path / "x.json", {"f1": float("nan")})
        assert not (tmp_path / "x.json").exists()
