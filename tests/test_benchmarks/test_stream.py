"""Tests of ``benchmarks.running.video`` and ``csm-bench stream`` on a video the test writes."""

from __future__ import annotations

import csv
import json
import re
import time

import cv2
import numpy as np
import pytest
from cli_helpers import one_line_error, run_cli, write_video

import baselines
import csm
from baselines.csm_detector import CombinedSubmatrix
from benchmarks.cli import main
from benchmarks.running.video import MethodStats, annotate, open_source, parse_size, stream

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
            assert s.fps > 0 and s.mean_ms > 0 and s.p95_ms > 0 and s.first_ms > 0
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


class RecordingCsm(CombinedSubmatrix):
    """The ``csm`` detector, keeping every frame it is given and every map it returns."""

    def __init__(self, **params):
        super().__init__(**params)
        self.frames, self.maps = [], []

    def detect(self, image):
        self.frames.append(image)
        self.maps.append(super().detect(image))
        return self.maps[-1]


def read_frames(video) -> list[np.ndarray]:
    capture = cv2.VideoCapture(str(video))
    frames = []
    while (frame := capture.read()[1]) is not None:
        frames.append(frame)
    capture.release()
    return frames


class SlowStart(RecordingCsm):
    """The ``csm`` detector with a one-off start-up of 0.2 s on its first call."""

    def detect(self, image):
        if not self.frames:
            time.sleep(0.2)
        return super().detect(image)


class TestWarmUp:
    def test_start_up_is_timed_apart(self, video):
        (slow,) = stream(str(video), {"slow": SlowStart()}, progress=False)
        assert slow.first_ms >= 200
        # Counted as a frame it would add 10 ms to the mean of 20 frames.
        assert slow.frames == N_FRAMES and slow.mean_ms < 10 and slow.p95_ms < 10


class TestStreamInput:
    @pytest.mark.parametrize(
        ("input", "conversion"),
        [("rgb", cv2.COLOR_BGR2RGB), ("gray", cv2.COLOR_BGR2GRAY)],
        ids=["rgb", "gray"],
    )
    def test_every_detector_gets_the_same_converted_frame(self, video, input, conversion):
        first, second = RecordingCsm(), RecordingCsm()
        stream(str(video), {"a": first, "b": second}, input=input, progress=False)
        expected = [cv2.cvtColor(frame, conversion) for frame in read_frames(video)]
        assert len(expected) == N_FRAMES
        # The warm-up call on the first frame, then one call per frame.
        assert len(first.frames) == len(second.frames) == N_FRAMES + 1
        assert first.frames[0] is first.frames[1]
        for got, other, want in zip(first.frames[1:], second.frames[1:], expected):
            assert got is other  # converted once per frame, outside the timed calls
            assert got.dtype == np.uint8 and got.shape == want.shape
            np.testing.assert_array_equal(got, want)
        assert expected[0].ndim == (2 if input == "gray" else 3)

    def test_gray_maps_are_those_of_combined_edges(self, video, tmp_path):
        detector = RecordingCsm()
        out = tmp_path / "annotated.avi"
        stream(str(video), {"csm": detector}, input="gray", out=out, progress=False)
        params = detector.params
        for frame, edges in zip(read_frames(video), detector.maps[1:], strict=True):
            want = csm.combined_edges(
                cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY),
                [csm.Config.coerce(c) for c in params["configs"]],
                threshold_mode=params["threshold_mode"],
                seams=params["seams"],
            )
            np.testing.assert_array_equal(edges, want)
        assert 0 < sum(int(e.sum()) for e in detector.maps) < N_FRAMES * SIZE[0] * SIZE[1]
        # The annotated video is drawn on the colour frame (the rectangle is not gray).
        panels = read_frames(out)
        assert len(panels) == N_FRAMES and panels[0].shape == (SIZE[1], SIZE[0], 3)
        blue, red = panels[0][30, 25, 0], panels[0][30, 25, 2]
        assert int(blue) - int(red) > 20

    def test_on_frame_gets_every_map_in_frame_order(self, video):
        detector = RecordingCsm()
        seen = []
        stream(
            str(video),
            {"csm": detector, "sobel": baselines.get("sobel")},
            input="gray",
            max_frames=5,
            progress=False,
            on_frame=lambda name, edges: seen.append((name, edges)),
        )
        assert [name for name, _ in seen] == ["csm", "sobel"] * 5
        # The warm-up call's map is not passed on; the others are, as detected.
        for (_, edges), want in zip(seen[::2], detector.maps[1:], strict=True):
            assert edges is want

    @pytest.mark.parametrize("bad", ["grey", "RGB", "", None, ["gray"]])
    def test_invalid(self, video, bad):
        match = f"Invalid input. Should be one of rgb, gray. Got: {re.escape(repr(bad))}$"
        with pytest.raises(ValueError, match=match):
            stream(str(video), {"canny": baselines.get("canny")}, input=bad, progress=False)

    def test_learned_model_refuses_gray(self, video, bsds):
        onnx = baselines.get("onnx", model=bsds.model)
        with pytest.raises(ValueError, match="Invalid input for onnx. Should be 'rgb'.*'gray'"):
            detectors = {"canny": baselines.get("canny"), "onnx": onnx}
            stream(str(video), detectors, input="gray", progress=False)
        stats = stream(str(video), {"onnx": onnx}, input="rgb", max_frames=2, progress=False)
        assert stats[0].frames == 2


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

    @pytest.mark.parametrize("input", ["rgb", "gray"])
    def test_input_is_recorded(self, video, tmp_path, capsys, input):
        out = tmp_path / "annotated.avi"
        code, text, err = run_cli(["stream", video, "--method", "csm", "--input", input,
                                   "--out", out, "--max-frames", "3", "--no-progress"],
                                  capsys)  # fmt: skip
        assert code == 0, err
        assert "csm" in text
        meta = json.loads((tmp_path / "annotated_stats.json").read_text())
        assert meta["input"] == input and meta["stats"][0]["frames"] == 3

    def test_default_input_is_rgb(self, video, tmp_path, capsys):
        out = tmp_path / "annotated.avi"
        argv = ["stream", video, "--method", "sobel", "--out", out, "--max-frames", "1"]
        assert run_cli([*argv, "--no-progress"], capsys)[0] == 0
        assert json.loads((tmp_path / "annotated_stats.json").read_text())["input"] == "rgb"

    def test_bad_input_exit_2(self, video, capsys):
        code, text, err = run_cli(["stream", video, "--input", "grey"], capsys)
        assert code == 2 and not text and "Traceback" not in err
        assert "argument --input: invalid choice: 'grey'" in err

    def test_learned_model_refuses_gray_exit_2(self, video, bsds, tmp_path, capsys):
        out = tmp_path / "annotated.mp4"
        code, _, err = run_cli(["stream", video, "--method", "onnx", "--param",
                                f"model={bsds.model}", "--input", "gray", "--out", out],
                               capsys)  # fmt: skip
        one_line_error(code, err, "Invalid input for onnx", "Should be 'rgb'", "'gray'")
        assert not [p for p in tmp_path.iterdir() if "annotated" in p.name]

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
