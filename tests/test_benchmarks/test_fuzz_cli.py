"""Bad input at the command line: exit 2 with one line naming what was wrong, no traceback,
no half-written output; valid but unusual input (16-bit, palette, gray+alpha, CMYK): exit 0.

Most cases call ``benchmarks.cli.main`` in-process (capsys); a few run ``csm-bench`` as a
subprocess to see exactly what a user sees.
"""

from __future__ import annotations

import shutil
import subprocess
import textwrap
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import TINY_PROFILE, files, one_line_error, run_cli
from PIL import Image

from benchmarks.files.imageio import read_image

RNG = np.random.default_rng(0)
GRAY = (RNG.random((40, 50)) * 255).astype(np.uint8)
GRAY[:, 25:] = 230  # a step, so there is something to detect


def _png(path: Path, mode: str = "L") -> Path:
    image = Image.fromarray(GRAY)
    if mode == "I;16":
        image = Image.fromarray(GRAY.astype(np.uint16) * 257)
    elif mode != "L":
        image = image.convert(mode)
    image.save(path)
    return path


def _truncated(path: Path, fmt: str) -> Path:
    good = path.with_name(f"full_{path.name}")
    Image.fromarray(np.dstack([GRAY] * 3)).save(good, fmt)
    data = good.read_bytes()
    good.unlink()
    path.write_bytes(data[: len(data) // 2])
    return path


IMAGE_FILES = {
    # name: (writer, expected exit code)
    "gray.png": (lambda p: _png(p), 0),
    "gray16.png": (lambda p: _png(p, "I;16"), 0),
    "palette.png": (lambda p: _png(p, "P"), 0),
    "gray_alpha.png": (lambda p: _png(p, "LA"), 0),
    "rgba.png": (lambda p: _png(p, "RGBA"), 0),
    "cmyk.jpg": (lambda p: Image.new("CMYK", (50, 40), (10, 200, 30, 0)).save(p, "JPEG"), 0),
    "truncated.png": (lambda p: _truncated(p, "PNG"), 2),
    "truncated.jpg": (lambda p: _truncated(p, "JPEG"), 2),
    "text.png": (lambda p: p.write_text("not an image\n"), 2),
    "empty.png": (lambda p: p.write_bytes(b""), 2),
    "zeros.jpg": (lambda p: p.write_bytes(bytes(1000)), 2),
}


class TestDetect:
    @pytest.mark.parametrize("name", sorted(IMAGE_FILES))
    def test_one_file(self, name, tmp_path, capsys):
        writer, expected = IMAGE_FILES[name]
        path = tmp_path / name
        writer(path)
        out = tmp_path / "out"
        code, stdout, err = run_cli(["detect", path, "--out", out], capsys)
        stem = Path(name).stem
        if expected == 0:
            assert code == 0, err
            assert err == ""
            assert files(out) == sorted(
                [f"{stem}_csm.png", f"{stem}_csm_overlay.png", f"{stem}_panel.png"]
            )
            edges = read_image(out / f"{stem}_csm.png")
            assert edges.shape == (40, 50) and set(np.unique(edges)) <= {0, 255}
        else:
            one_line_error(code, err, "Cannot read", name)
            assert files(out) == []  # nothing written, not even the folder

    def test_decoded_values(self, tmp_path):
        # Unusual formats arrive as the gray or RGB the detectors expect.
        assert read_image(_png(tmp_path / "a.png", "I;16")).dtype == np.uint16
        for mode in ("P", "LA", "RGBA"):
            image = read_image(_png(tmp_path / f"{mode}.png", mode))
            assert image.shape == (40, 50, 3) and image.dtype == np.uint8
            np.testing.assert_allclose(image[..., 0], GRAY, atol=8)  # palette quantises
        IMAGE_FILES["cmyk.jpg"][0](tmp_path / "cmyk.jpg")
        rgb = read_image(tmp_path / "cmyk.jpg")
        expected = np.asarray(Image.open(tmp_path / "cmyk.jpg").convert("RGB"))
        np.testing.assert_allclose(rgb.astype(int), expected.astype(int), atol=2)

    def test_folder_with_one_bad_file(self, tmp_path, capsys):
        folder = tmp_path / "photos"
        folder.mkdir()
        for name in ("a.png", "b.png"):
            _png(folder / name)
        (folder / "bad.png").write_text("not an image")
        (folder / "notes.txt").write_text("ignored: not an image suffix")
        out = tmp_path / "out"
        code, stdout, err = run_cli(["detect", folder, "--out", out, "--method", "sobel"], capsys)
        assert code == 0, err
        assert "Traceback" not in err
        assert "skipped bad.png: Cannot read" in stdout
        assert "2 image(s)" in stdout
        assert "contact_sheet.png" in files(out)
        assert not any(name.startswith("bad") for name in files(out))

    def test_folder_of_bad_files_only(self, tmp_path, capsys):
        folder = tmp_path / "photos"
        folder.mkdir()
        (folder / "bad.png").write_text("x")
        code, stdout, err = run_cli(["detect", folder, "--out", tmp_path / "out"], capsys)
        one_line_error(code, err, "Cannot read", "bad.png")
        assert files(tmp_path / "out") == []

    @pytest.mark.parametrize(
        "args, needles",
        [
            (["--method", "nosuch"], ["Unknown method 'nosuch'"]),
            (["--method", "csm", "--method", "csm"], ["--method", "repeated"]),
            (["--param", "threshold_scale=-1"], ["threshold_scale", "-1"]),
            (["--param", "threshold_scale=nan"], ["threshold_scale", "nan"]),
            (["--param", "noequals"], ["--param", "noequals"]),
            (["--param", "nosuch=1"], ["nosuch"]),
            (["--method", "canny", "--param", "canny.sigma=[1,2]"], ["sigma", "[1, 2]"]),
            (["--method", "sobel", "--param", "canny.sigma=0.5"], ["canny", "--method"]),
            (["--method", "canny", "--method", "sobel", "--param", "sigma=1"], ["METHOD.KEY"]),
        ],
    )
    def test_bad_options(self, args, needles, tmp_path, capsys):
        out = tmp_path / "out"
        code, _, err = run_cli(["detect", _png(tmp_path / "a.png"), "--out", out, *args], capsys)
        one_line_error(code, err, *needles)
        assert files(out) == []

    def test_missing_input(self, tmp_path, capsys):
        code, _, err = run_cli(["detect", tmp_path / "nope.png", "--out", tmp_path / "o"], capsys)
        one_line_error(code, err, "nope.png")


# name: (profile text, what the one-line error must contain besides the file name)
BAD_PROFILES = {
    "bad_toml": ("name = \n", ["not valid TOML"]),
    "unknown_top_key": ("sedes = [1]\n" + TINY_PROFILE, ["'sedes'", "top level"]),
    "unknown_method_key": (
        TINY_PROFILE.replace('name = "sobel"', 'name = "sobel"\nparam = {}'),
        ["'param'", "methods[0]"],
    ),
    "unknown_scene_key": (
        TINY_PROFILE.replace('group = "shapes"', 'group = "shapes"\nshape = ["circle"]'),
        ["'shape'", "scenes[0]"],
    ),
    "missing_key": (TINY_PROFILE.replace("size = [32, 32]\n", ""), ["'size'"]),
    "size_wrong_type": (TINY_PROFILE.replace("[32, 32]", '"big"'), ["'size'", "'big'"]),
    "size_too_small": (TINY_PROFILE.replace("[32, 32]", "[4, 32]"), ["'size'", "[4, 32]"]),
    "seeds_float": (TINY_PROFILE.replace("seeds = [0]", "seeds = [0.5]"), ["'seeds'", "0.5"]),
    "seeds_repeated": (TINY_PROFILE.replace("seeds = [0]", "seeds = [1, 1]"), ["'seeds'"]),
    "seeds_overlap": (
        TINY_PROFILE.replace("tuning_seeds = [100]", "tuning_seeds = [0]"),
        ["'tuning_seeds'", "overlap"],
    ),
    "max_dist_negative": ("max_dist = -1\n" + TINY_PROFILE, ["'max_dist'", "-1"]),
    "methods_not_array": (
        TINY_PROFILE.replace('[[methods]]\nname = "sobel"\n', "").replace(
            "seeds = [0]\n", 'seeds = [0]\nmethods = "sobel"\n'
        ),
        ["'methods'"],
    ),
    "unknown_method": (
        TINY_PROFILE.replace('name = "sobel"', 'name = "sobell"'),
        ["Unknown method 'sobell'", "'sobel'"],
    ),
    "bad_method_param": (
        TINY_PROFILE.replace('name = "sobel"', 'name = "sobel"\nparams = { threshold = -3 }'),
        ["methods[0].params", "threshold", "-3"],
    ),
    "unknown_method_param": (
        TINY_PROFILE.replace('name = "sobel"', 'name = "sobel"\nparams = { treshold = 3 }'),
        ["methods[0].params", "treshold"],
    ),
    "tune_not_bool": (
        TINY_PROFILE.replace('name = "sobel"', 'name = "sobel"\ntune = "yes"'),
        ["'tune'", "'yes'"],
    ),
    "duplicate_label": (
        TINY_PROFILE.replace('name = "sobel"\n', 'name = "sobel"\n\n[[methods]]\nname = "sobel"\n'),
        ["'label'", "'sobel'"],
    ),
    "unknown_shape": (TINY_PROFILE.replace('["circle"]', '["circel"]'), ["circel", "'circle'"]),
    "unknown_degradation": (
        TINY_PROFILE.replace("gaussian_noise", "gausian_noise"),
        ["gausian_noise", "'gaussian_noise'"],
    ),
    "degradation_level_negative": (
        TINY_PROFILE.replace("[0, 10]", "[0, -10]"),
        ["degradations.gaussian_noise", "-10"],
    ),
    "degradation_level_too_high": (
        TINY_PROFILE.replace("gaussian_noise = [0, 10]", "salt_pepper = [2]"),
        ["degradations.salt_pepper", "2"],
    ),
    "unknown_scene_param": (
        TINY_PROFILE.replace('group = "shapes"', 'group = "shapes"\nparams = { radus = 5 }'),
        ["scenes[0].params", "radus"],
    ),
    "unknown_sweep_param": (
        TINY_PROFILE.replace('group = "shapes"', 'group = "shapes"\nsweep = { rotaton = [0] }'),
        ["scenes[0].sweep", "rotaton"],
    ),
    "sweep_two_params": (
        TINY_PROFILE.replace('group = "shapes"', 'group = "shapes"\nsweep = { a = [0], b = [1] }'),
        ["'sweep'", "exactly one"],
    ),
    "not_utf8": ('name = "\xff"\n', ["not UTF-8"]),  # written as latin-1 below
}


class TestRunProfiles:
    @pytest.mark.parametrize("name", sorted(BAD_PROFILES))
    def test_bad_profile(self, name, tmp_path, capsys):
        text, needles = BAD_PROFILES[name]
        path = tmp_path / f"{name}.toml"
        path.write_bytes(text.encode("latin-1" if name == "not_utf8" else "utf-8"))
        out = tmp_path / "out"
        code, _, err = run_cli(["run", "--profile", path, "--out", out, "--no-report"], capsys)
        one_line_error(code, err, str(path), *needles)
        assert not out.exists()  # rejected before anything is written

    def test_good_profile_runs(self, tmp_path, capsys):
        path = tmp_path / "tiny.toml"
        path.write_text(TINY_PROFILE)
        out = tmp_path / "out"
        argv = ["run", "--profile", path, "--out", out, "--no-report", "--workers", "1"]
        code, stdout, err = run_cli(argv, capsys)
        assert code == 0, err
        assert "2 tasks: 2 computed, 0 cached" in stdout
        assert {"results.csv", "metadata.json", "tuning.csv"} <= set(files(out))
        assert not [n for n in files(out) if n.startswith(".")]

    def test_unknown_profile_name(self, tmp_path, capsys):
        code, _, err = run_cli(["run", "--profile", "quik", "--out", tmp_path / "o"], capsys)
        one_line_error(code, err, "Unknown profile 'quik'", "'quick'")

    def test_missing_profile_file(self, tmp_path, capsys):
        code, _, err = run_cli(
            ["run", "--profile", tmp_path / "no.toml", "--out", tmp_path], capsys
        )
        one_line_error(code, err, "no.toml")


class TestRunOptions:
    @pytest.fixture
    def profile(self, tmp_path):
        path = tmp_path / "tiny.toml"
        path.write_text(TINY_PROFILE)
        return path

    @pytest.mark.parametrize(
        "args, needles",
        [
            (["--workers", "0"], ["Invalid workers", "Got: 0"]),
            (["--workers", "-3"], ["Invalid workers", "Got: -3"]),
            (["--executor", "dask", "--workers", "0"], ["Invalid workers", "Got: 0"]),
            # One process per pending task, about 250 MiB each: it used to fork on and on.
            (["--workers", "100000"], ["Invalid workers", "4 per core", "Got: 100000"]),
            (["--executor", "dask", "--workers", "100000"], ["Invalid workers", "4 per core"]),
            (["--scheduler", "nonsense"], ["Invalid scheduler", "'nonsense'"]),
            (["--scheduler", "localhost:8786"], ["Invalid scheduler", "'localhost:8786'"]),
        ],
    )
    def test_bad_executor_options(self, profile, args, needles, tmp_path, capsys):
        out = tmp_path / "out"
        argv = ["run", "--profile", profile, "--out", out, "--no-report", *args]
        code, _, err = run_cli(argv, capsys)
        one_line_error(code, err, *needles)
        assert not out.exists()

    @pytest.mark.parametrize(
        "args, needle",
        [
            (["--workers", "two"], "--workers"),
            (["--executor", "spark"], "--executor"),
            ([], "--out"),
        ],
    )
    def test_argparse_errors(self, profile, args, needle, capsys):
        # argparse's own format: the usage line, then one error line naming the option.
        argv = ["run", "--profile", profile, "--no-report", *args]
        if args:
            argv += ["--out", "unused"]
        code, _, err = run_cli(argv, capsys)
        assert code == 2
        assert "Traceback" not in err
        assert err.strip().splitlines()[-1].startswith("csm-bench run: error:")
        assert needle in err.strip().splitlines()[-1]
        assert not Path("unused").exists()

    def test_out_is_a_file(self, profile, tmp_path, capsys):
        out = tmp_path / "results.txt"
        out.write_text("keep me")
        code, _, err = run_cli(["run", "--profile", profile, "--out", out, "--no-report"], capsys)
        one_line_error(code, err, "--out", "results.txt")
        assert out.read_text() == "keep me"

    def test_out_inside_a_file(self, profile, tmp_path, capsys):
        parent = tmp_path / "file"
        parent.write_text("x")
        argv = ["run", "--profile", profile, "--out", parent / "sub", "--workers", "1"]
        code, _, err = run_cli([*argv, "--no-report"], capsys)
        one_line_error(code, err, "file")


class TestSubprocess:
    """What a user sees in a terminal: exit code and stderr of the real executable."""

    @pytest.fixture(scope="class")
    @classmethod
    def exe(cls):
        exe = shutil.which("csm-bench")
        if exe is None:
            pytest.fail("csm-bench is not on PATH: pip install -e .")
        return exe

    def _run(self, exe, *args):
        return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, timeout=120)

    def test_truncated_png(self, exe, tmp_path):
        path = _truncated(tmp_path / "t.png", "PNG")
        proc = self._run(exe, "detect", path, "--out", tmp_path / "out")
        one_line_error(proc.returncode, proc.stderr, "Cannot read", "t.png")
        assert not (tmp_path / "out").exists()

    def test_bad_toml(self, exe, tmp_path):
        path = tmp_path / "p.toml"
        path.write_text(textwrap.dedent("[[methods]\nname = 1\n"))
        proc = self._run(exe, "run", "--profile", path, "--out", tmp_path / "out")
        one_line_error(proc.returncode, proc.stderr, str(path), "not valid TOML")

    def test_workers_zero(self, exe, tmp_path):
        proc = self._run(exe, "run", "--out", tmp_path / "out", "--workers", "0")
        one_line_error(proc.returncode, proc.stderr, "Invalid workers", "0")
