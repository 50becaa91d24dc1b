"""A sequence folder is either whole or refused: overwrites, manifests, motion files and
videos that belong to another walk."""

from __future__ import annotations

import json
import shutil

import pytest
from cli_helpers import assert_video_holds, one_line_error, run_cli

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


WALK = {"frames": 4, "size": (48, 64), "seed": 1, "antialias": 1}


def _in_memory_walk():
    """The walk of ``csm-bench generate --sequence curb`` with WALK and --degrade
    low_light=4, made in memory: every frame at once, as the program did before it
    streamed."""
    from benchmarks.running.cases import degradation_seed
    from benchmarks.running.sequences import degrade_sequence
    from synthetic.walk import make_sequence

    walk = make_sequence("curb", **WALK)
    return degrade_sequence(
        walk, [("low_light", 4.0)], seed=degradation_seed(1, "low_light", stream=2)
    )


def _generate(out, capsys):
    argv = ["generate", "--sequence", "curb", "--frames", "4", "--size", "48x64", "--seed", "1",
            "--antialias", "1", "--degrade", "low_light=4", "--out", out]  # fmt: skip
    return run_cli(argv, capsys)


class TestStreamedWrite:
    def test_generate_writes_the_files_of_the_walk_made_in_memory(self, tmp_path, capsys):
        import io

        import numpy as np

        from benchmarks.running.sequences import sequence_truth
        from synthetic import scene_files

        code, _, err = _generate(tmp_path / "walk", capsys)
        assert code == 0, err
        folder = tmp_path / "walk"
        walk = _in_memory_walk()
        truth = sequence_truth(walk)
        for k, frame in enumerate(walk):  # every frame's files, byte for byte
            for name, data in scene_files(frame, f"frame_{k:04d}").items():
                assert (folder / name).read_bytes() == data, name
        expected = io.BytesIO()  # the motion file np.savez_compressed wrote, byte for byte
        np.savez_compressed(expected, **{str(k): t.motion for k, t in enumerate(truth) if k})
        assert (folder / MOTION).read_bytes() == expected.getvalue()
        assert_video_holds(folder / VIDEO, [frame.image for frame in walk])
        manifest = json.loads((folder / MANIFEST).read_text())
        assert manifest["degradations"] == [{"kind": "low_light", "level": 4.0}]
        assert manifest["size"] == [48, 64] and manifest["seed"] == 1
        assert manifest["frames"] == [
            {"frame": k, "time_s": t.time_s, "distance_m": t.distance_m,
             "camera": f.params["camera"], "stem": f"frame_{k:04d}"}
            for k, (f, t) in enumerate(zip(walk, truth, strict=True))
        ]  # fmt: skip
        back, _ = read_sequence(folder)
        assert back[0].motion is None
        for read, made in zip(back[1:], truth[1:], strict=True):
            assert np.array_equal(read.motion, made.motion, equal_nan=True)

    def test_a_frame_is_dropped_once_written(self, tmp_path):
        # write_sequence keeps the frame it writes and the one before (for the motion),
        # not the walk: frames from an iterator are freed as it goes on.
        import weakref

        from benchmarks.files.sequence_files import write_sequence
        from synthetic.walk import iter_sequence

        alive, seen = [], []

        def frames():
            for frame in iter_sequence("pole", frames=6, size=(24, 32), antialias=1):
                seen.append(sum(ref() is not None for ref in alive))
                alive.append(weakref.ref(frame))
                yield frame
                del frame

        write_sequence(frames(), tmp_path / "walk", fps=30)
        assert len(seen) == 6 and max(seen) <= 2, seen
        assert len(read_sequence(tmp_path / "walk")[0]) == 6

    @pytest.mark.parametrize("failure", [KeyboardInterrupt, OSError])
    @pytest.mark.parametrize("at", [0, 2])
    def test_a_failure_on_frame_k_leaves_a_whole_or_refused_folder(
        self, walks, tmp_path, capsys, monkeypatch, failure, at
    ):
        # A Ctrl-C or a full disk while frame k is made: no video, no motion file, no
        # temporary file; an older walk in the folder is left whole when nothing was
        # written yet (k = 0), else its manifest is gone and the folder is refused until
        # a write ends.
        import benchmarks.running.sequences as sequences

        stream = sequences.degrade_frames

        def failing(frames, steps, *, seed):
            for k, frame in enumerate(stream(frames, steps, seed=seed)):
                if k == at:
                    raise failure(28, "No space left on device") if failure is OSError else failure
                yield frame

        monkeypatch.setattr(sequences, "degrade_frames", failing)
        fresh, old = tmp_path / "walk", _copy(walks, tmp_path)
        before = {p.name: p.read_bytes() for p in old.iterdir()}
        for folder in (fresh, old):
            code, _, err = _generate(folder, capsys)
            assert code != 0 and "Traceback" not in err
            last = err.strip().splitlines()[-1]
            assert ("No space left on device" if failure is OSError else "interrupted") in last
            names = {p.name for p in folder.iterdir()} if folder.exists() else set()
            assert not [n for n in names if n.startswith(".")]
            if folder == old and at == 0:
                assert {p.name: p.read_bytes() for p in old.iterdir()} == before
                assert len(read_sequence(old)[0]) == 3
                continue
            if folder == fresh:  # a folder the write made goes with its failure
                assert not folder.exists()
                continue
            assert MANIFEST not in names
            with pytest.raises(ValueError, match="no sequence.json"):
                read_sequence(folder)
        monkeypatch.undo()
        code, _, err = _generate(fresh, capsys)  # the next write makes it whole
        assert code == 0, err
        assert len(read_sequence(fresh)[0]) == 4


