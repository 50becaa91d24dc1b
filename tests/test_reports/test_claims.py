"""Tests of the claims checklist (reports/claims/) on hand-built results tables."""

from __future__ import annotations

import pandas as pd
import pytest

from reports.claims import CLAIMS, KINDS, VERDICTS, VIEWS, Check, Claim, evaluate_claims, tally
from reports.claims import checks as C
from reports.claims import ga as G

METRICS = ("precision", "recall", "f1", "tol_precision", "tol_recall", "tol_f1", "cosine",
           "cosine_excess", "jaccard", "iou")  # fmt: skip


def _rows(group, shape, scores, *, protocol="default", seeds=(0, 1), sweep="none",
          sweep_value=0.0, degradation="none", level=0.0):  # fmt: skip
    """One row per (method, seed); ``scores`` maps a method to a score or to a dict of them.

    A bare score fills every metric; a dict fills its metrics and leaves the rest at 0.5.
    """
    out = []
    for method, value in scores.items():
        values = value if isinstance(value, dict) else dict.fromkeys(METRICS, value)
        for seed in seeds:
            out.append(
                {
                    "protocol": protocol,
                    "group": group,
                    "shape": shape,
                    "sweep": sweep,
                    "sweep_value": sweep_value,
                    "degradation": degradation,
                    "level": level,
                    "seed": seed,
                    "method": method,
                    "label": method,
                    **dict.fromkeys(METRICS, 0.5),
                    **values,
                    "time_s": 0.01,
                }  # fmt: skip
            )
    return out


def _table(*parts) -> pd.DataFrame:
    return pd.DataFrame([row for part in parts for row in part])


def _shapes(scores, **kw):
    return [row for shape in ("rectangle", "triangle", "circle")
            for row in _rows("shapes", shape, scores, **kw)]  # fmt: skip


def _navigation(scores, **kw):
    return [
        row for shape in ("staircase", "door") for row in _rows("navigation", shape, scores, **kw)
    ]


def _rotated(scores, **kw):
    return _rows("orientation", "rectangle", scores, sweep="rotation", sweep_value=45.0, **kw)


class TestAccuracyBand:
    def test_within_the_band(self):
        table = _table(_shapes({"csm": 0.52, "sobel": 0.7, "canny": 0.5, "hed": 0.4}))
        check = C.comparable_accuracy(table, view="default")
        assert check.passed is True
        assert "median of the others 0.5" in check.numbers and "+0.020" in check.numbers

    def test_only_the_papers_methods_compete(self):
        # hed-int8, a quantised copy of HED, would pull the median up to 0.6.
        table = _table(_shapes({"csm": 0.5, "sobel": 0.4, "hed": 0.6, "hed-int8": 0.9}))
        check = C.comparable_accuracy(table, view="default")
        assert check.passed is True and "median of the others 0.5" in check.numbers
        assert "hed-int8" not in C.no_single_best(table, view="default").numbers

    def test_outside_the_band_either_way(self):
        for csm in (0.3, 0.7):
            table = _table(_shapes({"csm": csm, "sobel": 0.7, "canny": 0.5, "hed": 0.4}))
            assert C.comparable_accuracy(table, view="default").passed is False


