"""Tests of ``csm-bench generate``."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

import benchmarks.cli as cli
import synthetic


@pytest.fixture
def main(monkeypatch):
    """``benchmarks.cli.main`` with only this subcommand loaded, so that these unit tests
    do not depend on the other subcommands' modules (the subprocess test loads them all)."""
    monkeypatch.setattr(cli, "COMMANDS", ["generate"])
    return cli.main


def _error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err  # one line, no traceback
    return err[0]


class TestGenerate:
    def test_writes_every_file(self, main, tmp_path, capsys):
        out = tmp_path / "data"
        code = main(
            ["generate", "--out", str(out), "--count", "2", "--size", "24x40", "--seed", "5"]
        )
        assert code == 0
        names = sorted(p.name for p in out.iterdir())
        stems = [f"{s}_{i:04d}" for s in ("circle", "rectangle", "triangle") for i in (5, 6)]
        expected = sorted(
            f"{stem}{suffix}"
            for stem in stems
            for suffix in (".png", ".json", "_mask.png", "_contour.png")
        )
        assert names == expected
        captured = capsys.readouterr()
        assert f"Wrote 6 scenes (24 files) to {out}" in captured.out
        assert "generate" in captured.err  # the tqdm bar

    def test_files_read_back_as_the_scene(self, main, tmp_path):
        assert (
            main(
                [
                    "generate",
                    "--out",
                    str(tmp_path),
                    "--shapes",
                    "staircase,door",
                    "--size",
                    "32",
                    "--seed",
                    "3",
                    "--antialias",
                    "2",
                ]
            )
            == 0
        )
        for shape in ("staircase", "door"):
            back = synthetic.read_scene(tmp_path / f"{shape}_0003")
            ref = synthetic.make_scene(shape, size=(32, 32), seed=3, antialias=2)
            np.testing.assert_array_equal(back.image, ref.image)
            np.testing.assert_array_equal(back.contour, ref.contour)
            assert back.params == ref.params

    def test_degradations_are_applied_and_recorded(self, main, tmp_path):
        assert (
            main(
                [
                    "generate",
                    "--out",
                    str(tmp_path),
                    "--shapes",
                    "circle",
                    "--size",
                    "32x32",
                    "--degrade",
                    "gaussian_noise=10",
                    "--degrade",
                    "blur=1",
                ]
            )
            == 0
        )
        back = synthetic.read_scene(tmp_path / "circle_0000.json")
        assert back.degradations == (("gaussian_noise", 10.0), ("blur", 1.0))
        clean = synthetic.make_scene("circle", size=(32, 32), seed=0)
        expected = synthetic.apply_degradations(clean.image, back.degradations, seed=0)
        np.testing.assert_array_equal(back.image, expected)
        meta = json.loads((tmp_path / "circle_0000.json").read_text())
        assert meta["degradation_seed"] == 0

    def test_degradation_with_an_angle(self, main, tmp_path):
        argv = ["generate", "--out", str(tmp_path), "--shapes", "triangle", "--size", "32x40",
                "--seed", "2", "--degrade", "motion_blur=5,angle=30",
                "--degrade", "gaussian_noise=3", "--degrade", "motion_blur= 4 , angle = 0"]  # fmt: skip
        assert main(argv) == 0
        recorded = (
            ("motion_blur", 5.0, {"angle": 30.0}),
            ("gaussian_noise", 3.0),
            ("motion_blur", 4.0, {"angle": 0.0}),
        )
        back = synthetic.read_scene(tmp_path / "triangle_0002")
        assert back.degradations == recorded
        meta = json.loads((tmp_path / "triangle_0002.json").read_text())
        assert meta["degradations"] == [
            {"kind": "motion_blur", "level": 5.0, "options": {"angle": 30.0}},
            {"kind": "gaussian_noise", "level": 3.0},
            {"kind": "motion_blur", "level": 4.0, "options": {"angle": 0.0}},
        ]
        clean = synthetic.make_scene("triangle", size=(32, 40), seed=2)
        expected = synthetic.apply_degradations(clean.image, recorded, seed=2)
        np.testing.assert_array_equal(back.image, expected)
        # The angle is applied: another angle gives another image.
        other = synthetic.apply_degradations(
            clean.image, [("motion_blur", 5, {"angle": 120}), *recorded[1:]], seed=2
        )
        assert not np.array_equal(back.image, other)

    def test_help_lists_every_kind(self, main, capsys):
        with pytest.raises(SystemExit):
            main(["generate", "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert "KIND=LEVEL[,OPTION=VALUE...]" in text
        for kind in synthetic.DEGRADATIONS:
            assert kind in text, kind
        assert "motion_blur=5,angle=30" in text

    @pytest.mark.parametrize(
        ("item", "message"),
        [
            (
                item,
                f"Invalid --degrade. Should be KIND=LEVEL[,OPTION=VALUE...], e.g. blur=1.5 "
                f"or motion_blur=5,angle=30. Got: {item!r}",
            )
            for item in (
                "motion_blur=5,angle",
                "motion_blur=5,angle=x",
                "motion_blur=5,=3",
                "motion_blur=5,",
                "=5",
                "motion_blur=",
                "motion_blur=5;angle=3",
            )
        ]
        + [
            (
                "motion_blur=5,angle=30,angle=40",
                "Invalid --degrade. Should not repeat an option ('angle'). "
                "Got: 'motion_blur=5,angle=30,angle=40'",
            ),
            (
                "motion_blur=5,anlge=30",
                "Invalid --degrade 'motion_blur=5,anlge=30': Unknown option 'anlge' of "
                "degradation 'motion_blur'. Did you mean 'angle'? Available: angle",
            ),
            (
                "motion_blur=5,angle=180",
                "Invalid --degrade 'motion_blur=5,angle=180': Invalid option 'angle' of "
                "degradation 'motion_blur'. Should be a finite number in [0, 180) (degrees). "
                "Got: 180.0",
            ),
            (
                "motion_blur=5,angle=nan",
                "Invalid --degrade 'motion_blur=5,angle=nan': Invalid option 'angle' of "
                "degradation 'motion_blur'. Should be a finite number in [0, 180) (degrees). "
                "Got: nan",
            ),
            (
                "blur=1,angle=3",
                "Invalid --degrade 'blur=1,angle=3': Invalid option 'angle' of degradation "
                "'blur'. It takes no options. Got: angle=3.0",
            ),
            (
                "motion_blur=500,angle=3",
                "Invalid --degrade 'motion_blur=500,angle=3': Invalid level for motion_blur. "
                "Should be a finite number >= 0 and <= 101.0 (pixels (streak length)). Got: 500.0",
            ),
        ],
    )
    def test_bad_degrade_options(self, main, tmp_path, capsys, item, message):
        out = tmp_path / "never"
        argv = ["generate", "--out", str(out), "--size", "16", "--degrade", "blur=1"]
        assert main([*argv, "--degrade", item]) == 2
        assert _error_line(capsys) == f"csm-bench generate: error: {message}"
        assert not out.exists()  # nothing written

    def test_a_sequence_refuses_a_bad_option_before_writing(self, main, tmp_path, capsys):
        out = tmp_path / "never"
        argv = ["generate", "--out", str(out), "--sequence", "curb", "--frames", "2",
                "--degrade", "motion_blur=5,angle=200"]  # fmt: skip
        assert main(argv) == 2
        assert _error_line(capsys).startswith(
            "csm-bench generate: error: Invalid --degrade 'motion_blur=5,angle=200': Invalid "
            "option 'angle' of degradation 'motion_blur'."
        )
        assert not out.exists()

    @pytest.mark.parametrize(
        ("args", "message"),
        [
            (["--shapes", "cirle"], "Unknown shape 'cirle'. Did you mean 'circle'?"),
            (["--shapes", ","], "Invalid --shapes"),
            (["--count", "0"], "Invalid --count. Should be an integer >= 1. Got: '0'"),
            (["--count", "two"], "Invalid --count"),
            (["--seed", "-3"], "Invalid --seed. Should be an integer >= 0. Got: '-3'"),
            (["--size", "32by32"], "Invalid --size. Should be HEIGHTxWIDTH"),
            (["--size", "4x4"], "Invalid size. Should be (height, width), integers >= 8"),
            (["--antialias", "0"], "Invalid --antialias"),
            (["--antialias", "1000"], "Invalid antialias. Should be an integer in [1, 16]"),
            (["--shapes", "circle,circle"], "Should not repeat a shape. Got: 'circle,circle'"),
            (["--degrade", "blur"], "Invalid --degrade. Should be KIND=LEVEL"),
            (["--degrade", "fog=1"], "Unknown degradation 'fog'"),
            (["--degrade", "jpeg=120"], "Invalid level for jpeg"),
        ],
    )
    def test_bad_arguments(self, main, tmp_path, capsys, args, message):
        out = tmp_path / "never"
        assert main(["generate", "--out", str(out), "--size", "16", *args]) == 2
        line = _error_line(capsys)
        assert line.startswith("csm-bench generate: error: ")
        assert message in line
        assert not out.exists()  # nothing written

    def test_count_that_cannot_fit_on_the_disk(self, main, tmp_path, capsys):
        out = tmp_path / "never"
        free = shutil.disk_usage(tmp_path).free
        count = free // (3 * 64 * 64) + 1  # more scenes of 64x64 than the disk holds
        assert main(["generate", "--out", str(out), "--size", "64", "--shapes", "circle",
                     "--count", str(count)]) == 2  # fmt: skip
        line = _error_line(capsys)
        assert line.startswith(f"csm-bench generate: error: Invalid --count. {count} scenes")
        assert line.endswith(f"Got: {count} for 1 shape(s)")
        assert not out.exists()

    def test_out_is_a_file(self, main, tmp_path, capsys):
        target = tmp_path / "file"
        target.write_text("x")
        assert main(["generate", "--out", str(target), "--size", "16"]) == 2
        assert "Invalid --out. Should be a directory. Got a file" in _error_line(capsys)


def test_console_script_end_to_end(tmp_path):
    exe = shutil.which("csm-bench")
    assert exe, "the csm-bench console script is not installed (pip install -e .)"
    out = tmp_path / "set"
    ok = subprocess.run(
        [exe, "generate", "--out", str(out), "--shapes", "rectangle", "--size", "16x16"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ok.returncode == 0, ok.stderr
    assert f"to {out}" in ok.stdout
    assert synthetic.read_scene(out / "rectangle_0000").mask.any()
    bad = subprocess.run(
        [exe, "generate", "--out", str(out), "--count", "-1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2
    assert bad.stderr.strip() == (
        "csm-bench generate: error: Invalid --count. Should be an integer >= 1. Got: '-1'"
    )
