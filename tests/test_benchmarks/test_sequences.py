"""Walking sequences scored: benchmarks.running.sequences, their files, the profile section, the
runner's tables and ``csm-bench generate --sequence`` / ``csm-bench stream --truth``."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from cli_helpers import assert_video_holds, one_line_error, run_cli

import baselines
import synthetic
from bench_common.results import read_results
from bench_common.results.rules import FLOODED_GROUND
from bench_common.results.sequences import (
    FRAME_COLUMNS,
    LEAD_COLUMNS,
    PART_COLUMNS,
    UNFLOODED,
    read_sequences,
)
from benchmarks.files.sequence_files import MANIFEST, VIDEO, read_sequence, write_sequence
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import SequenceSpec, load_profile
from benchmarks.running.runner import run_profile
from benchmarks.running.sequence_runner import SequenceCase, render_sequence
from benchmarks.running.sequences import (
    CRITICAL_PARTS,
    critical_part,
    degrade_frames,
    degrade_sequence,
    score_maps,
    score_sequence,
    sequence_truth,
)
from synthetic.obstacles import OBSTACLES
from synthetic.walk import distance_ahead, make_sequence

SMALL = (96, 128)
FRAMES = 4


@pytest.fixture(scope="module")
def walk():
    # 7 m: at this small size the nearer default flight's treads would be about 1 px.
    return make_sequence("stairs_up", frames=FRAMES, size=SMALL, antialias=1, seed=0, distance=7.0)


class Scripted:
    """A detector that returns the given maps, one per call."""

    def __init__(self, maps):
        self.maps = iter(maps)

    def detect(self, image):
        return next(self.maps)


def _truth(frames):
    return Scripted([f.contour for f in frames])


def _empty(frames):
    return Scripted([np.zeros(SMALL, bool) for _ in frames])


class TestScoreSequence:
    def test_columns_and_dtypes(self, walk):
        scores = score_sequence(baselines.get("canny"), walk)
        assert list(scores.frames.columns) == FRAME_COLUMNS
        assert list(scores.parts.columns) == PART_COLUMNS
        assert scores.frames["frame"].tolist() == list(range(FRAMES))
        assert scores.frames["frame"].dtype == np.int64
        assert all(scores.frames[c].dtype == np.float64 for c in FRAME_COLUMNS[1:])
        assert scores.parts["part"].tolist() == list(walk[0].parts)
        assert scores.parts["critical"].dtype == bool
        assert str(scores.parts["found_frame"].dtype) == "Int64"
        assert str(scores.parts["kept_frame"].dtype) == "Int64"
        np.testing.assert_allclose(scores.frames["time_s"], np.arange(FRAMES) / 30.0)
        np.testing.assert_allclose(scores.frames["distance_m"], [distance_ahead(f) for f in walk])

    def test_perfect_detector(self, walk):
        scores = score_sequence(_truth(walk), walk)
        frames, parts = scores.frames, scores.parts
        for column in ("tol_precision", "tol_recall", "tol_f1", "part_recall"):
            assert frames[column].tolist() == [1.0] * FRAMES, column
        assert frames["ground_false_rate"].tolist() == [0.0] * FRAMES
        assert np.isnan(frames["flicker"][0])
        # The truth moves as the known motion says, up to the pixel grid.
        assert (frames["flicker"][1:] < 0.1).all(), frames["flicker"].tolist()
        assert parts["found_frame"].tolist() == [0] * len(parts)
        assert parts["kept_frame"].tolist() == [0] * len(parts)
        assert parts["found_distance_m"].tolist() == [distance_ahead(walk[0])] * len(parts)
        assert parts["critical"].tolist() == [name == "nosing_1" for name in walk[0].parts]

    def test_empty_detector(self, walk):
        scores = score_sequence(_empty(walk), walk)
        frames, parts = scores.frames, scores.parts
        assert frames["tol_f1"].tolist() == [0.0] * FRAMES
        assert frames["part_recall"].tolist() == [0.0] * FRAMES
        assert frames["flicker"][1:].tolist() == [0.0] * (FRAMES - 1)  # nothing either side
        assert frames["ground_false_rate"].tolist() == [0.0] * FRAMES
        assert parts["found_frame"].isna().all() and parts["kept_frame"].isna().all()
        assert parts["found_distance_m"].isna().all() and parts["kept_distance_m"].isna().all()

    def test_found_then_kept(self, walk):
        # Frame 0 finds everything, frame 1 nothing, frames 2 and 3 everything again.
        maps = [f.contour if k != 1 else np.zeros(SMALL, bool) for k, f in enumerate(walk)]
        scores = score_sequence(Scripted(maps), walk)
        assert scores.parts["found_frame"].tolist() == [0] * len(walk[0].parts)
        assert scores.parts["kept_frame"].tolist() == [2] * len(walk[0].parts)
        assert scores.parts["kept_distance_m"].tolist() == [distance_ahead(walk[2])] * 5
        # Everything vanishes at frame 1, everything appears at frame 2.
        assert scores.frames["flicker"][1:3].tolist() == [1.0, 1.0]

    def test_lost_at_the_end_is_never_kept(self, walk):
        maps = [f.contour for f in walk[:-1]] + [np.zeros(SMALL, bool)]
        parts = score_sequence(Scripted(maps), walk).parts
        assert parts["found_frame"].tolist() == [0] * 5
        assert parts["kept_frame"].isna().all()

    def test_critical_part(self):
        assert critical_part("stairs_up", "nosing_1") and critical_part("stairs_down", "nosing_1")
        assert not critical_part("stairs_up", "nosing_2")
        assert not critical_part("curb", "nosing_1")
        # One critical part per obstacle, a part the obstacle has.
        assert set(CRITICAL_PARTS) == set(OBSTACLES)
        for obstacle, part in CRITICAL_PARTS.items():
            parts = synthetic.make_scene(obstacle, size=(24, 32), antialias=1).parts
            assert [p for p in parts if critical_part(obstacle, p)] == [part], obstacle

    def test_a_flooded_frame_finds_no_part(self, walk):
        # Frames 0 and 1 mark everything (they flood the ground), frames 2 and 3 the truth:
        # the raw columns find every part on frame 0, the flood-aware ones on frame 2.
        full = np.ones(SMALL, bool)
        maps = [full, full, walk[2].contour, walk[3].contour]
        scores = score_sequence(Scripted(maps), walk)
        assert (scores.frames["ground_false_rate"][:2] > FLOODED_GROUND).all()
        parts = scores.parts
        n = len(walk[0].parts)
        assert parts["found_frame"].tolist() == [0] * n
        assert parts["kept_frame"].tolist() == [0] * n
        assert parts["found_frame" + UNFLOODED].tolist() == [2] * n
        assert parts["kept_frame" + UNFLOODED].tolist() == [2] * n
        assert parts["found_distance_m" + UNFLOODED].tolist() == [distance_ahead(walk[2])] * n
        assert str(parts["found_frame" + UNFLOODED].dtype) == "Int64"

    def test_found_fraction_and_max_dist_are_used(self, walk):
        shifted = [np.roll(f.contour, 2, axis=0) for f in walk]  # two rows off
        near = score_sequence(Scripted(shifted), walk, max_dist=2.0)
        far = score_sequence(Scripted(shifted), walk, max_dist=1.0)
        assert near.frames["tol_f1"].min() > far.frames["tol_f1"].max()

    @pytest.mark.parametrize(
        "frames, kwargs, pattern",
        [
            ("empty", {}, r"Invalid frames\. Should be a non-empty list"),
            ("stairs", {}, r"Invalid frames\. Should be a non-empty list"),
            ("flat", {}, r"Invalid frames\[0\]\. Should be a synthetic\.street\.StreetScene"),
            ("walk", {"fps": 0.5}, r"Invalid fps\. Should be a number in \[1, 1000\]"),
            ("walk", {"max_dist": 0}, r"max_dist"),
            ("walk", {"found_fraction": 1.5}, r"Invalid found_fraction"),
        ],
    )
    def test_bad_input(self, walk, frames, kwargs, pattern):
        frames = {
            "empty": [],
            "walk": walk,
            "flat": [synthetic.make_scene("circle", size=(16, 16))],
        }.get(frames, frames)
        with pytest.raises(ValueError, match=pattern):
            score_sequence(_truth(walk), frames, **kwargs)

    def test_mixed_sizes_are_refused(self, walk):
        other = make_sequence("stairs_up", frames=1, size=(48, 64), antialias=1)
        with pytest.raises(ValueError, match=r"Invalid frames\[1\]\. Should show 'stairs_up'"):
            sequence_truth([walk[0], other[0]])

    def test_detector_without_detect(self, walk):
        with pytest.raises(ValueError, match=r"Invalid detector\. Should have a detect"):
            score_sequence(object(), walk)

    @pytest.mark.parametrize("count, got", [(FRAMES - 1, str(FRAMES - 1)), (FRAMES + 1, "more")])
    def test_one_map_per_frame(self, walk, count, got):
        maps = [walk[0].contour] * count
        with pytest.raises(ValueError, match=rf"Should be {FRAMES}, one per frame\. Got: {got}"):
            score_maps(maps, sequence_truth(walk))

    def test_same_frames_same_scores(self, walk):
        again = make_sequence(
            "stairs_up", frames=FRAMES, size=SMALL, antialias=1, seed=0, distance=7.0
        )
        a = score_sequence(baselines.get("canny"), walk)
        b = score_sequence(baselines.get("canny"), again)
        pd.testing.assert_frame_equal(a.frames, b.frames)
        pd.testing.assert_frame_equal(a.parts, b.parts)


class TestDegradeSequence:
    def test_noise_differs_per_frame_and_truth_is_kept(self, walk):
        noisy = degrade_sequence(walk, [("gaussian_noise", 10)], seed=3)
        deltas = [f.image.astype(int) - c.image.astype(int) for f, c in zip(noisy, walk)]
        assert not np.array_equal(deltas[0], deltas[1])
        for f, c in zip(noisy, walk):
            assert f.degradations == (("gaussian_noise", 10.0),)
            assert np.array_equal(f.contour, c.contour) and np.array_equal(f.points, c.points)
        again = degrade_sequence(walk, [("gaussian_noise", 10)], seed=3)
        assert all(np.array_equal(a.image, b.image) for a, b in zip(noisy, again))

    def test_steps_and_seed_are_checked_at_the_call(self):
        def never():  # the frames are never asked for
            raise AssertionError("frames read")
            yield

        with pytest.raises(ValueError, match=r"Unknown degradation 'blurr'"):
            degrade_frames(never(), [("blurr", 1)])
        with pytest.raises(ValueError, match=r"Invalid level for blur.*Got: -1"):
            degrade_frames(never(), [("none", 0), ("blur", -1)])
        with pytest.raises(ValueError, match=r"seed.*Got: -1"):
            degrade_frames(never(), [("blur", 1)], seed=-1)

    def test_level_zero_is_clean(self, walk):
        assert degrade_sequence(walk, [("gaussian_noise", 0)], seed=3) == list(walk)
        assert degrade_sequence(walk, [("none", 0)], seed=3) == list(walk)


class TestSequenceFiles:
    def test_round_trip(self, walk, tmp_path):
        noisy = degrade_sequence(walk, [("gaussian_noise", 5)], seed=1)
        write_sequence(noisy, tmp_path, fps=30, seed=0)
        truth, manifest = read_sequence(tmp_path)
        assert manifest["obstacle"] == "stairs_up" and manifest["lossless"] is True
        assert manifest["degradations"] == [{"kind": "gaussian_noise", "level": 5.0}]
        assert [r["camera"] for r in manifest["frames"]] == [f.params["camera"] for f in walk]
        # The video gives back every frame exactly.
        assert_video_holds(tmp_path / VIDEO, [frame.image for frame in noisy])
        # And the truth read back scores the same maps as the scenes.
        expected = sequence_truth(noisy)
        for read, made in zip(truth, expected):
            assert np.array_equal(read.contour, made.contour)
            assert list(read.parts) == list(made.parts)
            assert (read.motion is None) == (made.motion is None)
            if made.motion is not None:
                np.testing.assert_array_equal(read.motion, made.motion)
        canny = baselines.get("canny")
        direct = score_sequence(canny, noisy)
        read_back = score_maps([canny.detect(f.image) for f in noisy], truth)
        pd.testing.assert_frame_equal(direct.frames, read_back.frames)
        pd.testing.assert_frame_equal(direct.parts, read_back.parts)

    def test_bad_folders(self, walk, tmp_path):
        with pytest.raises(ValueError, match=r"no sequence\.json"):
            read_sequence(tmp_path)
        (tmp_path / MANIFEST).write_text('{"format": "other"}')
        with pytest.raises(ValueError, match=r"should have format 'csm-bench-sequence'"):
            read_sequence(tmp_path)
        write_sequence(walk[:2], tmp_path)
        (tmp_path / "motion.npz").unlink()
        with pytest.raises(ValueError, match=r"a file is missing or malformed"):
            read_sequence(tmp_path)


PROFILE = """
name = "walks"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "sobel"

