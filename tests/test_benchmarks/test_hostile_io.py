"""Input a hostile user gives: file names that are not UTF-8, inputs past the
resource limits, ``--out`` on a file, damaged map PNGs, images holding NaN.

Each gets one line naming the parameter and the value, exit code 2 and no partial file,
or works. The runs on undecodable names are subprocesses: OpenCV used to crash on them
(a segmentation fault), which in-process would take the test session down with it.
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import sys
import warnings
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest
from cli_helpers import TINY_PROFILE, files, one_line_error, run_cli, write_video

from bench_common.naming import display_name
from benchmarks.cli import main
from benchmarks.files.imageio import (
    ascii_text,
    decode_image,
    encode_png,
    opencv_path,
    read_image,
)
from benchmarks.files.limits import MAX_IMAGE_PIXELS

RNG = np.random.default_rng(14)
GRAY = (RNG.random((40, 50)) * 255).astype(np.uint8)
GRAY[:, 25:] = 230  # a step, so there is something to detect

#: A file name that is not valid UTF-8 ("café" in Latin-1), as Python sees it.
CAFE = os.fsdecode(b"caf\xe9")


def _run(*argv) -> subprocess.CompletedProcess:
    """``csm-bench ARGV`` in a subprocess whose terminal refuses undecodable text."""
    env = {**os.environ, "PYTHONIOENCODING": "utf-8:strict"}
    return subprocess.run(
        [sys.executable, "-m", "benchmarks", *map(str, argv)],
        capture_output=True,
        env=env,
        timeout=300,
    )


def _hidden(folder: Path) -> list[str]:
    """Temporary files a crash would leave (``atomic_path`` names them ".<name>.*")."""
    return [name for name in files(folder) if name.startswith(".")]


def _count_frames(path: Path) -> int:
    with opencv_path(path) as name:
        capture = cv2.VideoCapture(name)
    count = 0
    while capture.read()[0]:
        count += 1
    capture.release()
    return count


def _png_header(width: int, height: int) -> bytes:
    """A PNG whose header claims ``width`` x ``height`` (its pixel data is a 4x4 image's):
    the size check must refuse it from the header, before any decoding."""
    data = bytearray(encode_png(np.zeros((4, 4), np.uint8)))
    data[16:24] = struct.pack(">II", width, height)  # IHDR width, height
    data[29:33] = struct.pack(">I", zlib.crc32(bytes(data[12:29])))
    return bytes(data)


class TestNames:
    def test_display_and_ascii(self):
        assert display_name(Path(f"/x/{CAFE}.png")) == "/x/caf\\xe9.png"
        assert display_name("naïve.png") == "naïve.png"  # valid UTF-8 is kept
        assert ascii_text("naïve") == "na\\xefve"
        assert ascii_text(f"{CAFE}.png").isascii()

    def test_opencv_path(self, tmp_path):
        plain = tmp_path / "plain.png"
        with opencv_path(plain) as name:
            assert name == str(plain)
        odd = tmp_path / f"{CAFE}.avi"
        odd.write_bytes(b"video bytes")
        with opencv_path(odd) as name:
            assert name.isascii() and name.endswith(".avi")
            assert Path(name).read_bytes() == b"video bytes"
        assert not Path(name).exists()  # the link and its folder are gone
        assert odd.read_bytes() == b"video bytes"

    def test_read_image(self, tmp_path):
        path = tmp_path / f"{CAFE}.png"
        path.write_bytes(encode_png(GRAY))
        np.testing.assert_array_equal(read_image(path), GRAY)

    def test_detect_folder(self, tmp_path):
        photos = tmp_path / "photos"
        photos.mkdir()
        (photos / f"{CAFE}.png").write_bytes(encode_png(GRAY))
        (photos / "plain.png").write_bytes(encode_png(GRAY))
        out = tmp_path / f"out_{CAFE}"
        proc = _run("detect", photos, "--method", "sobel", "--out", out)
        assert proc.returncode == 0, proc.stderr
        assert b"Traceback" not in proc.stderr and b"skipped" not in proc.stdout
        assert b"2 image(s)" in proc.stdout and b"out_caf\\xe9" in proc.stdout
        names = files(out)
        assert f"{CAFE}_sobel.png" in names and f"{CAFE}_panel.png" in names
        assert "contact_sheet.png" in names and not _hidden(out)
        edges = read_image(out / f"{CAFE}_sobel.png")
        assert edges.shape == GRAY.shape and edges.any()

    def test_stream_in_and_out(self, tmp_path):
        source = write_video(tmp_path / f"in_{CAFE}.avi")
        out = tmp_path / f"out_{CAFE}.mp4"
        proc = _run("stream", source, "--method", "sobel", "--out", out, "--no-progress")
        assert proc.returncode == 0, proc.stderr
        assert _count_frames(out) == 6
        assert files(tmp_path) == sorted(
            [source.name, out.name, f"out_{CAFE}_stats.csv", f"out_{CAFE}_stats.json"]
        )

    def test_eval_bsds_predictions(self, bsds, tmp_path):
        predictions = tmp_path / f"pred_{CAFE}"
        shutil.copytree(bsds.predictions, predictions)
        proc = _run(
            "eval-bsds", "--root", bsds.root, "--predictions", predictions,
            "--thresholds", "4", "--workers", "1", "--no-progress", "--out", tmp_path / "out",
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        # The fixture's known scores (bsds_fixture, tests/test_benchmarks/test_bsds.py::TestKnownScores).
        assert proc.stdout.decode().splitlines()[-1].startswith("ODS=0.909 OIS=1.000 ")
        assert "pred_caf\\xe9" in (tmp_path / "out" / "summary.csv").read_text()

    def test_report_of_results_dir(self, tmp_path):
        profile = tmp_path / "tiny.toml"
        profile.write_text(TINY_PROFILE)
        out = tmp_path / f"results_{CAFE}"
        proc = _run("run", "--profile", profile, "--out", out, "--workers", "1", "--no-progress")
        assert proc.returncode == 0, proc.stderr
        assert (out / "report" / "report.md").is_file()
        assert any(name.startswith("maps_") for name in files(out / "report" / "figures"))
        assert not _hidden(out)


class TestLimits:
    @pytest.mark.parametrize(
        "size, got", [((8192, 8193), "Got: 8192x8193"), ((20000, 20000), "Got: over")]
    )
    def test_too_many_pixels(self, size, got, tmp_path, capsys):
        path = tmp_path / "huge.png"
        path.write_bytes(_png_header(*size))
        with pytest.raises(ValueError, match=f"at most {MAX_IMAGE_PIXELS} pixels"):
            decode_image(path)
        out = tmp_path / "out"
        code, _, err = run_cli(["detect", path, "--out", out], capsys)
        one_line_error(code, err, "Invalid image", "huge.png", got)
        assert not out.exists()

    def test_largest_allowed_header_passes_the_check(self, tmp_path):
        # 8192 x 8192 passes the size check; its data (a 4x4 image's) does not decode.
        path = tmp_path / "max.png"
        path.write_bytes(_png_header(8192, 8192))
        with pytest.raises(ValueError, match="Cannot read"):
            decode_image(path)

    def test_same_bound_as_synthetic_scenes(self):
        from synthetic.scene import MAX_PIXELS

        assert MAX_IMAGE_PIXELS == MAX_PIXELS

    @pytest.mark.parametrize("thresholds", ["1000000", "1001", "0"])
    def test_thresholds(self, thresholds, bsds, tmp_path, capsys):
        out = tmp_path / "out"
        argv = ["eval-bsds", "--root", bsds.root, "--predictions", bsds.predictions]
        code, _, err = run_cli([*argv, "--thresholds", thresholds, "--out", out], capsys)
        one_line_error(code, err, "Invalid --thresholds", "[1, 1000]", f"Got: {thresholds}")
        assert not out.exists()

    @pytest.mark.parametrize("max_dist", ["1000", "0.06", "nan", "0"])
    def test_max_dist(self, max_dist, bsds, tmp_path, capsys):
        # 1000 used to ask numpy for 244 GiB (a MemoryError traceback); 10 took 2.5 GB
        # on a 40 x 50 image, and scores no differently from 1 (the whole diagonal).
        out = tmp_path / "out"
        argv = ["eval-bsds", "--root", bsds.root, "--predictions", bsds.predictions]
        code, _, err = run_cli([*argv, "--max-dist", max_dist, "--out", out], capsys)
        one_line_error(code, err, "Invalid --max-dist", "(0, 0.05]", "Got: ")
        assert not out.exists()

    def test_blur_in_generate(self, tmp_path, capsys):
        out = tmp_path / "out"
        code, _, err = run_cli(["generate", "--out", out, "--degrade", "blur=1e300"], capsys)
        one_line_error(code, err, "Invalid level for blur", "<= 100", "1e+300")
        assert not out.exists()
        code, _, err = run_cli(["generate", "--out", out, "--degrade", "blur=100"], capsys)
        assert code == 0, err

    def test_blur_in_profile(self, tmp_path, capsys):
        profile = tmp_path / "blurry.toml"
        profile.write_text(TINY_PROFILE.replace("gaussian_noise = [0, 10]", "blur = [1e300]"))
        out = tmp_path / "out"
        code, _, err = run_cli(["run", "--profile", profile, "--out", out, "--no-report"], capsys)
        one_line_error(code, err, "degradations.blur", "1e+300", "<= 100")
        assert not out.exists()

    def test_stream_size(self, tmp_path, capsys):
        video = write_video(tmp_path / "v.avi")
        code, _, err = run_cli(["stream", video, "--size", "100000x100000"], capsys)
        one_line_error(code, err, "Invalid size", "8192]", "'100000x100000'")
        code, out, err = run_cli(["stream", video, "--size", "8192x8", "--method", "sobel",
                               "--max-frames", "1", "--no-progress"], capsys)  # fmt: skip
        assert code == 0, err

    def test_stream_frames_too_large_for_a_model(self, bsds, tmp_path, capsys):
        video = write_video(tmp_path / "v.avi")
        out = tmp_path / "annotated.mp4"
        argv = ["stream", video, "--method", "onnx", "--param", f"model={bsds.model}"]
        code, _, err = run_cli([*argv, "--size", "2000x1100", "--out", out], capsys)
        one_line_error(code, err, "Invalid size for onnx", "2097152", "2000x1100")
        assert not [name for name in files(tmp_path) if "annotated" in name]
        code, _, err = run_cli(
            [*argv, "--size", "64x48", "--max-frames", "1", "--no-progress"], capsys
        )
        assert code == 0, err

    def test_detect_scales_a_large_photo_for_a_model(self, bsds, tmp_path, capsys, monkeypatch):
        # The limit lowered so that a small photo exceeds it. The model is real (onnx): its
        # strength is the grey level, so a thick bright outline is its edge map.
        monkeypatch.setattr("benchmarks.cli.detect.MAX_MODEL_PIXELS", 32 * 24)
        photo = np.zeros((96, 128), np.uint8)
        cv2.rectangle(photo, (28, 20), (99, 71), 255, 4)
        path = tmp_path / "photo.png"
        path.write_bytes(encode_png(photo))
        out = tmp_path / "out"
        argv = ["detect", path, "--method", "onnx", "--param", f"model={bsds.model}"]
        code, _, err = run_cli([*argv, "--out", out], capsys)
        assert code == 0, err
        assert err.strip() == (
            "csm-bench detect: warning: photo.png is 128x96; onnx runs on it scaled to 32x24 "
            "(at most 768 pixels)"
        )
        edges = read_image(out / "photo_onnx.png") > 0
        assert edges.shape == photo.shape  # scaled back to the photo's size
        # Thinned at full size: one line along the outline (perimeter 244), inside its band.
        band = cv2.dilate(photo, np.ones((3, 3), np.uint8)) > 0
        assert not (edges & ~band).any()
        assert 0.8 * 244 < edges.sum() < 1.2 * 244
        # Within the limit: no warning.
        monkeypatch.setattr("benchmarks.cli.detect.MAX_MODEL_PIXELS", 128 * 96)
        code, _, err = run_cli([*argv, "--out", tmp_path / "out2"], capsys)
        assert code == 0 and err == ""


def _existing_file(tmp_path: Path) -> Path:
    path = tmp_path / "taken.txt"
    path.write_text("keep me")
    return path


class TestOutIsAFile:
    @pytest.fixture
    def inputs(self, tmp_path, bsds):
        image = tmp_path / "a.png"
        image.write_bytes(encode_png(GRAY))
        profile = tmp_path / "tiny.toml"
        profile.write_text(TINY_PROFILE)
        return {"image": image, "bsds": bsds, "profile": profile}

    COMMANDS = {
        "detect": lambda i: ["detect", i["image"]],
        "optimize": lambda i: ["optimize", i["image"], "--generations", "1"],
        "generate": lambda i: ["generate"],
        "eval-bsds": lambda i: [
            "eval-bsds",
            "--root",
            i["bsds"].root,
            "--predictions",
            i["bsds"].predictions,
        ],  # fmt: skip
        "bsds-table": lambda i: ["bsds-table", i["bsds"].root],
        "run": lambda i: ["run", "--profile", i["profile"], "--no-report"],
    }

    @pytest.mark.parametrize("command", sorted(COMMANDS))
    def test_out_is_a_file(self, command, inputs, tmp_path, capsys):
        taken = _existing_file(tmp_path)
        code, _, err = run_cli([*self.COMMANDS[command](inputs), "--out", taken], capsys)
        one_line_error(code, err, "Invalid --out", "Got a file", "taken.txt")
        assert taken.read_text() == "keep me"

    @pytest.mark.parametrize("command", sorted(COMMANDS))
    def test_out_inside_a_file(self, command, inputs, tmp_path, capsys):
        taken = _existing_file(tmp_path)
        code, _, err = run_cli([*self.COMMANDS[command](inputs), "--out", taken / "sub"], capsys)
        one_line_error(code, err, "Invalid --out", "taken.txt' is a file", "sub")

    def test_report(self, tmp_path, capsys):
        taken = _existing_file(tmp_path)
        code, _, err = run_cli(["report", tmp_path, "--out", taken], capsys)
        one_line_error(code, err, "Invalid --out", "taken.txt")

    def test_stream(self, tmp_path, capsys):
        video = write_video(tmp_path / "v.avi")
        taken = _existing_file(tmp_path)
        code, _, err = run_cli(["stream", video, "--out", taken / "v.mp4"], capsys)
        one_line_error(code, err, "Invalid --out", "taken.txt' is a file")
        folder = tmp_path / "folder.mp4"
        folder.mkdir()
        code, _, err = run_cli(["stream", video, "--out", folder], capsys)
        one_line_error(code, err, "Invalid --out. Should be a file", "folder.mp4")


@pytest.fixture(scope="module")
def tiny_results(tmp_path_factory) -> Path:
    """A results directory of TINY_PROFILE (two cases with maps), run once."""
    folder = tmp_path_factory.mktemp("tiny")
    profile = folder / "tiny.toml"
    profile.write_text(TINY_PROFILE)
    out = folder / "results"
    assert main(["run", "--profile", str(profile), "--out", str(out), "--workers", "1",
                 "--no-progress", "--no-report"]) == 0  # fmt: skip
    return out


class TestDamagedMaps:
    @pytest.fixture
    def results(self, tiny_results, tmp_path):
        out = tmp_path / "results"
        shutil.copytree(tiny_results, out)
        assert len(list((out / "maps").rglob("*.png"))) == 6  # two cases: image, truth, sobel
        argv = ["run", "--profile", tiny_results.parent / "tiny.toml", "--out", out,
                "--workers", "1", "--no-progress", "--no-report"]  # fmt: skip
        return argv, out

    @pytest.mark.parametrize("damage", ["truncate", "delete", "garbage"])
    def test_rerun_rewrites_a_damaged_map(self, results, damage, capsys):
        argv, out = results
        target = sorted((out / "maps").rglob("sobel.png"))[0]
        good = target.read_bytes()
        if damage == "truncate":
            target.write_bytes(good[: len(good) // 2])
        elif damage == "delete":
            target.unlink()
        else:
            target.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(64))
        code, stdout, err = run_cli(argv, capsys)
        assert code == 0, err
        assert "2 tasks: 1 computed, 1 cached" in stdout
        assert target.read_bytes() == good

    def test_rerun_rewrites_a_damaged_shared_image(self, results, capsys):
        argv, out = results
        target = sorted((out / "maps").rglob("image.png"))[0]
        good = target.read_bytes()
        target.write_bytes(good[:20])
        code, stdout, err = run_cli(argv, capsys)
        assert code == 0, err
        assert "2 tasks: 1 computed, 1 cached" in stdout
        assert target.read_bytes() == good

    def test_intact_maps_are_not_rerun(self, results, capsys):
        argv, _ = results
        code, stdout, err = run_cli(argv, capsys)
        assert code == 0, err
        assert "2 tasks: 0 computed, 2 cached" in stdout

    def test_report_names_the_damaged_map(self, results, capsys):
        _, out = results
        target = sorted((out / "maps").rglob("sobel.png"))[0]
        target.write_bytes(b"not a png")
        code, _, err = run_cli(["report", out], capsys)
        line = one_line_error(code, err, "Cannot read", "sobel.png", "csm-bench run")
        assert str(target) in line


class TestNonFinite:
    def _tiff(self, path: Path, value) -> Path:
        image = np.linspace(0, 1, 40 * 50, dtype=np.float32).reshape(40, 50)
        image[3, 4] = value
        ok, buf = cv2.imencode(".tiff", image)
        assert ok
        path.write_bytes(buf.tobytes())
        return path

    @pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
    def test_read_image(self, value, tmp_path):
        path = self._tiff(tmp_path / "bad.tiff", value)
        with pytest.raises(ValueError, match=r"bad\.tiff'\. Should hold finite values"):
            read_image(path)

    def test_finite_float_tiff_reads(self, tmp_path):
        image = read_image(self._tiff(tmp_path / "ok.tiff", 0.5))
        assert image.dtype == np.uint8 and image.min() == 0 and image.max() == 255

    def test_detect(self, tmp_path, capsys):
        path = self._tiff(tmp_path / "nan.tiff", np.nan)
        out = tmp_path / "out"
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a RuntimeWarning was the symptom
            code, _, err = run_cli(["detect", path, "--out", out], capsys)
        one_line_error(code, err, "Invalid image", "nan.tiff", "NaN or infinity")
        assert not out.exists()


class TestDetectSameStem:
    def test_images_of_one_stem_keep_their_own_maps(self, tmp_path, capsys):
        # a.png and a.jpg both wrote a_csm.png: the second silently replaced the first.
        folder, out = tmp_path / "photos", tmp_path / "out"
        folder.mkdir()
        cv2.imwrite(str(folder / "a.png"), GRAY)
        cv2.imwrite(str(folder / "a.jpg"), GRAY[:20])
        cv2.imwrite(str(folder / "b.png"), GRAY)
        code, out_text, err = run_cli(["detect", folder, "--out", out], capsys)
        assert code == 0, err
        assert "3 image(s)" in out_text
        names = files(out)
        assert {"a.png_csm.png", "a.jpg_csm.png", "b_csm.png"} <= set(names)
        assert not any(name.startswith("a_") for name in names)
        assert read_image(out / "a.jpg_csm.png").shape == (20, 50)