class TestHorizontalVertical:
    def test_better_rank_on_navigation(self):
        table = _table(
            _navigation({"csm": 0.8, "sobel": 0.7, "canny": 0.6}),
            _rotated({"csm": 0.5, "sobel": 0.7, "canny": 0.6}),
        )
        check = C.horizontal_vertical(table, view="default")
        assert check.passed is True
        assert "staircase/door: CSM rank 1 of 3" in check.numbers
        assert "rotated: CSM rank 3 of 3" in check.numbers

    def test_last_on_both_is_not_an_advantage(self):
        # CSM less far behind on staircase/door, but last on both
        table = _table(
            _navigation({"csm": 0.6, "sobel": 0.7, "canny": 0.65}),
            _rotated({"csm": 0.1, "sobel": 0.7, "canny": 0.65}),
        )
        assert C.horizontal_vertical(table, view="default").passed is False

    def test_better_rank_while_behind_is_not_an_advantage(self):
        # Second on staircase/door, last at 45 deg: relatively better, still behind Sobel.
        table = _table(
            _navigation({"csm": 0.7, "sobel": 0.8, "canny": 0.6}),
            _rotated({"csm": 0.1, "sobel": 0.8, "canny": 0.6}),
        )
        check = C.horizontal_vertical(table, view="default")
        assert check.passed is False and "staircase/door: CSM rank 2 of 3" in check.numbers

    def test_first_on_both_decided_by_the_lead(self):
        nav = _navigation({"csm": 0.9, "sobel": 0.7})
        lead = _table(nav, _rotated({"csm": 0.75, "sobel": 0.7}))
        assert C.horizontal_vertical(lead, view="default").passed is True
        larger_when_rotated = _table(nav, _rotated({"csm": 0.99, "sobel": 0.7}))
        assert C.horizontal_vertical(larger_when_rotated, view="default").passed is False

    def test_compared_among_methods_not_with_itself(self):
        # CSM better on navigation than rotated in absolute terms, yet behind everyone
        table = _table(
            _navigation({"csm": 0.8, "sobel": 0.9}), _rotated({"csm": 0.2, "sobel": 0.3})
        )
        assert C.horizontal_vertical(table, view="default").passed is False

    def test_ranked_among_the_methods_of_both(self):
        # SM ran on staircase/door only: it does not push CSM down there
        table = _table(
            _navigation({"csm": 0.8, "sobel": 0.7, "sm": 0.9}),
            _rotated({"csm": 0.5, "sobel": 0.7}),
        )
        check = C.horizontal_vertical(table, view="default")
        assert check.passed is True and "CSM rank 1 of 2" in check.numbers

    def test_tuned_view_reads_tuned_rows(self):
        table = _table(
            _navigation({"csm": 0.8, "sobel": 0.7}, protocol="tuned"),
            _rotated({"csm": 0.5, "sobel": 0.7}, protocol="tuned"),
        )
        assert C.horizontal_vertical(table, view="tuned").passed is True
        assert C.horizontal_vertical(table, view="default").passed is None


class TestCosine:
    def test_highest_with_the_chance_level_beside(self):
        # CSM has the highest cosine only because its map is dense: above chance it is last
        table = _table(
            _rows("navigation", "staircase", {
                "csm": {"cosine": 0.4, "cosine_excess": 0.01},
                "sobel": {"cosine": 0.3, "cosine_excess": 0.2},
            })
        )  # fmt: skip
        check = C.highest_cosine_steps(table, view="default")
        assert check.passed is True
        assert "as many pixels at random: csm 0.39, sobel 0.1" in check.numbers
        assert "highest above chance: sobel" in check.numbers

    def test_not_highest(self):
        table = _table(_rows("navigation", "staircase", {"csm": 0.2, "sobel": 0.3}))
        assert C.highest_cosine_steps(table, view="paper").passed is False

    def test_only_the_staircase_counts(self):
        table = _table(_rows("navigation", "door", {"csm": 0.9, "sobel": 0.3}))
        assert C.highest_cosine_steps(table, view="default").passed is None

    def test_cross_jaccard(self):
        def cross(values):
            return {f"cross_jaccard_{k}": v for k, v in values.items()}

        scores = {
            "csm": {"f1": 0.5, **cross({"sobel": 0.6, "canny": 0.3})},
            "sobel": {"f1": 0.5, **cross({"csm": 0.6, "canny": 0.4})},
            "canny": {"f1": 0.5, **cross({"csm": 0.3, "sobel": 0.4})},
        }
        table = _table(_rows("navigation", "staircase", scores))
        check = C.cross_jaccard_csm_sobel(table, view="default")
        assert check.passed is True and "csm-sobel 0.6" in check.numbers
        table["cross_jaccard_canny"] = table["cross_jaccard_canny"].where(
            table["method"] != "sobel", 0.9
        )
        assert C.cross_jaccard_csm_sobel(table, view="default").passed is False
        plain = table.drop(columns=[c for c in table if c.startswith("cross_jaccard_")])
        assert C.cross_jaccard_csm_sobel(plain, view="default").passed is None


