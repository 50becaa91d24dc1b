"""bench_common.atomic: whole files or nothing."""

import os
import signal
import tempfile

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


def _ctrl_c_at(monkeypatch, module, name, *, after: bool):
    """Make ``module.name`` send this process a SIGINT (a Ctrl-C) before or after its work."""
    real = getattr(module, name)

    def interrupted(*args, **kwargs):
        if not after:
            os.kill(os.getpid(), signal.SIGINT)
        result = real(*args, **kwargs)
        if after:
            os.kill(os.getpid(), signal.SIGINT)
        return result

    monkeypatch.setattr(module, name, interrupted)


class TestCtrlC:
    """A Ctrl-C never leaves a temporary file, and never cuts the rename short."""

    def test_while_the_temporary_is_created(self, tmp_path, monkeypatch):
        path = tmp_path / "entry.json"
        atomic_write_json(path, {"rows": 1})
        # Just after the file exists: before the write could even learn its name.
        _ctrl_c_at(monkeypatch, tempfile, "mkstemp", after=True)
        with pytest.raises(KeyboardInterrupt):
            atomic_write_json(path, {"rows": 2})
        assert os.listdir(tmp_path) == ["entry.json"]
        assert path.read_text() == '{\n  "rows": 1\n}\n'

    def test_while_renaming_waits_for_the_whole_file(self, tmp_path, monkeypatch):
        path = tmp_path / "entry.json"
        _ctrl_c_at(monkeypatch, os, "replace", after=False)
        with pytest.raises(KeyboardInterrupt):
            atomic_write_json(path, {"rows": 2})
        assert os.listdir(tmp_path) == ["entry.json"]
        assert path.read_text() == '{\n  "rows": 2\n}\n'

    def test_while_writing_stops_at_once_and_cleans_up(self, tmp_path):
        with pytest.raises(KeyboardInterrupt):
            with atomic_path(tmp_path / "video.avi") as tmp:
                tmp.write_bytes(b"frame")
                os.kill(os.getpid(), signal.SIGINT)
                tmp.write_bytes(b"never reached")  # the write itself is not held
        assert os.listdir(tmp_path) == []

    def test_handler_is_restored(self, tmp_path):
        before = signal.getsignal(signal.SIGINT)
        atomic_write_json(tmp_path / "x.json", {})
        assert signal.getsignal(signal.SIGINT) is before


class TestErrorsNameTheDestination:
    def test_a_directory_in_the_way(self, tmp_path):
        (tmp_path / "table.csv").mkdir()
        with pytest.raises(IsADirectoryError) as info:
            atomic_write_csv(tmp_path / "table.csv", [{"a": 1}])
        assert info.value.filename == str(tmp_path / "table.csv")
        assert [p.name for p in tmp_path.iterdir()] == ["table.csv"]  # no temporary left

    def test_a_folder_that_cannot_be_written(self, tmp_path, monkeypatch):
        def refuse(*args, **kwargs):
            raise PermissionError(13, "Permission denied", str(tmp_path / ".x.json.abc.json"))

        monkeypatch.setattr(tempfile, "mkstemp", refuse)
        with pytest.raises(PermissionError) as info:
            atomic_write_json(tmp_path / "x.json", {})
        assert info.value.filename == str(tmp_path / "x.json")

    def test_the_writers_own_error(self, tmp_path):
        with pytest.raises(OSError) as info, atomic_path(tmp_path / "v.mkv") as tmp:
            raise OSError(28, "No space left on device", str(tmp))
        assert info.value.errno == 28 and info.value.filename == str(tmp_path / "v.mkv")
        assert list(tmp_path.iterdir()) == []
