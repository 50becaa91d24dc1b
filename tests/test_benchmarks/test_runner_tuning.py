"""The tuned protocol: one rule and one budget for every method, per scene group and condition."""

from __future__ import annotations

import json
import textwrap

import pandas as pd
import pytest

import baselines
from bench_common.results import read_results
from benchmarks import metrics
from benchmarks.running.cases import Case, render_case
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import choose_settings, run_profile

BUDGET = 5
PROFILE = textwrap.dedent(
    f"""
    name = "tuning-small"
    size = [48, 48]
    seeds = [0]
    tuning_seeds = [100, 101]
    tune_budget = {BUDGET}

    [[methods]]
    name = "csm"
    params = {{ configs = [[2, 3, 120.0], [3, 2, 120.0]] }}
    tune = true

    [[methods]]
    name = "sobel"
    tune = true

    [[methods]]
    name = "canny"
    tune = true

    [[scenes]]
    group = "shapes"
    shapes = ["rectangle"]
    degradations = {{ gaussian_noise = [0, 30], blur = [0, 1.5] }}
    tune = true

    [[scenes]]
    group = "navigation"
    shapes = ["staircase"]
    degradations = {{ gaussian_noise = [0, 30] }}
    tune = true
    """
)
CASE_KEYS = ["group", "shape", "sweep", "sweep_value", "degradation", "level", "seed"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    path = tmp_path_factory.mktemp("profile") / "p.toml"
    path.write_text(PROFILE)
    profile = load_profile(path)
    with LocalExecutor(workers=1) as executor:
        result = run_profile(
            profile,
            tmp_path_factory.mktemp("out"),
            executor=executor,
            progress=False,
            save_maps=False,
        )
    return profile, result


def _tuning_table(scores: dict[tuple, list[float]]) -> pd.DataFrame:
    """Rows of tuning.csv for (label, group, degradation, level, seed) -> one F1 per setting."""
    rows = []
    for (label, group, degradation, level, seed), f1s in scores.items():
        for index, f1 in enumerate(f1s):
            rows.append(
                {
                    "protocol": "tuned",
                    "group": group,
                    "shape": "rectangle",
                    "sweep": "none",
                    "sweep_value": 0.0,
                    "degradation": degradation,
                    "level": level,
                    "seed": seed,
                    "method": label,
                    "label": label,
                    "setting": index,
                    "params": json.dumps({"t": index}),
                    "tol_precision": f1,
                    "tol_recall": f1,
                    "tol_f1": f1,
                }
            )
    return pd.DataFrame(rows)


class TestChooser:
    SCORES = {
        # shapes, clean: setting 2 has the best mean (0.7 against 0.6 and 0.45).
        ("a", "shapes", "none", 0.0, 100): [0.6, 0.5, 0.9],
        ("a", "shapes", "none", 0.0, 101): [0.6, 0.4, 0.5],
        # shapes, noise 20: settings 1 and 2 tie at 0.6; the first of them wins.
        ("a", "shapes", "gaussian_noise", 20.0, 100): [0.1, 0.7, 0.5],
        ("a", "shapes", "gaussian_noise", 20.0, 101): [0.1, 0.5, 0.7],
        # navigation, clean: a three-way tie goes to setting 0, the method's own.
        ("a", "navigation", "none", 0.0, 100): [0.3, 0.3, 0.3],
        ("a", "navigation", "none", 0.0, 101): [0.2, 0.2, 0.2],
    }

    def test_per_group_and_condition_ties_to_the_first(self):
        chosen = choose_settings(_tuning_table(self.SCORES), 3)
        assert chosen == {
            "a": {
                "budget": 3,
                "chosen": [
                    {
                        "group": group,
                        "degradation": degradation,
                        "level": level,
                        "setting": setting,
                        "params": {"t": setting},
                        "mean_tol_f1": pytest.approx(mean),
                        "own_tol_f1": pytest.approx(own),
                        "cases": 2,
                    }
                    for group, degradation, level, setting, mean, own in [
                        ("shapes", "none", 0.0, 2, 0.7, 0.6),
                        ("shapes", "gaussian_noise", 20.0, 1, 0.6, 0.1),
                        ("navigation", "none", 0.0, 0, 0.25, 0.25),
                    ]
                ],
            }
        }

    def test_level_zero_of_any_degradation_is_the_clean_condition(self):
        scores = {
            ("a", "shapes", "blur", 0.0, 100): [0.1, 0.9],
            ("a", "shapes", "none", 0.0, 101): [0.5, 0.3],
        }
        (record,) = choose_settings(_tuning_table(scores), 2)["a"]["chosen"]
        assert (record["degradation"], record["level"], record["setting"]) == ("none", 0.0, 1)
        assert record["mean_tol_f1"] == pytest.approx(0.6)

    def test_methods_tuned_on_other_cases_are_refused(self):
        scores = dict(self.SCORES)
        scores |= {("b", *key[1:]): f1s for key, f1s in self.SCORES.items() if key[-1] == 100}
        with pytest.raises(ValueError, match="'b' was tuned on other cases than 'a'"):
            choose_settings(_tuning_table(scores), 3)

    def test_a_case_without_every_setting_is_refused(self):
        table = _tuning_table(self.SCORES)
        with pytest.raises(ValueError, match="Every case of 'a' should have 3 distinct settings"):
            choose_settings(table.iloc[1:], 3)

    def test_a_table_without_the_own_setting_is_refused(self):
        # Settings 1 to 3: as many per case, but none is the method's own (0).
        table = _tuning_table(self.SCORES)
        table["setting"] += 1
        with pytest.raises(
            ValueError, match=r"The settings of 'a' should be 0 \(its own\) to 2\. Got: \[1, 2, 3\]"
        ):
            choose_settings(table, 3)

    @pytest.mark.parametrize("budget", ["3", 3.0, 0, True, None])
    def test_the_budget_is_an_integer(self, budget):
        with pytest.raises(
            ValueError, match=rf"^Invalid budget\. Should be an integer >= 1\. Got: {budget!r}$"
        ):
            choose_settings(_tuning_table(self.SCORES), budget)

    def test_an_empty_or_incomplete_table_is_refused(self):
        with pytest.raises(ValueError, match=r"^Invalid tuning table\. Should have rows\."):
            choose_settings(pd.DataFrame(), 3)
        with pytest.raises(ValueError, match=r"^Invalid tuning table\. Should have rows\."):
            choose_settings(_tuning_table(self.SCORES).iloc[:0], 3)
        table = _tuning_table(self.SCORES).drop(columns=["degradation", "tol_f1"])
        with pytest.raises(
            ValueError,
            match=r"^Invalid tuning table\. Should have the columns degradation, tol_f1\. "
            r"Got the columns: protocol, group, ",
        ):
            choose_settings(table, 3)


class TestSmallRun:
    def test_every_method_is_tuned_on_the_same_cases_with_the_same_budget(self, run):
        profile, result = run
        tuning = result.tuning
        cases = {}
        for label, frame in tuning.groupby("label"):
            per_case = frame.groupby(CASE_KEYS)["setting"].apply(sorted)
            assert all(s == list(range(BUDGET)) for s in per_case)
            cases[label] = set(per_case.index)
        assert set(cases) == {"csm", "sobel", "canny"}
        assert cases["csm"] == cases["sobel"] == cases["canny"]
        # Each clean scene once (not once per degradation), every noisy level on its own,
        # the navigation group too: 2 seeds x (rectangle x 3 + staircase x 2) conditions.
        assert len(cases["csm"]) == 2 * (3 + 2)
        assert result.metadata["tuning"] == {
            "budget": BUDGET,
            "seeds": [100, 101],
            "groups": ["shapes", "navigation"],
            "methods": ["csm", "sobel", "canny"],
            "rule": result.metadata["tuning"]["rule"],
        }

    def test_the_params_column_is_the_detectors_tuning_space(self, run):
        profile, result = run
        for spec in profile.methods:
            space = baselines.get(spec.name, **spec.params).tune_space(BUDGET)
            rows = result.tuning[result.tuning["label"] == spec.label]
            for index, text in zip(rows["setting"], rows["params"]):
                assert json.loads(text) == json.loads(json.dumps(space[index]))

    def test_tuned_rows_use_their_own_conditions_setting(self, run):
        profile, result = run
        table = result.table
        tuned = table[table["protocol"] == "tuned"]
        differs = 0
        for spec in profile.methods:
            space = baselines.get(spec.name, **spec.params).tune_space(BUDGET)
            chosen = {
                (r["group"], r["degradation"], r["level"]): r["setting"]
                for r in result.metadata["tuned"][spec.label]["chosen"]
            }
            assert {g for g, _, _ in chosen} == {"shapes", "navigation"}
            differs += (
                chosen["navigation", "gaussian_noise", 30.0] != chosen["navigation", "none", 0.0]
            )
            rows = tuned[(tuned["label"] == spec.label) & (tuned["level"] == 30)]
            assert len(rows) == 2  # the noisy rectangle and staircase of the one seed
            for row in rows.itertuples():
                setting = space[chosen[row.group, "gaussian_noise", 30.0]]
                case = Case(
                    group=row.group,
                    shape=row.shape,
                    seed=row.seed,
                    degradation=row.degradation,
                    level=row.level,
                    size=profile.size,
                )
                scene, image = render_case(case)
                edges = baselines.get(spec.name, **{**spec.params, **setting}).detect(image)
                scores = metrics.boundary_scores(edges, scene.contour, max_dist=profile.max_dist)
                assert row.tol_f1 == pytest.approx(scores["f1"], abs=1e-12)
        assert differs  # the noisy condition is not tuned like the clean one

    def test_the_own_setting_is_the_default_and_tuned_is_never_worse_there(self, run):
        profile, result = run
        tuning = result.tuning
        for spec in profile.methods:
            own = tuning[(tuning["label"] == spec.label) & (tuning["setting"] == 0)].iloc[0]
            case = Case(
                group=own["group"],
                shape=own["shape"],
                seed=int(own["seed"]),
                degradation=own["degradation"],
                level=float(own["level"]),
                size=profile.size,
            )
            scene, image = render_case(case)
            edges = baselines.get(spec.name, **spec.params).detect(image)
            scores = metrics.boundary_scores(edges, scene.contour, max_dist=profile.max_dist)
            assert own["tol_f1"] == pytest.approx(scores["f1"], abs=1e-12)
            for record in result.metadata["tuned"][spec.label]["chosen"]:
                assert record["mean_tol_f1"] >= record["own_tol_f1"]

    def test_what_is_on_disk_reads_back(self, run):
        _, result = run
        table, tuning, metadata = read_results(result.out)
        assert metadata["tuned"] == json.loads(json.dumps(result.metadata["tuned"]))
        pd.testing.assert_frame_equal(tuning, result.tuning, check_dtype=False)

    def test_metadata_records_each_metrics_direction_unit_and_bounds(self, run):
        """What a report needs of a column, taken from the registry when the run wrote it."""
        _, result = run
        _, _, metadata = read_results(result.out)
        columns = [c for c in result.table.columns if c in metrics.METRICS]
        assert columns and set(metadata["metrics"]) == set(columns)
        assert (metadata["time_s"]["unit"], metadata["time_s"]["bounds"]) == ("s", None)
        for name in columns:
            record = metadata["metrics"][name]
            metric = metrics.get_metric(name)
            bounds = None if metric.bounds is None else list(metric.bounds)
            assert (record["higher_is_better"], record["unit"], record["bounds"]) == (
                metric.higher_is_better,
                metric.unit,
                bounds,
            )

    @pytest.mark.parametrize("name", ["tuning.csv", "results.csv"])
    def test_a_missing_table_is_named_with_how_to_rewrite_it(self, run, tmp_path, name):
        _, result = run
        copy = tmp_path / "copy"
        copy.mkdir()
        for kept in ("results.csv", "tuning.csv", "metadata.json"):
            if kept != name:
                (copy / kept).write_bytes((result.out / kept).read_bytes())
        with pytest.raises(ValueError) as info:
            read_results(copy)
        assert str(info.value) == (
            f"Invalid results directory {str(copy)!r}: {name} is missing "
            f"({str(copy / name)!r}); rerun `csm-bench run` into this directory (with the "
            "same profile) to rewrite it from its cache"
        )


class TestNavigationSection:
    """reports.sections.navigation on the small run: defaults beside tuned, from the files alone."""

    class Context:
        def __init__(self, out):
            self.table, self.tuning, self.metadata = read_results(out)
            self.tables = {}

        def add_table(self, name, numbers, display, caption):
            from reports.document import Table

            self.tables[name] = (numbers, display)
            return Table(display, caption, csv=f"tables/{name}.csv")

    def test_defaults_and_tuned_per_condition(self, run):
        from reports.document import render_markdown
        from reports.sections.navigation import navigation_tuned

        _, result = run
        ctx = self.Context(result.out)
        markdown = render_markdown(navigation_tuned(ctx))
        numbers, display = ctx.tables["navigation_tuned"]
        assert len(numbers) == 3 * 2  # 3 methods x (clean, noise 30) on the staircase
        table = result.table[result.table["group"] == "navigation"]
        for row in numbers.itertuples():
            rows = table[(table["label"] == row.label) & (table["level"] == row.level)]
            for protocol in ("default", "tuned"):
                mean = rows.loc[rows["protocol"] == protocol, "tol_f1"].mean()
                assert getattr(row, protocol) == pytest.approx(mean)
            (record,) = [
                r
                for r in result.metadata["tuned"][row.label]["chosen"]
                if r["group"] == "navigation" and r["level"] == row.level
            ]
            assert json.loads(row.setting) == record["params"]
            assert row.tuning_f1 == pytest.approx(record["mean_tol_f1"])
        assert set(display["condition"]) == {"clean", "gaussian_noise 30"}
        assert "staircase, clean: best at defaults" in markdown


class TestBudgetKey:
    def _load(self, tmp_path, line):
        path = tmp_path / "p.toml"
        path.write_text(PROFILE.replace(f"tune_budget = {BUDGET}", line))
        return load_profile(path), str(path)

    def test_default_and_recorded(self, tmp_path):
        profile, _ = self._load(tmp_path, "")
        assert profile.tune_budget == 24 and profile.to_dict()["tune_budget"] == 24

    @pytest.mark.parametrize(
        ("params", "maximum"),
        [('{ thresholds = "median" }', 951), ('{ thresholds = "median", sigma = 0.3333 }', 952)],
    )
    def test_a_budget_beyond_a_methods_space_names_the_method_and_its_maximum(
        self, tmp_path, params, maximum
    ):
        path = tmp_path / "p.toml"
        text = PROFILE.replace(f"tune_budget = {BUDGET}", f"tune_budget = {maximum + 1}")
        path.write_text(text.replace('name = "canny"', f'name = "canny"\nparams = {params}'))
        with pytest.raises(ValueError) as info:
            load_profile(path)
        assert str(info.value).startswith(
            f"Invalid profile {path}: 'tune_budget' should be at most {maximum} for methods[2] "
            f"(method 'canny', params {{'thresholds': 'median'"
        )
        assert str(info.value).endswith(f"distinct settings. Got: {maximum + 1}")
        path.write_text(
            text.replace(f"= {maximum + 1}", f"= {maximum}").replace(
                'name = "canny"', f'name = "canny"\nparams = {params}'
            )
        )
        assert load_profile(path).tune_budget == maximum  # the maximum itself is allowed

    @pytest.mark.parametrize("value", ["0", "1001", "2.5", "true", '"24"'])
    def test_invalid(self, tmp_path, value):
        with pytest.raises(ValueError) as info:
            self._load(tmp_path, f"tune_budget = {value}")
        assert "'tune_budget' should be an integer in [1, 1000]. Got: " in str(info.value)


class TestTuneFlags:
    """A tuned method needs a tuned scene group and the reverse: else nothing is tuned."""

    def _load(self, tmp_path, text):
        path = tmp_path / "p.toml"
        path.write_text(text)
        return load_profile(path), str(path)

    def test_methods_tuned_without_a_tuned_group_are_refused(self, tmp_path):
        head, scenes = PROFILE.split("[[scenes]]", 1)
        text = head + "[[scenes]]" + scenes.replace("tune = true", "")
        with pytest.raises(ValueError) as info:
            self._load(tmp_path, text)
        assert str(info.value) == (
            f"Invalid profile {tmp_path / 'p.toml'}: 'tune' is true in methods[0], methods[1], "
            "methods[2], but no scene group ([[scenes]]) has 'tune' true: the tuned protocol "
            "would run nothing. Set 'tune = true' on a scene group too, or remove it from "
            "methods[0], methods[1], methods[2]"
        )

    def test_groups_tuned_without_a_tuned_method_are_refused(self, tmp_path):
        head, scenes = PROFILE.split("[[scenes]]", 1)
        text = head.replace("tune = true", "") + "[[scenes]]" + scenes
        with pytest.raises(ValueError) as info:
            self._load(tmp_path, text)
        assert str(info.value).startswith(
            f"Invalid profile {tmp_path / 'p.toml'}: 'tune' is true in scenes[0], scenes[1], but "
            "no method ([[methods]]) has 'tune' true"
        )

    def test_no_tuning_at_all_and_the_shipped_profiles_load(self, tmp_path):
        profile, _ = self._load(tmp_path, PROFILE.replace("tune = true", ""))
        assert not any(m.tune for m in profile.methods)
        for name in ("quick", "full", "wearable"):
            shipped = load_profile(name)
            assert any(m.tune for m in shipped.methods) == any(g.tune for g in shipped.scenes)
