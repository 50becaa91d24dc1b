"""A sequence folder is either whole or refused: overwrites, manifests, motion files and
videos that belong to another walk."""

from __future__ import annotations

import json
import shutil

import pytest
from cli_helpers import one_line_error, run_cli

from benchmarks.cli import main
from benchmarks.files.sequence_files import MANIFEST, MOTION, VIDEO, read_sequence

ARGS = ["--frames", "3", "--size", "48x64"]


@pytest.fixture(scope="module")
def walks(tmp_path_factory):
    root = tmp_path_factory.mktemp("walks")
    for name, obstacle in (("curb", "curb"), ("pole", "pole")):
        assert main(["generate", "--sequence", obstacle, *ARGS, "--out", str(root / name)]) == 0
    return root


def _copy(walks, tmp_path, name="curb"):
    return shutil.copytree(walks / name, tmp_path / name)


def _edit_manifest(folder, edit):
    path = folder / MANIFEST
    manifest = json.loads(path.read_text())
    edit(manifest)
    path.write_text(json.dumps(manifest))


class TestManifest:
    @pytest.mark.parametrize(
        "edit, needle",
        [
            (lambda m: m.update(fps=-5), "fps should be a positive number. Got: -5"),
            (lambda m: m.update(fps=float("nan")), "fps should be a positive number"),
            (
                lambda m: m["frames"][1].update(distance_m=float("nan")),
                "frames[1].distance_m should be a finite number",
            ),
            (
                lambda m: m["frames"][2].update(stem="../pole/frame_0002"),
                "frames[2] should be frame 2 with stem 'frame_0002'",
            ),
            (lambda m: m["frames"].__setitem__(0, "x"), "frames[0] should be an object"),
        ],
    )
    def test_bad_values_are_refused(self, walks, tmp_path, edit, needle):
        folder = _copy(walks, tmp_path)
        _edit_manifest(folder, edit)
        with pytest.raises(ValueError, match="Invalid sequence folder") as info:
            read_sequence(folder)
        assert needle in str(info.value)

    def test_truncated_motion_file(self, walks, tmp_path):
        folder = _copy(walks, tmp_path)
        data = (folder / MOTION).read_bytes()
        (folder / MOTION).write_bytes(data[:100])
        with pytest.raises(ValueError, match="a file is missing or malformed"):
            read_sequence(folder)


class TestOverwrite:
    def test_the_old_manifest_goes_first(self, walks, tmp_path, monkeypatch):
        # A write cut short after its first frame must not leave the old manifest
        # describing a folder that now mixes two walks.
        folder = _copy(walks, tmp_path)
        import benchmarks.files.sequence_files as files

        calls = []

        def interrupted(path, data):
            calls.append(path)
            raise KeyboardInterrupt

        monkeypatch.setattr(files, "atomic_write_bytes", interrupted)
        from synthetic.walk import make_sequence

        frames = make_sequence("curb", frames=3, size=(48, 64), antialias=1)
        with pytest.raises(KeyboardInterrupt):
            files.write_sequence(frames, folder, fps=15)
        assert calls and not (folder / MANIFEST).exists()
        with pytest.raises(ValueError, match="no sequence.json"):
            read_sequence(folder)


class TestStreamChecksTheVideo:
    def test_another_walks_truth_is_refused_before_running(self, walks, tmp_path, capsys):
        out = tmp_path / "annotated.mkv"
        code, _, err = run_cli(
            ["stream", walks / "curb" / VIDEO, "--truth", walks / "pole", "--method",
             "sobel", "--out", out, "--no-progress"],
            capsys,
        )  # fmt: skip
        one_line_error(code, err, "Invalid --truth", "not the truth's first image")
        assert not out.exists() and list(tmp_path.iterdir()) == []

    def test_its_own_truth_is_accepted(self, walks, capsys):
        code, out, err = run_cli(
            ["stream", walks / "curb" / VIDEO, "--truth", walks / "curb", "--method",
             "sobel", "--no-progress"],
            capsys,
        )  # fmt: skip
        assert code == 0, err
        assert "sobel" in out