class TestSubmatrixMethod:
    def test_csm_improves_on_sm(self):
        good = _table(_shapes({"csm": 0.8, "sm": 0.6}), _navigation({"csm": 0.8, "sm": 0.7}))
        assert C.csm_improves_on_sm(good, view="default").passed is True
        close = _table(_shapes({"csm": 0.8, "sm": 0.78}), _navigation({"csm": 0.8, "sm": 0.7}))
        check = C.csm_improves_on_sm(close, view="default")
        assert check.passed is False and "on 2 of 5 clean scenes" in check.numbers

    def test_sm_fails_complex_shapes(self):
        assert C.sm_fails_complex(_table(_shapes({"csm": 0.8, "sm": 0.5})), view="paper").passed
        fair = _table(_shapes({"csm": 0.8, "sm": 0.79}))
        assert C.sm_fails_complex(fair, view="paper").passed is False

    def test_sm_filters_clutter_at_the_strongest_noise(self):
        table = _table(
            _navigation({"sm": 0.5, "sobel": 0.9, "canny": 0.9}, degradation="gaussian_noise",
                        level=10.0),
            _navigation({"sm": 0.8, "sobel": 0.4, "canny": 0.3}, degradation="gaussian_noise",
                        level=40.0),
        )  # fmt: skip
        check = C.sm_filters_clutter(table, view="default")
        assert check.passed is True and "sigma 40" in check.numbers
        table.loc[table["method"] == "canny", "tol_precision"] = 0.95
        assert C.sm_filters_clutter(table, view="default").passed is False

    def test_without_sm_no_data(self):
        table = _table(_shapes({"csm": 0.8, "sobel": 0.5}), _navigation({"csm": 0.8}))
        for check in (C.csm_improves_on_sm, C.sm_fails_complex, C.sm_filters_clutter):
            result = check(table, view="default")
            assert result.passed is None and result.numbers.startswith("no data")


class TestConditions:
    def test_blur_defeats_the_three_methods(self):
        clean = _shapes({"csm": 0.9, "sobel": 0.9, "canny": 0.9})
        mild = _shapes({"csm": 0.7, "sobel": 0.8, "canny": 0.8}, degradation="blur", level=1.0)
        strong = {"csm": 0.2, "sobel": 0.4, "canny": 0.3}
        blurred = _shapes(strong, degradation="blur", level=3.0)
        check = C.blur_defeats_all(_table(clean, mild, blurred), view="default")
        assert check.passed is True
        assert check.numbers.startswith("blur 3: csm 0.2, sobel 0.4, canny 0.3")
        # HED is not one of the paper's three (Figures 5 and 6): it does not decide.
        hed = _shapes({"hed": 0.85}, degradation="blur", level=3.0)
        assert C.blur_defeats_all(_table(clean, blurred, hed), view="default").passed is True
        canny = _shapes({**strong, "canny": 0.85}, degradation="blur", level=3.0)
        assert C.blur_defeats_all(_table(clean, canny), view="default").passed is False
        without_canny = _shapes({"csm": 0.2, "sobel": 0.4}, degradation="blur", level=3.0)
        assert C.blur_defeats_all(_table(clean, without_canny), view="default").passed is None
        assert C.blur_defeats_all(_table(clean), view="default").passed is None

    def test_large_gradients_reads_the_known_methods(self):
        known = {"hed": 0.85, "sobel": 0.9, "canny": 0.82}
        check = C.large_gradients_effective(_table(_shapes({**known, "csm": 0.3})), view="default")
        assert check.passed is True and "csm 0.3" in check.numbers  # beside, not tested
        low = _table(_shapes({**known, "hed": 0.6}))
        assert C.large_gradients_effective(low, view="default").passed is False
        no_hed = _table(_shapes({"csm": 0.9, "sobel": 0.9, "canny": 0.9}))
        assert C.large_gradients_effective(no_hed, view="default").passed is None

    def test_no_single_best_and_csm_sometimes_best(self):
        table = _table(
            _shapes({"csm": 0.6, "sobel": 0.9}),
            _navigation({"csm": 0.9, "sobel": 0.6}),
        )
        assert C.no_single_best(table, view="default").passed is True
        check = C.csm_sometimes_best(table, view="default")
        assert check.passed is True and "2 of 5" in check.numbers
        sobel_everywhere = _table(
            _shapes({"csm": 0.6, "sobel": 0.9}), _navigation({"csm": 0.6, "sobel": 0.6})
        )
        assert C.no_single_best(sobel_everywhere, view="default").passed is False
        # a tie is no win
        assert C.csm_sometimes_best(sobel_everywhere, view="default").passed is False

    def test_a_method_is_judged_where_it_ran(self):
        # SM ran on the shapes only and lost there; Sobel is best wherever it ran
        table = _table(
            _shapes({"csm": 0.6, "sobel": 0.9, "sm": 0.5}), _navigation({"csm": 0.6, "sobel": 0.7})
        )
        check = C.no_single_best(table, view="default")
        assert check.passed is False and "sobel 1, csm 0, sm 0" in check.numbers
        assert C.csm_sometimes_best(table, view="default").passed is False

    def test_degraded_conditions_count(self):
        table = _table(
            _shapes({"csm": 0.6, "sobel": 0.9}),
            _shapes({"csm": 0.5, "sobel": 0.1}, degradation="gaussian_noise", level=40.0),
        )
        assert C.csm_sometimes_best(table, view="paper").passed is True


