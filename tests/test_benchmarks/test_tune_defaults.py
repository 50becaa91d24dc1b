"""CSM's default preset: the paper's GA and fitness on non-evaluation scenes, no ground truth."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

import baselines
from baselines.csm_detector import DEFAULT_PRESET, load_preset, preset_names
from benchmarks.running.profiles import load_profile, profile_names
from benchmarks.studies import tune_defaults as td
from csm import Config, load_configs


def _preset_document(name):
    return json.loads((resources.files("baselines") / "presets" / f"{name}.json").read_text())


def _candidate(name, fitness, *, symmetric, eligible=True):
    return {"variant": name, "fitness": fitness, "symmetric": symmetric, "eligible": eligible}


@pytest.fixture(scope="module")
def small_scenes():
    """Four small tuning scenes: a shape and a navigation scene, clean and noisy."""
    return td.tuning_scenes(
        shapes=("rectangle", "staircase"), seeds=(1000,), size=(48, 48), noise=(0, 20)
    )


def _small_tune(scenes, variants=td.VARIANTS):
    return td.tune(scenes, population=6, generations=2, variants=variants, progress=False)


class TestVariants:
    def test_every_structure_with_and_without_seams(self):
        names = [v.name for v in td.VARIANTS]
        assert names == [
            "paired",
            "paired+seams",
            "free",
            "free+seams",
            "single",
            "single+seams",
        ]
        by_name = {v.name: v for v in td.VARIANTS}
        assert by_name["paired+seams"] == td.Variant("paired+seams", 1, True, True, True)
        assert by_name["free"] == td.Variant("free", 2, False, False, True)
        # The plain submatrix method is searched for the record, never chosen.
        assert not by_name["single"].eligible and not by_name["single+seams"].eligible

    def test_a_subset_and_an_unknown_structure(self):
        assert [v.name for v in td.build_variants(("free",))] == ["free", "free+seams"]
        with pytest.raises(ValueError, match="Invalid structures.*'pairs'"):
            td.build_variants(("paired", "pairs"))

    @pytest.mark.parametrize("variant", td.VARIANTS, ids=lambda v: v.name)
    def test_the_ga_gets_the_paper_fitness_and_no_truth(self, variant):
        options = td.optimize_options(variant, population=7, generations=3)
        assert options["fitness"] == "paper"
        assert "truth" not in options and "reference" not in options
        assert (options["configs"], options["symmetric"], options["seams"]) == variant[1:4]
        assert (options["population"], options["generations"]) == (7, 3)
        assert (options["constraint"] is not None) == variant.eligible

    def test_eligible_variants_refuse_a_configuration_twice(self):
        assert td._distinct([Config(2, 3, 9.0), Config(3, 2, 9.0)])
        assert not td._distinct([Config(4, 4, 9.0), Config(4, 4, 9.0)])


class TestRule:
    def test_the_best_pairing_wins_unless_free_is_clearly_better(self):
        paired = [
            _candidate("paired", 0.50, symmetric=True),
            _candidate("paired+seams", 0.52, symmetric=True),
        ]
        close = _candidate("free", 0.52 + td.FREE_MARGIN / 2, symmetric=False)
        clear = _candidate("free+seams", 0.52 + 2 * td.FREE_MARGIN, symmetric=False)
        assert td.choose([*paired, close])["variant"] == "paired+seams"
        assert td.choose([*paired, close, clear])["variant"] == "free+seams"

    def test_ineligible_variants_are_never_chosen(self):
        candidates = [
            _candidate("paired", 0.5, symmetric=True),
            _candidate("single", 0.9, symmetric=False, eligible=False),
        ]
        assert td.choose(candidates)["variant"] == "paired"

    def test_without_a_pairing_the_best_free_and_ties_go_first(self):
        free = [
            _candidate("free", 0.4, symmetric=False),
            _candidate("free+seams", 0.4, symmetric=False),
        ]
        assert td.choose(free)["variant"] == "free"
        with pytest.raises(ValueError, match="eligible"):
            td.choose([_candidate("single", 0.9, symmetric=False, eligible=False)])


class TestScenes:
    def test_no_shipped_profile_evaluates_or_tunes_on_the_tuning_seeds(self):
        assert min(td.SEEDS) >= td.MIN_SEED
        for name in profile_names():
            profile = load_profile(name)
            assert max((*profile.seeds, *profile.tuning_seeds)) < td.MIN_SEED, name

    def test_profile_seeds_are_refused(self):
        with pytest.raises(ValueError, match=r"Invalid seeds.*>= 1000.*\[999\]"):
            td.tuning_scenes(seeds=(999, 1000))

    def test_shapes_and_navigation_scenes_under_noise(self, small_scenes):
        assert td.SHAPES == ("rectangle", "triangle", "circle", "staircase", "door")
        assert [(s["shape"], s["sigma"]) for s in small_scenes] == [
            ("rectangle", 0),
            ("rectangle", 20),
            ("staircase", 0),
            ("staircase", 20),
        ]
        clean, noisy = small_scenes[:2]
        assert not np.array_equal(clean["image"], noisy["image"])
        np.testing.assert_array_equal(clean["contour"], noisy["contour"])


class TestTune:
    def test_the_choice_never_reads_ground_truth(self, small_scenes):
        rng = np.random.default_rng(0)
        garbage = [{**s, "contour": rng.random(s["contour"].shape) < 0.3} for s in small_scenes]
        honest, fooled = _small_tune(small_scenes), _small_tune(garbage)
        assert fooled["configs"] == honest["configs"]
        assert fooled["seams"] == honest["seams"]
        assert fooled["fitness"] == honest["fitness"]
        assert fooled["scores"] == honest["scores"]
        for a, b in zip(honest["candidates"], fooled["candidates"], strict=True):
            assert (a["configs"], a["fitness"]) == (b["configs"], b["fitness"])
        # The garbage did reach the information fields, the only ones that read contours.
        assert fooled["information"]["mean_tol_f1"] != honest["information"]["mean_tol_f1"]

    def test_a_small_run_gives_a_loadable_pairing(self, small_scenes):
        doc = _small_tune(small_scenes, variants=td.VARIANTS[:2])
        first, second = doc["configs"]
        assert (second["m"], second["n"], second["threshold"]) == (
            first["n"],
            first["m"],
            first["threshold"],
        )
        assert doc["procedure"]["variant"] in {"paired", "paired+seams"}
        assert doc["procedure"]["fitness"].startswith("paper:")
        assert doc["tuning_scenes"]["count"] == 4
        assert doc["tuning_scenes"]["shapes"] == ["rectangle", "staircase"]
        assert doc["fitness"] == pytest.approx(doc["scores"]["fitness"], abs=1e-9)
        assert set(doc["scores"]["by_noise_sigma"]) == {"0", "20"}
        assert "not used" in doc["information"]["note"]
        assert load_configs(doc)["configs"] == [Config(**c) for c in doc["configs"]]

    def test_paper_scores_are_the_papers_fitness(self, small_scenes):
        from benchmarks.metrics import cosine_similarity, pixel_scores
        from csm import combined_edges
        from csm.fitness import canny_reference

        configs = [Config(4, 8, 40.0), Config(8, 4, 40.0)]
        references = [canny_reference(s["image"]) for s in small_scenes]
        got = td.paper_scores(configs, small_scenes, references, seams=True)
        rows = []
        for s, ref in zip(small_scenes, references, strict=True):
            edges = combined_edges(s["image"], configs, seams=True)
            rows.append(
                0.7 * cosine_similarity(edges, s["image"]) + 0.3 * pixel_scores(edges, ref)["f1"]
            )
        assert got["fitness"] == pytest.approx(np.mean(rows), abs=1e-12)
        assert 0 <= got["density"] <= 1


class TestShippedPresets:
    def test_the_default_is_the_paper_ga_preset(self):
        assert DEFAULT_PRESET == "paper-ga"
        preset = load_preset(DEFAULT_PRESET)
        params = baselines.get("csm").params
        assert params["configs"] == [c.to_dict() for c in preset["configs"]]
        assert (params["seams"], params["threshold_mode"]) == (
            preset["seams"],
            preset["threshold_mode"],
        )

    def test_the_default_is_the_rule_applied_to_its_recorded_candidates(self):
        doc = _preset_document(DEFAULT_PRESET)
        assert doc["procedure"]["fitness"] == td.PAPER_FITNESS
        assert doc["procedure"]["ground_truth"] == "not used for the choice"
        assert min(doc["tuning_scenes"]["seeds"]) >= td.MIN_SEED
        chosen = td.choose(doc["candidates"])
        assert chosen["variant"] == doc["procedure"]["variant"]
        assert (chosen["configs"], chosen["seams"]) == (doc["configs"], doc["seams"])
        assert chosen["fitness"] == doc["fitness"]

    def test_the_default_reproduces_its_paper_fitness(self):
        from csm.fitness import canny_reference

        doc = _preset_document(DEFAULT_PRESET)
        assert doc["fitness"] == pytest.approx(
            np.mean([r["fitness"] for r in doc["scores"]["per_scene"]]), abs=1e-12
        )
        # Every shape once, at the first seed and a noisy level: the recorded rows.
        seed, sigma = (
            doc["tuning_scenes"]["seeds"][0],
            doc["tuning_scenes"]["degradation"]["levels"][-1],
        )
        want = [r for r in doc["scores"]["per_scene"] if (r["seed"], r["sigma"]) == (seed, sigma)]
        scenes = td.tuning_scenes(
            shapes=[r["shape"] for r in want],
            seeds=(seed,),
            noise=(sigma,),
            size=tuple(doc["tuning_scenes"]["size"]),
        )
        references = [canny_reference(s["image"]) for s in scenes]
        got = td.paper_scores(doc["configs"], scenes, references, seams=doc["seams"])["per_scene"]
        assert [r["shape"] for r in got] == list(doc["tuning_scenes"]["shapes"])
        for mine, recorded in zip(got, want, strict=True):
            assert mine["fitness"] == pytest.approx(recorded["fitness"], abs=1e-9), mine["shape"]

    def test_the_truth_tuned_preset_is_kept_and_labelled(self):
        assert {"paper-ga", "truth-f1"} <= set(preset_names())
        doc = _preset_document("truth-f1")
        assert doc["label"] == "tuned on ground truth: for the tuned protocol only"
        assert doc["procedure"]["fitness"].startswith("truth")
        assert load_preset("truth-f1")["configs"] != load_preset(DEFAULT_PRESET)["configs"]

    def test_the_retired_name_says_what_to_use(self):
        with pytest.raises(
            ValueError, match="'rational': no longer shipped.*'truth-f1'.*'paper-ga'"
        ):
            baselines.get("csm", preset="rational")
