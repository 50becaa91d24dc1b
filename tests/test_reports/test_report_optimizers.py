"""The optimiser comparison: the profile's [optimizers] section, optimizers.json, the report."""

from __future__ import annotations

import json

import pytest

from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import OptimizerSpec, load_profile
from benchmarks.running.runner import run_profile
from benchmarks.studies.optimizer_comparison import run_comparison
from reports import build_report

# In-process: no worker forked from the test process (and faster for a few cases).
SERIAL = LocalExecutor(workers=1)

PROFILE = """
name = "tiny"
size = [24, 24]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "sobel"

[[scenes]]
group = "shapes"
shapes = ["rectangle"]
"""

SECTION = """
[optimizers]
optimizers = ["ga", "random"]
fitnesses = ["paper", "truth"]
population = 5
generations = 2
configs = 1
seed = 3
shapes = ["rectangle"]
scene_seeds = [7]
"""


def _profile(tmp_path, section=SECTION):
    path = tmp_path / "tiny.toml"
    path.write_text(PROFILE + section)
    return load_profile(path)


def _spec(**changes) -> OptimizerSpec:
    settings = {
        "optimizers": ("ga", "random"),
        "fitnesses": ("paper", "truth"),
        "population": 5,
        "generations": 2,
        "configs": 1,
        "seed": 3,
        "shapes": ("rectangle",),
        "scene_seeds": (7,),
    }
    return OptimizerSpec(**{**settings, **changes})


class TestSection:
    def test_parsed(self, tmp_path):
        assert _profile(tmp_path).optimizers == _spec()

    def test_defaults(self, tmp_path):
        spec = _profile(tmp_path, "[optimizers]\n").optimizers
        assert spec == OptimizerSpec(
            optimizers=("ga", "random", "de"),
            fitnesses=("paper", "truth"),
            population=50,
            generations=50,
            configs=3,
            seed=0,
            shapes=("rectangle", "triangle", "circle"),
            scene_seeds=(100,),  # the tuning seeds
        )

    def test_absent(self, tmp_path):
        profile = _profile(tmp_path, "")
        assert profile.optimizers is None
        assert profile.to_dict()["optimizers"] is None

    def test_recorded_in_the_profile_dict(self, tmp_path):
        assert _profile(tmp_path).to_dict()["optimizers"] == _spec().to_dict()

    @pytest.mark.parametrize(
        "line, message",
        [
            ("population = 4", "'optimizers.population' should be an integer in [5, "),
            ("population = true", "'optimizers.population' should be an integer"),
            ("generations = 0", "'optimizers.generations' should be an integer in [1, "),
            ("configs = 1.5", "'optimizers.configs' should be an integer in [1, 100]. Got: 1.5"),
            ("seed = -1", "'optimizers.seed' should be an integer >= 0. Got: -1"),
            ('optimizers = ["ga", "pso"]', "optimizers.optimizers: Unknown optimizer 'pso'"),
            ('optimizers = ["ga", "ga"]', "'optimizers.optimizers' should be a non-empty list"),
            ("optimizers = []", "'optimizers.optimizers' should be a non-empty list"),
            ('fitnesses = ["papr"]', "optimizers.fitnesses: Unknown fitness 'papr'"),
            ('shapes = ["hexagon"]', "optimizers.shapes: Unknown shape 'hexagon'"),
            ("scene_seeds = []", "'optimizers.scene_seeds' should be a non-empty list"),
            ("scene_seeds = [-2]", "'optimizers.scene_seeds' should hold integers >= 0. Got: -2"),
            ("budget = 10", "unknown key 'budget' in [optimizers]"),
        ],
    )
    def test_bad_values_name_key_and_value(self, tmp_path, line, message):
        with pytest.raises(ValueError, match="Invalid profile .*tiny.toml") as info:
            _profile(tmp_path, f"[optimizers]\n{line}\n")
        assert message in str(info.value)

    def test_not_a_table(self, tmp_path):
        path = tmp_path / "tiny.toml"
        path.write_text("optimizers = 3\n" + PROFILE)
        with pytest.raises(ValueError, match=r"'optimizers' should be a table .* Got: 3"):
            load_profile(path)


def _read(path):
    return json.loads(path.read_text())


