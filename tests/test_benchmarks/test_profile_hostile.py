"""Hostile profile values that used to pass the loader: names that escape --out, NaN and
infinity that break metadata.json at the end of a run, geometry refused mid-run, values
given twice, unbounded levels and walks past the camera's range."""

from __future__ import annotations

import re

import pytest

from benchmarks.cli import main
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile, profile_names
from benchmarks.running.runner import run_profile

BASE = """
name = "tiny"
size = [32, 32]
seeds = [0, 1]
tuning_seeds = [100]
{top}
[[methods]]
name = "{method}"
{method_keys}

[[scenes]]
group = "{group}"
shapes = {shapes}
{scene_keys}
{tail}
"""


def _write(tmp_path, **fields) -> str:
    values = {
        "top": "",
        "method": "sobel",
        "method_keys": "",
        "group": "shapes",
        "shapes": '["circle"]',
        "scene_keys": "",
        "tail": "",
        **fields,
    }
    path = tmp_path / "p.toml"
    path.write_text(BASE.format(**values))
    return str(path)


def _refused(path, message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(f"Invalid profile {path}: {message}")):
        load_profile(path)


class TestFileNames:
    @pytest.mark.parametrize(
        "label", ["../../../../ESCAPED", "a/b", "..", ".", "", "a\\\\b", ".hidden", "-x"]
    )
    def test_unsafe_label(self, tmp_path, label):
        path = _write(tmp_path, method_keys=f'label = "{label}"')
        shown = label.replace("\\\\", "\\")
        _refused(path, "'methods[0].label' should be a file-name component")
        with pytest.raises(ValueError, match=re.escape(f"Got: {shown!r}")):
            load_profile(path)

    @pytest.mark.parametrize("group", ["../../ESCGROUP", "x/y", "..", ""])
    def test_unsafe_group(self, tmp_path, group):
        path = _write(tmp_path, group=group)
        _refused(path, "'scenes[0].group' should be a file-name component")

    def test_cli_writes_nothing_outside_out(self, tmp_path, capsys):
        path = _write(tmp_path, method_keys='label = "../../ESCAPED"')
        out = tmp_path / "deep" / "out"
        assert main(["run", "--profile", path, "--out", str(out), "--no-report"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"csm-bench run: error: Invalid profile {path}: 'methods[0].label'")
        assert "Traceback" not in err
        assert not (tmp_path / "ESCAPED.png").exists() and not out.exists()

    @pytest.mark.parametrize("label", ["sobel-nothinning", "hed-int8", "csm_2", "a.b+c"])
    def test_safe_names_pass(self, tmp_path, label):
        path = _write(tmp_path, method_keys=f'label = "{label}"', group=label)
        profile = load_profile(path)
        assert profile.methods[0].label == label and profile.scenes[0].group == label

    @pytest.mark.parametrize("name", profile_names())
    def test_shipped_profiles_pass(self, name):
        assert load_profile(name).name == name


class TestFinite:
    @pytest.mark.parametrize(
        "fields, key, shown",
        [
            (
                {"method": "sm", "method_keys": "params = { threshold = inf }"},
                "methods[0].params.threshold",
                "inf",
            ),
            (
                {"method": "csm", "method_keys": "params = { configs = [[3, 5, inf]] }"},
                "methods[0].params.configs[0][2]",
                "inf",
            ),
        ],
    )
    def test_refused_naming_the_key_path(self, tmp_path, fields, key, shown):
        path = _write(tmp_path, **fields)
        _refused(path, f"'{key}' should be a finite number. Got: {shown}")

    def test_cli_refuses_before_creating_out(self, tmp_path, capsys):
        path = _write(tmp_path, method="sm", method_keys="params = { threshold = inf }")
        out = tmp_path / "out"
        assert main(["run", "--profile", path, "--out", str(out), "--no-report"]) == 2
        assert capsys.readouterr().err == (
            f"csm-bench run: error: Invalid profile {path}: "
            f"'methods[0].params.threshold' should be a finite number. Got: inf\n"
        )
        assert not out.exists()


class TestGeometry:
    @pytest.mark.parametrize(
        "shape, params",
        [
            ("rectangle", "{ width = 1000, height = 1000 }"),
            ("circle", "{ radius = 46 }"),
            ("triangle", "{ radius = 200 }"),
        ],
    )
    def test_covers_the_whole_image_for_every_seed(self, tmp_path, shape, params):
        path = _write(tmp_path, shapes=f'["{shape}"]', scene_keys=f"params = {params}")
        _refused(
            path,
            f"scenes[0].params (shape {shape!r}): Invalid geometry for shape {shape!r}: it "
            f"covers the whole 32x32 image, so the scene would show no edge (wherever its centre)",
        )

    def test_in_a_sweep(self, tmp_path):
        path = _write(tmp_path, scene_keys="sweep = { radius = [5, 100] }")
        _refused(path, "scenes[0].sweep.radius = 100 (shape 'circle'): Invalid geometry")

    @pytest.mark.parametrize(
        "shape, params",
        [("rectangle", "{ width = 1000, height = 10 }"), ("circle", "{ radius = 43 }")],
    )
    def test_a_visible_edge_passes(self, tmp_path, shape, params):
        path = _write(tmp_path, shapes=f'["{shape}"]', scene_keys=f"params = {params}")
        assert load_profile(path).scenes[0].params

    def test_a_seed_dependent_geometry_names_the_group_mid_run(self, tmp_path):
        # A rectangle of 0.1 x 0.1 px covers a pixel centre only for some draws of its
        # centre: the load cannot tell, the run names the profile and the group.
        path = _write(
            tmp_path, shapes='["rectangle"]', scene_keys="params = { width = 0.1, height = 0.1 }"
        )
        out = tmp_path / "out"
        with LocalExecutor(workers=1) as executor, pytest.raises(ValueError) as info:
            run_profile(load_profile(path), out, executor=executor, progress=False)
        assert str(info.value).startswith(
            f"Invalid profile {path}: scenes[0] (group 'shapes'): shape 'rectangle', seed 0: "
            f"Invalid geometry for shape 'rectangle': it covers no pixel centre"
        )
        assert not (out / "cache").exists()


class TestGivenTwice:
    @pytest.mark.parametrize(
        "fields, message",
        [
            (
                {"scene_keys": "sweep = { rotation = [0, 0] }", "shapes": '["rectangle"]'},
                "scenes[0]: sweep 'rotation' has repeated values. Got: [0, 0]",
            ),
            (
                {"scene_keys": "sweep = { rotation = [0, 0.0] }", "shapes": '["rectangle"]'},
                "scenes[0]: sweep 'rotation' has repeated values. Got: [0, 0.0]",
            ),
            (
                {"shapes": '["rectangle", "rectangle"]'},
                "scenes[0]: 'shapes' has repeated shapes. Got: ['rectangle', 'rectangle']",
            ),
            (
                {
                    "shapes": '["rectangle"]',
                    "scene_keys": "params = { rotation = 5 }\nsweep = { rotation = [0, 15] }",
                },
                "scenes[0]: 'rotation' is in both 'params' and 'sweep'; give it once. "
                "Got: params.rotation = 5",
            ),
            (
                {"method": "csm", "method_keys": "params = { configs = [[3,5,10],[3,5,10]] }"},
                "methods[0].params: Invalid configs. Should not repeat a configuration.",
            ),
            (
                {
                    "method": "csm",
                    "method_keys": 'params = { configs = [[3,5,10]], preset = "paper-ga" }',
                },
                "methods[0].params: Invalid parameters for method 'csm': give 'configs' or "
                "'preset', not both. Got: preset='paper-ga'",
            ),
        ],
    )
    def test_refused(self, tmp_path, fields, message):
        _refused(_write(tmp_path, **fields), message)

    def test_distinct_configs_pass(self, tmp_path):
        path = _write(
            tmp_path, method="csm", method_keys="params = { configs = [[3,5,10],[5,3,10]] }"
        )
        assert len(load_profile(path).methods[0].params["configs"]) == 2


class TestBoundsAndTypes:
    def test_gaussian_noise_has_an_upper_bound(self, tmp_path):
        path = _write(tmp_path, scene_keys="degradations = { gaussian_noise = [1e300] }")
        _refused(
            path,
            "'scenes[0].degradations.gaussian_noise': Invalid level for gaussian_noise. "
            "Should be a finite number >= 0 and <= 255.0",
        )

    def test_gaussian_noise_255_passes(self, tmp_path):
        path = _write(tmp_path, scene_keys="degradations = { gaussian_noise = [0, 255] }")
        assert load_profile(path).scenes[0].degradations == (("gaussian_noise", (0.0, 255.0)),)

    def test_description_must_be_a_string(self, tmp_path):
        _refused(
            _write(tmp_path, top="description = 5"), "'description' should be a string. Got: 5"
        )

    def test_optimizer_scene_seeds_must_not_be_evaluation_seeds(self, tmp_path):
        path = _write(tmp_path, tail="[optimizers]\nscene_seeds = [1, 7]")
        _refused(path, "'optimizers.scene_seeds' must not overlap 'seeds'")
        with pytest.raises(ValueError, match=re.escape("Got: [1]")):
            load_profile(path)

    def test_optimizer_scene_seeds_apart_pass(self, tmp_path):
        path = _write(tmp_path, tail="[optimizers]\nscene_seeds = [7]")
        assert load_profile(path).optimizers.scene_seeds == (7,)


class TestSequenceFrames:
    def test_frames_past_the_camera_range_named(self, tmp_path):
        path = _write(tmp_path, tail='[[sequences]]\nobstacle = "stairs_up"\nframes = 100000000')
        with pytest.raises(ValueError) as info:
            load_profile(path)
        message = str(info.value)
        assert message.startswith(
            f"Invalid profile {path}: sequences[0].frames: Invalid frames. 100000000 frames"
        )
        assert message.endswith("Got: 100000000")

    def test_frames_into_the_obstacle_named(self, tmp_path):
        path = _write(tmp_path, tail='[[sequences]]\nobstacle = "stairs_up"\nframes = 10000')
        _refused(path, "sequences[0].frames: Invalid frames for shape 'stairs_up'")