class TestTruthReadFrameByFrame:
    def test_frames_are_read_when_asked_for(self, walks, tmp_path):
        import numpy as np

        from benchmarks.running.sequences import score_maps

        folder = _copy(walks, tmp_path)
        truth, _ = read_sequence(folder)
        assert len(truth) == 3 and truth[1] is not truth[1]  # read again, not kept
        np.testing.assert_array_equal(truth[1].motion, truth[1:][0].motion)
        assert [t.time_s for t in truth[1:]] == [truth[1].time_s, truth[2].time_s]
        maps = [t.contour for t in truth]
        # A frame spoilt after the folder was read is refused when it is scored.
        (folder / "frame_0002_contour.png").write_bytes(b"not a png")
        with pytest.raises(ValueError, match="Invalid sequence folder.*missing or malformed"):
            score_maps(maps, truth)

    def test_a_bad_frame_is_refused_at_once(self, walks, tmp_path):
        folder = _copy(walks, tmp_path)
        (folder / "frame_0002_mask.png").unlink()
        with pytest.raises(ValueError, match="Invalid sequence folder.*missing or malformed"):
            read_sequence(folder)


class TestOptions:
    """Steps with options, ``(kind, level, options)``, through the sequence API and
    ``generate --sequence``."""

    def test_generate_a_walk_with_an_option(self, tmp_path, capsys):
        import numpy as np

        import synthetic
        from benchmarks.running.cases import degradation_seed
        from benchmarks.running.sequences import degrade_sequence
        from synthetic.walk import make_sequence

        out = tmp_path / "walk"
        argv = ["generate", "--sequence", "curb", *ARGS, "--antialias", "1",
                "--degrade", "motion_blur=3,angle=30", "--out", out]  # fmt: skip
        code, _, err = run_cli(argv, capsys)
        assert code == 0, err
        truth, manifest = read_sequence(out)
        step = {"kind": "motion_blur", "level": 3.0, "options": {"angle": 30.0}}
        assert manifest["degradations"] == [step] and len(truth) == 3
        frames = make_sequence("curb", frames=3, size=(48, 64), antialias=1)
        seed = degradation_seed(0, "motion_blur", stream=2)
        walk = degrade_sequence(frames, [("motion_blur", 3, {"angle": 30})], seed=seed)
        flat = degrade_sequence(frames, [("motion_blur", 3)], seed=seed)  # the angle 0
        for k, frame in enumerate(walk):
            assert json.loads((out / f"frame_{k:04d}.json").read_text())["degradations"] == [step]
            back = synthetic.read_scene(out / f"frame_{k:04d}")
            assert back.degradations == (("motion_blur", 3.0, {"angle": 30.0}),)
            np.testing.assert_array_equal(back.image, frame.image)
            assert not np.array_equal(back.image, flat[k].image)

    def test_a_pair_records_no_options(self, walks, tmp_path):
        from benchmarks.files.sequence_files import write_sequence
        from benchmarks.running.sequences import degrade_frames
        from synthetic.walk import iter_sequence

        walk = iter_sequence("curb", frames=2, size=(24, 32), antialias=1)
        write_sequence(degrade_frames(walk, [("gaussian_noise", 10)]), tmp_path / "w")
        manifest = json.loads((tmp_path / "w" / MANIFEST).read_text())
        assert manifest["degradations"] == [{"kind": "gaussian_noise", "level": 10.0}]

    def test_an_error_leaves_no_new_folder(self, tmp_path):
        from benchmarks.files.sequence_files import write_sequence

        out = tmp_path / "new" / "walk"
        with pytest.raises(ValueError, match="Invalid frames"):
            write_sequence(iter(()), out)
        assert not (tmp_path / "new").exists()