class TestStairsReliable:
    def test_relative_to_the_one_sided_cap(self):
        # 0.8 x 0.62: a thin detector finds at most 0.62 of the two-sided truth.
        ok = _table(_rows("navigation", "staircase", {"csm": 0.5, "sobel": 0.6}))
        check = C.stairs_reliable(ok, view="default")
        assert check.passed is True and "bar 0.496" in check.numbers
        low = _table(_rows("navigation", "staircase", {"csm": 0.49, "sobel": 0.6}))
        assert C.stairs_reliable(low, view="default").passed is False
        assert C.stairs_reliable(_table(_shapes({"csm": 0.9})), view="default").passed is None


class TestSmOnStairs:
    def test_sm_similar_on_stairs(self):
        table = _table(_rows("navigation", "staircase", {"sm": 0.62, "sobel": 0.7, "canny": 0.6}))
        check = C.sm_similar_on_stairs(table, view="default")
        assert check.passed is True and "mean of Sobel and Canny 0.65" in check.numbers
        far = _table(_rows("navigation", "staircase", {"sm": 0.4, "sobel": 0.7, "canny": 0.6}))
        assert C.sm_similar_on_stairs(far, view="default").passed is False
        no_sm = _table(_rows("navigation", "staircase", {"sobel": 0.7, "canny": 0.6}))
        assert C.sm_similar_on_stairs(no_sm, view="default").passed is None


class TestTuning:
    def test_adjustable_advantage(self):
        default = _shapes({"csm": 0.5, "sobel": 0.7})
        table = _table(default, _shapes({"csm": 0.8, "sobel": 0.75}, protocol="tuned"))
        check = C.adjustable_advantage(table)
        assert check.passed is True and "csm 0.3, sobel 0.05" in check.numbers
        assert "over 6 cases" in check.numbers  # 3 shapes x 2 seeds
        # Degraded conditions count as much as clean ones: a larger gain for Sobel under
        # noise turns the verdict.
        noisy = {"degradation": "gaussian_noise", "level": 20.0}
        both = _table(
            default,
            _shapes({"csm": 0.8, "sobel": 0.75}, protocol="tuned"),
            _shapes({"csm": 0.4, "sobel": 0.1}, **noisy),
            _shapes({"csm": 0.5, "sobel": 0.9}, protocol="tuned", **noisy),
        )
        check = C.adjustable_advantage(both)
        assert check.passed is False and "over 12 cases" in check.numbers
        table = _table(default, _shapes({"csm": 0.6, "sobel": 0.9}, protocol="tuned"))
        assert C.adjustable_advantage(table).passed is False
        assert C.adjustable_advantage(_table(default)).passed is None

    def test_preadjusted_high(self):
        assert C.preadjusted_high(_table(_navigation({"csm": 0.85}, protocol="tuned"))).passed
        low = _table(_navigation({"csm": 0.85}, protocol="tuned"))
        # The bar is 0.8 of a thin detector's ceiling: 0.8 x 0.8166 = 0.653 on the door.
        low.loc[low["shape"] == "door", "tol_f1"] = 0.66
        check = C.preadjusted_high(low)
        assert check.passed is True and "door 0.653" in check.numbers
        low.loc[low["shape"] == "door", "tol_f1"] = 0.64
        assert C.preadjusted_high(low).passed is False
        assert C.preadjusted_high(_table(_navigation({"csm": 0.85}))).passed is None


