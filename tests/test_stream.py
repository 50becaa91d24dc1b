"""Tests of ``benchmarks.video`` and ``csm-bench stream`` on a video the test writes."""

from __future__ import annotations

import csv
import json

import cv2
import numpy as np
import pytest
from cli_helpers import write_video

import baselines
from benchmarks.cli import main
from benchmarks.video import MethodStats, annotate, open_source, parse_size, stream

N_FRAMES = 20
SIZE = (96, 64)  # width, height


@pytest.fixture(scope="module")
def video(tmp_path_factory):
    """20 MJPG frames of a bright rectangle moving right on a dark background."""
    return write_video(tmp_path_factory.mktemp("video") / "moving.avi", N_FRAMES, SIZE)


class TestParseSize:
    def test_ok(self):
        assert parse_size("640x480") == (640, 480)
        assert parse_size("32X16") == (32, 16)
        assert parse_size("8192x8192") == (8192, 8192)

    @pytest.mark.parametrize(
        "bad", ["640", "0x480", "axb", "640x-1", "8193x480", "640x8193", "100000x100000"]
    )
    def test_invalid(self, bad):
        with pytest.raises(ValueError, match="Invalid size"):
            parse_size(bad)


class TestOpenSource:
    def test_missing_file(self, tmp_path):
        with pytest.raises(ValueError, match="No such file"):
            open_source(str(tmp_path / "none.mp4"))

    def test_not_a_video(self, tmp_path):
        bad = tmp_path / "bad.avi"
        bad.write_bytes(b"this is not a video")
        with pytest.raises(ValueError, match="Could not open the video"):
            open_source(str(bad))


class TestAnnotate:
    def test_draws_contours(self):
        frame = np.zeros((120, 160, 3), np.uint8)
        edges = np.zeros((120, 160), bool)
        edges[100, 5:150] = True
        out = annotate(frame, edges, label="x")
        assert out.shape == frame.shape and out.dtype == np.uint8
        assert (out[100, 5:150] == (0, 255, 0)).all()
        assert out[:40].any()  # the label
        assert not frame.any()  # the input is not modified


class TestStream:
    @pytest.mark.parametrize("methods", [["canny"], ["sobel", "canny"], ["csm"]])
    def test_stats_and_video(self, video, tmp_path, methods):
        assert set(methods) <= set(baselines.available())
        detectors = {m: baselines.get(m) for m in methods}
        out = tmp_path / "annotated.avi"
        stats = stream(str(video), detectors, out=out, progress=False)
        assert [s.method for s in stats] == methods
        for s in stats:
            assert isinstance(s, MethodStats)
            assert s.frames == N_FRAMES
            assert s.fps > 0 and s.mean_ms > 0 and s.p95_ms > 0
            assert s.fps == pytest.approx(1000.0 / s.mean_ms, rel=1e-6)
        check = cv2.VideoCapture(str(out))
        ok, frame = check.read()
        n = 1 if ok else 0
        while check.read()[0]:
            n += 1
        check.release()
        assert ok and n == N_FRAMES
        assert frame.shape == (SIZE[1], SIZE[0] * len(methods), 3)

    def test_max_frames_and_size(self, video):
        stats = stream(
            str(video), {"canny": baselines.get("canny")}, max_frames=5, size=(48, 32),
            progress=False,
        )  # fmt: skip
        assert stats[0].frames == 5

    def test_invalid(self, video, tmp_path):
        with pytest.raises(ValueError, match="Invalid detectors"):
            stream(str(video), {}, progress=False)
        with pytest.raises(ValueError, match="Invalid max_frames"):
            stream(str(video), {"canny": baselines.get("canny")}, max_frames=0, progress=False)
        with pytest.raises(ValueError, match="Invalid out"):
            stream(str(video), {"canny": baselines.get("canny")}, out=tmp_path / "a.gif")


class TestStreamCli:
    def test_end_to_end(self, video, tmp_path, capsys):
        out = tmp_path / "annotated.mp4"
        code = main(["stream", str(video), "--method", "canny", "--method", "sobel",
                     "--out", str(out), "--max-frames", "8", "--size", "64x48",
                     "--no-progress"])  # fmt: skip
        assert code == 0
        text = capsys.readouterr().out
        assert "method" in text and "fps" in text and "canny" in text and "sobel" in text
        assert out.is_file() and out.stat().st_size > 0
        meta = json.loads((tmp_path / "annotated_stats.json").read_text())
        assert [r["method"] for r in meta["stats"]] == ["canny", "sobel"]
        assert all(r["frames"] == 8 for r in meta["stats"])
        rows = list(csv.DictReader((tmp_path / "annotated_stats.csv").open()))
        assert [r["method"] for r in rows] == ["canny", "sobel"]
        assert float(rows[0]["p95_ms"]) > 0
        # No temporary files are left beside the outputs.
        assert sorted(p.name for p in tmp_path.iterdir()) == [
            "annotated.mp4",
            "annotated_stats.csv",
            "annotated_stats.json",
        ]

    def test_default_method_is_csm(self, video, capsys):
        assert main(["stream", str(video), "--max-frames", "3", "--no-progress"]) == 0
        assert "csm" in capsys.readouterr().out

    def test_unopenable_video_exit_2(self, tmp_path, capsys):
        bad = tmp_path / "bad.mp4"
        bad.write_bytes(b"nope")
        assert main(["stream", str(bad), "--method", "canny"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("csm-bench stream: error: Could not open the video")

    def test_bad_size_exit_2(self, video, capsys):
        assert main(["stream", str(video), "--size", "big"]) == 2
        assert "Invalid size" in capsys.readouterr().err