class TestComparison:
    def test_writes_every_optimizer_and_fitness(self, tmp_path):
        done = run_comparison(_spec(), size=(24, 24), out=tmp_path, progress=False)
        assert done == {"path": tmp_path / "optimizers.json", "computed": True}
        data = _read(done["path"])
        final = data["final"]
        runs = {(opt, fit) for fit, by_optimizer in final.items() for opt in by_optimizer}
        assert runs == {("ga", "paper"), ("random", "paper"), ("ga", "truth"), ("random", "truth")}
        assert {(r["optimizer"], r["fitness"]) for r in data["records"]} == runs
        # Two generations of five: the curves end at the budget, never decreasing.
        for opt, fit in runs:
            curve = [r for r in data["records"] if (r["optimizer"], r["fitness"]) == (opt, fit)]
            assert [r["evaluations"] for r in curve] == [5, 10]
            assert curve[0]["best"] <= curve[1]["best"]
        for opt, fit in runs:
            run = final[fit][opt]
            assert run["evaluations"] == 10
            assert set(run["scores"]) == {"reference", "truth", "truth_tolerance_1px"}
            assert 0 <= run["scores"]["truth"]["f1"] <= 1
            assert 0 <= run["cosine"] <= 1 and 0 <= run["default_cosine"] <= 1
            # Each fitness is what its optimum scores: the truth fitness its 1-px F1, the
            # paper's 0.7 cosine + 0.3 pixel-exact F1 against the Canny reference.
            expected = (
                run["scores"]["truth_tolerance_1px"]["f1"]
                if fit == "truth"
                else 0.7 * run["cosine"] + 0.3 * run["scores"]["reference"]["f1"]
            )
            assert run["best"] == pytest.approx(expected, abs=1e-6)
        assert data["settings"]["size"] == [24, 24]
        assert data["settings"]["scene_seeds"] == [7]

    def test_rerun_reuses_the_file_unless_settings_change_or_forced(self, tmp_path):
        path = run_comparison(_spec(), size=(24, 24), out=tmp_path, progress=False)["path"]
        first = path.read_bytes()
        again = run_comparison(_spec(), size=(24, 24), out=tmp_path, progress=False)
        assert again["computed"] is False and path.read_bytes() == first
        forced = run_comparison(_spec(), size=(24, 24), out=tmp_path, force=True, progress=False)
        assert forced["computed"] is True
        changed = run_comparison(_spec(seed=4), size=(24, 24), out=tmp_path, progress=False)
        assert changed["computed"] is True
        assert _read(path)["settings"]["seed"] == 4

    def test_damaged_file_is_recomputed(self, tmp_path):
        path = run_comparison(_spec(), size=(24, 24), out=tmp_path, progress=False)["path"]
        path.write_text('{"records": [')
        assert run_comparison(_spec(), size=(24, 24), out=tmp_path, progress=False)["computed"]
        assert set(_read(path)["final"]) == {"paper", "truth"}


class TestRunAndReport:
    def test_run_profile_writes_and_reuses_it_and_the_report_shows_it(self, tmp_path):
        profile = _profile(tmp_path)
        out = tmp_path / "run"
        run_profile(profile, out, executor=SERIAL, progress=False)
        path = out / "optimizers.json"
        first = path.read_bytes()
        run_profile(profile, out, executor=SERIAL, progress=False)
        assert path.read_bytes() == first  # reused, not recomputed
        md = build_report(out)["markdown"].read_text()
        section = md.split("## Optimizers of the CSM parameters")[1].split("\n## ")[0]
        assert "Not in this results directory" not in section
        assert "5 candidates (10 fitness evaluations)" in section
        rows = [line for line in section.splitlines() if line.startswith("| paper |")]
        rows += [line for line in section.splitlines() if line.startswith("| truth |")]
        assert [r.split(" | ")[1] for r in rows] == ["ga", "random", "ga", "random"]

    def test_profile_without_the_section_writes_none(self, tmp_path):
        out = tmp_path / "run"
        run_profile(_profile(tmp_path, ""), out, executor=SERIAL, progress=False)
        assert not (out / "optimizers.json").exists()
        md = build_report(out)["markdown"].read_text()
        assert "Not in this results directory: `optimizers.json`" in md