def _ga_records(best, *, optimizer="ga", fitness="paper"):
    return [
        {"optimizer": optimizer, "fitness": fitness, "evaluations": 20 * (g + 1), "best": b}
        for g, b in enumerate(best)
    ]


class TestGeneticAlgorithm:
    def test_converges_within_30_to_50(self):
        best = [min(0.5, 0.1 + 0.01 * g) for g in range(61)]  # reaches 0.5 at generation 40
        check = G.ga_converges({"records": _ga_records(best)})
        assert check.passed is True and "generation 40 of 60" in check.numbers
        assert check.numbers.endswith("last gain at generation 40")

    def test_converges_too_fast(self):
        best = [min(0.5, 0.4 + 0.01 * g) for g in range(61)]  # at 0.5 from generation 10
        assert G.ga_converges({"records": _ga_records(best)}).passed is False

    def test_still_improving(self):
        rising = [0.1 + 0.01 * g for g in range(21)]
        assert G.ga_converges({"records": _ga_records(rising)}).passed is None  # too short
        rising = [0.1 + 0.01 * g for g in range(71)]
        check = G.ga_converges({"records": _ga_records(rising)})
        assert check.passed is False and "still improving after generation 50" in check.numbers

    def test_other_optimizers_are_ignored(self):
        records = _ga_records([0.5] * 61)
        records += _ga_records([0.6, 0.9], optimizer="de")
        records += _ga_records([0.6, 0.9], fitness="truth")
        assert "generation 0 of 60" in G.ga_converges({"records": records}).numbers

    def test_final_values(self):
        ga = {"elapsed_s": 120.0, "evaluations": 1000, "cosine": 0.4, "default_cosine": 0.5,
              "initial_cosine": 0.3, "scores": {"reference": {"precision": 0.2, "recall": 0.9, "f1": 0.3},
                         "truth": {"precision": 0.9, "recall": 0.9, "f1": 0.9}}}  # fmt: skip
        data = {"records": [], "final": {"paper": {"ga": ga}, "truth": {"ga": {}}}}
        assert G.ga_recall_high_f1_low(data).passed is True
        assert G.ga_takes_minutes(data).passed is True
        # Compared with where the search started, not with the default setting.
        check = G.ga_closer_to_image(data)
        assert check.passed is True
        assert check.numbers == (
            "cosine at the optimum 0.4, at the start 0.3, of CSM's default setting 0.5"
        )
        assert G.ga_closer_to_image({**data, "final": {"paper": {"ga": {
            **ga, "initial_cosine": None}}}}).passed is None  # fmt: skip
        ga |= {"elapsed_s": 2.5, "cosine": 0.2}
        ga["scores"]["reference"]["f1"] = 0.6
        assert G.ga_recall_high_f1_low(data).passed is False
        check = G.ga_takes_minutes(data)
        assert check.passed is False and "ours: 2.5 s for 1000" in check.numbers
        assert G.ga_closer_to_image(data).passed is False

    @pytest.mark.parametrize(
        "data", [None, {}, [], {"records": [], "final": {"paper": {"de": {}}, "truth": {"ga": {}}}}]
    )
    def test_without_the_file_no_data(self, data):
        for claim in CLAIMS:
            if claim.source == "optimizers":
                assert claim.check(data, view="optimizers").passed is None