[[methods]]
name = "canny"

[[scenes]]
group = "shapes"
shapes = ["circle"]
"""

SEQUENCE = """
[[sequences]]
obstacle = "curb"
frames = 3
degradations = { none = [0], gaussian_noise = [10] }
params = { size = [48, 64], antialias = 1 }
"""


def _write(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


class TestProfileSection:
    def test_valid(self, tmp_path):
        profile = load_profile(_write(tmp_path, PROFILE + SEQUENCE))
        assert profile.sequences == (
            SequenceSpec(
                obstacle="curb",
                frames=3,
                fps=30.0,
                seeds=(0,),
                size=(48, 64),
                params={"antialias": 1},
                degradations=(("none", (0.0,)), ("gaussian_noise", (10.0,))),
            ),
        )
        assert profile.to_dict()["sequences"][0]["size"] == [48, 64]
        assert load_profile(_write(tmp_path, PROFILE, "q.toml")).sequences == ()

    def test_defaults(self, tmp_path):
        text = PROFILE + '[[sequences]]\nobstacle = "pole"\nframes = 2\nseeds = [4, 5]\n'
        (spec,) = load_profile(_write(tmp_path, text)).sequences
        assert (spec.fps, spec.seeds, spec.size, spec.params) == (30.0, (4, 5), (32, 32), {})
        assert spec.degradations == (("none", (0.0,)),)

    @pytest.mark.parametrize(
        "line, message",
        [
            ("speed = 2", "unknown key 'speed' in sequences[0]"),
            ('obstacle = "stairs"', "Unknown obstacle 'stairs'. Did you mean 'stairs_up'"),
            ("frames = 0", "sequences[0]: 'frames' should be an integer >= 1. Got: 0"),
            ("frames = 1000", "Invalid frames for shape 'curb': 1000 frames"),
            ("fps = 0", "sequences[0]: 'fps' should be a number in [1, 1000]. Got: 0"),
            ("seeds = [1, 1]", "'sequences[0].seeds' has repeated values"),
            ("params = { seed = 3 }", "sequences[0].params: 'seed' is not a parameter here"),
            ("params = { size = [4, 4] }", "sequences[0].params.size: Invalid size"),
            ("params = { texture = 9 }", "sequences[0]: Invalid texture. Should be a number"),
            ("params = { steps = 3 }", "Unknown parameter 'steps'"),
            ("degradations = { fog = [1] }", "sequences[0]: Unknown degradation 'fog'"),
            ("degradations = { blur = [-1] }", "'sequences[0].degradations.blur' should hold"),
        ],
    )
    def test_errors_name_the_key_and_value(self, tmp_path, line, message):
        key = line.split(" =")[0]
        body = [ln for ln in SEQUENCE.strip().splitlines() if not ln.startswith(f"{key} =")]
        path = _write(tmp_path, PROFILE + "\n".join([*body, line]) + "\n")
        with pytest.raises(ValueError) as info:
            load_profile(path)
        assert message in str(info.value) and str(path) in str(info.value), str(info.value)

    def test_missing_keys(self, tmp_path):
        path = _write(tmp_path, PROFILE + '[[sequences]]\nobstacle = "curb"\n')
        with pytest.raises(ValueError, match=r"sequences\[0\]: missing required key 'frames'"):
            load_profile(path)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("walks")
    profile = load_profile(_write(folder, PROFILE + SEQUENCE))
    result = run_profile(profile, folder / "out", progress=False)
    return profile, result


class TestRunner:
    def test_tables(self, run_dir):
        profile, result = run_dir
        tables = read_sequences(result.out)
        frames, parts = tables["sequences"], tables["sequence_parts"]
        assert list(frames.columns) == LEAD_COLUMNS + FRAME_COLUMNS
        assert list(parts.columns) == LEAD_COLUMNS + PART_COLUMNS
        assert len(frames) == 2 * 2 * 3  # methods x levels x frames
        assert frames["method"].unique().tolist() == ["sobel", "canny"]
        assert frames["degradation"].unique().tolist() == ["none", "gaussian_noise"]
        assert str(parts["found_frame"].dtype) == "Int64" and parts["critical"].dtype == bool
        # Each method's rows are score_sequence's on the same frames.
        for degradation, level in (("none", 0.0), ("gaussian_noise", 10.0)):
            walk = make_sequence("curb", frames=3, size=(48, 64), antialias=1, seed=0)
            from benchmarks.running.sequence_runner import SequenceCase

            case = SequenceCase("curb", 3, 30.0, 0, (48, 64), degradation, level)
            walk = degrade_sequence(walk, [(degradation, level)], seed=case.degradation_seed())
            for method in ("sobel", "canny"):
                expected = score_sequence(baselines.get(method), walk)
                mine = (frames["method"] == method) & (frames["degradation"] == degradation)
                got = frames[mine][FRAME_COLUMNS].reset_index(drop=True)
                pd.testing.assert_frame_equal(got, expected.frames)
                mine = (parts["method"] == method) & (parts["degradation"] == degradation)
                got = parts[mine][PART_COLUMNS].reset_index(drop=True)
                pd.testing.assert_frame_equal(got, expected.parts, check_dtype=False)

    def test_metadata_and_digests(self, run_dir):
        _, result = run_dir
        assert {"sequences_sha256", "sequence_parts_sha256"} <= set(result.metadata)
        assert result.metadata["sequence_scoring"]["found_fraction"] == 0.5
        assert result.metadata["profile"]["sequences"][0]["obstacle"] == "curb"
        read_results(result.out)  # the still scenes' tables are unchanged
        path = result.out / "sequences.csv"
        saved = path.read_bytes()
        try:
            path.write_bytes(saved.replace(b"canny", b"cAnny"))
            with pytest.raises(ValueError, match=r"sequences\.csv .*SHA-256 differs"):
                read_sequences(result.out)
        finally:
            path.write_bytes(saved)

    def test_rerun_is_cached_and_workers_agree(self, run_dir, tmp_path):
        profile, result = run_dir
        again = run_profile(profile, result.out, progress=False)
        assert again.metadata["tasks"]["computed"] == 0
        with LocalExecutor(workers=2) as executor:
            other = run_profile(profile, tmp_path / "two", executor=executor, progress=False)
        for name in ("sequences.csv", "sequence_parts.csv"):
            assert (other.out / name).read_bytes() == (result.out / name).read_bytes(), name

    def test_no_sequences_no_tables(self, tmp_path):
        profile = load_profile(_write(tmp_path, PROFILE))
        result = run_profile(profile, tmp_path / "out", progress=False)
        assert read_sequences(result.out) is None
        assert not (result.out / "sequences.csv").exists()
        assert "sequences_sha256" not in result.metadata


ARGS = ["--sequence", "stairs_up", "--frames", "6", "--size", "96x128", "--seed", "2"]


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    from benchmarks.cli import main

    out = tmp_path_factory.mktemp("gen") / "walk"
    assert main(["generate", *ARGS, "--degrade", "gaussian_noise=5", "--out", str(out)]) == 0
    return out


class TestCli:
    def test_generate_writes_the_sequence(self, generated):
        manifest = json.loads((generated / MANIFEST).read_text())
        assert manifest["codec"] == "FFV1" and len(manifest["frames"]) == 6
        assert manifest["size"] == [96, 128] and manifest["seed"] == 2
        assert manifest["fps"] == 30.0
        for k, record in enumerate(manifest["frames"]):
            assert record["time_s"] == pytest.approx(k / 30)
            for suffix in (".png", "_contour.png", "_mask.png", "_ground.png", ".json"):
                assert (generated / f"frame_{k:04d}{suffix}").is_file()
        scene = synthetic.read_scene(generated / "frame_0000")
        assert list(scene.parts) == [f"nosing_{i}" for i in range(1, 6)]
        assert not list(generated.glob(".*"))  # no temporary files left

    def test_stream_scores_as_the_runner(self, generated, tmp_path, capsys):
        out = tmp_path / "annotated.mkv"
        code, text, err = run_cli(
            ["stream", generated / VIDEO, "--truth", generated, "--method", "sobel",
             "--method", "canny", "--no-progress", "--out", out],
            capsys,
        )  # fmt: skip
        assert code == 0, err
        assert "tol F1" in text and "nosing_1 found m" in text and "kept m" in text
        frames = pd.read_csv(tmp_path / "annotated_sequences.csv")
        parts = pd.read_csv(tmp_path / "annotated_sequence_parts.csv")
        assert list(frames.columns) == LEAD_COLUMNS + FRAME_COLUMNS
        assert list(parts.columns) == LEAD_COLUMNS + PART_COLUMNS
        assert frames[
            ["obstacle", "seed", "degradation", "level"]
        ].drop_duplicates().values.tolist() == [["stairs_up", 2, "gaussian_noise", 5.0]]
        # The generated walk is the profile's walk of the same case (noise included).
        case = SequenceCase(obstacle="stairs_up", frames=6, fps=30.0, seed=2, size=(96, 128),
                            degradation="gaussian_noise", level=5.0)  # fmt: skip
        walk = render_sequence(case)
        for method in ("sobel", "canny"):
            expected = score_sequence(baselines.get(method), walk)
            got = frames[frames["method"] == method][FRAME_COLUMNS].reset_index(drop=True)
            pd.testing.assert_frame_equal(got, expected.frames, check_exact=False, rtol=1e-12)
            got = parts[parts["method"] == method]["found_frame"].tolist()
            want = [np.nan if pd.isna(v) else v for v in expected.parts["found_frame"]]
            np.testing.assert_array_equal(got, np.asarray(want, float))

    def test_stream_without_truth_is_unchanged(self, generated, tmp_path, capsys):
        code, text, _ = run_cli(["stream", generated / VIDEO, "--method", "sobel",
                                 "--no-progress"], capsys)  # fmt: skip
        assert code == 0 and "fps" in text and "tol F1" not in text

    @pytest.mark.parametrize(
        "extra, needles",
        [
            (["--size", "64x48"], ["Invalid --size", "--truth"]),
            (["--max-frames", "3"], None),
        ],
    )
    def test_stream_options_with_truth(self, generated, capsys, extra, needles):
        code, text, err = run_cli(
            ["stream", generated / VIDEO, "--truth", generated, "--method", "sobel",
             "--no-progress", *extra],
            capsys,
        )  # fmt: skip
        if needles is None:
            assert code == 0 and "tol F1" in text, err
        else:
            one_line_error(code, err, *needles)

    def test_generate_reproduces_a_profile_walk(self, tmp_path, capsys):
        # --distance and the noise of a profile's walk: the wearable profile's walks.
        out = tmp_path / "far"
        code, _, err = run_cli(["generate", "--sequence", "curb", "--frames", "2", "--fps", "8",
                                "--distance", "10", "--size", "48x64", "--seed", "1",
                                "--degrade", "low_light=4", "--out", out], capsys)  # fmt: skip
        assert code == 0, err
        case = SequenceCase(obstacle="curb", frames=2, fps=8.0, seed=1, size=(48, 64),
                            degradation="low_light", level=4.0, params={"distance": 10.0})  # fmt: skip
        walk = render_sequence(case)
        back, _ = read_sequence(out)
        assert [round(t.distance_m, 6) for t in back] == [round(distance_ahead(f), 6) for f in walk]
        assert back[0].distance_m == pytest.approx(10.0)
        for k, frame in enumerate(walk):
            np.testing.assert_array_equal(
                synthetic.read_scene(out / f"frame_{k:04d}").image, frame.image
            )

    def test_stream_truth_errors(self, generated, tmp_path, capsys):
        code, _, err = run_cli(
            ["stream", generated / VIDEO, "--truth", tmp_path, "--no-progress"], capsys
        )
        one_line_error(code, err, "Invalid sequence folder", "no sequence.json")
        from benchmarks.cli import main

        short = tmp_path / "short"
        assert main(["generate", *ARGS[:2], "--frames", "2", "--size", "96x128",
                     "--out", str(short)]) == 0  # fmt: skip
        capsys.readouterr()
        code, _, err = run_cli(
            ["stream", short / VIDEO, "--truth", generated, "--method", "sobel", "--no-progress"],
            capsys,
        )
        one_line_error(code, err, "Invalid --truth", "should have 6 frames", "Got: 2")

    @pytest.mark.parametrize(
        "args, needles",
        [
            (["--sequence", "stairs", "--frames", "3"], ["Unknown obstacle 'stairs'"]),
            (["--sequence", "curb"], ["Invalid --sequence", "--frames"]),
            (["--sequence", "curb", "--frames", "0"], ["Invalid --frames", "Got: '0'"]),
            (["--sequence", "curb", "--frames", "900"], ["Invalid frames", "Got: 900"]),
            (["--frames", "3"], ["Invalid --frames", "--sequence"]),
            (["--sequence", "curb", "--frames", "3", "--count", "2"], ["Invalid --count"]),
            (["--sequence", "curb", "--frames", "3", "--shapes", "circle"], ["Invalid --shapes"]),
            (["--sequence", "curb", "--frames", "3", "--fps", "0"], ["Invalid --fps", "'0'"]),
            (["--sequence", "curb", "--frames", "3", "--degrade", "blur=-1"], ["blur", "-1"]),
            (
                ["--sequence", "curb", "--frames", "3", "--distance", "40"],
                ["Invalid --distance. Should be a number in [1, 30]", "'40'"],
            ),
            (["--sequence", "curb", "--frames", "60", "--distance", "2"], ["Invalid frames"]),
            (["--distance", "5"], ["Invalid --distance", "--sequence"]),
        ],
    )
    def test_generate_errors(self, tmp_path, capsys, args, needles):
        code, _, err = run_cli(["generate", *args, "--out", tmp_path / "g"], capsys)
        one_line_error(code, err, *needles)
        assert not (tmp_path / "g").exists()