def _views_claim(key, results, kind="claim"):
    """A claim whose check returns ``results[view]`` under each view."""
    return Claim(
        key,
        f"claim {key}",
        "test",
        ((1, "phrase"),),
        lambda table, *, view: Check(results[view], f"{view} numbers"),
        tuple(results),
        kind=kind,
    )


@pytest.fixture(scope="module")
def shapes_only():
    """Every claim on clean shapes of four methods: no SM, scenes, tuning or GA."""
    table = _table(_shapes({"csm": 0.5, "sobel": 0.8, "canny": 0.2, "hed": 0.4}))
    return evaluate_claims(table, optimizers=None)


class TestVerdictAndTally:
    def test_verdict_over_the_views_with_data(self):
        claims = [
            _views_claim("all", {"paper": True, "default": True, "tuned": None}),
            _views_claim("some", {"paper": True, "default": False, "tuned": True}),
            _views_claim("none", {"paper": False, "default": None, "tuned": False}),
            _views_claim("empty", {"paper": None, "default": None}),
            _views_claim("obs", {"default": False}, kind="observation"),
        ]
        out = evaluate_claims(pd.DataFrame(), claims=claims).set_index("key")
        assert list(out["verdict"]) == [
            "reproduced", "partly reproduced", "not reproduced", "no data", "not reproduced",
        ]  # fmt: skip
        assert out.loc["some", "protocols"] == (
            "paper: reproduced; default: not reproduced; tuned: reproduced"
        )
        assert out.loc["all", "numbers"] == (
            "paper: paper numbers | default: default numbers | tuned: tuned numbers"
        )
        # each claim once, observations apart
        assert tally(out.reset_index()) == {
            "reproduced": 1, "partly reproduced": 1, "not reproduced": 1, "no data": 1,
        }  # fmt: skip

    def test_one_row_per_claim(self, shapes_only):
        assert list(shapes_only["key"]) == [c.key for c in CLAIMS]
        assert set(shapes_only["verdict"]) <= set(VERDICTS)
        assert set(shapes_only["kind"]) <= set(KINDS)
        counts = tally(shapes_only)
        assert sum(counts.values()) == sum(c.kind == "claim" for c in CLAIMS)

    def test_missing_data_is_no_data(self, shapes_only):
        out = shapes_only.set_index("key")
        for key in ("highest_cosine_steps", "horizontal_vertical", "ga_converges",
                    "adjustable_advantage", "csm_improves_on_sm"):  # fmt: skip
            assert out.loc[key, "verdict"] == "no data", key
            assert "no data" in out.loc[key, "numbers"]
        assert out.loc["comparable_accuracy", "verdict"] == "not reproduced"

    def test_paper_table_column(self, shapes_only):
        out = shapes_only.set_index("key")
        assert out.loc["sobel_highest_f1", "paper_table"] == "holds"
        assert out.loc["canny_precision_low", "paper_table"] == "holds"
        # Table 1: CSM 0.31 on the rectangle, the others' median 0.034
        assert out.loc["comparable_accuracy", "paper_table"] == "fails"
        assert out.loc["horizontal_vertical", "paper_table"] == "n/a"  # no scenes there


class TestClaimsAreCited:
    def test_every_claim_has_lines_and_phrases(self):
        keys = [c.key for c in CLAIMS]
        assert len(set(keys)) == len(keys)
        for claim in CLAIMS:
            assert claim.cited, claim.key
            for line, phrase in claim.cited:
                assert isinstance(line, int) and line > 0 and len(phrase) >= 4, claim.key
            assert claim.kind in KINDS and claim.test and claim.text
            assert set(claim.views) <= set(VIEWS)

    def test_no_speed_claim(self):
        # The paper never says CSM is about as fast as Sobel.
        assert not [c for c in CLAIMS if "fast" in c.text.lower()]

    def test_unknown_view(self):
        with pytest.raises(ValueError, match="Invalid view"):
            C.sobel_highest_f1(_table(_shapes({"sobel": 0.5})), view="seeds")
